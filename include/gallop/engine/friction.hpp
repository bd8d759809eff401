#pragma once
// Coulomb friction and the body's surge for a heave-only rigid body (model.md s.7); with
// pitch the rigid engine couples friction into the vertical motion itself
// (rigid_engine.cpp, friction_impact.hpp) and uses this law over chatter tails only.
//
// Heave-only, the normal and tangential directions decouple (Delassus W_nt = 0): the
// normal forces and impulses come from the vertical dynamics unchanged, and drive the
// surge X through friction without being driven by it. So the rigid engine solves the
// vertical interval first and then, over the same interval and with the same stuck
// feet, the surge:
//
//   slip velocity  s_i = X' + h_i'(Phi),  h_i the tip's horizontal motion (sinusoid)
//   sliding        m X'' = -mu sum sigma_i N_i(Phi),  sigma_i = sign(s_i)
//                  -> X' is linear + sinusoid in time, so each slip zero is a root of
//                     the same function class as a gap (Motion's guaranteed first_root)
//   gripping       X' = -h_g'(Phi) at one foot g, while the force it needs,
//                  F_g = -m h_g'' + mu sum_(j sliding) sigma_j N_j, is inside the cone
//                  |F_g| <= mu N_g (both margins are constant + sinusoid: closed form)
//   impacts        the normal impulses P_i with friction |P_t,i| <= mu P_i, resolved as
//                  the impact process in the normal impulse (each foot's friction
//                  opposes its current slip until that slip is zero): it never creates
//                  energy, and for one foot it is s+ = sign(s-) max(|s-| - mu P/m, 0),
//                  where Newton's, Poisson's and Stronge's hypotheses all agree (W_nt = 0).
//
// A chattering tail summed by the engine (a Zeno sequence of bounces) is charged as
// persistent contact over the tail, with the chattering foot's force scaled to deliver
// the bounces' total normal impulse m_eff v (1 + e) / (1 - e).
// At a slip zero a foot grips when the cone holds, else its slip reverses; a grip ends
// where a cone margin reaches zero and the foot slides the way the missing force points.
// Within a long interval of persistent contact (the table below Gamma 1, a resting
// crawler) the surge is stepped period by period until it repeats and then extrapolated
// over the whole periods that remain (the forcing is exactly periodic there).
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
