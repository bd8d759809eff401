#pragma once
// The rigid impact with Coulomb friction when the normal and tangential directions are
// coupled (heave + pitch: the friction moment d_j P_t,j turns the body, so it changes
// every normal rate too; contact_system.hpp's W_nt). model.md s.7.
//
// Newton's restitution (v+ = -e v-) can then create energy: friction may stop or
// reverse the slip during the impact, and Newton's rule ignores how the normal impulse
// was delivered. This law follows the impact process instead (Darboux, Keller), with
// Stronge's energetic coefficient of restitution:
//
//   - the striking contact p's normal impulse P grows from 0; per unit of it, each
//     contact's tangential impulse is -mu sign(s) times its normal one while it slides,
//     or whatever keeps s = 0 while that stays within its cone (stick);
//   - a held contact h (on the floor, not approaching: a stuck foot) takes normal impulse
//     only to keep its normal rate from going negative (perfectly plastic, e = 0), with
//     its own friction;
//   - compression ends where p's normal rate reaches zero, having done work W_c <= 0 on
//     it; restitution goes on until the normal work of restitution is -e^2 W_c (Stronge,
//     J. Appl. Mech. 58:1049, 1991).
// Everything is piecewise linear in P (each contact's rates are constant between a slip
// reaching zero, a held contact landing, and the end of compression), so the process is
// solved piece by piece in closed form.
//
// Energy: the impulses' work on the contact velocities is the normal work of p,
// (1 - e^2) W_c <= 0, plus each held contact's normal work (zero: it acts at zero rate)
// plus friction's (<= 0: it opposes slip, or acts at zero slip). So no impact gains
// energy in the feet's frame, whatever the slip does. Without coupling (W_nt = 0) the
// normal rate grows linearly and this is Newton's, Poisson's and Stronge's one answer.
//
// Two contacts striking together are resolved one after the other, the faster first
// (each step dissipative), until none approaches.
#include <array>

#include "gallop/engine/contact_system.hpp"
#include "gallop/engine/event.hpp"

namespace gallop {

struct FrictionImpact {
  std::array<double, max_feet> normal{};      // P_n,i >= 0, N s
  std::array<double, max_feet> tangential{};  // P_t,i, |P_t,i| <= mu P_n,i, N s
};

// Resolve the impact of the contacts in `contacts` (bit i: foot i, all on the floor) on
// body `b` at drive phase Phi (sp = sin Phi, cp = cos Phi): changes Y', theta' and X'
// of `b` and returns the impulses. A contact approaching faster than `rate_tol` strikes;
// a slip within `slip_tol` of zero is zero. Throws NumericalError if the process jams
// (a normal rate that the impulse cannot raise: excluded by ContactSystem::painleve_free).
FrictionImpact friction_impact(const ContactSystem& sys, unsigned contacts, double sp, double cp, double rate_tol,
                               double slip_tol, BodyState& b);

// The same impact's body velocities after it, (Y', theta', X'), and their derivatives
// with respect to the velocities before it and the drive phase, (Y', theta', X', Phi):
// exact along the impact's pieces (forward-mode differentiation of the same process).
struct FrictionImpactJacobian {
  double velocity[3] = {};
  double derivative[3][4] = {};
};
FrictionImpactJacobian friction_impact_jacobian(const ContactSystem& sys, unsigned contacts, double phase,
                                                double rate_tol, double slip_tol, const BodyState& b);

}  // namespace gallop
