// The time-stepping cross-check of the rigid contact model (see odeint_rigid.hpp).
//
// Method. Between events the body (height y, pitch coordinate p, as a deviation from
// the free flight it had at the last anchor, see Frame) and, optionally, the feet's
// vibration (u_i'' = -omega^2 u_i) are integrated as one dimensionless ODE by
// Boost.Odeint's controlled Dormand-Prince 5(4) stepper with dense output. The contact
// configuration (which feet are stuck) selects the right-hand side: flight, or the
// constrained motion with the contact forces solved from the stuck feet's constraints.
// After every step each free foot's gap and each stuck foot's normal force is sampled
// at a few points on the dense output; the first sign change is localised by Brent's
// method on the dense output, the state there is taken from the dense output, the
// impact law (single or two-contact Newton impact, an LCP solved by enumerating active
// sets) or the lift-off is applied, and the event is returned. The next advance()
// restarts the stepper there.
//
// What this method cannot guarantee: a grazing contact whose dip below the floor falls
// between two samples (or a double root) is missed; so is a lift-off at a tangency. The
// event-driven engine uses derivative bounds for that; the cross-checks use regular
// orbits whose impacts are transversal. Chatter is not summed: a landing whose rebound
// falls below stick_velocity comes to rest at once (impact made plastic, then stick).
// The one analytic shortcut: when every foot is held, the body is slaved to the feet
// and the contact forces are bounded away from zero for all time, no event can come and
// the state jumps to the horizon (a resting body would otherwise be stepped forever).
//
// Independence: nothing here calls RigidEngine or the Motion root finder.
#include "gallop/engine/reference/odeint_rigid.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include <boost/numeric/odeint.hpp>

#include "gallop/design/errors.hpp"
#include "odeint_lcp.hpp"

namespace gallop {
namespace {

namespace odeint = boost::numeric::odeint;

constexpr double two_pi = 2.0 * std::numbers::pi;
constexpr double infinity = std::numeric_limits<double>::infinity();

// Dimensionless state: the body's deviation from its reference flight (y, y', p, p'),
// then, when the feet are integrated, u_i, u_i' per foot.
constexpr int iY = 0, iVY = 1, iP = 2, iVP = 3;
constexpr int iU(int i) { return 4 + 2 * i; }
constexpr int iV(int i) { return 5 + 2 * i; }

using Scales = OdeintRigid::Scales;
using Flags = std::array<bool, max_feet>;
using odeint_detail::force_lcp;
using odeint_detail::impact_lcp;
using odeint_detail::Pair;
using odeint_detail::solve_active;
using odeint_detail::wmat;

// Brent's zero finder on [lo, hi] with F(lo) > 0 >= F(hi). Returns a point within `tol`
// of the sign change on its non-positive side.
template <class F>
double brent(F&& fn, double lo, double hi, double flo, double fhi, double tol) {
  double a = lo, b = hi, fa = flo, fb = fhi;
  double c = a, fc = fa, d = b - a, e = d;
  constexpr double eps = std::numeric_limits<double>::epsilon();
  for (int it = 0; it < 200; ++it) {
    if ((fb > 0) == (fc > 0)) {
      c = a; fc = fa; d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b; b = c; c = a;
      fa = fb; fb = fc; fc = fa;
    }
    const double t = 2 * eps * std::abs(b) + tol;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= t || fb == 0) break;
    if (std::abs(e) < t || std::abs(fa) <= std::abs(fb)) {
      d = e = m;
    } else {
      double s = fb / fa, p, q;
      if (a == c) {
        p = 2 * m * s;
        q = 1 - s;
      } else {
        const double qq = fa / fc, r = fb / fc;
        p = s * (2 * m * qq * (qq - r) - (b - a) * (r - 1));
        q = (qq - 1) * (r - 1) * (s - 1);
      }
      if (p > 0) q = -q; else p = -p;
      s = e;
      e = d;
      if (2 * p < 3 * m * q - std::abs(t * q) && p < std::abs(0.5 * s * q)) {
        d = p / q;
      } else {
        d = e = m;
      }
    }
    a = b;
    fa = fb;
    b += std::abs(d) > t ? d : (m > 0 ? t : -t);
    fb = fn(b);
  }
  return fb <= 0 ? b : c;
}

// The body in dimensionless coordinates: height y, pitch coordinate p and their rates.
struct Body {
  double y = 0, vy = 0, p = 0, vp = 0;
};

// One anchored stretch of motion: local time s = omega (t - anchor), the contact
// configuration, and the right-hand side of the ODE for it.
//
// The body is integrated as a deviation z from the free flight it had at the anchor
// (Encke's method): body(s) = reference(s) + z(s), reference(s) the closed-form parabola
// (y0 + v0 s - G s^2 / 2, p0 + p0' s). In flight z stays zero; while a foot is held, z
// carries the contact forces' effect. The point is precision, not speed: flights reach
// 1e4 foot amplitudes of height, and carrying the height itself through 1e5 steps loses
// about one unit in the last place per step, 1e-8 of a period in the landing time.
// With Integ the state also carries the feet (u_i, u_i'), integrated as u'' = -u.
template <bool Integ>
struct Frame {
  static constexpr bool integrated = Integ;
  static constexpr int N = Integ ? 8 : 4;
  using Vec = std::array<double, N>;

