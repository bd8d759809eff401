// The compliant-contact engine (compliant_engine.hpp): closed-form flight with a
// guaranteed onset search, Boost.Odeint Dormand-Prince 5(4) with dense output while a
// foot indents the floor, onsets and releases located by bisection on calc_state.
#include "gallop/engine/compliant_engine.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include <boost/numeric/odeint.hpp>

#include "gallop/design/design.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/engine/run.hpp"

namespace gallop {

// The integration code below reads the engine's private dimensionless constants.
struct CompliantKernel {
  using K = CompliantEngine::Constants;
};

namespace {

namespace odeint = boost::numeric::odeint;
using K = CompliantKernel::K;

constexpr double two_pi = 2.0 * std::numbers::pi;

// Dimensionless state: y, y', p, p' (p = theta lever_ref / length), then each foot's
// contact force integrated over local time (impulse / (m length omega)).
using Vec = std::array<double, 4 + max_feet>;
constexpr int iY = 0, iV = 1, iP = 2, iQ = 3;
constexpr int iJ(int i) { return 4 + i; }



// The feet's motion relative to a local time origin at phase phi0, and which feet
// indent the floor: u_i(tau) = S_i sin tau + C_i cos tau.
struct Segment {
  double S[max_feet] = {}, C[max_feet] = {};
  bool on[max_feet] = {};
  double inv_w[max_feet] = {};  // 1 / (dimensionless approach speed)
};

Segment make_segment(const K& k, double phi0, const bool* on, const double* w) {
  Segment s;
  for (int i = 0; i < k.feet; ++i) {
    const double a = phi0 + k.phase[i];
    s.S[i] = k.amplitude[i] * std::cos(a);
    s.C[i] = k.amplitude[i] * std::sin(a);
    s.on[i] = on[i];
    s.inv_w[i] = on[i] ? 1.0 / w[i] : 0.0;
  }
  return s;
}

inline double gap_of(const K& k, const Segment& s, const Vec& x, int i, double sn, double cs) {
  return x[iY] + k.lever[i] * x[iP] + s.S[i] * sn + s.C[i] * cs;
}
inline double rate_of(const K& k, const Segment& s, const Vec& x, int i, double sn, double cs) {
  return x[iV] + k.lever[i] * x[iQ] + s.S[i] * cs - s.C[i] * sn;
}
// Dimensionless force of foot i (F / (m length omega^2)); 0 unless it is on and indenting.
inline double force_of(const K& k, const Segment& s, const Vec& x, int i, double sn, double cs) {
  if (!s.on[i]) return 0.0;
  const double d = -gap_of(k, s, x, i, sn, cs);
  if (!(d > 0)) return 0.0;
  const double f = k.kappa * d * std::sqrt(d) * (1.0 - k.chi * rate_of(k, s, x, i, sn, cs) * s.inv_w[i]);
  return f > 0 ? f : 0.0;
}

struct Rhs {
  const K& k;
  const Segment& s;
  void operator()(const Vec& x, Vec& dx, double t) const {
    const double sn = std::sin(t), cs = std::cos(t);
    double fy = 0, fp = 0;
    for (int i = 0; i < max_feet; ++i) {
      double f = 0;
      if (i < k.feet) f = force_of(k, s, x, i, sn, cs);
      dx[iJ(i)] = f;
      fy += f;
      fp += k.lever[i] * f;
    }
    dx[iY] = x[iV];
    dx[iV] = -k.G + fy;
    dx[iP] = x[iQ];
    dx[iQ] = k.mu * fp;
  }
};

// ---------------------------------------------------------------------------------
// First root of a smooth function with a bound B4 on |f''''|: between two points the
// function is within B4 w^4 / 384 (+ slack) of its cubic Hermite interpolant.

struct Point {
  double t, v, d;  // time, value, derivative
};

// Minimum of the cubic Hermite interpolant on [a, b] and where it is (interior or end).
double hermite_min(const Point& a, const Point& b, double& where) {
  const double w = b.t - a.t;
  const double D = a.v, C = w * a.d;
  const double B = 3 * (b.v - a.v) - w * (2 * a.d + b.d);
  const double A = 2 * (a.v - b.v) + w * (a.d + b.d);
  double best = a.v;
  where = a.t;
  if (b.v < best) { best = b.v; where = b.t; }
  // H'(s) = 3A s^2 + 2B s + C.
  const double qa = 3 * A, qb = 2 * B, qc = C;
  double roots[2];
  int n = 0;
  if (std::fabs(qa) < 1e-300) {
    if (std::fabs(qb) > 0) roots[n++] = -qc / qb;
  } else {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const double sq = std::sqrt(disc);
      const double q = -0.5 * (qb + (qb >= 0 ? sq : -sq));
      roots[n++] = q / qa;
      if (q != 0) roots[n++] = qc / q;
    }
  }
  for (int j = 0; j < n; ++j) {
    const double s = roots[j];
    if (s > 0 && s < 1) {
      const double h = ((A * s + B) * s + C) * s + D;
      if (h < best) { best = h; where = a.t + s * w; }
    }
  }
  return best;
}

// Locate a root in (a, b] with f(a) > 0 >= f(b), returning the side where f <= 0.
template <class Eval>
double locate(const Eval& f, double a, double fa, double b, double fb) {
  // Illinois (regula falsi with halving), safeguarded by bisection.
  int side = 0;
  for (int it = 0; it < 200; ++it) {
    const double width = b - a;
    if (width <= 4 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::fabs(b))) break;
    double m = (fa * b - fb * a) / (fa - fb);
    if (!(m > a && m < b) || it % 8 == 7) m = 0.5 * (a + b);
    const double fm = f(m);
    if (fm > 0) {
      a = m;
      fa = fm;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = m;
      fb = fm;
      if (fm == 0) break;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
  }
  return b;
}

// First t in (a.t, b.t] with f(t) <= 0, given f > 0 at a (or `a` cleared). `point(t)`
// returns the Point at t; `value(t)` just f(t).
template <class PointFn, class ValueFn>
std::optional<double> first_root(const PointFn& point, const ValueFn& value, const Point& a, const Point& b,
                                 double B4, double slack, double h_min, int depth = 0) {
  const double w = b.t - a.t;
  if (!(w > 0)) return std::nullopt;
  const double bound = B4 * w * w * w * w / 384.0 + slack;
  if (b.v > 0) {
    double where;
    const double hmin = hermite_min(a, b, where);
    if (hmin - bound > 0) return std::nullopt;
    if (w <= h_min || depth > 40) {
      if (where > a.t && where < b.t) {
        const double fm = value(where);
        if (fm <= 0) return locate(value, a.t, std::max(a.v, 1e-300), where, fm);
      }
      return std::nullopt;  // a graze within the bound: no contact worth the name
    }
  } else if (w <= h_min || depth > 40) {
    return locate(value, a.t, std::max(a.v, 1e-300), b.t, b.v);
  }
  const Point m = point(0.5 * (a.t + b.t));
  if (auto r = first_root(point, value, a, m, B4, slack, h_min, depth + 1)) return r;
  return first_root(point, value, m, b, B4, slack, h_min, depth + 1);
}

// ---------------------------------------------------------------------------------
// Flight: y = y0 + v0 t - G t^2/2, p = p0 + q0 t; gap_i = c0 + c1 t - G t^2 / 2 + u_i(t).

struct FlightGap {
  double c0, c1, G, S, C;
  double value(double t) const { return c0 + t * (c1 - 0.5 * G * t) + S * std::sin(t) + C * std::cos(t); }
  Point point(double t) const {
    const double sn = std::sin(t), cs = std::cos(t);
    return {t, c0 + t * (c1 - 0.5 * G * t) + S * sn + C * cs, c1 - G * t + S * cs - C * sn};
  }
  double quadratic(double t) const { return c0 + t * (c1 - 0.5 * G * t); }
};

Vec flight_state(const K& k, const Vec& x0, double t) {
  Vec x = x0;
  x[iY] = x0[iY] + t * (x0[iV] - 0.5 * k.G * t);
  x[iV] = x0[iV] - k.G * t;
  x[iP] = x0[iP] + t * x0[iQ];
  return x;
}

// First onset of foot i in (0, t_end] during flight from x0, or nullopt.
std::optional<double> flight_onset(const K& k, const Segment& seg, const Vec& x0, int i, double t_end) {
  const FlightGap g{x0[iY] + k.lever[i] * x0[iP], x0[iV] + k.lever[i] * x0[iQ], k.G, seg.S[i], seg.C[i]};
  const double a = k.amplitude[i];
  const double M2 = k.G + a;  // bound on |gap''|
  const double slack = 1e-15 * (std::fabs(g.c0) + a + 1.0);
  // Start: just after a release the gap is 0 with a positive rate; the bound
  // g(t) >= g(0) + g'(0) t - M2 t^2 / 2 clears (0, g'(0)/M2].
  Point p0 = g.point(0.0);
  double t0 = 0;
  if (p0.v <= k.gap_tol) {
    if (p0.d > 0) t0 = std::min(p0.d / M2, t_end);
    else t0 = std::min(1e-9, t_end);
    p0 = g.point(t0);
    if (p0.v <= 0) return t0;  // touching and not leaving: contact resumes at once
  }
  // Skip analytically while the quadratic part alone keeps the foot above the floor.
  if (g.quadratic(t0) > a) {
    double t_skip;
    if (k.G > 0) {
      const double disc = g.c1 * g.c1 + 2 * k.G * (g.c0 - a);
      t_skip = (g.c1 + std::sqrt(std::max(disc, 0.0))) / k.G;
    } else if (g.c1 < 0) {
      t_skip = (g.c0 - a) / (-g.c1);
    } else {
      return std::nullopt;  // no gravity, not approaching: never
    }
    t_skip = t_skip * (1 - 1e-12) - 1e-12;
    if (t_skip > t0) {
      if (t_skip >= t_end) return std::nullopt;
      t0 = t_skip;
      p0 = g.point(t0);
    }
  }
  const double h = k.scan_step;
  auto point = [&g](double t) { return g.point(t); };
  auto value = [&g](double t) { return g.value(t); };
  Point pa = p0;
  while (pa.t < t_end) {
    const double tb = std::min(pa.t + h, t_end);
    const Point pb = g.point(tb);
    if (auto r = first_root(point, value, pa, pb, a, slack, k.finest_step)) return r;
    if (k.G == 0 && g.c1 >= 0 && g.quadratic(tb) > a) return std::nullopt;
    pa = pb;
  }
  return std::nullopt;
}

}  // namespace

