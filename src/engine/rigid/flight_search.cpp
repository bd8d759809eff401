// The rigid engine's search for the next lift-off or contact (flight_search.hpp).
#include "flight_search.hpp"

#include <algorithm>
#include <limits>
#include <optional>

#include "contact_resolution.hpp"

namespace gallop::rigid {

Configuration configuration(const Konst& k, const State& st, double sp0, double cp0) {
  Configuration c;
  const int n = k.sys.feet;
  for (int i = 0; i < n; ++i) {
    c.start[i] = Start::clear;
    if (st.contact[static_cast<size_t>(i)] == FootContact::stuck) {
      c.stuck |= bit(i);
      continue;
    }
    if (k.sys.gap(st.body, i, sp0, cp0) > gap_resolution(k, st.body, i)) continue;
    c.rate[i] = k.sys.gap_rate(st.body, i, sp0, cp0);
    double vres = rate_resolution(k, st.body, i);
    if (c.rate[i] < -vres) {
      c.approaching |= bit(i);
      c.start[i] = Start::approaching;
    } else if (c.rate[i] <= vres) {
      c.resting |= bit(i);
      c.start[i] = Start::resting;
    } else {
      c.rising |= bit(i);
      c.start[i] = Start::rising;
    }
  }
  return c;
}

// The gap of free foot j in mode m as a Motion in tau.
Motion gap_motion(const Konst& k, const Mode& m, int j, double Phi0) {
  Harmonic q = m.Y;
  q.axpy(k.sys.lever[j], m.th);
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

namespace {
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
// The first trough of the gap's sinusoid at or after its band entry: where the foot
// most likely lands first (the order of two searches only, never a result).
double landing_guess(const Motion& f) {
  const double entry = band_entry(f);
  if (!(f.omega > 0) || f.amp == 0) return entry;
  const double trough = f.amp > 0 ? -0.5 * pi : 0.5 * pi;
  double ds = trough - (f.omega * entry + f.phase);
  ds -= two_pi * std::floor(ds * (1 / two_pi));
  return entry + ds / f.omega;
}
}  // namespace

// First contact of free foot j within (0, hi] (gap f in mode m), or inf. `resolution`
// is the rounding level of the gap at tau = 0 (gap_resolution).
double search_gap(const Konst& k, const Mode& m, int j, Start start, double Phi0, double hi, double resolution,
                  const Motion& f, double sp0, double cp0) {
  if (start == Start::clear && f.c2 <= 0 && std::isfinite(hi)) {
    // concave quadratic part: its minimum over (0, hi] is at an end; no contact is
    // possible while it stays above |amp| (a cheap skip before the guaranteed search)
    double q0 = f.c0, q1 = f.c0 + hi * (f.c1 + hi * f.c2);
    if (std::min(q0, q1) - std::fabs(f.amp) > resolution) return inf;
  }
  RootOptions ro;
  ro.time_tolerance = k.root_time_tol;
  ro.touch_tolerance = resolution;  // a grazing minimum within rounding of zero is a contact
  // sin and cos of the gap's phase at tau = 0: the event's, rotated by the mode's offset
  const double so = k.tab.gap_phase_sin[m.index][j], co = k.tab.gap_phase_cos[m.index][j];
  ro.sin_at_lo = sp0 * co + cp0 * so;
  ro.cos_at_lo = cp0 * co - sp0 * so;
  std::optional<double> r;
  switch (start) {
    case Start::clear:
      // never a "root" at tau = 0 for a foot clear of the floor. f(0) = c0 + amp sin(phase)
      // is at least c0 - |amp| as computed (rounding is monotone): skip its sine when that
      // already leaves the tolerance as it is.
      if (!(0.5 * (f.c0 - std::fabs(f.amp)) > ro.touch_tolerance))
        ro.touch_tolerance = std::min(ro.touch_tolerance, 0.5 * (f.c0 + f.amp * ro.sin_at_lo));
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
      ro.sin_at_lo = ro.cos_at_lo = std::numeric_limits<double>::quiet_NaN();  // lo = tc, not 0
      r = first_root(f, tc, hi, false, ro);
      break;
    }
    case Start::approaching:
      return 0;
  }
  return r ? std::max(*r, 0.0) : inf;
}

NextEvent next_event(const Konst& k, const State& st, const Configuration& c, const Mode& m,
                     const std::array<Arc, max_feet>& arcS, double T, double sp0, double cp0) {
  const int n = k.sys.feet;
  const unsigned S = c.stuck;
  const double Phi0 = st.time.phase;
  NextEvent e;
  for (int i = 0; i < n; ++i)
    if (has(S, i)) {
      double t = time_to_nonpos(arcS[i], Phi0, k.opt.arc_phase_tolerance, k.sys.omega);
      if (t < e.time) e.time = t, e.foot = i, e.liftoff = true;
    }
  std::array<Motion, max_feet> gaps{};
  std::array<int, max_feet> order{0, 1};
  std::array<double, max_feet> key{0, 0};
  for (int j = 0; j < n; ++j)
    if (!has(S, j)) gaps[j] = gap_motion(k, m, j, Phi0);
  if (n == 2 && S == 0) {  // two searches: the one that lands first bounds the other
    key[0] = landing_guess(gaps[0]);
    key[1] = landing_guess(gaps[1]);
    if (key[1] < key[0]) order = {1, 0};
  }
  for (int o = 0; o < n; ++o) {
    int j = order[o];
    if (has(S, j)) continue;
    double hi = std::min(T, e.time + k.simultaneous_dt);
    double t = search_gap(k, m, j, c.start[j], Phi0, hi, gap_resolution(k, st.body, j), gaps[j], sp0, cp0);
    e.hit[j] = t;
    if (t < e.time) e.time = t, e.foot = j, e.liftoff = false;
  }
  return e;
}

}  // namespace gallop::rigid
