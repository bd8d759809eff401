// The event-driven rigid-contact engine (model.md s.3, s.6).
//
// Between two events the contact configuration (the set S of stuck feet) is fixed and
// every quantity is closed form in the local time tau since the last event:
//
//   - the normal force of a stuck foot is a constant plus a sinusoid at the drive
//     frequency (the accelerations are prescribed by gravity and the feet);
//   - the body's Y and theta, and so every free foot's gap, are a quadratic in tau plus
//     a sinusoid (Motion).
//
// Sinusoids are stored against the ABSOLUTE drive phase Phi = omega t mod 2 pi
// (s sin Phi + c cos Phi), so states are evaluated at the exact phase of a SimTime,
// never at omega tau of a long double-precision tau.
//
// Events: a free foot's first contact (guaranteed first root of its gap, Motion's
// first_root, searched on gap/tau right after the foot left the floor), a stuck foot's
// lift-off (first zero of its force, in closed form: constant + sinusoid), the
// horizon. Contacts are resolved by the small LCPs of impact_law.hpp: Newton impacts
// at velocity level, sticking / separation at acceleration level. Chattering tails
// are summed to their accumulation point.
//
// Degenerate zeros (a force or a gap acceleration touching zero, a contact landing
// with zero rate) are decided by one function, the arc classification of a constant +
// sinusoid below, so that the decision to stick and the next lift-off search (or the
// decision to fly and the next landing search) always agree and time always advances.
#include "gallop/engine/rigid_engine.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "gallop/design/errors.hpp"
#include "gallop/engine/friction.hpp"
#include "gallop/engine/friction_impact.hpp"
#include "gallop/engine/impact_law.hpp"
#include "gallop/engine/laws/coulomb.hpp"
#include "gallop/motion/motion.hpp"
#include "gallop/motion/phase_sincos.hpp"
#include "harmonic_arc.hpp"