  const Scales* sc = nullptr;
  double phase0 = 0;  // anchor phase
  Flags stuck{false, false};
  Body ref;           // the body at the anchor

  double u(int i, const Vec& x, double s) const {
    if constexpr (Integ) {
      (void)s;
      return x[iU(i)];
    } else {
      return sc->amplitude[i] * std::sin(s + phase0 + sc->phase[i]);
    }
  }
  double du(int i, const Vec& x, double s) const {
    if constexpr (Integ) {
      (void)s;
      return x[iV(i)];
    } else {
      (void)x;
      return sc->amplitude[i] * std::cos(s + phase0 + sc->phase[i]);
    }
  }
  Body body(const Vec& x, double s) const {
    return Body{ref.y + s * (ref.vy - 0.5 * sc->gravity * s) + x[iY],
                ref.vy - sc->gravity * s + x[iVY], ref.p + ref.vp * s + x[iP], ref.vp + x[iVP]};
  }
  double lift(int i, const Vec& x, double s) const {  // y + r p, the body at foot i
    return ref.y + s * (ref.vy - 0.5 * sc->gravity * s) + x[iY] +
           sc->lever[i] * (ref.p + ref.vp * s + x[iP]);
  }
  double gap(int i, const Vec& x, double s) const { return lift(i, x, s) + u(i, x, s); }
  double rate(int i, const Vec& x, double s) const {
    return ref.vy - sc->gravity * s + x[iVY] + sc->lever[i] * (ref.vp + x[iVP]) + du(i, x, s);
  }
  unsigned stuck_mask() const {
    unsigned m = 0;
    for (int i = 0; i < sc->feet; ++i)
      if (stuck[i]) m |= 1u << i;
    return m;
  }
  // b_i = G - u_i'' = G + u_i (the feet move as u'' = -u in these units).
  Pair rhs_b(const Vec& x, double s) const {
    Pair b{};
    for (int i = 0; i < sc->feet; ++i) b[i] = sc->gravity + u(i, x, s);
    return b;
  }
  // Contact forces of the held feet (as accelerations), no sign condition.
  Pair forces(const Vec& x, double s) const {
    Pair f{0.0, 0.0};
    const unsigned m = stuck_mask();
    if (m) solve_active(*sc, m, rhs_b(x, s), f);
    return f;
  }
  // Free gap acceleration of foot i given the held feet's forces f.
  double free_accel(int i, const Vec& x, double s, const Pair& f) const {
    double a = -sc->gravity - u(i, x, s);
    for (int k = 0; k < sc->feet; ++k) a += wmat(*sc, i, k) * f[k];
    return a;
  }
  // The event function of foot i: its gap when free, its normal force when held. With
  // closed-form feet, a foot whose body point is above its reach gets the lower bound
  // lift - |A_i| (positive: the sign is all a sample needs) instead of its exact gap.
  void event_values(const Vec& x, double s, Pair& v) const {
    const unsigned m = stuck_mask();
    Pair f{0.0, 0.0};
    if (m) solve_active(*sc, m, rhs_b(x, s), f);
    for (int i = 0; i < sc->feet; ++i) {
      if (stuck[i]) {
        v[i] = f[i];
        continue;
      }
      if constexpr (!Integ) {
        const double low = lift(i, x, s) - std::abs(sc->amplitude[i]);
        if (low > 0) {
          v[i] = low;
          continue;
        }
      }
      v[i] = gap(i, x, s);
    }
  }

