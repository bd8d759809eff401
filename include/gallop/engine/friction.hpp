#pragma once
// Coulomb friction and the body's surge for a heave-only rigid body (model.md s.7). Heave-
// only the normal forces and impulses do not depend on the surge (Delassus W_nt = 0), so the
// rigid engine solves the vertical interval first and then the surge over it with this law;
// with pitch it couples friction itself and uses this over chatter tails only. The method
// (slips, cones, impacts, the long-contact skip): docs/rigid_engine.md.
#include <array>
#include <cstdint>

#include "gallop/engine/contact_system.hpp"
#include "gallop/engine/event.hpp"

namespace gallop {

// How finely the friction events are resolved (the rigid engine passes its own).
struct FrictionResolution {
  double slip_tolerance = 0;   // m/s: a slip velocity this small is zero
  double arc_min = 1e-5;       // rad: narrower cone-violation arcs are tangencies
  double arc_eps = 1e-9;       // rad: which side of a cone margin's zero a phase is on
  double root_time_tol = 0;    // s: bracket width of the slip-zero search
};

// Advance the surge of `body` (X, X') and the feet's `slip` states over `duration`
// seconds from `start`, with the feet of `stuck` (bit i: foot i) in persistent contact
// under the normal forces `normal` (constant + sinusoid of the drive phase). Adds each
// stuck foot's sliding time to `slip_time`. Flight (stuck = 0) or mu = 0: X' constant.
// Never allocates; throws NumericalError if a friction event cannot advance time.
void advance_surge(const ContactSystem& sys, const FrictionResolution& res, unsigned stuck,
                   const std::array<Harmonic, max_feet>& normal, const SimTime& start, double duration,
                   BodyState& body, std::array<std::int8_t, max_feet>& slip, std::array<double, max_feet>& slip_time);

// The friction of an impact with normal impulses `normal_impulse` (N s, per foot, at
// drive phase sp = sin Phi, cp = cos Phi): changes X' only.
void apply_friction_impulse(const ContactSystem& sys, const std::array<double, max_feet>& normal_impulse, double sp,
                            double cp, double slip_tolerance, BodyState& body);

}  // namespace gallop