namespace gallop {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double two_pi = 2 * std::numbers::pi;
constexpr double inf = std::numeric_limits<double>::infinity();

inline unsigned bit(int i) { return 1u << i; }
inline bool has(unsigned mask, int i) { return (mask >> i) & 1u; }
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
constexpr int table_size = 4 * 9;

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

// c0 + c1 tau + c2 tau^2 + s sin(Phi) + c cos(Phi), Phi = Phi0 + omega tau.
struct Qs {
  double c0 = 0, c1 = 0, c2 = 0, s = 0, c = 0;
};
inline Qs qs(const Harmonic& h) { return Qs{h.c0, 0, 0, h.s, h.c}; }
// Gap acceleration of foot i with no contact force: -g + u_i''.
inline Qs free_accel(const ContactSystem& sys, int i) { return qs(sys.free_gap_acceleration(i)); }
inline double q_val(const Qs& q, double tau, double sp, double cp) {
  return q.c0 + tau * (q.c1 + tau * q.c2) + q.s * sp + q.c * cp;
}
inline double q_der(const Qs& q, double tau, double sp, double cp, double w) {
  return q.c1 + 2 * q.c2 * tau + w * (q.s * cp - q.c * sp);
}
inline void q_axpy(Qs& y, double a, const Qs& x) {
  y.c0 += a * x.c0;
  y.c1 += a * x.c1;
  y.c2 += a * x.c2;
  y.s += a * x.s;
  y.c += a * x.c;
}
// The motion with x(0) = x0, x'(0) = v0 and x'' = acc (a constant + sinusoid).
inline Qs integrate2(const Qs& acc, double x0, double v0, double sp0, double cp0, double w) {
  double S0 = acc.s * sp0 + acc.c * cp0;   // sinusoid at tau = 0
  double dS0 = acc.s * cp0 - acc.c * sp0;  // its d/dPhi
  double iw2 = 1.0 / (w * w);
  return Qs{x0 + S0 * iw2, v0 + dS0 / w, 0.5 * acc.c0, -acc.s * iw2, -acc.c * iw2};
}

using detail::Arc;
using detail::nonpos_now;
using detail::time_to_nonpos;
using detail::time_to_positive;
inline Arc make_arc(const Qs& h, double arc_min) { return detail::make_arc(h.c0, h.s, h.c, arc_min); }

// Normal forces of the stuck set A (constant + sinusoid): W_AA N = -a_free (ContactSystem);
// coupled, with the tangential forces F of the slip pattern solved together.
struct Forces {
  std::array<Qs, max_feet> N{}, F{};
  bool ok = true;  // false: a heave-only pair of feet that cannot both stay on the floor
};
Forces compute_stuck_forces(const ContactSystem& sys, unsigned A) {
  const StuckForces sf = sys.stuck_forces(A);
  Forces f;
  f.ok = sf.ok;
  for (int i = 0; i < sys.feet; ++i) f.N[i] = qs(sf.force[i]);
  return f;
}
Forces compute_stuck_forces(const ContactSystem& sys, unsigned A, const std::array<std::int8_t, max_feet>& slip) {
  const StuckForces sf = sys.stuck_forces(A, slip);
  Forces f;
  f.ok = sf.ok;
  for (int i = 0; i < sys.feet; ++i) f.N[i] = qs(sf.force[i]), f.F[i] = qs(sf.tangential[i]);
  return f;
}

// Gap acceleration of free foot j while the feet of A are stuck with forces f.
inline Qs gap_accel(const ContactSystem& sys, unsigned A, const Forces& f, int j) {
  Qs F = free_accel(sys, j);
  for (int i = 0; i < sys.feet; ++i)
    if (has(A, i)) {
      q_axpy(F, sys.delassus.w[j][i], f.N[i]);
      if (sys.coupled) q_axpy(F, sys.w_nt(j, i), f.F[i]);
    }
  return F;
}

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
  std::array<std::array<Qs, max_feet>, table_size> accel{};
  std::array<std::array<double, max_feet>, table_size> jerk{};
  std::array<std::array<double, max_feet>, table_size> gap_amp{}, gap_phase{};
  std::array<Arc, table_size> cone_plus{}, cone_minus{};
};
inline const Forces& stuck_forces(const Konst& k, unsigned A) { return k.tab.forces[k.mode(A)]; }

}  // namespace
struct RigidTables : Tables {};
namespace {

// The surge over `duration` from st.time with the feet of A stuck under forces f
// (friction.hpp); the vertical state is the caller's.
// Coupled, the surge is the mode's (eval_body) and only the sliding time is counted here,
// except over a chatter tail (`tail`): there the surge follows friction.hpp's law under the
// tail's normal forces, as heave-only (the tail's friction moment on the pitch, over a
// fraction chatter_tail_phase of a radian, is not resolved).
void advance_surge(const Konst& k, unsigned A, const Forces& f, State& st, double duration,
                   std::array<double, max_feet>& slip_time, bool tail = false) {
  if (k.sys.coupled && !tail) {
    for (int i = 0; i < k.sys.feet; ++i)
      if (has(A, i) && k.slip[i] != 0) slip_time[i] += duration;
    return;
  }
  std::array<Harmonic, max_feet> normal{};
  for (int i = 0; i < k.sys.feet; ++i) normal[i] = Harmonic{f.N[i].c0, f.N[i].s, f.N[i].c};
  advance_surge(k.sys, k.friction(), A, normal, st.time, duration, st.body, st.slip, slip_time);
}
// A foot that leaves persistent contact forgets its slip.
inline void release_slip(State& st, int feet) {
  for (int i = 0; i < feet; ++i)
    if (st.contact[static_cast<std::size_t>(i)] != FootContact::stuck) st.slip[static_cast<std::size_t>(i)] = 0;
}

// Does free foot j (gap 0, rate 0) leave the floor while the feet of A stay stuck?
// Decided on the force j would carry if it stuck too (A + j), so that it is the exact
// complement of "j can stick"; on the gap acceleration when A + j cannot all stick.
bool separates(const Konst& k, unsigned A, int j, double Phi) {
  const int B = k.mode(A | bit(j));
  if (k.tab.forces[B].ok) return nonpos_now(k.tab.force_arc[B][j], Phi, k.opt.arc_phase_tolerance);
  return !nonpos_now(k.tab.accel_arc[k.mode(A)][j], Phi, k.opt.arc_phase_tolerance);
}
// How long free foot j (gap 0, rate 0) keeps a positive gap acceleration, with A stuck.
double separation_time(const Konst& k, unsigned A, int j, double Phi) {
  const double eps = k.opt.arc_phase_tolerance;
  const int B = k.mode(A | bit(j));
  if (k.tab.forces[B].ok) return time_to_positive(k.tab.force_arc[B][j], Phi, eps, k.sys.omega);
  return time_to_nonpos(k.tab.accel_arc[k.mode(A)][j], Phi, eps, k.sys.omega);
}

// Acceleration-level contact problem of the feet in C (all at gap 0 and rate 0): the
// set that stays stuck, with positive forces, while the others separate.
unsigned stuck_set(const Konst& k, unsigned C, double Phi) {
  const unsigned order[4] = {0u, 1u, 2u, 3u};
  for (unsigned A : order) {
    if ((A & ~C) != 0) continue;
    const int mA = k.mode(A);
    if (!k.tab.forces[mA].ok) continue;
    bool ok = true;
    for (int i = 0; i < k.sys.feet && ok; ++i) {
      if (has(A, i)) ok = !nonpos_now(k.tab.force_arc[mA][i], Phi, k.opt.arc_phase_tolerance);
      else if (has(C, i)) ok = separates(k, A, i, Phi);
    }
    if (ok) return A;
  }
  // Tolerance conflict (not expected): the LCP on the accelerations at this instant.
  std::array<double, max_feet> b{};
  double sp = std::sin(Phi), cp = std::cos(Phi), scale = 0;
  for (int i = 0; i < k.sys.feet; ++i) {
    Qs a = free_accel(k.sys, i);
    b[i] = a.c0 + a.s * sp + a.c * cp;
    scale = std::max(scale, std::fabs(b[i]));
  }
  return solve_lcp(k.sys.delassus, b, C, lcp_relative_tolerance * scale).active & C;
}

// The body's trajectory with the feet of A stuck (coupled friction: its surge X too).
struct Mode {
  unsigned stuck = 0;
  int index = 0;  // the tables' entry (Konst::mode)
  Forces f;
  Qs Y, th, X;
};
Mode make_mode(const Konst& k, unsigned A, const Forces& f, const BodyState& b, double sp0, double cp0) {
  Mode m;
  m.stuck = A;
  m.index = k.mode(A);
  m.f = f;
  if (A == 0) {
    m.Y = Qs{b.height, b.velocity, -0.5 * k.sys.gravity, 0, 0};
    m.th = Qs{b.pitch, b.pitch_rate, 0, 0, 0};
    m.X = Qs{b.surge, b.surge_velocity, 0, 0, 0};
    return m;
  }
  Qs ya{-k.sys.gravity, 0, 0, 0, 0}, ta{}, xa{};
  for (int i = 0; i < k.sys.feet; ++i)
    if (has(A, i)) {
      q_axpy(ya, k.sys.inv_mass, f.N[i]);
      q_axpy(ta, k.sys.inv_inertia * k.sys.lever[i], f.N[i]);
      if (k.sys.coupled) {
        q_axpy(ta, k.sys.inv_inertia * k.sys.depth[i], f.F[i]);
        q_axpy(xa, k.sys.inv_mass, f.F[i]);
      }
    }
  m.Y = integrate2(ya, b.height, b.velocity, sp0, cp0, k.sys.omega);
  m.th = integrate2(ta, b.pitch, b.pitch_rate, sp0, cp0, k.sys.omega);
  if (k.sys.coupled) m.X = integrate2(xa, b.surge, b.surge_velocity, sp0, cp0, k.sys.omega);
  return m;
}
inline void eval_body(const Konst& k, const Mode& m, double tau, double sp, double cp, BodyState& b) {
  b.height = q_val(m.Y, tau, sp, cp);
  b.velocity = q_der(m.Y, tau, sp, cp, k.sys.omega);
  if (k.sys.pitch) {
    b.pitch = q_val(m.th, tau, sp, cp);
    b.pitch_rate = q_der(m.th, tau, sp, cp, k.sys.omega);
  }
  if (k.sys.coupled) {
    b.surge = q_val(m.X, tau, sp, cp);
    b.surge_velocity = q_der(m.X, tau, sp, cp, k.sys.omega);
  }
}

// Move the body along M^-1 J^T so that the gaps (or the gap rates) of the feet in
// `mask` vanish (least squares for an inconsistent heave-only pair).
void project(const Konst& k, BodyState& b, unsigned mask, double sp, double cp, bool rates) {
  if (mask == 0) return;
  if (mask != 3u) {  // one contact
    int i = lowest(mask);
    double val = rates ? k.sys.gap_rate(b, i, sp, cp) : k.sys.gap(b, i, sp, cp);
    double z = -val / k.sys.delassus.w[i][i];
    if (rates) {
      b.velocity += k.sys.inv_mass * z;
      b.pitch_rate += k.sys.inv_inertia * k.sys.lever[i] * z;
    } else {
      b.height += k.sys.inv_mass * z;
      b.pitch += k.sys.inv_inertia * k.sys.lever[i] * z;
    }
    return;
  }
  std::array<double, max_feet> val{};
  for (int i = 0; i < k.sys.feet; ++i)
    if (has(mask, i)) val[i] = rates ? k.sys.gap_rate(b, i, sp, cp) : k.sys.gap(b, i, sp, cp);
  std::array<double, max_feet> z{};
  detail::solve_block(k.sys.delassus, val, mask, z);
  double dy = 0, dth = 0;
  for (int i = 0; i < k.sys.feet; ++i) {
    dy += k.sys.inv_mass * z[i];
    dth += k.sys.inv_inertia * k.sys.lever[i] * z[i];
  }
  if (rates) {
    b.velocity += dy;
    b.pitch_rate += dth;
  } else {
    b.height += dy;
    b.pitch += dth;
  }
}
inline void snap(const Konst& k, BodyState& b, unsigned on_floor, unsigned at_rest, double sp, double cp) {
  project(k, b, on_floor, sp, cp, false);
  project(k, b, at_rest, sp, cp, true);
}

// How a free foot starts the interval.
enum class Start : unsigned char { clear, rising, resting, approaching };

// Rounding level of foot i's gap in body state b: a gap this small is a contact.
inline double gap_resolution(const Konst& k, const BodyState& b, int i) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  return k.gap_tol + 8 * eps * (std::fabs(b.height) + std::fabs(k.sys.lever[i] * b.pitch) + std::fabs(k.sys.amplitude[i]));
}

// The gap of free foot j in mode m as a Motion in tau.
Motion gap_motion(const Konst& k, const Mode& m, int j, double Phi0) {
  Qs q = m.Y;
  q_axpy(q, k.sys.lever[j], m.th);
  q.s += k.sys.us[j];
  q.c += k.sys.uc[j];
  Motion f;
  f.c0 = q.c0;
  f.c1 = q.c1;
  f.c2 = q.c2;
  f.omega = k.sys.omega;
  if (m.stuck == 0) {
    f.amp = k.sys.amplitude[j];
    f.phase = Phi0 + k.sys.phase[j];
  } else {
    f.amp = k.tab.gap_amp[m.index][j];  // std::hypot(q.s, q.c)
    f.phase = Phi0 + k.tab.gap_phase[m.index][j];  // Phi0 + std::atan2(q.c, q.s)
  }
  return f;
}

// Where the quadratic part of a concave gap comes down to within |amp| of the floor
// for good (0 when it may be there already): only used to order the feet's searches,
// so that the foot that lands first is searched first and bounds the other's search.
double band_entry(const Motion& f) {
  if (!(f.c2 < 0)) return 0;
  double c = f.c0 - std::fabs(f.amp);
  double disc = f.c1 * f.c1 - 4 * f.c2 * c;
  if (!(disc > 0)) return 0;
  double r2 = (-f.c1 - std::sqrt(disc)) / (2 * f.c2);  // the larger root (c2 < 0)
  return std::max(r2, 0.0);
}