  void operator()(const Vec& x, Vec& dxdt, double s) const {
    const Pair f = forces(x, s);
    dxdt[iY] = x[iVY];
    dxdt[iVY] = f[0] + f[1];
    dxdt[iP] = x[iVP];
    dxdt[iVP] = sc->kappa * (sc->lever[0] * f[0] + sc->lever[1] * f[1]);
    if constexpr (Integ) {
      for (int i = 0; i < max_feet; ++i) {
        dxdt[iU(i)] = x[iV(i)];
        dxdt[iV(i)] = -x[iU(i)];
      }
    }
  }
};

// Closed-form gap and rate of foot i of body b at phase `phase`.
double exact_gap(const Scales& sc, const Body& b, int i, double phase) {
  return b.y + sc.lever[i] * b.p + sc.amplitude[i] * std::sin(phase + sc.phase[i]);
}
double exact_rate(const Scales& sc, const Body& b, int i, double phase) {
  return b.vy + sc.lever[i] * b.vp + sc.amplitude[i] * std::cos(phase + sc.phase[i]);
}

// Everything one advance() call needs.
class Integrator {
 public:
  Integrator(const Scales& sc, const ContactSystem& sys, const OdeintOptions& oo)
      : sc_(sc), sys_(sys), oo_(oo), omega_(sys.omega), mass_(sys.mass) {}

  template <bool Integ>
  Event advance(State& st, const SimTime& horizon) const;

 private:
  // The first sign change of the feet's event functions in (s_prev, s]: the foot (-1 for
  // none) and its local time.
  struct Crossing {
    int foot = -1;
    double s = infinity;
  };

  const Scales& sc_;
  const ContactSystem& sys_;
  const OdeintOptions& oo_;
  double omega_;
  double mass_;  // kg, for the impulses reported in SI

  double vel_si() const { return sc_.length * omega_; }
  // Accelerations (and contact forces, as accelerations) this small count as zero.
  double acc_tol() const { return oo_.acceleration_tolerance * (1.0 + sc_.gravity); }

  Body to_body(const State& st) const {
    Body b;
    b.y = st.body.height / sc_.length;
    b.vy = st.body.velocity / vel_si();
    if (sys_.pitch) {
      b.p = st.body.pitch * sc_.lever_ref / sc_.length;
      b.vp = st.body.pitch_rate * sc_.lever_ref / vel_si();
    }
    return b;
  }

  // Moves (y, p) so that the feet in `on_floor` touch the floor, and (y', p') so that
  // the feet in `held` have zero gap rate, the feet taken in closed form at `phase`: the
  // time stepper's own feet and constraints carry its small integration error, and a
  // State has no room for them.
  void project(Body& b, double phase, unsigned on_floor, unsigned held, int primary) const {
    const bool two = sys_.pitch && sc_.lever[0] != sc_.lever[1];
    auto solve = [&](unsigned mask, double g0, double g1, double& dy, double& dp) {
      dy = dp = 0;
      if (mask == 3u && two) {
        dp = -(g1 - g0) / (sc_.lever[1] - sc_.lever[0]);  // [1 r0; 1 r1] [dy; dp] = -[g0; g1]
        dy = -g0 - sc_.lever[0] * dp;
      } else if (mask) {
        const int i = (mask & (1u << primary)) ? primary : ((mask & 1u) ? 0 : 1);
        dy = -(i == 0 ? g0 : g1);
      }
    };
    double dy, dp;
    solve(on_floor, exact_gap(sc_, b, 0, phase), sc_.feet > 1 ? exact_gap(sc_, b, 1, phase) : 0,
          dy, dp);
    b.y += dy;
    b.p += dp;
    solve(held, exact_rate(sc_, b, 0, phase), sc_.feet > 1 ? exact_rate(sc_, b, 1, phase) : 0, dy,
          dp);
    b.vy += dy;
    b.vp += dp;
  }