// ---------------------------------------------------------------------------------

CompliantEngine::CompliantEngine(const ContactSystem& system, const CompliantOptions& options)
    : system_(system), options_(options) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("compliant engine: ") + what);
  };
  require(options.stiffness > 0 && std::isfinite(options.stiffness), "the Hertz constant must be positive and finite");
  require(options.abs_tolerance > 0 && options.rel_tolerance >= 0 && options.max_step_periods > 0 &&
              options.contact_steps >= 1 && options.samples_per_step >= 1 && options.reanchor_periods >= 1 &&
              options.steady_tolerance >= 0 && options.steady_periods >= 1 && options.max_steps >= 1 &&
              options.gap_tolerance >= 0 && options.flight_scan_intervals >= 1 && options.finest_search_periods > 0,
          "tolerances, steps and sample counts must be positive");
  require(std::isnan(options.chi) || (options.chi >= 0 && std::isfinite(options.chi)), "chi must be finite and >= 0");
  require(system.restitution > 0 || !std::isnan(options.chi),
          "e = 0 needs an infinite damping factor in the compliant law (validate() refuses it)");

  K& k = k_;
  k.feet = system.feet;
  k.pitch = system.pitch;
  k.omega = system.omega;
  k.gravity = system.gravity;
  k.mass = system.mass;
  k.inertia = system.inertia;
  const double omega = k.omega, m = k.mass, Kh = options.stiffness;
  const double a_max = system.amplitude_max;
  double r_max = 0;
  for (int i = 0; i < k.feet; ++i) r_max = std::max(r_max, std::fabs(system.lever[i]));
  if (a_max > 0) k.length = a_max;
  else if (k.gravity > 0) k.length = static_indentation(m * k.gravity, Kh);
  else k.length = 1e-6;
  const double L = k.length;
  k.lever_ref = (k.pitch && r_max > 0) ? r_max : 1.0;
  k.G = k.gravity / (L * omega * omega);
  k.kappa = Kh * std::sqrt(L) / (m * omega * omega);
  k.mu = k.pitch ? m * k.lever_ref * k.lever_ref / k.inertia : 0.0;
  k.chi = std::isnan(options.chi) ? matched_chi(system.restitution) : options.chi;
  for (int i = 0; i < k.feet; ++i) {
    k.lever[i] = k.pitch ? system.lever[i] / k.lever_ref : 0.0;
    k.amplitude[i] = system.amplitude[i] / L;
    k.phase[i] = system.phase[i];
    k.m_eff_ratio[i] = 1.0 / (1.0 + k.mu * k.lever[i] * k.lever[i]);
  }
  const double v_ref = a_max > 0 ? a_max * omega : k.gravity / omega;
  const double v_min = options.min_approach_speed > 0 ? options.min_approach_speed : 1e-3 * v_ref;
  k.min_w = std::max(v_min / (L * omega), 1e-12);
  k.max_dt = two_pi * options.max_step_periods;
  // Elastic contact time in rad: 3.218 omega (m_eff^2 / (K^2 v0))^(1/5), v0 = w L omega.
  k.tc_factor = hertz_elastic_time_factor * omega * std::pow(m * m / (Kh * Kh * L * omega), 0.2);
  k.gap_tol = options.gap_tolerance;
  k.scan_step = two_pi / options.flight_scan_intervals;
  k.finest_step = two_pi * options.finest_search_periods;
}