// Rounding level of foot i's gap rate in body state b: a rate this small is zero.
inline double rate_resolution(const Konst& k, const BodyState& b, int i) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  return k.rate_tol + 8 * eps * (std::fabs(b.velocity) + std::fabs(k.sys.lever[i] * b.pitch_rate) +
                                 std::fabs(k.sys.amplitude[i]) * k.sys.omega);
}

// First contact of free foot j within (0, hi] (gap f in mode m), or inf. `resolution`
// is the rounding level of the gap at tau = 0 (gap_resolution).
double search_gap(const Konst& k, const Mode& m, int j, Start start, double Phi0, double hi, double resolution,
                  const Motion& f) {
  if (start == Start::clear && f.c2 <= 0 && std::isfinite(hi)) {
    // concave quadratic part: its minimum over (0, hi] is at an end; no contact is
    // possible while it stays above |amp| (a cheap skip before the guaranteed search)
    double q0 = f.c0, q1 = f.c0 + hi * (f.c1 + hi * f.c2);
    if (std::min(q0, q1) - std::fabs(f.amp) > resolution) return inf;
  }
  RootOptions ro;
  ro.time_tolerance = k.root_time_tol;
  ro.touch_tolerance = resolution;  // a grazing minimum within rounding of zero is a contact
  std::optional<double> r;
  switch (start) {
    case Start::clear:
      // never a "root" at tau = 0 for a foot clear of the floor. f(0) = c0 + amp sin(phase)
      // is at least c0 - |amp| as computed (rounding is monotone): skip its sine when that
      // already leaves the tolerance as it is.
      if (!(0.5 * (f.c0 - std::fabs(f.amp)) > ro.touch_tolerance))
        ro.touch_tolerance = std::min(ro.touch_tolerance, 0.5 * f.value(0));
      r = first_root(f, 0, hi, false, ro);
      break;
    case Start::rising:
      // the known root at tau = 0: the finder searches (f(tau) - f(0)) / tau, so the
      // rounding residue of f(0) plays no part
      r = first_root(f, 0, hi, true, ro);
      break;
    case Start::resting: {
      // The gap stays positive while its acceleration does (gap and rate start at 0).
      double tc = separation_time(k, m.stuck, j, Phi0);
      if (!(tc < hi)) return inf;
      double fc = f.value(tc);
      if (fc <= resolution) return tc;  // a sliver of flight, below resolution
      ro.touch_tolerance = std::min(ro.touch_tolerance, 0.5 * fc);
      r = first_root(f, tc, hi, false, ro);
      break;
    }
    case Start::approaching:
      return 0;
  }
  return r ? std::max(*r, 0.0) : inf;
}

// Impacts summed into a chatter tail: bounces until a flight is shorter than the time
// resolution of SimTime (the series itself is infinite).
constexpr double sim_time_resolution = 1e-15;  // rad: a phase in [0, 2 pi) resolves ~1e-15
int chatter_count(double flight, double e, double omega) {
  if (!(e > 0)) return 1;
  double res = sim_time_resolution / omega;
  if (!(flight > res)) return 1;
  double nb = std::log(res / flight) / std::log(e);
  return static_cast<int>(std::min(1e9, std::ceil(nb) + 1));
}

}  // namespace

RigidEngine::RigidEngine(const ContactSystem& system, const RigidOptions& options)
    : system_(system), options_(options) {
  for (double t : {options.chatter_velocity, options.chatter_tail_phase, options.chatter_tolerance,
                   options.gap_tolerance, options.rate_tolerance, options.simultaneous_phase,
                   options.root_phase_tolerance, options.arc_phase_tolerance, options.tangency_half_width,
                   options.grazing_rate})
    if (!(t >= 0) || !std::isfinite(t)) throw std::invalid_argument("rigid engine: tolerances must be finite and >= 0");
  double length = system.length_scale(), speed = system.speed_scale();
  if (!(length > 0)) length = 1e-6, speed = 1e-6 * system.omega;  // nothing moves and no gravity
  gap_tol_ = options.gap_tolerance * length;
  rate_tol_ = options.rate_tolerance * speed;
  simultaneous_dt_ = options.simultaneous_phase / system.omega;
  root_time_tol_ = options.root_phase_tolerance / system.omega;

  if (system.coupled && !system.painleve_free)
    throw std::invalid_argument("rigid engine: friction this strong makes the coupled contact ill posed (Painleve)");
  auto tables = std::make_shared<RigidTables>();
  Konst k{system_, options_, *tables, gap_tol_, rate_tol_, simultaneous_dt_, root_time_tol_};
  const double arc_min = options_.tangency_half_width;
  // One entry per stuck set; coupled, per stuck set and slip pattern (3 x 3 patterns,
  // a free foot's slip ignored).
  const int patterns = system_.coupled ? 9 : 1;
  for (int pattern = 0; pattern < patterns; ++pattern) {
    k.slip = {static_cast<std::int8_t>(pattern % 3 - 1), static_cast<std::int8_t>(pattern / 3 - 1)};
    for (unsigned A = 0; A < 4; ++A) {
      const int mi = k.mode(A);
      Forces& f = tables->forces[mi];
      f = system_.coupled ? compute_stuck_forces(system_, A, k.slip) : compute_stuck_forces(system_, A);
      const Mode m = make_mode(k, A, f, BodyState{}, 0.0, 1.0);  // its sinusoids do not depend on the state
      for (int j = 0; j < system_.feet; ++j) {
        if (has(A, j)) {
          tables->force_arc[mi][j] = make_arc(f.N[j], arc_min);
          continue;
        }
        tables->accel[mi][j] = gap_accel(system_, A, f, j);
        tables->jerk[mi][j] = std::hypot(tables->accel[mi][j].s, tables->accel[mi][j].c) * system_.omega;
        tables->accel_arc[mi][j] = make_arc(tables->accel[mi][j], arc_min);
        Qs q = m.Y;
        q_axpy(q, system_.lever[j], m.th);
        q.s += system_.us[j];
        q.c += system_.uc[j];
        tables->gap_amp[mi][j] = std::hypot(q.s, q.c);
        tables->gap_phase[mi][j] = std::atan2(q.c, q.s);
      }
      if (!system_.coupled) continue;
      Qs plus{}, minus{};  // the gripping feet's cone: mu sum N_g +- sum F_g
      for (int g = 0; g < system_.feet; ++g)
        if (has(A, g) && k.slip[g] == 0) {
          q_axpy(plus, system_.friction, f.N[g]);
          q_axpy(minus, system_.friction, f.N[g]);
          q_axpy(plus, 1.0, f.F[g]);
          q_axpy(minus, -1.0, f.F[g]);
        }
      tables->cone_plus[mi] = make_arc(plus, arc_min);
      tables->cone_minus[mi] = make_arc(minus, arc_min);
    }
  }
  tables_ = std::move(tables);
}

