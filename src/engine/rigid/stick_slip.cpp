// The rigid engine's friction at the stuck feet (stick_slip.hpp).
#include "stick_slip.hpp"

#include <algorithm>
#include <optional>

#include "contact_resolution.hpp"
#include "gallop/engine/laws/coulomb.hpp"
#include "gallop/motion/phase_sincos.hpp"

namespace gallop::rigid {

void surge_over(const Konst& k, unsigned A, const Forces& f, State& st, double duration,
                std::array<double, max_feet>& slip_time, bool tail) {
  if (k.sys.coupled && !tail) {
    for (int i = 0; i < k.sys.feet; ++i)
      if (has(A, i) && k.slip[i] != 0) slip_time[i] += duration;
    return;
  }
  gallop::advance_surge(k.sys, k.friction(), A, f.N, st.time, duration, st.body, st.slip, slip_time);
}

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
    const Harmonic& N = m.f->N[i];
    ev.sustained_impulse[i] += N.integral(w, w * dt, sp0, cp0, sp1, cp1);
    ev.peak_force[i] = std::max(ev.peak_force[i], N.max_over(Phi0, w * dt, sp0, cp0, sp1, cp1));
  }
  const Harmonic& th = m.th;
  const auto theta_at = [&](double tau) { return std::fabs(th.at(tau, std::sin(Phi0 + w * tau), std::cos(Phi0 + w * tau))); };
  double top = std::max(std::fabs(th.at(0, sp0, cp0)), std::fabs(th.at(dt, sp1, cp1)));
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

bool friction_event_first(const Konst& k, State& st, const Mode& m, const Forces& fS, double best, double T,
                          double sp0, double cp0, Event& ev) {
  const int n = k.sys.feet;
  const unsigned S = m.stuck;
  const double Phi0 = st.time.phase;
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
    surge_over(k, S, fS, st, t_friction, ev.slip_time);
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
    ev.time = st.time;
    ev.state = st;
    return true;
  }
  return false;
}

}  // namespace gallop::rigid