  // The event at `when` with body b: the feet in `on_floor` put on the floor, those in
  // `at_rest` given zero gap rate, those in `held` marked stuck.
  Event finish(const State& st, Body b, const SimTime& when, unsigned on_floor, unsigned at_rest,
               unsigned held, int primary) const {
    project(b, when.phase, on_floor, at_rest, primary);
    Event ev;
    ev.time = when;
    State& out = ev.state;
    out.time = when;
    for (int i = 0; i < max_feet; ++i)
      out.contact[i] = (held & (1u << i)) ? FootContact::stuck : FootContact::free;
    out.body.height = b.y * sc_.length;
    out.body.velocity = b.vy * vel_si();
    if (sys_.pitch) {
      out.body.pitch = b.p * sc_.length / sc_.lever_ref;
      out.body.pitch_rate = b.vp * vel_si() / sc_.lever_ref;
    } else {
      out.body.pitch = st.body.pitch;
      out.body.pitch_rate = st.body.pitch_rate;
    }
    return ev;
  }

  template <class Fr>
  std::optional<Event> start_event(const State& st, const SimTime& anchor, const Fr& fr,
                                   const typename Fr::Vec& x, Flags& departing) const;
  template <class Fr>
  bool rests_forever(const SimTime& anchor, const Fr& fr) const;
  template <class Fr>
  Event step_to_event(const State& st, const SimTime& horizon, SimTime anchor, Fr fr,
                      const typename Fr::Vec& x, const Flags& departing) const;
  template <class Fr, class Stepper>
  Crossing first_crossing(const Fr& fr, const Stepper& stepper, const typename Fr::Vec& x,
                          const Pair& prev, const Pair& val, double s_prev, double s) const;