namespace {

// Coupled friction: the slip direction each free foot would have were it stuck now (its
// slip's sign; 0, gripping, at zero slip).
void refresh_free_slips(Konst& k, const State& st, double sp, double cp) {
  for (int i = 0; i < k.sys.feet; ++i) {
    if (st.contact[static_cast<size_t>(i)] == FootContact::stuck) continue;
    const double s = k.sys.slip_velocity(st.body, i, sp, cp);
    k.slip[i] = std::fabs(s) <= k.rate_tol ? std::int8_t{0} : (s > 0 ? std::int8_t{1} : std::int8_t{-1});
  }
}

// Coupled friction, at the start of an interval: each stuck foot's slip state
// (laws/coulomb.hpp), the cones those of the tables' modes. Same tips here also need the
// same depth (the friction moments differ otherwise).
void decide_slips(Konst& k, State& st, double Phi, double sp, double cp) {
  const ContactSystem& sys = k.sys;
  refresh_free_slips(k, st, sp, cp);
  ContactSlips at;
  at.feet = sys.feet;
  SlipPattern pattern = k.slip;
  for (int i = 0; i < sys.feet; ++i) {
    if (st.contact[static_cast<size_t>(i)] != FootContact::stuck) continue;
    at.stuck |= bit(i);
    at.slip[i] = sys.slip_velocity(st.body, i, sp, cp);
    pattern[i] = st.slip[static_cast<size_t>(i)];
  }
  if (sys.feet == 2) {
    const double w2 = sys.omega * sys.omega;
    at.parting = -w2 * ((sys.ts[1] - sys.ts[0]) * sp + (sys.tc[1] - sys.tc[0]) * cp);
  }
  at.same_tips = sys.feet == 2 && sys.ts[0] == sys.ts[1] && sys.tc[0] == sys.tc[1] && sys.depth[0] == sys.depth[1];
  const double eps = k.opt.arc_phase_tolerance;
  const auto verdict = [&](int, const SlipPattern& p) {
    const int mi = mode_index(at.stuck, p);
    return ConeVerdict{k.tab.forces[mi].ok && !nonpos_now(k.tab.cone_plus[mi], Phi, eps),
                       !nonpos_now(k.tab.cone_minus[mi], Phi, eps)};
  };
  CoulombLaw(k.rate_tol).decide(at, pattern, verdict);
  for (int i = 0; i < sys.feet; ++i)
    if (has(at.stuck, i)) st.slip[static_cast<size_t>(i)] = pattern[i], k.slip[i] = pattern[i];
}

// Coupled friction: foot i's slip velocity in mode m as a Motion in tau, times `sign`.
Motion slip_motion(const Konst& k, const Mode& m, int i, double sign, double Phi0) {
  const double w = k.sys.omega, d = k.sys.depth[i];
  Motion f;
  f.omega = w;
  f.c0 = sign * (m.X.c1 + d * m.th.c1);
  f.c1 = sign * 2 * (m.X.c2 + d * m.th.c2);
  // w (q.s cos Phi - q.c sin Phi) for X + d theta, plus the tip's w (ts cos Phi - tc sin Phi)
  const double S = -w * (m.X.c + d * m.th.c + k.sys.tc[i]), C = w * (m.X.s + d * m.th.s + k.sys.ts[i]);
  f.amp = std::hypot(S, C);
  f.phase = Phi0 + std::atan2(sign * C, sign * S);
  return f;
}

// Coupled friction: what `dt` seconds of mode m from phase Phi0 add to the event's
// sustained forces (their integral and peak per stuck foot) and its largest |theta| (at
// the ends and at the zeros of theta', a line plus a sinusoid, found by the guaranteed
// root finder where they can matter).
void account_mode(const Konst& k, const Mode& m, double Phi0, double sp0, double cp0, double dt, double sp1,
                  double cp1, Event& ev) {
  const double w = k.sys.omega;
  for (int i = 0; i < k.sys.feet; ++i) {
    if (!has(m.stuck, i)) continue;
    const Harmonic N{m.f.N[i].c0, m.f.N[i].s, m.f.N[i].c};
    ev.sustained_impulse[i] += N.integral(w, w * dt, sp0, cp0, sp1, cp1);
    ev.peak_force[i] = std::max(ev.peak_force[i], N.max_over(Phi0, w * dt, sp0, cp0, sp1, cp1));
  }
  const Qs& th = m.th;
  const auto theta_at = [&](double tau) { return std::fabs(q_val(th, tau, std::sin(Phi0 + w * tau), std::cos(Phi0 + w * tau))); };
  double top = std::max(std::fabs(q_val(th, 0, sp0, cp0)), std::fabs(q_val(th, dt, sp1, cp1)));
  if (m.stuck != 0 && dt > 0) {
    Motion rate;  // theta'(tau)
    rate.c0 = th.c1;
    rate.c1 = 2 * th.c2;
    rate.omega = w;
    rate.amp = w * std::hypot(th.s, th.c);
    rate.phase = Phi0 + std::atan2(w * th.s, -w * th.c);
    RootOptions ro;
    ro.time_tolerance = k.root_time_tol;
    // theta = quadratic + sinusoid: where the quadratic is monotone, theta(tau + T) -
    // theta(tau) keeps one sign, so its extremes over such a stretch lie within a period
    // of the stretch's ends. Search theta' = 0 there only.
    const double period = 2 * pi / w;
    double cuts[3] = {0, dt, dt};
    int ncuts = 2;
    if (th.c2 != 0) {
      const double vertex = -th.c1 / (2 * th.c2);
      if (vertex > 0 && vertex < dt) cuts[1] = vertex, cuts[2] = dt, ncuts = 3, top = std::max(top, theta_at(vertex));
    }
    for (int c = 0; c + 1 < ncuts; ++c) {
      const double lo_s = cuts[c], hi_s = cuts[c + 1];
      const double windows[2][2] = {{lo_s, std::min(lo_s + period, hi_s)}, {std::max(hi_s - period, lo_s), hi_s}};
      for (int wdx = 0; wdx < 2; ++wdx) {
        double lo = windows[wdx][0];
        const double hi = windows[wdx][1];
        if (wdx == 1 && windows[1][0] <= windows[0][1]) lo = windows[0][1];  // overlap: searched already
        bool at_root = false;
        for (int extremes = 0; extremes < 16 && lo < hi; ++extremes) {
          const auto r = first_root(rate, lo, hi, at_root, ro);
          if (!r || !(*r < hi)) break;
          top = std::max(top, theta_at(*r));
          lo = *r, at_root = true;
        }
      }
    }
  }
  ev.max_pitch = std::isnan(ev.max_pitch) ? top : std::max(ev.max_pitch, top);
}

void fill_rates(const Konst& k, const BodyState& b, double sp, double cp, Event& ev) {
  for (int i = 0; i < k.sys.feet; ++i) ev.rate_before[i] = k.sys.gap_rate(b, i, sp, cp);
}

// A change of the stuck set at the current instant (no impulse): feet of A stick, the
// others of C separate.
Event change_contacts(const Konst& k, State& st, unsigned S, unsigned C, unsigned A, double sp, double cp) {
  Event ev;
  fill_rates(k, st.body, sp, cp, ev);
  unsigned stuck_new = A & ~S, released = S & ~A;
  snap(k, st.body, C, A, sp, cp);
  for (int i = 0; i < k.sys.feet; ++i)
    if (has(C, i)) st.contact[static_cast<size_t>(i)] = has(A, i) ? FootContact::stuck : FootContact::free;
  release_slip(st, k.sys.feet);
  ev.kind = stuck_new ? EventKind::stick : EventKind::liftoff;
  ev.foot = stuck_new ? lowest(stuck_new) : lowest(released);
  ev.velocity_before = ev.rate_before[ev.foot];
  ev.velocity_after = k.sys.gap_rate(st.body, ev.foot, sp, cp);
  ev.simultaneous = popcount(stuck_new | released) > 1;
  ev.time = st.time;
  ev.state = st;
  return ev;
}

// The feet of `hit` touch the floor now (the state is at the event time): snap them,
// then solve the contact problem with the stuck feet (Newton impact LCP, or the
// acceleration-level problem for a zero-rate landing).
Event resolve_contact(const Konst& k_in, State& st, unsigned hit, int primary, double sp, double cp) {
  Konst k = k_in;
  if (k.sys.coupled) refresh_free_slips(k, st, sp, cp);
  Event ev;
  unsigned S = 0;
  for (int i = 0; i < k.sys.feet; ++i)
    if (st.contact[static_cast<size_t>(i)] == FootContact::stuck) S |= bit(i);
  hit &= ~S;
  // A foot moving away from the floor strikes nothing (it may still take part in the
  // contact problem below, held to a non-negative rate, when it is on the floor).
  unsigned on_floor = 0;
  for (int i = 0; i < k.sys.feet; ++i) {
    if (has(S, i)) continue;
    if (k.sys.gap(st.body, i, sp, cp) <= gap_resolution(k, st.body, i)) on_floor |= bit(i);
    if (has(hit, i) && i != primary && k.sys.gap_rate(st.body, i, sp, cp) > rate_resolution(k, st.body, i))
      hit &= ~bit(i);
  }
  unsigned C = hit | S | on_floor;
  snap(k, st.body, C, S, sp, cp);
  std::array<double, max_feet> v{};
  unsigned approaching = 0;
  for (int i = 0; i < k.sys.feet; ++i) {
    v[i] = has(S, i) ? 0.0 : k.sys.gap_rate(st.body, i, sp, cp);
    ev.rate_before[i] = v[i];
    if (has(hit, i) && v[i] < -rate_resolution(k, st.body, i)) approaching |= bit(i);
  }
  if (approaching && !has(approaching, primary)) {
    primary = lowest(approaching);
    if (approaching == 3u && v[1] < v[0]) primary = 1;
  }
  ev.foot = primary;
  ev.velocity_before = v[primary];
  ev.time = st.time;
  if (!approaching) {
    unsigned landing = 0;
    for (int i = 0; i < k.sys.feet; ++i)
      if (has(hit, i) && v[i] <= rate_resolution(k, st.body, i)) landing |= bit(i);
    if (!landing) {
      // A touch within rounding by a foot already moving away: nothing to resolve.
      ev.kind = EventKind::impact;
      ev.velocity_after = v[primary];
      ev.state = st;
      return ev;
    }
    hit = landing;
    C = hit | S;
    // Landing with zero relative velocity: straight to sticking if the force is positive.
    project(k, st.body, C, sp, cp, true);
    unsigned A = stuck_set(k, C, st.time.phase);
    snap(k, st.body, A, A, sp, cp);
    for (int i = 0; i < k.sys.feet; ++i)
      if (has(C, i)) st.contact[static_cast<size_t>(i)] = has(A, i) ? FootContact::stuck : FootContact::free;
    release_slip(st, k.sys.feet);
    if (A & hit) {
      ev.kind = EventKind::stick;
      if (!has(A, primary)) ev.foot = primary = lowest(A & hit);
      ev.velocity_before = v[primary];
    } else {
      ev.kind = EventKind::impact;  // a grazing touch: the foot goes on with zero rate
    }
    ev.velocity_after = k.sys.gap_rate(st.body, primary, sp, cp);
    ev.simultaneous = popcount(hit) > 1;
    ev.state = st;
    return ev;
  }
  ImpactSolution imp;
  if (k.sys.coupled) {
    // The impact process with friction (Stronge's restitution): the friction moment
    // changes the normal rates too
    double rtol = 0;
    for (int i = 0; i < k.sys.feet; ++i) rtol = std::max(rtol, rate_resolution(k, st.body, i));
    imp.impulse = friction_impact(k.sys, C, sp, cp, rtol, k.rate_tol, st.body).normal;
    for (int i = 0; i < k.sys.feet; ++i) imp.rate_after[i] = k.sys.gap_rate(st.body, i, sp, cp);
  } else {
    if (C == bit(primary)) {  // one contact: Newton's law in closed form
      imp.impulse[primary] = newton_impulse(v[primary], k.sys.restitution, k.sys.delassus.w[primary][primary]);
    } else {
      imp = newton_impact(k.sys.delassus, v, C, k.sys.restitution);
    }
    double dy = 0, dth = 0;
    for (int i = 0; i < k.sys.feet; ++i) {
      dy += k.sys.inv_mass * imp.impulse[i];
      dth += k.sys.inv_inertia * k.sys.lever[i] * imp.impulse[i];
    }
    st.body.velocity += dy;
    st.body.pitch_rate += dth;
    apply_friction_impulse(k.sys, imp.impulse, sp, cp, k.rate_tol, st.body);
  }
  for (int i = 0; i < k.sys.feet; ++i)
    if (has(S, i) && imp.rate_after[i] > rate_resolution(k, st.body, i))
      st.contact[static_cast<size_t>(i)] = FootContact::free;
  release_slip(st, k.sys.feet);
  unsigned still = 0;
  for (int i = 0; i < k.sys.feet; ++i)
    if (st.contact[static_cast<size_t>(i)] == FootContact::stuck) still |= bit(i);
  project(k, st.body, still, sp, cp, true);
  ev.kind = EventKind::impact;
  ev.velocity_after = k.sys.gap_rate(st.body, primary, sp, cp);
  ev.simultaneous = popcount(approaching) > 1;
  ev.impulse = imp.impulse;
  ev.state = st;
  return ev;
}

// One interval of the engine: its event, or (coupled friction) a slip reaching zero or a
// grip ending first, after which `friction_event` is set and the state is left there.
Event advance_once(Konst& k, State& st, const SimTime& horizon, bool& friction_event) {
  const int n = k.sys.feet;
  double T = horizon.seconds_since(st.time, k.sys.omega);
  const double Phi0 = st.time.phase;
  double sp0, cp0;
  phase_sincos(Phi0, sp0, cp0);

  if (!(T > 0)) {
    Event ev;
    fill_rates(k, st.body, sp0, cp0, ev);
    ev.time = st.time;
    ev.state = st;
    return ev;
  }

  // The contact configuration now.
  unsigned S = 0, approaching = 0, resting = 0, rising = 0;
  std::array<double, max_feet> v{};
  std::array<Start, max_feet> start{};
  for (int i = 0; i < n; ++i) {
    start[i] = Start::clear;
    if (st.contact[static_cast<size_t>(i)] == FootContact::stuck) {
      S |= bit(i);
      continue;
    }
    if (k.sys.gap(st.body, i, sp0, cp0) > gap_resolution(k, st.body, i)) continue;
    v[i] = k.sys.gap_rate(st.body, i, sp0, cp0);
    double vres = rate_resolution(k, st.body, i);
    if (v[i] < -vres) {
      approaching |= bit(i);
      start[i] = Start::approaching;
    } else if (v[i] <= vres) {
      resting |= bit(i);
      start[i] = Start::resting;
    } else {
      rising |= bit(i);
      start[i] = Start::rising;
    }
  }

  if (k.sys.coupled) decide_slips(k, st, Phi0, sp0, cp0);

  // A free foot on the floor and moving into it: impact now.
  if (approaching) return resolve_contact(k, st, approaching | resting | rising, lowest(approaching), sp0, cp0);

  // Stuck feet's forces; zero-rate feet: who sticks, who separates.
  const Forces& fS = stuck_forces(k, S);
  std::array<Arc, max_feet> arcS{};
  bool release = false;
  for (int i = 0; i < n; ++i)
    if (has(S, i)) {
      arcS[i] = k.tab.force_arc[k.mode(S)][i];
      release = release || nonpos_now(arcS[i], Phi0, k.opt.arc_phase_tolerance);
    }
  if (resting || release) {
    unsigned C = S | resting;
    unsigned A = stuck_set(k, C, Phi0);
    if (A != S) return change_contacts(k, st, S, C, A, sp0, cp0);
  }

  // Chattering: a foot that just bounced with a tiny rate into a gap accelerating back
  // towards the floor; sum the geometric series of bounces to its accumulation point.
  for (int i = 0; i < n; ++i) {
    if (!has(rising, i)) continue;
    const Qs& F = k.tab.accel[k.mode(S)][i];  // gap_accel(k.sys, S, fS, i)
    double a = F.c0 + F.s * sp0 + F.c * cp0;
    if (!(a < 0)) continue;
    double flight = 2 * v[i] / -a;
    double e = k.sys.restitution;
    double tail = flight / (1 - e);
    double jerk = k.tab.jerk[k.mode(S)][i];  // bound on |g'''|
    // The velocity criterion alone is not enough: with a tiny |a| (near a zero of the
    // contact force) the tail would span a large part of a period, over which a can change
    // sign and the foot truly lift off. Below chatter_velocity it still must be short.
    bool summable = jerk * tail <= k.opt.chatter_tolerance * -a ||
                    (v[i] <= k.opt.chatter_velocity && tail * k.sys.omega <= k.opt.chatter_tail_phase);
    if (!summable || !(tail < T)) continue;
    unsigned A0 = S | bit(i);
    const Forces& f0 = stuck_forces(k, A0);
    if (!f0.ok) continue;
    BodyState b = st.body;
    project(k, b, A0, sp0, cp0, true);
    Mode m0 = make_mode(k, A0, f0, b, sp0, cp0);
    bool clear = true;
    for (int j = 0; j < n && clear; ++j)
      if (!has(A0, j))
        clear = !(search_gap(k, m0, j, start[j], Phi0, tail, gap_resolution(k, b, j),
                             gap_motion(k, m0, j, Phi0)) <=
                  tail);
    if (!clear) continue;
    SimTime t1 = st.time.advanced(tail, k.sys.omega);
    double sp1, cp1;
    phase_sincos(t1.phase, sp1, cp1);
    eval_body(k, m0, tail, sp1, cp1, b);
    unsigned A = stuck_set(k, A0, t1.phase);
    if (!has(A, i)) continue;
    Event ev;
    ev.rate_before[i] = -v[i];
    for (int j = 0; j < n; ++j)
      if (j != i) ev.rate_before[j] = k.sys.gap_rate(b, j, sp1, cp1);
    // The tail's friction as that of persistent contact over it, with foot i's force
    // scaled so that it delivers the tail's own normal impulse m_eff v (1 + e) / (1 - e)
    // (the bounces' sum) rather than its integral 2 m_eff v / (1 - e): the projection
    // above already took the rebound's m_eff v out of the body.
    Forces ff = f0;
    {
      const Harmonic N{f0.N[i].c0, f0.N[i].s, f0.N[i].c};
      const double delivered = N.integral(k.sys.omega, tail * k.sys.omega, sp0, cp0, sp1, cp1);
      const double scale = delivered > 0 ? 1 - k.sys.effective_mass(i) * v[i] / delivered : 1.0;
      ff.N[i].c0 *= scale, ff.N[i].s *= scale, ff.N[i].c *= scale;
    }
    {
      // Coupled, with theta' held at its value over the tail: the slip is X' + d theta' + h',
      // so friction.hpp's law runs on X' + d theta' (the feet share one depth d).
      const double turn = k.sys.coupled ? k.sys.depth[0] * st.body.pitch_rate : 0.0;
      State tail_state = st;
      if (k.sys.coupled) tail_state.body.surge_velocity += turn, tail_state.body.pitch_rate = 0;
      advance_surge(k, A0, ff, tail_state, tail, ev.slip_time, true);
      st.slip = tail_state.slip;
      b.surge = tail_state.body.surge - turn * tail;
      b.surge_velocity = tail_state.body.surge_velocity - turn;
    }
    st.time = t1;
    st.body = b;
    snap(k, st.body, A0, A, sp1, cp1);
    for (int j = 0; j < n; ++j)
      if (has(A0, j)) st.contact[static_cast<size_t>(j)] = has(A, j) ? FootContact::stuck : FootContact::free;
    release_slip(st, n);
    ev.kind = EventKind::stick;
    ev.foot = i;
    ev.velocity_before = -v[i];
    ev.velocity_after = 0;
    ev.chatter_impacts = chatter_count(flight, e, k.sys.omega);
    ev.time = st.time;
    ev.state = st;
    return ev;
  }

  // The next event: first lift-off of a stuck foot, first contact of a free foot.
  Mode m = make_mode(k, S, fS, st.body, sp0, cp0);
  double best = inf;
  int foot = -1;
  bool liftoff = false;
  for (int i = 0; i < n; ++i)
    if (has(S, i)) {
      double t = time_to_nonpos(arcS[i], Phi0, k.opt.arc_phase_tolerance, k.sys.omega);
      if (t < best) best = t, foot = i, liftoff = true;
    }
  std::array<double, max_feet> t_hit{inf, inf};
  std::array<Motion, max_feet> gaps{};
  std::array<int, max_feet> order{0, 1};
  std::array<double, max_feet> key{0, 0};
  for (int j = 0; j < n; ++j)
    if (!has(S, j)) gaps[j] = gap_motion(k, m, j, Phi0);
  if (n == 2 && S == 0) {  // two searches: the one that lands first bounds the other
    key[0] = band_entry(gaps[0]);
    key[1] = band_entry(gaps[1]);
    if (key[1] < key[0]) order = {1, 0};
  }
  for (int o = 0; o < n; ++o) {
    int j = order[o];
    if (has(S, j)) continue;
    double hi = std::min(T, best + k.simultaneous_dt);
    double t = search_gap(k, m, j, start[j], Phi0, hi, gap_resolution(k, st.body, j), gaps[j]);
    t_hit[j] = t;
    if (t < best) best = t, foot = j, liftoff = false;
  }

  if (k.sys.coupled && S != 0) {
    // Coupled friction: the first slip zero of a sliding stuck foot, or end of the grip.
    const double hi = std::min(T, best);
    double t_friction = inf;
    int slip_foot = -1;  // reaches zero slip (else a grip ends)
    std::int8_t breakaway = 0;
    RootOptions ro;
    ro.time_tolerance = k.root_time_tol;
    for (int i = 0; i < n; ++i) {
      if (!has(S, i) || k.slip[i] == 0) continue;
      const Motion f = slip_motion(k, m, i, k.slip[i], Phi0);
      std::optional<double> r;
      if (f.value(0) > k.rate_tol) {
        r = first_root(f, 0, hi, false, ro);
      } else {
        // sliding from zero slip: after a reversal its rate is non-zero (order 1), after a
        // breakaway from grip zero too (order 2)
        const double accel_scale =
            k.sys.friction * k.sys.gravity + k.sys.omega * k.sys.omega * std::hypot(k.sys.ts[i], k.sys.tc[i]);
        RootOptions r0 = ro;
        r0.root_order = f.derivative(0) > 1e-9 * accel_scale ? 1 : 2;
        r = first_root(f, 0, hi, true, r0);
      }
      if (r && *r < t_friction) t_friction = *r, slip_foot = i;
    }
    if ((has(S, 0) && k.slip[0] == 0) || (n == 2 && has(S, 1) && k.slip[1] == 0)) {
      const double eps = k.opt.arc_phase_tolerance;
      const double tp = time_to_nonpos(k.tab.cone_plus[m.index], Phi0, eps, k.sys.omega);
      const double tm = time_to_nonpos(k.tab.cone_minus[m.index], Phi0, eps, k.sys.omega);
      if (std::min(tp, tm) < t_friction) t_friction = std::min(tp, tm), slip_foot = -1, breakaway = tm <= tp ? -1 : 1;
    }
    if (t_friction < best && t_friction <= T) {
      SimTime t1 = st.time.advanced(t_friction, k.sys.omega);
      double sp1, cp1;
      phase_sincos(t1.phase, sp1, cp1);
      Event ev;
      advance_surge(k, S, fS, st, t_friction, ev.slip_time);
      account_mode(k, m, Phi0, sp0, cp0, t_friction, sp1, cp1, ev);
      st.time = t1;
      eval_body(k, m, t_friction, sp1, cp1, st.body);
      snap(k, st.body, S, S, sp1, cp1);
      if (slip_foot >= 0) {
        // exactly zero slip; then it grips if its cone holds, else reverses (decide_slips)
        st.body.surge_velocity =
            -k.sys.tip_velocity(slip_foot, sp1, cp1) - k.sys.depth[slip_foot] * st.body.pitch_rate;
        st.slip[static_cast<size_t>(slip_foot)] = 0;
      } else {
        for (int i = 0; i < n; ++i)
          if (has(S, i) && k.slip[i] == 0) st.slip[static_cast<size_t>(i)] = breakaway;
      }
      friction_event = true;
      ev.time = st.time;
      ev.state = st;
      return ev;
    }
  }

  if (!(best <= T)) {
    // Nothing before the horizon.
    double sp1, cp1;
    phase_sincos(horizon.phase, sp1, cp1);
    Event ev;
    advance_surge(k, S, fS, st, T, ev.slip_time);
    if (k.sys.coupled) account_mode(k, m, Phi0, sp0, cp0, T, sp1, cp1, ev);
    st.time = horizon;
    eval_body(k, m, T, sp1, cp1, st.body);
    snap(k, st.body, S, S, sp1, cp1);
    fill_rates(k, st.body, sp1, cp1, ev);
    ev.time = st.time;
    ev.state = st;
    return ev;
  }

  SimTime t1 = st.time.advanced(best, k.sys.omega);
  double sp1, cp1;
  phase_sincos(t1.phase, sp1, cp1);
  std::array<double, max_feet> slip_time{};
  advance_surge(k, S, fS, st, best, slip_time);
  Event sustained;  // coupled: the interval's forces and pitch
  if (k.sys.coupled) account_mode(k, m, Phi0, sp0, cp0, best, sp1, cp1, sustained);
  st.time = t1;
  eval_body(k, m, best, sp1, cp1, st.body);
  if (liftoff) {
    Event ev;
    ev.slip_time = slip_time;
    ev.sustained_impulse = sustained.sustained_impulse, ev.peak_force = sustained.peak_force;
    ev.max_pitch = sustained.max_pitch;
    snap(k, st.body, S, S, sp1, cp1);
    fill_rates(k, st.body, sp1, cp1, ev);
    st.contact[static_cast<size_t>(foot)] = FootContact::free;
    st.slip[static_cast<size_t>(foot)] = 0;
    ev.kind = EventKind::liftoff;
    ev.foot = foot;
    ev.velocity_before = ev.rate_before[foot];
    ev.velocity_after = ev.velocity_before;
    ev.time = st.time;
    ev.state = st;
    return ev;
  }
  unsigned hit = 0;
  for (int j = 0; j < n; ++j)
    if (t_hit[j] <= best + k.simultaneous_dt) hit |= bit(j);
  Event ev = resolve_contact(k, st, hit, foot, sp1, cp1);
  ev.slip_time = slip_time;
  ev.sustained_impulse = sustained.sustained_impulse, ev.peak_force = sustained.peak_force;
  ev.max_pitch = sustained.max_pitch;
  return ev;
}


// ---------------------------------------------------------------------------------
// Coupled friction's tangent vectors (carried_tangent.hpp, with X' in the surge row):
// mapped through each sub-interval of the engine from the states before and after it,
// so that the engine itself is the same code with or without them. Between events the
// forces depend on the phase alone (the flow's Jacobian is free flight's); a slip zero
// (its time depends on the state) crosses with the saltation of the force's jump; an
// impact with the saltation of the impact process (its Jacobian differentiated along the
// process's pieces, friction_impact_jacobian);
// sticking projects onto the constraints (a gripping foot's slip too); lift-off and a
// grip's end (their times fixed by the phase, the forces continuous) are the identity.

// The vector field (Y', Y'', theta', theta'', X'') of the mode in force for stuck set A
// (table entry mi) at body state b and phase (sp, cp).
std::array<double, 5> coupled_field(const Konst& k, unsigned A, int mi, const BodyState& b, double sp, double cp) {
  const ContactSystem& sys = k.sys;
  double aY = -sys.gravity, aT = 0, aX = 0;
  const Forces& f = k.tab.forces[mi];
  for (int i = 0; i < sys.feet; ++i) {
    if (!has(A, i)) continue;
    const double N = q_val(f.N[i], 0, sp, cp), F = q_val(f.F[i], 0, sp, cp);
    aY += sys.inv_mass * N;
    aT += sys.inv_inertia * (sys.lever[i] * N + sys.depth[i] * F);
    aX += sys.inv_mass * F;
  }
  return {b.velocity, aY, b.pitch_rate, aT, aX};
}

// k with the slip pattern decide_slips gives state s at its time (on copies).
Konst decided(const Konst& k, const State& s) {
  Konst out = k;
  State c = s;
  double sp, cp;
  phase_sincos(s.time.phase, sp, cp);
  decide_slips(out, c, s.time.phase, sp, cp);
  return out;
}

struct CoupledTangent {
  const Konst& k;
  CarriedTangent& t;
  int columns() const { return static_cast<int>(t.body.cols()); }
  double get(int row, int c) const { return row < 4 ? t.body(row, c) : t.surge(0, c); }
  void set(int row, int c, double v) { (row < 4 ? t.body(row, c) : t.surge(0, c)) = v; }

