#pragma once
// The event-driven rigid-contact engine (model.md s.3, s.6, s.7): flight, Newton impact with
// restitution, two-contact impacts, chattering summed to its accumulation point, sticking and
// lift-off, for one or two feet, heave-only or heave + pitch, with Coulomb friction. Between
// events everything is closed form, so the engine jumps from event to event exactly. The
// method and its parts (src/engine/rigid/): docs/rigid_engine.md.
//
// Model/workspace split: a RigidEngine is constant after construction and can be shared by
// threads; all mutable state lives in the caller's State.
#include <cstdint>
#include <memory>

#include "gallop/engine/carried_tangent.hpp"
#include "gallop/engine/contact_system.hpp"
#include "gallop/engine/event.hpp"
#include "gallop/engine/tangent_map.hpp"

namespace gallop {

// Numerical resolution of the rigid engine. The physics (plant, pitch, restitution)
// is the ContactSystem's; these say how finely it is resolved. Lengths and speeds are
// relative to the system's scales (ContactSystem::length_scale, speed_scale), phases
// in rad of drive phase (time tolerances are phase / omega).
struct RigidOptions {
  // Chattering tails (docs/rigid_engine.md): a bounce slower than chatter_velocity (m/s)
  // whose tail spans at most chatter_tail_phase (rad), or whose gap acceleration changes
  // by at most chatter_tolerance of itself over the tail, is summed analytically. Both
  // criteria 0: every bounce simulated.
  double chatter_velocity = 1e-9;
  double chatter_tail_phase = 1e-3;
  double chatter_tolerance = 1e-3;
  // A gap below gap_tolerance x length_scale is a contact; a gap rate below
  // rate_tolerance x speed_scale is zero (both plus the rounding of the state itself).
  double gap_tolerance = 1e-12;
  double rate_tolerance = 1e-12;
  // Impacts closer than this (rad) are one two-contact impact.
  double simultaneous_phase = 1e-9;
  // Bracket width of the guaranteed first-root search (rad).
  double root_phase_tolerance = 1e-13;
  // Which side of a zero of a force or cone margin a phase is on (rad), so that two
  // complementary decisions (stick or fly, grip or slide) never both look admissible.
  double arc_phase_tolerance = 1e-9;
  // Negative force arcs narrower than twice this (rad) are tangencies and lift nothing.
  double tangency_half_width = 1e-5;
  // Linearisation: an impact slower than this x speed_scale is a grazing touch (identity).
  double grazing_rate = 1e-9;
};

struct RigidTables;  // what each stuck set fixes, once per engine (rigid_engine.cpp)

class RigidEngine {
 public:
  static constexpr bool compliant = false;  // events carry Newton impulses (engine_concept.hpp)
  // Throws std::invalid_argument on negative tolerances (a programming error: the
  // system's preconditions are ContactSystem's).
  explicit RigidEngine(const ContactSystem& system, const RigidOptions& options = {});

  // Advance `state` to the next event (impact, stick, liftoff; docs/rigid_engine.md), or to
  // `horizon` if none comes first, and return it; `state` is left just after it. A state
  // inconsistent at its own time first yields the event that resolves it, at that time.
  // Never allocates; throws nothing but first_root's NumericalError in its pathological
  // case (a gap hovering within rounding of a tangency for ~1e6 periods).
  Event advance(State& state, const SimTime& horizon) const;
  // The same, carrying `tangent`'s columns (body rows Y, Y', theta, theta' and X' in its
  // surge row) through the interval. Precondition carries_tangents() (else
  // std::logic_error: an uncoupled system's tangents are linearisation()'s).
  Event advance(State& state, const SimTime& horizon, CarriedTangent* tangent) const;
  // What this engine can do for its system (engine_concept.hpp): carry tangents under
  // coupled friction, else give its linearisation (no model of the coupled one yet).
  bool carries_tangents() const { return system_.coupled; }
  bool linearisable() const { return !system_.coupled; }

  const ContactSystem& system() const { return system_; }
  const RigidOptions& options() const { return options_; }
  // The engine's linearisation. Precondition linearisable() (else InputError).
  TangentModel linearisation() const { return TangentModel(system_, options_.grazing_rate); }

 private:
  ContactSystem system_;
  RigidOptions options_;
  // Absolute resolutions, derived once from the options and the system's scales.
  double gap_tol_ = 0, rate_tol_ = 0;  // m, m/s
  double simultaneous_dt_ = 0;         // s
  double root_time_tol_ = 0;           // s
  std::shared_ptr<const RigidTables> tables_;
};

}  // namespace gallop
