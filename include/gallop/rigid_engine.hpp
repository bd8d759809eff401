#pragma once
// The event-driven rigid-contact engine (model.md s.3): flight, Newton impact with
// restitution, two-contact impacts, chattering summed to its accumulation point,
// sticking and lift-off, for one or two feet, heave-only or heave + pitch. Between
// events every gap and normal force is a closed-form Motion, so the engine jumps
// from event to event exactly.
//
// Model/workspace split: a RigidEngine is constant after construction and can be
// shared by threads; all mutable state lives in the caller's State.
#include <cstdint>

#include "gallop/event.hpp"
#include "gallop/plant.hpp"

namespace gallop {

struct RigidOptions {
  double restitution = 0.6;  // Newton's coefficient e, 0 <= e < 1
  bool pitch = false;        // heave + pitch (true) or heave-only (false)
  // A bounce whose relative velocity falls below this (m/s) is summed with its
  // chattering tail analytically (geometric series of ratio e) instead of simulated.
  double chatter_velocity = 1e-9;
};

class RigidEngine {
 public:
  RigidEngine(const Plant& plant, const RigidOptions& options);

  // Advance `state` to the next event, or to `horizon` if none comes first, and
  // return that event (kind horizon in the latter case). `state` is left just after it.
  Event advance(State& state, const SimTime& horizon) const;

  // Relative position and rate of foot i in state s (gap g_i and g_i').
  double gap(const State& s, int foot) const;
  double gap_rate(const State& s, int foot) const;

  const Plant& plant() const { return plant_; }
  const RigidOptions& options() const { return options_; }

 private:
  Plant plant_;
  RigidOptions options_;
};

}  // namespace gallop