  void flow(double dt) {
    if (!(dt > 0)) return;
    t.body.row(0) += dt * t.body.row(1);
    t.body.row(2) += dt * t.body.row(3);
  }
  // x += u (n . x) for every column
  void rank_one(const std::array<double, 5>& u, const std::array<double, 5>& n) {
    for (int c = 0; c < columns(); ++c) {
      double nx = 0;
      for (int r = 0; r < 5; ++r) nx += n[r] * get(r, c);
      for (int r = 0; r < 5; ++r) set(r, c, get(r, c) + u[r] * nx);
    }
  }
  // onto the constraints of stuck set A (M-orthogonally, positions and velocities), and a
  // gripping foot's slip X' + d theta' + h' = 0
  void project(unsigned A, const Konst& after) {
    const ContactSystem& sys = k.sys;
    if (A == 3u) {
      t.body.setZero();
    } else if (A != 0) {
      const int i = lowest(A);
      const double W = sys.delassus.w[i][i], a = sys.inv_mass / W, b = sys.inv_inertia * sys.lever[i] / W;
      for (int c = 0; c < columns(); ++c)
        for (int r : {0, 1}) {  // (Y, theta) and (Y', theta')
          const double y = t.body(r, c), th = t.body(r + 2, c), g = y + sys.lever[i] * th;
          t.body(r, c) = y - a * g;
          t.body(r + 2, c) = th - b * g;
        }
    }
    for (int g = 0; g < sys.feet; ++g)
      if (has(A, g) && after.slip[g] == 0) {
        for (int c = 0; c < columns(); ++c) t.surge(0, c) = -sys.depth[g] * t.body(3, c);
        break;
      }
  }
};

// Carry the tangent through one sub-interval of advance_once: from `before` to the event
// `ev`, the state `after` just after it.
void carry(const Konst& k, const State& before, const Event& ev, const State& after, bool friction_event,
           CarriedTangent& tangent) {
  const ContactSystem& sys = k.sys;
  CoupledTangent T{k, tangent};
  const unsigned S0 = sys.stuck_set(before), S1 = sys.stuck_set(after);
  const Konst kb = decided(k, before);
  const int mb = kb.mode(S0);
  const double dt = after.time.seconds_since(before.time, sys.omega);
  T.flow(dt);
  double sp, cp;
  const double Phi = after.time.phase;
  phase_sincos(Phi, sp, cp);
  if (friction_event) {
    for (int i = 0; i < sys.feet; ++i) {
      if (!has(S0, i) || kb.slip[i] == 0 || after.slip[static_cast<size_t>(i)] != 0) continue;
      // foot i's slip reached zero: the saltation of the forces' jump
      const Konst ka = decided(k, after);
      const int ma = ka.mode(S1);
      const auto fm = coupled_field(kb, S0, mb, after.body, sp, cp), fp = coupled_field(ka, S1, ma, after.body, sp, cp);
      const double tip_acc = -sys.omega * sys.omega * (sys.ts[i] * sp + sys.tc[i] * cp);
      const double sdot = fm[4] + sys.depth[i] * fm[3] + tip_acc;
      if (!(std::fabs(sdot) > 0)) return;
      std::array<double, 5> u{};
      for (int r = 0; r < 5; ++r) u[r] = (fp[r] - fm[r]) / sdot;
      T.rank_one(u, {0, 0, 0, sys.depth[i], 1});
      return;
    }
    return;  // a grip ended: the identity
  }
  const Konst ka = decided(k, after);
  const int ma = ka.mode(S1);
  if (ev.kind == EventKind::stick) {
    T.project(S1, ka);
    return;
  }
  if (ev.kind != EventKind::impact || ev.foot < 0) return;  // lift-off, horizon: the identity
  const int p = ev.foot;
  const double vminus = ev.velocity_before;
  if (!(std::fabs(vminus) > 1e-9 * sys.speed_scale())) {  // a grazing touch
    T.project(S1, ka);
    return;
  }
  // The state just before the impact: the interval's mode from `before`.
  double sp0, cp0;
  phase_sincos(before.time.phase, sp0, cp0);
  BodyState pre = before.body;
  if (dt > 0) {
    const Mode m = make_mode(kb, S0, k.tab.forces[mb], before.body, sp0, cp0);
    eval_body(kb, m, dt, sp, cp, pre);
  }
  unsigned C = S0 | bit(p);
  double rtol = 0;
  for (int i = 0; i < sys.feet; ++i) {
    if (sys.gap(pre, i, sp, cp) <= gap_resolution(k, pre, i)) C |= bit(i);
    rtol = std::max(rtol, rate_resolution(k, pre, i));
  }
  // R_x on the velocities and R_t: the impact process differentiated along its pieces
  const FrictionImpactJacobian D = friction_impact_jacobian(sys, C, Phi, rtol, k.rate_tol, pre);
  double J[3][3], Rt[3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) J[r][c] = D.derivative[r][c];
    Rt[r] = sys.omega * D.derivative[r][3];
  }
  // S = R + (f+ - R f- - R_t) n^T / g'-, n the striker's gap gradient (1, 0, r_p, 0, 0)
  const auto fm = coupled_field(kb, S0, mb, pre, sp, cp), fp = coupled_field(ka, S1, ma, after.body, sp, cp);
  const int vel[3] = {1, 3, 4};  // rows of Y', theta', X'
  std::array<double, 5> Rfm = fm;
  for (int r = 0; r < 3; ++r) {
    Rfm[vel[r]] = 0;
    for (int c = 0; c < 3; ++c) Rfm[vel[r]] += J[r][c] * fm[vel[c]];
  }
  std::array<double, 5> u{};
  for (int r = 0; r < 5; ++r) u[r] = (fp[r] - Rfm[r]) / vminus;
  for (int r = 0; r < 3; ++r) u[vel[r]] -= Rt[r] / vminus;
  const std::array<double, 5> n{1, 0, sys.lever[p], 0, 0};
  for (int c = 0; c < T.columns(); ++c) {
    double x[5], nx = 0;
    for (int r = 0; r < 5; ++r) x[r] = T.get(r, c), nx += n[r] * x[r];
    double y[5] = {x[0], 0, x[2], 0, 0};
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) y[vel[r]] += J[r][q] * x[vel[q]];
    for (int r = 0; r < 5; ++r) T.set(r, c, y[r] + u[r] * nx);
  }
  if (S1) T.project(S1, ka);
}

