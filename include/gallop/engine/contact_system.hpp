#pragma once
// The rigid two-foot contact system (model.md s.3), derived once from the plant: what
// every engine, the tangent model and the force accounting read, and the only place
// that turns the plant into levers, foot sinusoids and the effective-mass matrix.
//
//   gap        g_i = Y + r_i theta + u_i(Phi),   u_i = A_i sin(Phi + psi_i) = us_i sin Phi + uc_i cos Phi
//   Delassus   W_ij = 1/m + r_i r_j / I_G        (heave-only: r_i = 0, W_ij = 1/m)
//   free gap acceleration (no contact force)     a_i = -g + u_i''
//   stuck-foot forces of a stuck set S           W_SS N_S = -a_S   (model.md s.3, thesis Eqs. 18-21)
//
// With friction (model.md s.7) each foot's tip also slips: s_i = X' + d_i theta' + h_i'(Phi),
// d_i the tip's depth below the centre of mass, h_i the tip's horizontal motion. A
// tangential force F_j at foot j then turns the body too (moment d_j F_j), so with pitch
// the normal and tangential directions couple through the rest of the Delassus matrix:
//   W_nt(i, j) = r_i d_j / I_G,  W_tn(i, j) = d_i r_j / I_G,  W_tt(i, j) = 1/m + d_i d_j / I_G
// (heave-only every d_i theta' and W_nt vanish: friction drives the surge and nothing else).
// Phi = omega t mod 2 pi is the absolute drive phase; sinusoids are stored against it,
// so they are evaluated from the exact phase of a SimTime (sim_time.hpp).
//
// The plant is a precondition, not user input: design validation (design_keys.hpp)
// guarantees it, and a plant that violates it is a programming error
// (std::invalid_argument), not an InputError.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "gallop/beam/plant.hpp"
#include "gallop/engine/event.hpp"
#include "gallop/engine/impact_law.hpp"
#include "gallop/motion/harmonic.hpp"

namespace gallop {

// The forces of a stuck set, per foot (zero off the set).
struct StuckForces {
  std::array<Harmonic, max_feet> force{};
  // Coupled systems (stuck_forces with a slip pattern): the tangential force on each
  // stuck foot, -mu sign(s) N while it slides, the force that keeps it gripping else.
  std::array<Harmonic, max_feet> tangential{};
  bool ok = true;  // false: a heave-only pair that cannot both stay on the floor (inconsistent)
};

class ContactSystem {
 public:
  ContactSystem() = default;
  // Heave-only (`pitch` false) sets every lever and 1/I_G to zero. Throws
  // std::invalid_argument on a plant that breaks the preconditions above.
  // `friction` is the Coulomb coefficient of the feet on the floor; `load` (N) a constant
  // horizontal force on the body at its centre of mass toward -X (X'' gets -load / m).
  ContactSystem(const Plant& plant, bool pitch, double restitution, double friction = 0, double load = 0);

  int feet = 0;
  bool pitch = false;
  double omega = 0;        // rad/s
  double gravity = 0;      // m/s^2
  double mass = 0;         // kg
  double inertia = 0;      // kg m^2 about the centre of mass (the plant's, even heave-only)
  double inv_mass = 0;     // 1/m
  double inv_inertia = 0;  // 1/I_G (0 heave-only)
  double restitution = 0;  // Newton's e
  double friction = 0;     // Coulomb's mu
  double load = 0;         // N, horizontal, at the centre of mass, toward -X (no moment)
  // Heave + pitch with friction: the friction moment couples the tangential and normal
  // directions (W_nt != 0), and the engines resolve both together.
  bool coupled = false;
  // Coupled: no sliding pattern makes a normal force's own compliance negative (the
  // Painleve paradox: mu d_i r_i / I_G against 1/m + r_i^2 / I_G), so sustained contact
  // and impacts with friction are well posed. Always true when not coupled.
  bool painleve_free = true;
  std::array<double, max_feet> lever{};      // r_i = x_i - x_G (0 heave-only)
  std::array<double, max_feet> depth{};      // d_i, tip below the centre of mass (0 heave-only)
  std::array<double, max_feet> amplitude{};  // A_i
  std::array<double, max_feet> phase{};      // psi_i
  std::array<double, max_feet> us{};         // A_i cos psi_i
  std::array<double, max_feet> uc{};         // A_i sin psi_i
  double amplitude_max = 0;                  // max |A_i|
  // The foot tips' horizontal motion relative to the body, h_i = ts_i sin Phi + tc_i cos Phi.
  std::array<double, max_feet> ts{};
  std::array<double, max_feet> tc{};
  Delassus delassus;                         // W