double CompliantEngine::contact_force(const State& s, int foot) const {
  if (s.contact[foot] != FootContact::stuck) return 0.0;
  HertzLaw law{options_.stiffness, k_.chi};
  const double v0 = std::max(s.approach_speed[foot], k_.min_w * k_.length * k_.omega);
  return law.force(-system_.gap(s, foot), -system_.gap_rate(s, foot), v0);
}

Event CompliantEngine::advance(State& state, const SimTime& horizon) const {
  const K& k = k_;
  const CompliantOptions& o = options_;
  const double L = k.length, w_unit = L * k.omega;
  const double force_unit = k.mass * L * k.omega * k.omega;  // N
  const double impulse_unit = k.mass * L * k.omega;          // N s

  // Dimensionless state and contact set.
  Vec x{};
  x[iY] = state.body.height / L;
  x[iV] = state.body.velocity / w_unit;
  if (k.pitch) {
    x[iP] = state.body.pitch * k.lever_ref / L;
    x[iQ] = state.body.pitch_rate * k.lever_ref / w_unit;
  }
  bool on[max_feet] = {};
  double w[max_feet] = {};
  for (int i = 0; i < k.feet; ++i) {
    on[i] = state.contact[i] == FootContact::stuck;
    w[i] = on[i] ? std::max(state.approach_speed[i] / w_unit, k.min_w) : 0.0;
  }
  SimTime anchor = state.time;
  Segment seg = make_segment(k, anchor.phase, on, w);
  double t_h = horizon.phase_since(anchor);
  double peak[max_feet] = {};

  // The event at local time t with dimensionless state xe; updates `state`.
  auto emit = [&](EventKind kind, int foot, double t, const Vec& xe) {
    Event ev;
    ev.kind = kind;
    ev.foot = foot;
    const double sn = std::sin(t), cs = std::cos(t);
    for (int i = 0; i < k.feet; ++i) {
      ev.rate_before[i] = rate_of(k, seg, xe, i, sn, cs) * w_unit;
      ev.impulse[i] = xe[iJ(i)] * impulse_unit;
      peak[i] = std::max(peak[i], force_of(k, seg, xe, i, sn, cs));
      ev.peak_force[i] = peak[i] * force_unit;
    }
    if (foot >= 0) {
      ev.velocity_before = ev.velocity_after = ev.rate_before[foot];
      if (kind == EventKind::impact) {
        on[foot] = true;
        w[foot] = std::max(-rate_of(k, seg, xe, foot, sn, cs), k.min_w);
      } else if (kind == EventKind::liftoff) {
        on[foot] = false;
        w[foot] = 0;
      }
    }
    state.time = (kind == EventKind::horizon && t == t_h) ? horizon : anchor.shifted(t);
    state.body.height = xe[iY] * L;
    state.body.velocity = xe[iV] * w_unit;
    if (k.pitch) {
      state.body.pitch = xe[iP] * L / k.lever_ref;
      state.body.pitch_rate = xe[iQ] * w_unit / k.lever_ref;
    }
    for (int i = 0; i < max_feet; ++i) {
      const bool fo = i < k.feet && on[i];
      state.contact[i] = fo ? FootContact::stuck : FootContact::free;
      state.approach_speed[i] = fo ? w[i] * w_unit : 0.0;
    }
    ev.time = state.time;
    ev.state = state;
    return ev;
  };

  if (!(t_h > 0)) return emit(EventKind::horizon, -1, 0.0, x);

  // 1. Consistency at the state's own time.
  for (int i = 0; i < k.feet; ++i) {
    const double g = gap_of(k, seg, x, i, 0.0, 1.0), r = rate_of(k, seg, x, i, 0.0, 1.0);
    if (!on[i] && ((g <= k.gap_tol && r < 0) || g < -k.gap_tol)) return emit(EventKind::impact, i, 0.0, x);
    if (on[i] && ((g >= -k.gap_tol && r > 0) || g > k.gap_tol)) return emit(EventKind::liftoff, i, 0.0, x);
  }

  const bool any_on = std::any_of(on, on + k.feet, [](bool b) { return b; });

  // 2. Flight: closed form.
  if (!any_on) {
    double best = t_h;
    int foot = -1;
    for (int i = 0; i < k.feet; ++i)
      if (auto r = flight_onset(k, seg, x, i, best)) {
        if (*r < best || foot < 0) { best = *r; foot = i; }
      }
    const Vec xe = flight_state(k, x, best);
    return emit(foot >= 0 ? EventKind::impact : EventKind::horizon, foot, best, xe);
  }

  // 3. Contact: integrate.
  const Rhs rhs{k, seg};
  double max_dt = k.max_dt;
  for (int i = 0; i < k.feet; ++i)
    if (on[i]) max_dt = std::min(max_dt, k.tc_factor * std::pow(k.m_eff_ratio[i], 0.4) * std::pow(w[i], -0.2) / o.contact_steps);
  using Stepper = decltype(odeint::make_dense_output(1.0, 1.0, 1.0, odeint::runge_kutta_dopri5<Vec>()));
  Stepper stepper = odeint::make_dense_output(o.abs_tolerance, o.rel_tolerance, max_dt, odeint::runge_kutta_dopri5<Vec>());
  stepper.initialize(x, 0.0, 0.25 * max_dt);

  // Per-foot value whose first zero is the next event: the gap of a free foot, the
  // indentation of an indenting one; with its derivative.
  auto foot_point = [&](const Vec& xs, double t, int i) {
    const double sn = std::sin(t), cs = std::cos(t);
    const double g = gap_of(k, seg, xs, i, sn, cs), r = rate_of(k, seg, xs, i, sn, cs);
    return on[i] ? Point{t, -g, -r} : Point{t, g, r};
  };
  // A foot that had its event at t = 0 starts at value 0: it is searched on its divided
  // value v(t) / t (model.md s.6), which starts at v'(0) > 0, so that same root is never
  // found again; one that starts tangentially (v'(0) ~ 0) is not searched before t_guard.
  const double t_guard = o.tangential_start_guard;
  bool divided[max_feet] = {};
  double guard[max_feet] = {};
  auto eval_point = [&](const Vec& xv, double t, int i) {
    const Point p = foot_point(xv, t, i);
    if (!divided[i]) return p;
    const double q = p.v / t;
    return Point{t, q, (p.d - q) / t};
  };
  Vec xs;
  auto dense_point = [&](double t, int i) {
    stepper.calc_state(t, xs);
    return eval_point(xs, t, i);
  };
  auto dense_value = [&](double t, int i) {
    stepper.calc_state(t, xs);
    return eval_point(xs, t, i).v;
  };

  // Samples: the last one per foot, and the last two force samples for the peak.
  Point last[max_feet];
  double fl_t[max_feet][2], fl_f[max_feet][2];
  {
    Vec dx;
    rhs(x, dx, 0.0);
    for (int i = 0; i < k.feet; ++i) {
      last[i] = foot_point(x, 0.0, i);
      if (std::fabs(last[i].v) <= 1e3 * k.gap_tol) {
        if (last[i].d > t_guard) {
          // v''(0): the gap's acceleration, y'' + r p'' + u'' (u'' = -u), signed like v.
          const double g2 = dx[iV] + k.lever[i] * dx[iQ] - seg.C[i];
          divided[i] = true;
          last[i] = Point{0.0, last[i].d, 0.5 * (on[i] ? -g2 : g2)};
        } else {
          guard[i] = t_guard;
        }
      }
      const double f = force_of(k, seg, x, i, 0.0, 1.0);
      fl_t[i][0] = fl_t[i][1] = 0.0;
      fl_f[i][0] = fl_f[i][1] = f;
      peak[i] = f;
    }
  }
  // Peaks of the current drive period and of the steady window (see the skip below).
  double peak_period[max_feet] = {}, peak_window[max_feet] = {};
  auto note_force = [&](int i, double t, double f) {
    peak[i] = std::max(peak[i], f);
    peak_period[i] = std::max(peak_period[i], f);
    // Parabola through the last three samples when the middle one is a local maximum.
    const double t1 = fl_t[i][0], f1 = fl_f[i][0], t2 = fl_t[i][1], f2 = fl_f[i][1];
    if (f2 > 0 && f1 > 0 && f > 0 && f2 >= f1 && f2 >= f && t2 > t1 && t > t2) {
      const double d1 = (f2 - f1) / (t2 - t1), d2 = (f - f2) / (t - t2);
      const double c = (d2 - d1) / (t - t1);  // second divided difference (< 0)
      if (c < 0) {
        const double tv = 0.5 * (t1 + t2) - d1 / (2 * c);  // vertex
        const double fv = f2 + (tv - t2) * (d1 + c * (tv - t1));
        if (fv > f2 && fv < 1.5 * f2) {
          peak[i] = std::max(peak[i], fv);
          peak_period[i] = std::max(peak_period[i], fv);
        }
      }
    }
    fl_t[i][0] = t2; fl_f[i][0] = f2;
    fl_t[i][1] = t;  fl_f[i][1] = f;
  };

  // Stroboscopic steady-state detection at whole periods of local time.
  double t_period = two_pi;
  Vec x_period = x, x_window = x;
  int steady = 0;  // consecutive periods that repeated to steady_tolerance, since x_window
  const double slack = o.abs_tolerance + 1e-15;
  double B4[max_feet];
  for (int i = 0; i < k.feet; ++i) B4[i] = 2.0 * k.amplitude[i] + 1e-12;

  for (long steps = 0;; ++steps) {
    if (steps >= o.max_steps) throw NumericalError("compliant engine: step limit exceeded in one advance()");
    std::pair<double, double> span;
    try {
      span = stepper.do_step(rhs);
    } catch (const odeint::step_adjustment_error&) {
      throw NumericalError("compliant engine: step size control failed");
    }
    const double t0 = span.first, t1 = span.second;
    const int ns = o.samples_per_step;
    double t_event = 0;
    int foot_event = -1;
    bool at_horizon = false;
    for (int j = 1; j <= ns && foot_event < 0 && !at_horizon; ++j) {
      double t = j == ns ? t1 : t0 + (t1 - t0) * j / ns;
      if (t >= t_h) { t = t_h; at_horizon = true; }
      if (t == t1) xs = stepper.current_state();
      else stepper.calc_state(t, xs);
      const Vec xj = xs;
      for (int i = 0; i < k.feet; ++i) {
        if (t <= guard[i]) continue;
        if (guard[i] > 0) {  // first sample past the guard: search from the guard on
          last[i] = dense_point(guard[i], i);
          if (last[i].v <= 0) {
            if (foot_event < 0 || guard[i] < t_event) { t_event = guard[i]; foot_event = i; }
            continue;
          }
          guard[i] = 0;
        }
        const Point pj = eval_point(xj, t, i);
        const std::optional<double> r = first_root([&](double tt) { return dense_point(tt, i); },
                                                   [&](double tt) { return dense_value(tt, i); }, last[i], pj,
                                                   B4[i], slack, k.finest_step);
        if (r && (foot_event < 0 || *r < t_event)) {
          t_event = *r;
          foot_event = i;
        }
      }
      if (foot_event >= 0) {
        at_horizon = false;
        break;
      }
      const double sn = std::sin(t), cs = std::cos(t);
      for (int i = 0; i < k.feet; ++i) {
        if (t > guard[i]) last[i] = eval_point(xj, t, i);
        note_force(i, t, force_of(k, seg, xj, i, sn, cs));
      }
    }
    if (foot_event >= 0) {
      stepper.calc_state(t_event, xs);
      const Vec xe = xs;
      return emit(on[foot_event] ? EventKind::liftoff : EventKind::impact, foot_event, t_event, xe);
    }
    if (at_horizon) {
      stepper.calc_state(t_h, xs);
      const Vec xe = xs;
      return emit(EventKind::horizon, -1, t_h, xe);
    }
    // Whole periods passed in this step: steady-state test, skip, re-anchor.
    if (t1 >= t_period) {
      stepper.calc_state(t_period, xs);
      Vec xp = xs;
      double diff = 0;
      for (int c = 0; c < 4; ++c) diff += std::fabs(xp[c] - x_period[c]);
      if (diff <= o.steady_tolerance) {
        if (steady == 0) {
          x_window = x_period;
          for (int i = 0; i < k.feet; ++i) peak_window[i] = 0;
        }
        for (int i = 0; i < k.feet; ++i) peak_window[i] = std::max(peak_window[i], peak_period[i]);
        ++steady;
      } else {
        steady = 0;
      }
      for (int i = 0; i < k.feet; ++i) peak_period[i] = 0;
      double restart_at = -1;
      if (o.steady_skip && steady >= o.steady_periods) {
        // Every period repeated, and the state did not drift over the whole window
        // either (a slow contraction would): a periodic steady state, to the tolerance.
        double drift = 0;
        for (int c = 0; c < 4; ++c) drift += std::fabs(xp[c] - x_window[c]);
        const double whole = std::floor((t_h - t_period) / two_pi) - 1;
        if (drift > o.steady_tolerance) {
          steady = 0;
        } else if (whole >= 1) {
          for (int i = 0; i < k.feet; ++i) {
            xp[iJ(i)] += whole * (xp[iJ(i)] - x_window[iJ(i)]) / steady;
            // The skipped periods repeat the steady window: the peak reported from here on
            // is theirs, not that of the decay which led to them.
            peak[i] = peak_window[i];
          }
          anchor = anchor.shifted(t_period + whole * two_pi);
          restart_at = t_period;
          steady = 0;
        }
      }
      if (restart_at < 0 && t_period >= two_pi * o.reanchor_periods - 1e-9) {
        anchor = anchor.shifted(t_period);
        restart_at = t_period;
      }
      if (restart_at >= 0) {
        // New local origin at this period boundary (same phase modulo 2 pi when skipping).
        t_h = horizon.phase_since(anchor);
        seg = make_segment(k, anchor.phase, on, w);
        stepper.initialize(xp, 0.0, std::min(max_dt, t1 - t0));
        for (int i = 0; i < k.feet; ++i) {
          divided[i] = false;
          guard[i] = 0;
          last[i] = foot_point(xp, 0.0, i);
          fl_t[i][0] = fl_t[i][1] = 0.0;
          fl_f[i][0] = fl_f[i][1] = force_of(k, seg, xp, i, 0.0, 1.0);
        }
        t_period = two_pi;
        x_period = xp;
        if (!(t_h > 0)) return emit(EventKind::horizon, -1, 0.0, xp);
        continue;
      }
      x_period = xp;
      t_period += two_pi;
    }
  }
}

}  // namespace gallop