// Coupled friction: slip zeros and grip ends change the forces, so they end intervals;
// they are not section points, so they stay inside one advance (their sliding time
// carried to the event that ends it). With `tangent`, its columns are carried along.
Event advance_coupled(Konst& k, State& st, const SimTime& horizon, CarriedTangent* tangent, double rate_tol) {
  const ContactSystem& system = k.sys;
  bool friction_event = false;
  std::array<double, max_feet> slip_time{}, sustained{}, peak{};
  double max_pitch = std::numeric_limits<double>::quiet_NaN();
  // A long persistent contact repeats its stick-slip cycle every period once the gait
  // has settled: a friction event that finds the state of one a period earlier (same
  // phase, contacts, slips and body state, X' to rounding) skips the whole periods left
  // but one at once, as friction.hpp does heave-only (the motion is periodic there, and
  // that period held friction events only). Carried tangents cannot follow the skip.
  struct Mark {
    State state;
    std::array<double, max_feet> slip_time, sustained;
  };
  std::array<Mark, 8> marks{};
  int nmarks = 0, next_mark = 0;
  bool skipped = false;
  int stalls = 0;
  const double period = 2 * pi / system.omega;
  for (;;) {
    const State before = st;
    friction_event = false;
    Event ev = advance_once(k, st, horizon, friction_event);
    if (tangent && tangent->valid) carry(k, before, ev, st, friction_event, *tangent);
    for (int i = 0; i < system.feet; ++i) {
      slip_time[i] += ev.slip_time[i];
      sustained[i] += ev.sustained_impulse[i];
      peak[i] = std::max(peak[i], ev.peak_force[i]);
    }
    if (!std::isnan(ev.max_pitch)) max_pitch = std::isnan(max_pitch) ? ev.max_pitch : std::max(max_pitch, ev.max_pitch);
    if (!friction_event) {
      ev.slip_time = slip_time;
      ev.sustained_impulse = sustained;
      ev.peak_force = peak;
      ev.max_pitch = max_pitch;
      return ev;
    }
    stalls = st.time.cycle == before.time.cycle && st.time.phase == before.time.phase ? stalls + 1 : 0;
    if (stalls > 8)
      throw NumericalError("rigid engine: a stick-slip decision that does not advance time, at drive phase " +
                           std::to_string(st.time.phase) + " rad");
    if (skipped) continue;
    for (int m = 0; m < nmarks; ++m) {
      const State& a = marks[m].state;
      const auto close = [](double x, double y, double scale) { return std::fabs(x - y) <= 1e-12 * scale; };
      const double L = system.length_scale(), V = system.speed_scale(), R = system.pitch ? 1.0 : 0.0;
      if (a.time.cycle + 1 != st.time.cycle || std::fabs(a.time.phase - st.time.phase) > 1e-9 || a.contact != st.contact ||
          a.slip != st.slip || !close(a.body.height, st.body.height, L) || !close(a.body.velocity, st.body.velocity, V) ||
          !close(a.body.pitch, st.body.pitch, R) || !close(a.body.pitch_rate, st.body.pitch_rate, R * system.omega) ||
          std::fabs(a.body.surge_velocity - st.body.surge_velocity) >
              std::max(rate_tol, 8 * std::numeric_limits<double>::epsilon() * std::fabs(st.body.surge_velocity)))
        continue;
      const double n = std::floor(horizon.seconds_since(st.time, system.omega) / period) - 1;
      if (n > 0) {
        st.body.surge += n * (st.body.surge - a.body.surge);
        for (int i = 0; i < system.feet; ++i) {
          slip_time[i] += n * (slip_time[i] - marks[m].slip_time[i]);
          sustained[i] += n * (sustained[i] - marks[m].sustained[i]);
        }
        st.time = SimTime{st.time.cycle + static_cast<std::int64_t>(n), st.time.phase};
        if (tangent) tangent->valid = false;
      }
      skipped = true;
      break;
    }
    if (!skipped) {
      marks[static_cast<std::size_t>(next_mark)] = Mark{st, slip_time, sustained};
      next_mark = (next_mark + 1) % 8;
      nmarks = std::min(nmarks + 1, 8);
    }
  }
}

}  // namespace

Event RigidEngine::advance(State& st, const SimTime& horizon) const {
  Konst k{system_, options_, *tables_, gap_tol_, rate_tol_, simultaneous_dt_, root_time_tol_};
  bool friction_event = false;
  if (!system_.coupled) return advance_once(k, st, horizon, friction_event);
  return advance_coupled(k, st, horizon, nullptr, rate_tol_);
}

Event RigidEngine::advance(State& st, const SimTime& horizon, CarriedTangent* tangent) const {
  if (!system_.coupled) throw std::logic_error("rigid engine: carried tangents are for coupled friction only (else linearisation())");
  Konst k{system_, options_, *tables_, gap_tol_, rate_tol_, simultaneous_dt_, root_time_tol_};
  return advance_coupled(k, st, horizon, tangent, rate_tol_);
}

}  // namespace gallop