  // Length and speed scales of the motion: the largest foot amplitude plus the
  // free-fall distance over one radian of drive phase, and the matching speed.
  double length_scale() const;
  double speed_scale() const;

  double effective_mass(int i) const { return 1.0 / delassus.w[i][i]; }
  // The coupling blocks of the Delassus matrix (header comment): rate change at contact i
  // per unit impulse at contact j, normal (n) or tangential (t).
  double w_nt(int i, int j) const { return lever[i] * depth[j] * inv_inertia; }
  double w_tn(int i, int j) const { return depth[i] * lever[j] * inv_inertia; }
  double w_tt(int i, int j) const { return inv_mass + depth[i] * depth[j] * inv_inertia; }

  double foot_position(int i, double sp, double cp) const { return us[i] * sp + uc[i] * cp; }
  double foot_velocity(int i, double sp, double cp) const { return omega * (us[i] * cp - uc[i] * sp); }
  double foot_acceleration(int i, double sp, double cp) const { return -omega * omega * foot_position(i, sp, cp); }
  double tip_position(int i, double sp, double cp) const { return ts[i] * sp + tc[i] * cp; }
  double tip_velocity(int i, double sp, double cp) const { return omega * (ts[i] * cp - tc[i] * sp); }
  // Slip velocity of foot i on the floor: X' plus the tip's horizontal velocity (plus
  // d_i theta' with pitch).
  double slip_velocity(const BodyState& b, int i, double sp, double cp) const {
    const double s = b.surge_velocity + tip_velocity(i, sp, cp);
    return pitch ? s + depth[i] * b.pitch_rate : s;
  }

  // Gap and gap rate of foot i for body state b at drive phase Phi (sp = sin Phi, cp = cos Phi).
  double gap(const BodyState& b, int i, double sp, double cp) const {
    return b.height + lever[i] * b.pitch + us[i] * sp + uc[i] * cp;
  }
  double gap_rate(const BodyState& b, int i, double sp, double cp) const {
    return b.velocity + lever[i] * b.pitch_rate + omega * (us[i] * cp - uc[i] * sp);
  }
  double gap(const State& s, int i) const { return gap(s.body, i, std::sin(s.time.phase), std::cos(s.time.phase)); }
  double gap_rate(const State& s, int i) const {
    return gap_rate(s.body, i, std::sin(s.time.phase), std::cos(s.time.phase));
  }

  // Gap acceleration of foot i with no contact force: -g + u_i''.
  Harmonic free_gap_acceleration(int i) const {
    const double w2 = omega * omega;
    return Harmonic{-gravity, -w2 * us[i], -w2 * uc[i]};
  }
  // The normal forces of the feet of `stuck` (bit i: foot i) held at g = g' = 0.
  // A heave-only pair (W singular) gets the minimum-norm, even split of the load.
  StuckForces stuck_forces(unsigned stuck) const;
  // Coupled: the normal and tangential forces of the feet of `stuck` with foot i sliding
  // forward (slip[i] = +1: friction -mu N_i), backward (-1) or gripping (0: its slip held
  // at zero). Both feet gripping share one tangential force equally (their tips move
  // alike: the only way both can grip). Solves the gap (and gripping slip) accelerations
  // to zero with the whole Delassus matrix.
  StuckForces stuck_forces(unsigned stuck, const std::array<std::int8_t, max_feet>& slip) const;

  // The set of stuck feet of a state, as a bit mask.
  unsigned stuck_set(const State& s) const {
    unsigned m = 0;
    for (int i = 0; i < feet; ++i)
      if (s.contact[static_cast<std::size_t>(i)] == FootContact::stuck) m |= 1u << i;
    return m;
  }
};

}  // namespace gallop
