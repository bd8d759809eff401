#pragma once
// Internal to the rigid engine (src/engine/rigid/): what every phase reads. The engine's
// constants (Konst: the system, the resolutions, the per-stuck-set tables), the closed
// form of the body between events (a quadratic plus a sinusoid against the absolute drive
// phase, per stuck set: Mode) and the rounding levels of a gap and a gap rate.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>

#include "../harmonic_arc.hpp"
#include "gallop/engine/contact_system.hpp"
#include "gallop/engine/foot_mask.hpp"
#include "gallop/engine/event.hpp"
#include "gallop/engine/friction.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "gallop/motion/harmonic.hpp"

namespace gallop::rigid {

inline constexpr double pi = std::numbers::pi;
inline constexpr double two_pi = 2 * std::numbers::pi;
inline constexpr double inf = std::numeric_limits<double>::infinity();

inline unsigned bit(int i) { return 1u << i; }
inline int lowest(unsigned mask) { return mask & 1u ? 0 : (mask & 2u ? 1 : -1); }
inline int popcount(unsigned mask) { return static_cast<int>(mask & 1u) + static_cast<int>((mask >> 1) & 1u); }

struct Tables;
// The table entry of a stuck set: the set itself, or with coupled friction (heave +
// pitch, ContactSystem::coupled) the set and its feet's slip pattern, each stuck foot
// sliding forward (+1), backward (-1) or gripping (0).
inline int mode_index(unsigned A, const std::array<std::int8_t, max_feet>& slip) {
  const int s0 = A & 1u ? slip[0] + 1 : 1, s1 = A & 2u ? slip[1] + 1 : 1;
  return static_cast<int>(A) + 4 * (s0 + 3 * s1);
}
inline constexpr int table_size = 4 * 9;

// What the helpers below read: the contact system, the engine's resolution and its
// per-stuck-set tables.
struct Konst {
  const ContactSystem& sys;
  const RigidOptions& opt;
  const Tables& tab;
  double gap_tol, rate_tol, simultaneous_dt, root_time_tol;  // absolute: m, m/s, s, s
  // Coupled: the slip pattern the tables are read with (each foot's, were it stuck:
  // decided at the start of an advance, the stuck feet's kept in the state).
  std::array<std::int8_t, max_feet> slip{};
  FrictionResolution friction() const {
    return FrictionResolution{rate_tol, opt.tangency_half_width, opt.arc_phase_tolerance, root_time_tol};
  }
  int mode(unsigned A) const { return sys.coupled ? mode_index(A, slip) : static_cast<int>(A); }
};

using detail::Arc;
using detail::nonpos_now;
using detail::time_to_nonpos;
using detail::time_to_positive;
inline Arc make_arc(const Harmonic& h, double arc_min) { return detail::make_arc(h.c0, h.s, h.c, arc_min); }

// Normal forces of the stuck set A (constant + sinusoid): W_AA N = -a_free (ContactSystem);
// coupled, with the tangential forces F of the slip pattern solved together.
struct Forces {
  std::array<Harmonic, max_feet> N{}, F{};
  bool ok = true;  // false: a heave-only pair of feet that cannot both stay on the floor
};
Forces compute_stuck_forces(const ContactSystem& sys, unsigned A);
Forces compute_stuck_forces(const ContactSystem& sys, unsigned A, const std::array<std::int8_t, max_feet>& slip);
// Gap acceleration of free foot j while the feet of A are stuck with forces f.
Harmonic gap_accel(const ContactSystem& sys, unsigned A, const Forces& f, int j);

// What a stuck set A fixes whatever the state, computed once per engine by the same
// expressions the events used (so the same bits): the stuck feet's forces and the arcs
// where they are negative, the free feet's gap accelerations and their arcs, and the
// amplitude and phase offset of each free foot's gap sinusoid in that mode.
// Indexed by Konst::mode (the stuck set, with coupled friction its slip pattern too);
// coupled, also the gripping foot's friction cone margins mu N_g + F_g and mu N_g - F_g
// (the pair's joint cone when both grip).
struct Tables {
  std::array<Forces, table_size> forces{};
  std::array<std::array<Arc, max_feet>, table_size> force_arc{}, accel_arc{};
  // a free foot's gap acceleration and |g'''| bound (|sinusoid| omega): the chatter test's
  std::array<std::array<Harmonic, max_feet>, table_size> accel{};
  std::array<std::array<double, max_feet>, table_size> jerk{};
  std::array<std::array<double, max_feet>, table_size> gap_amp{}, gap_phase{};
  // sin and cos of the gap sinusoid's phase offset (flight: the foot's own phase), so that
  // a search starting at an event rotates the event's sin and cos instead of evaluating
  std::array<std::array<double, max_feet>, table_size> gap_phase_sin{}, gap_phase_cos{};
  std::array<Arc, table_size> cone_plus{}, cone_minus{};
};
inline const Forces& stuck_forces(const Konst& k, unsigned A) { return k.tab.forces[k.mode(A)]; }

// The body's trajectory with the feet of A stuck (coupled friction: its surge X too).
struct Mode {
  unsigned stuck = 0;
  int index = 0;               // the tables' entry (Konst::mode)
  const Forces* f = nullptr;  // the stuck feet's forces (the engine's tables outlive a mode)
  Harmonic Y, th, X;
};
Mode make_mode(const Konst& k, unsigned A, const Forces& f, const BodyState& b, double sp0, double cp0);
inline void eval_body(const Konst& k, const Mode& m, double tau, double sp, double cp, BodyState& b) {
  b.height = m.Y.at(tau, sp, cp);
  b.velocity = m.Y.rate(tau, sp, cp, k.sys.omega);
  if (k.sys.pitch) {
    b.pitch = m.th.at(tau, sp, cp);
    b.pitch_rate = m.th.rate(tau, sp, cp, k.sys.omega);
  }
  if (k.sys.coupled) {
    b.surge = m.X.at(tau, sp, cp);
    b.surge_velocity = m.X.rate(tau, sp, cp, k.sys.omega);
  }
}


// How a free foot starts the interval.
enum class Start : unsigned char { clear, rising, resting, approaching };

// Rounding level of foot i's gap in body state b: a gap this small is a contact.
inline double gap_resolution(const Konst& k, const BodyState& b, int i) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  return k.gap_tol + 8 * eps * (std::fabs(b.height) + std::fabs(k.sys.lever[i] * b.pitch) + std::fabs(k.sys.amplitude[i]));
}


// Rounding level of foot i's gap rate in body state b: a rate this small is zero.
inline double rate_resolution(const Konst& k, const BodyState& b, int i) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  return k.rate_tol + 8 * eps * (std::fabs(b.velocity) + std::fabs(k.sys.lever[i] * b.pitch_rate) +
                                 std::fabs(k.sys.amplitude[i]) * k.sys.omega);
}

// The tables of every stuck set (and coupled, slip pattern) of `k.sys`, into `k.tab`.
void fill_tables(Konst& k, Tables& tab);

}  // namespace gallop::rigid

namespace gallop {
struct RigidTables : rigid::Tables {};
}  // namespace gallop
