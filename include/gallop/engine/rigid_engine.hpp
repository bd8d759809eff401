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

#include "gallop/engine/event.hpp"
#include "gallop/beam/plant.hpp"

namespace gallop {

struct RigidOptions {
  double restitution = 0.6;  // Newton's coefficient e, 0 <= e < 1
  bool pitch = false;        // heave + pitch (true) or heave-only (false)
  // A bounce whose relative velocity falls below this (m/s) is summed with its
  // chattering tail analytically (geometric series of ratio e) instead of simulated.
  // Either criterion (this, for a tail shorter than 1e-3 rad of drive phase, or
  // chatter_tolerance) suffices; in both cases the tail is
  // summed only when the gap accelerates back towards the floor at the bounce and the
  // contact force is positive at the accumulation point (then one `stick` event).
  // Setting both to 0 simulates every bounce (until its rate is below rounding).
  double chatter_velocity = 1e-9;
  // Relative chatter criterion (used besides chatter_velocity): the tail of a bounce
  // with post-impact rate v+ on a gap accelerating at a = g'' < 0 lasts
  // 2 v+ / (|a| (1 - e)); it is summed when the gap acceleration changes by at most
  // this fraction of |a| over the tail (|g'''| tail <= chatter_tolerance |a|), so that
  // the geometric series with constant acceleration is exact to that order.
  double chatter_tolerance = 1e-3;
};

namespace detail {
// Constants the engine derives from the plant once (heave-only: levers and 1/I are 0).
struct RigidConstants {
  int feet = 0;
  bool pitch = false;
  double omega = 0, gravity = 0, inv_mass = 0, inv_inertia = 0, restitution = 0;
  double lever[max_feet] = {};      // r_i (0 in heave-only runs)
  double amplitude[max_feet] = {};  // A_i
  double phase[max_feet] = {};      // psi_i
  double us[max_feet] = {};         // A_i cos psi_i: u_i = us sin(Phi) + uc cos(Phi)
  double uc[max_feet] = {};         // A_i sin psi_i
  double w[max_feet][max_feet] = {};  // Delassus matrix
  double gap_tol = 0;      // m: a gap this small is a contact
  double rate_tol = 0;     // m/s: a gap rate this small is zero
  double simultaneous_dt = 0;  // s: impacts this close in time are one two-contact impact
  double root_time_tol = 0;    // s: bracket width of the root finder
  double arc_eps = 0;          // rad: phase tolerance at the ends of a force's negative arc
  double arc_min = 0;          // rad: negative force arcs narrower than 2 arc_min are tangencies
  double chatter_velocity = 0, chatter_tolerance = 0;
};
}  // namespace detail

class RigidEngine {
 public:
  // Throws InputError on an unusable plant or options (no feet or more than max_feet,
  // non-positive mass or frequency, non-positive inertia with pitch, e outside [0, 1)).
  RigidEngine(const Plant& plant, const RigidOptions& options);

  // Advance `state` to the next event, or to `horizon` if none comes first, and
  // return that event (kind horizon in the latter case). `state` is left just after it.
  // A state that is inconsistent at its own time (a free foot on the floor and
  // approaching it, or resting on it with a positive contact force, or a stuck foot
  // whose force is not positive) first yields the event that resolves it, at that same
  // time (impact, stick or liftoff). Events:
  //   impact   Newton impact (one contact, or the two-contact LCP with a second foot
  //            striking within simultaneous_dt or on the floor, or stuck); `impulse`
  //            per foot; a stuck foot the impulse lifts is left free. Also reported for
  //            a grazing touch (rate zero within rounding) that does not stick.
  //   stick    a foot enters persistent contact: chatter summed (chatter_impacts > 0),
  //            a zero-rate landing with positive force, or the zero-rate foot after an
  //            e = 0 impact (at the impact's time).
  //   liftoff  a stuck foot's normal force (constant + sinusoid, in closed form) falls
  //            to zero; a negative-force arc narrower than 2e-5 rad (Gamma within 5e-11
  //            of 1) is a tangency and lifts nothing.
  // Never allocates; throws nothing but the NumericalError of first_root in its
  // pathological case (a gap hovering within rounding of a tangency for ~1e6 periods).
  Event advance(State& state, const SimTime& horizon) const;

  // Relative position and rate of foot i in state s (gap g_i and g_i').
  double gap(const State& s, int foot) const;
  double gap_rate(const State& s, int foot) const;

  const Plant& plant() const { return plant_; }
  const RigidOptions& options() const { return options_; }

 private:
  Plant plant_;
  RigidOptions options_;
  detail::RigidConstants k_;
};

}  // namespace gallop