  template <class Fr>
  Event impact_event(const State& st, const SimTime& anchor, const Fr& fr,
                     const typename Fr::Vec& x, double s, int foot) const;
  template <class Fr>
  Event liftoff_event(const State& st, const SimTime& anchor, const Fr& fr,
                      const typename Fr::Vec& x, double s, int foot) const;
  template <class Fr>
  Event stick_event(const State& st, const SimTime& anchor, const Fr& fr,
                    const typename Fr::Vec& x, double s, int foot) const;
};

template <class Fr>
Event Integrator::impact_event(const State& st, const SimTime& anchor, const Fr& fr,
                               const typename Fr::Vec& x, double s, int foot) const {
  const int nf = sc_.feet;
  // The feet taking part: the struck one, the held ones, and any other free foot touching
  // the floor and approaching it.
  unsigned cand = 1u << foot;
  Pair vm{0.0, 0.0};
  for (int j = 0; j < nf; ++j) {
    vm[j] = fr.rate(j, x, s);
    if (j == foot) continue;
    if (fr.stuck[j]) {
      cand |= 1u << j;
    } else if (vm[j] < 0 && fr.gap(j, x, s) <= oo_.gap_tolerance + std::abs(vm[j]) * oo_.simultaneous_window) {
      cand |= 1u << j;
    }
  }
  for (int j = 0; j < nf; ++j)
    if (fr.stuck[j]) vm[j] = std::min(vm[j], 0.0);
  const double e = sys_.restitution;
  const Pair e_all{e, e};
  odeint_detail::ImpactSolution sol = impact_lcp(sc_, cand, vm, e_all);

  // Feet whose rebound falls below the stick threshold come to rest on the floor if
  // their contact force is positive: the impact is then plastic for them, they leave it
  // free with zero gap rate, and the next advance() reports their `stick` at the same
  // time (as RigidEngine does). Feet held before and still held stay held.
  unsigned sticky = 0;
  for (int j = 0; j < nf; ++j)
    if ((cand & (1u << j)) && sol.vplus[j] <= sc_.stick_velocity) sticky |= 1u << j;
  unsigned resting = 0;
  if (sticky) {
    Pair e_trial = e_all;
    for (int j = 0; j < nf; ++j)
      if (sticky & (1u << j)) e_trial[j] = 0;
    const odeint_detail::ImpactSolution trial = impact_lcp(sc_, cand, vm, e_trial);
    unsigned at_rest = 0;
    for (int j = 0; j < nf; ++j)
      if ((sticky & (1u << j)) && std::abs(trial.vplus[j]) <= oo_.rate_tolerance) at_rest |= 1u << j;
    Pair f;
    resting = force_lcp(sc_, at_rest, fr.rhs_b(x, s), acc_tol(), f);
    if (resting) sol = trial;
  }
  Body b = fr.body(x, s);
  for (int k = 0; k < nf; ++k) {
    b.vy += sol.impulse[k];
    b.vp += sc_.kappa * sc_.lever[k] * sol.impulse[k];
  }
  int struck = 0;
  for (int j = 0; j < nf; ++j)
    if ((cand & (1u << j)) && !fr.stuck[j] && vm[j] < 0) ++struck;

  Event ev = finish(st, b, anchor.shifted(s), cand, resting, resting & fr.stuck_mask(), foot);
  for (int j = 0; j < nf; ++j) {
    ev.rate_before[j] = fr.rate(j, x, s) * vel_si();
    ev.impulse[j] = mass_ * sol.impulse[j] * vel_si();
  }
  ev.foot = foot;
  ev.kind = EventKind::impact;
  ev.velocity_before = vm[foot] * vel_si();
  ev.velocity_after = (resting & (1u << foot)) ? 0.0 : sol.vplus[foot] * vel_si();
  ev.simultaneous = struck >= 2;
  return ev;
}

template <class Fr>
Event Integrator::stick_event(const State& st, const SimTime& anchor, const Fr& fr,
                              const typename Fr::Vec& x, double s, int foot) const {
  const unsigned cand = fr.stuck_mask() | (1u << foot);
  Pair f;
  unsigned held = force_lcp(sc_, cand, fr.rhs_b(x, s), acc_tol(), f);
  if (!(held & (1u << foot))) held |= 1u << foot;  // (only within the margins: it is resting)
  Event ev = finish(st, fr.body(x, s), anchor.shifted(s), cand, cand, held, foot);
  for (int j = 0; j < sc_.feet; ++j) ev.rate_before[j] = fr.rate(j, x, s) * vel_si();
  ev.foot = foot;
  ev.kind = EventKind::stick;
  ev.velocity_before = ev.rate_before[foot];
  ev.velocity_after = 0;
  // Simultaneous when the new contact also releases a held foot.
  ev.simultaneous = (fr.stuck_mask() & ~held) != 0;
  return ev;
}

template <class Fr>
Event Integrator::liftoff_event(const State& st, const SimTime& anchor, const Fr& fr,
                                const typename Fr::Vec& x, double s, int foot) const {
  const unsigned rest = fr.stuck_mask() & ~(1u << foot);
  Pair f;
  const unsigned held = rest ? force_lcp(sc_, rest, fr.rhs_b(x, s), 0.0, f) : 0u;
  Event ev = finish(st, fr.body(x, s), anchor.shifted(s), fr.stuck_mask(), fr.stuck_mask(),
                    held, foot);
  ev.foot = foot;
  ev.kind = EventKind::liftoff;
  ev.simultaneous = (rest & ~held) != 0;  // both feet let go together
  for (int j = 0; j < sc_.feet; ++j) ev.rate_before[j] = fr.rate(j, x, s) * vel_si();
  ev.velocity_before = ev.velocity_after = ev.rate_before[foot];
  return ev;
}

template <bool Integ>
Event Integrator::advance(State& st, const SimTime& horizon) const {
  using Fr = Frame<Integ>;
  if (!(st.time < horizon)) {
    Event ev;
    ev.time = st.time;
    ev.state = st;
    return ev;
  }
  const SimTime anchor = st.time;
  Fr fr;
  fr.sc = &sc_;
  fr.phase0 = anchor.phase;
  fr.ref = to_body(st);
  for (int i = 0; i < sc_.feet; ++i) fr.stuck[i] = st.contact[i] == FootContact::stuck;
  typename Fr::Vec x{};
  if constexpr (Integ) {
    for (int i = 0; i < sc_.feet; ++i) {
      x[iU(i)] = sc_.amplitude[i] * std::sin(anchor.phase + sc_.phase[i]);
      x[iV(i)] = sc_.amplitude[i] * std::cos(anchor.phase + sc_.phase[i]);
    }
  }
  Flags departing{false, false};
  std::optional<Event> ev = start_event(st, anchor, fr, x, departing);
  if (!ev && rests_forever(anchor, fr)) {
    // The projection puts every foot on the floor at the horizon.
    const unsigned all = fr.stuck_mask();
    ev = finish(st, fr.ref, horizon, all, all, all, 0);
  }
  if (!ev) ev = step_to_event(st, horizon, anchor, fr, x, departing);
  st = ev->state;
  return *ev;
}

// The configuration at the start: a held foot that no longer carries load lifts off, a
// free foot touching the floor and approaching it is struck, one at rest and pressed onto
// it sticks; the free feet touching it and leaving are marked `departing`.
template <class Fr>
std::optional<Event> Integrator::start_event(const State& st, const SimTime& anchor, const Fr& fr,
                                             const typename Fr::Vec& x, Flags& departing) const {
  const int nf = sc_.feet;
  const double acc_tol = this->acc_tol();
  if (fr.stuck_mask()) {
    Pair f;
    const unsigned held = force_lcp(sc_, fr.stuck_mask(), fr.rhs_b(x, 0.0), acc_tol, f);
    if (held != fr.stuck_mask()) {
      const unsigned released = fr.stuck_mask() & ~held;
      return liftoff_event(st, anchor, fr, x, 0.0, (released & 1u) ? 0 : 1);
    }
  }
  const Pair f = fr.forces(x, 0.0);
  int now = -1, resting = -1;
  double now_rate = infinity;
  for (int i = 0; i < nf; ++i) {
    if (fr.stuck[i]) continue;
    const double g = fr.gap(i, x, 0.0);
    if (g > oo_.gap_tolerance) continue;
    if (g < -oo_.penetration_limit)
      throw NumericalError("odeint rigid: foot " + std::to_string(i) +
                           " starts below the floor (gap " + std::to_string(g * sc_.length) +
                           " m)");
    const double v = fr.rate(i, x, 0.0);
    const double a = fr.free_accel(i, x, 0.0, f);
    if (v > oo_.rate_tolerance || (v >= -oo_.rate_tolerance && a >= -acc_tol)) {
      departing[i] = true;  // leaving the floor (just struck, or just lifted off)
    } else if (v >= -oo_.rate_tolerance) {
      resting = i;  // on the floor at rest and pressed onto it
    } else if (v < now_rate) {
      now = i;  // on the floor and approaching it
      now_rate = v;
    }
  }
  if (now >= 0) return impact_event(st, anchor, fr, x, 0.0, now);
  if (resting >= 0) return stick_event(st, anchor, fr, x, 0.0, resting);
  return std::nullopt;
}

// Resting for good: every foot held, the body slaved to the feet, and every force
// bounded away from zero (each is c + alpha sin(s) + beta cos(s)). No event can come.
template <class Fr>
bool Integrator::rests_forever(const SimTime& anchor, const Fr& fr) const {
  const int nf = sc_.feet;
  const bool slaved = (!sys_.pitch && nf == 1 && fr.stuck[0]) ||
                      (sys_.pitch && nf == 2 && fr.stuck[0] && fr.stuck[1]);
  if (!slaved) return false;
  Frame<false> ex;
  ex.sc = &sc_;
  ex.phase0 = anchor.phase;
  ex.stuck = fr.stuck;
  const std::array<double, 4> z{};
  const Pair f0 = ex.forces(z, 0.0), f1 = ex.forces(z, 0.5 * std::numbers::pi),
             f2 = ex.forces(z, std::numbers::pi);
  const double acc_tol = this->acc_tol();
  bool forever = true;
  for (int i = 0; i < nf; ++i) {
    const double c = 0.5 * (f0[i] + f2[i]);
    const double beta = 0.5 * (f0[i] - f2[i]);
    const double alpha = f1[i] - c;
    if (c - std::hypot(alpha, beta) <= acc_tol) forever = false;
  }
  return forever;
}

// Time stepping from x at the anchor to the first sign change of an event function
// (impact or lift-off there) or to the horizon, re-anchoring on the way.
template <class Fr>
Event Integrator::step_to_event(const State& st, const SimTime& horizon, SimTime anchor, Fr fr,
                                const typename Fr::Vec& x, const Flags& departing) const {
  using Vec = typename Fr::Vec;
  const int nf = sc_.feet;
  const double max_dt = two_pi * oo_.max_step_periods;
  // Re-anchor often while a foot is held: the reference parabola then drifts from the body.
  const double reanchor_span =
      fr.stuck_mask() ? two_pi : two_pi * static_cast<double>(oo_.reanchor_periods);
  auto stepper = odeint::make_dense_output(oo_.abs_tolerance, oo_.rel_tolerance, max_dt,
                                           odeint::runge_kutta_dopri5<Vec>());
  stepper.initialize(x, 0.0, Fr::integrated ? 0.25 * max_dt : max_dt);
  double s_h = horizon.phase_since(anchor);
  const int samples = std::max(0, oo_.samples_per_step);

  Pair prev;
  fr.event_values(x, 0.0, prev);
  for (int i = 0; i < nf; ++i)
    if (departing[i]) prev[i] = infinity;
  double s_prev = 0.0;
  Vec xs;
  Pair val;
  for (long step = 0;; ++step) {
    if (step >= oo_.max_steps)
      throw NumericalError("odeint rigid: no event within " + std::to_string(oo_.max_steps) +
                           " steps");
    std::pair<double, double> span;
    try {
      span = stepper.do_step(std::cref(fr));
    } catch (const odeint::step_adjustment_error& err) {
      throw NumericalError(std::string("odeint rigid: ") + err.what());
    }
    const double sa = span.first;
    const bool at_horizon = span.second >= s_h;
    const double sb = at_horizon ? s_h : span.second;
    for (int k = 1; k <= samples + 1; ++k) {
      const double s = k <= samples ? sa + (sb - sa) * k / (samples + 1) : sb;
      if (s <= s_prev) continue;
      if (s == span.second)
        xs = stepper.current_state();
      else
        stepper.calc_state(s, xs);
      fr.event_values(xs, s, val);
      const Crossing c = first_crossing(fr, stepper, x, prev, val, s_prev, s);
      if (c.foot >= 0) {
        stepper.calc_state(c.s, xs);
        if (fr.stuck[c.foot]) return liftoff_event(st, anchor, fr, xs, c.s, c.foot);
        return impact_event(st, anchor, fr, xs, c.s, c.foot);
      }
      prev = val;
      s_prev = s;
    }
    if (at_horizon) {
      stepper.calc_state(sb, xs);
      return finish(st, fr.body(xs, sb), horizon, fr.stuck_mask(), fr.stuck_mask(), fr.stuck_mask(), 0);
    }
    if (span.second > reanchor_span) {
      // Re-anchor: local time back to zero, a new reference flight, the stepper restarted.
      const double shift = span.second;
      const Vec xc = stepper.current_state();
      fr.ref = fr.body(xc, shift);
      anchor = anchor.shifted(shift);
      fr.phase0 = anchor.phase;
      s_h -= shift;
      s_prev = 0.0;
      Vec x0{};
      if constexpr (Fr::integrated) {
        for (int i = 0; i < nf; ++i) {
          x0[iU(i)] = xc[iU(i)];
          x0[iV(i)] = xc[iV(i)];
        }
      }
      stepper.initialize(x0, 0.0, stepper.current_time_step());
    }
  }
}

// The first sign change in (s_prev, s] over all feet (event values prev at s_prev, val
// at s), each located by Brent's method on the stepper's dense output.
template <class Fr, class Stepper>
Integrator::Crossing Integrator::first_crossing(const Fr& fr, const Stepper& stepper,
                                                const typename Fr::Vec& x, const Pair& prev,
                                                const Pair& val, double s_prev, double s) const {
  using Vec = typename Fr::Vec;
  Crossing out;
  for (int i = 0; i < sc_.feet; ++i) {
    if (!(val[i] <= 0)) continue;
    if (!(prev[i] > 0)) {
      if (!fr.stuck[i] && val[i] < -oo_.penetration_limit)
        throw NumericalError("odeint rigid: foot " + std::to_string(i) +
                             " went below the floor undetected");
      continue;
    }
    auto fn = [&](double t) {
      Vec xt;
      stepper.calc_state(t, xt);
      if (fr.stuck[i]) return fr.forces(xt, t)[i];
      return fr.gap(i, xt, t);
    };
    double lo = s_prev, flo;
    if (prev[i] == infinity) {
      // Departing foot: find a point of its flight above the floor before the sample
      // (the apex of the parabola it left on, else by halving).
      flo = -1;
      const double v0 = fr.rate(i, x, 0.0);
      const double a0 = fr.free_accel(i, x, 0.0, fr.forces(x, 0.0));
      if (v0 > 0 && a0 < 0 && v0 / -a0 < s) {
        lo = v0 / -a0;
        flo = fn(lo);
      }
      for (int h = 0; h < 60 && !(flo > 0); ++h) {
        lo = s_prev + (s - s_prev) * std::ldexp(1.0, -(h + 1));
        flo = fn(lo);
      }
      if (!(flo > 0)) {  // unresolved: the bracket's low end is the departure itself
        lo = s_prev;
        flo = std::numeric_limits<double>::min();
      }
    } else {
      flo = fn(s_prev);  // the exact value (a sample may hold a lower bound)
      if (!(flo > 0)) flo = std::numeric_limits<double>::min();
    }
    const double r = brent(fn, lo, s, flo, fn(s), oo_.root_tolerance);
    if (r < out.s) {
      out.s = r;
      out.foot = i;
    }
  }
  return out;
}

}  // namespace

