#pragma once
// The event-driven rigid-contact engine (model.md s.3): flight, Newton impact with
// restitution, two-contact impacts, chattering summed to its accumulation point,
// sticking and lift-off, for one or two feet, heave-only or heave + pitch. Between
// events every gap and normal force is a closed-form Motion, so the engine jumps
// from event to event exactly.
//
// With friction (ContactSystem::friction) the body's surge X, X' and each stuck foot's
// slip state are advanced over every interval and at every impact, and each event carries
// the feet's sliding time since the last. Heave-only (friction.hpp) the vertical motion
// does not depend on them (the same bits with or without friction). Heave + pitch
// (ContactSystem::coupled) the friction moment turns the body: each stuck set is
// tabulated per slip pattern (normal and tangential forces solved together), slip zeros
// and grip ends end intervals inside one advance, and impacts follow the impact process
// with Stronge's restitution (friction_impact.hpp). No linearisation then: constructing
// the TangentModel of a coupled system throws InputError naming friction.coefficient.
//
// Model/workspace split: a RigidEngine is constant after construction and can be
// shared by threads; all mutable state lives in the caller's State.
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
  // A bounce whose relative velocity falls below this (m/s) is summed with its
  // chattering tail analytically (geometric series of ratio e) instead of simulated,
  // provided its tail is shorter than chatter_tail_phase (near a zero of the contact
  // force a slow tail could otherwise span the arc where the floor pulls away).
  // Either criterion (this, or chatter_tolerance) suffices; in both cases the tail is
  // summed only when the gap accelerates back towards the floor at the bounce and the
  // contact force is positive at the accumulation point (then one `stick` event).
  // Setting both to 0 simulates every bounce (until its rate is below rounding).
  double chatter_velocity = 1e-9;
  double chatter_tail_phase = 1e-3;
  // Relative chatter criterion (used besides chatter_velocity): the tail of a bounce
  // with post-impact rate v+ on a gap accelerating at a = g'' < 0 lasts
  // 2 v+ / (|a| (1 - e)); it is summed when the gap acceleration changes by at most
  // this fraction of |a| over the tail (|g'''| tail <= chatter_tolerance |a|), so that
  // the geometric series with constant acceleration is exact to that order.
  double chatter_tolerance = 1e-3;
  // A gap below gap_tolerance x length_scale is a contact; a gap rate below
  // rate_tolerance x speed_scale is zero (both plus the rounding of the state itself).
  double gap_tolerance = 1e-12;
  double rate_tolerance = 1e-12;
  // Impacts closer than this (rad) are one two-contact impact.
  double simultaneous_phase = 1e-9;
  // Bracket width of the guaranteed first-root search (rad).
  double root_phase_tolerance = 1e-13;
  // At both ends of a stuck foot's negative force arc, this phase (rad) decides
  // which side the force is on (so sticking and flying never both look admissible).
  double arc_phase_tolerance = 1e-9;
  // Negative force arcs narrower than twice this (rad) are tangencies and lift nothing
  // (1e-5: Gamma within 5e-11 of 1).
  double tangency_half_width = 1e-5;
  // Linearisation (linearisation()): an impact slower than this x speed_scale is a
  // grazing touch, whose square-root singular map is passed with the identity.
  double grazing_rate = 1e-9;
};

struct RigidTables;  // what each stuck set fixes, once per engine (rigid_engine.cpp)

class RigidEngine {
 public:
  static constexpr bool compliant = false;  // events carry Newton impulses (engine_concept.hpp)
  // Throws std::invalid_argument on negative tolerances (a programming error: the
  // system's preconditions are ContactSystem's).
  explicit RigidEngine(const ContactSystem& system, const RigidOptions& options = {});

  // Advance `state` to the next event, or to `horizon` if none comes first, and
  // return that event (kind horizon in the latter case). `state` is left just after it.
  // A state that is inconsistent at its own time (a free foot on the floor and
  // approaching it, or resting on it with a positive contact force, or a stuck foot
  // whose force is not positive) first yields the event that resolves it, at that same
  // time (impact, stick or liftoff). Events:
  //   impact   Newton impact (one contact, or the two-contact LCP with a second foot
  //            striking within simultaneous_phase or on the floor, or stuck); `impulse`
  //            per foot; a stuck foot the impulse lifts is left free. Also reported for
  //            a grazing touch (rate zero within rounding) that does not stick.
  //   stick    a foot enters persistent contact: chatter summed (chatter_impacts > 0),
  //            a zero-rate landing with positive force, or the zero-rate foot after an
  //            e = 0 impact (at the impact's time).
  //   liftoff  a stuck foot's normal force (constant + sinusoid, in closed form) falls
  //            to zero; a negative-force arc narrower than 2 tangency_half_width is a
  //            tangency and lifts nothing.
  // Never allocates; throws nothing but the NumericalError of first_root in its
  // pathological case (a gap hovering within rounding of a tangency for ~1e6 periods).
  Event advance(State& state, const SimTime& horizon) const;
  // Coupled friction (ContactSystem::coupled) only: the same, carrying `tangent`'s columns
  // (body rows Y, Y', theta, theta' and X' in its surge row) through the interval: the
  // analysis' Lyapunov exponents where linearisation() has no model yet. Throws
  // std::logic_error on an uncoupled system (its tangents are linearisation()'s).
  Event advance(State& state, const SimTime& horizon, CarriedTangent* tangent) const;

  const ContactSystem& system() const { return system_; }
  const RigidOptions& options() const { return options_; }
  // The engine's linearisation: the capability analysis asks for (engine_concept.hpp).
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