OdeintRigid::OdeintRigid(const ContactSystem& system, const OdeintOptions& odeint) : system_(system), odeint_(odeint) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("odeint rigid: ") + what);
  };
  // Its own length unit needs gravity or a moving foot.
  require(system.gravity > 0 || system.amplitude_max > 0, "needs gravity or a moving foot");
  require(odeint.abs_tolerance >= 0 && odeint.rel_tolerance >= 0 && odeint.abs_tolerance + odeint.rel_tolerance > 0,
          "tolerances must be non-negative, not both zero");
  require(odeint.max_step_periods > 0 && odeint.max_step_periods <= 1, "max_step_periods must be in (0, 1]");
  require(odeint.samples_per_step >= 0 && odeint.reanchor_periods >= 1 && odeint.max_steps >= 1,
          "sampling and step limits must be positive");
  require(odeint.stick_velocity >= 0, "stick_velocity must be >= 0");

  // The geometry is the contact system's; the scaling of the integrated equations is this integrator's own.
  const double w = system.omega;
  const int nf = system.feet;
  double rmax = 0;
  for (int i = 0; i < nf; ++i) rmax = std::max(rmax, std::abs(system.lever[i]));
  const double amax = system.amplitude_max;
  sc_.feet = nf;
  sc_.length = amax > 0 ? amax : system.gravity / (w * w);
  sc_.gravity = system.gravity / (sc_.length * w * w);
  sc_.lever_ref = rmax > 0 ? rmax : 1.0;
  sc_.kappa = system.pitch ? system.mass * sc_.lever_ref * sc_.lever_ref / system.inertia : 0.0;
  for (int i = 0; i < nf; ++i) {
    sc_.lever[i] = system.pitch ? system.lever[i] / sc_.lever_ref : 0.0;
    sc_.amplitude[i] = system.amplitude[i] / sc_.length;
    sc_.phase[i] = system.phase[i];
  }
  sc_.stick_velocity = odeint.stick_velocity > 0 ? odeint.stick_velocity / (sc_.length * w) : 1e-5;
}

Event OdeintRigid::advance(State& state, const SimTime& horizon) const {
  const Integrator integrator(sc_, system_, odeint_);
  return odeint_.integrate_feet ? integrator.advance<true>(state, horizon)
                                : integrator.advance<false>(state, horizon);
}

}  // namespace gallop
