// The compliant engine's contact phase (advance.hpp, integrate_contact): Boost.Odeint's
// controlled Dormand-Prince 5(4) with dense output while a foot indents the floor; every
// step's dense output sampled for the events (first_root with the certified test of
// contact_test.hpp), the peaks and the reported integrals; the tangents carried a step
// at a time and the surge along the samples; whole periods tested for a steady state,
// skipped or re-anchored (docs/compliant_engine.md).
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include <boost/numeric/odeint.hpp>

#include "advance.hpp"
#include "angles.hpp"
#include "contact_test.hpp"
#include "hermite.hpp"
#include "mindlin.hpp"

namespace gallop::compliant {
namespace {

namespace odeint = boost::numeric::odeint;
// A margin within this of zero where it starts (dimensionless) is the event just taken.
constexpr double fresh_tolerance = 1e-10;
using Stepper = decltype(odeint::make_dense_output(1.0, 1.0, 1.0, odeint::runge_kutta_dopri5<Vec>()));

double contact_max_dt(const Advance& a) {
  const K& k = a.k;
  double max_dt = k.max_dt;
  for (int i = 0; i < k.feet; ++i)
    if (a.on[i])
      max_dt = std::min(max_dt, k.tc_factor * std::pow(k.m_eff_ratio[i], 0.4) * std::pow(a.w[i], -0.2) / a.o.contact_steps);
  return max_dt;
}

class ContactPhase {
 public:
  explicit ContactPhase(Advance& a);
  Event run();

 private:
  // The first event a step's samples found (foot -1: none), or the horizon reached.
  struct StepSearch {
    double t_event = 0;
    int foot_event = -1;
    bool at_horizon = false;
    int foot_switch = -1;  // Mindlin: the foot whose spring holds or slips at t_switch (the step ends there)
    double t_switch = 0;
  };

  Advance& a;
  const K& k;
  const CompliantOptions& o;
  const Rhs rhs;
  const double max_dt;
  Stepper stepper;
  SurgeTracker surge_at_period, surge_prev_period, surge_window;

  // A foot that had its event at t = 0 starts at value 0: it is searched on its divided
  // value v(t) / t (model.md s.6), which starts at v'(0) > 0, so that same root is never
  // found again; one that starts tangentially (v'(0) ~ 0) is not searched before t_guard.
  const double t_guard;
  bool divided[max_feet] = {};
  double guard[max_feet] = {};
  // The current step's quintics for the certified test (see ContactTest).
  StepPoly poly;
  double start_offset[max_feet] = {};  // a divided foot's value below 0 at t = 0, negated
  Vec xs, xa, xb;

  // Samples: the last one per foot, and the last two force samples for the peak.
  ContactNode last[max_feet] = {};  // the certified Point is filled in at each step's start
  double fl_t[max_feet][2], fl_f[max_feet][2];
  // Peaks of the current drive period and of the steady window (see the skip).
  double peak_period[max_feet] = {}, peak_window[max_feet] = {};

  // Stroboscopic steady-state detection at whole periods of local time.
  double t_period = two_pi;
  Vec x_period, x_window;
  int steady = 0;  // consecutive periods that repeated to steady_tolerance, since x_window

  // The tangent vectors follow the steps: at tan_t, where the force gradient is tan_g;
  // X_period is X at t_period (where the local time may restart).
  double tan_t = 0;
  ForceGradient tan_g;
  Tangent X_period;
  Vec xm;

  double sn0 = 0, cs0 = 1;  // sin, cos of the step's start
  AngleFrom step_angles;    // the current step's: sin, cos of its times from its start's

  // Mindlin: each foot's margin (mindlin.hpp) at the last sample, and its rate; the
  // modes at the last period boundary (a steady skip needs them to repeat).
  double tm_t = 0;
  double tm_v[max_feet] = {}, tm_r[max_feet] = {};
  std::int8_t slide_prev_period[max_feet] = {};
  Vec xt_, dxt_, dx_sample;
  Vec dx_end;                // the RHS at the step's end (Dormand-Prince's last stage, recorded)
  const Vec* last_dx = nullptr;
  bool restarted = false;  // period_end restarted the integration at the period boundary

  auto dense() const {
    return [this](double t, Vec& out) { stepper.calc_state(t, out); };
  }
  // Per-foot value whose first zero is the next event: the gap of a free foot, the
  // indentation of an indenting one; with its derivative (sn, cs: sin t, cos t).
  Point foot_point(const Vec& xv, double t, double sn, double cs, int i) const {
    const double g = gap_of(k, a.seg, xv, i, sn, cs), r = rate_of(k, a.seg, xv, i, sn, cs);
    return a.on[i] ? Point{t, -g, -r} : Point{t, g, r};
  }
  Point eval_point(const Vec& xv, double t, double sn, double cs, int i) const {
    const Point p = foot_point(xv, t, sn, cs, i);
    if (!divided[i]) return p;
    const double q = p.v / t;
    return Point{t, q, (p.d - q) / t};
  }
  // The search node at t: the sampled Point from the dense output, the certified one.
  ContactNode dense_node(double t, int i) {
    stepper.calc_state(t, xs);
    double sn, cs;
    step_angles.at(t, sn, cs);
    return ContactNode{eval_point(xs, t, sn, cs, i), cert_point(poly, a.seg, i, t, sn, cs)};
  }
  double dense_value(double t, int i) {
    stepper.calc_state(t, xs);
    double sn, cs;
    step_angles.at(t, sn, cs);
    return eval_point(xs, t, sn, cs, i).v;
  }

  void start();
  // Mindlin: foot i's margin at t on the dense output, and its rate (central difference).
  double margin_at(double t, int i);
  double margin_rate_at(double t, int i);
  double margin_of(const Vec& xv, double t, int i);
  void margins_at_start(const Vec& x0);
  void margins_of(const Vec& xv, const Vec& dx, double sn, double cs, double* v, double* r);
  std::optional<double> margin_zero(int i, double ta, double tb, double vb, double rb);
  void switch_tangential(int foot, double t);
  void note_force(int i, double t, double f);
  void carry_to(double t, const Vec& xt, double sn, double cs);
  void carry_step(double t0, double t1);
  std::pair<double, double> take_step();
  StepSearch search_step(double t0, double t1);
  bool search_switch(double t, const Vec& dx, double sn, double cs, StepSearch& found);
  void search_foot(int i, double t, const Vec& xj, double sn, double cs, ContactNode& nj, StepSearch& found);
  void cross_period(double t, const Vec& xj, double sn, double cs);
  std::optional<Event> period_end(double t0, double t1);
  bool skip_steady(Vec& xp);
  std::optional<Event> restart(const Vec& xp, double t0, double t1, bool skipped);
};

ContactPhase::ContactPhase(Advance& a_)
    : a(a_),
      k(a_.k),
      o(a_.o),
      rhs{a_.k, a_.seg},
      max_dt(contact_max_dt(a_)),
      stepper(odeint::make_dense_output(a_.o.abs_tolerance, a_.o.rel_tolerance, max_dt,
                                        odeint::runge_kutta_dopri5<Vec>())),
      surge_at_period(a_.surge),
      surge_prev_period(a_.surge),
      surge_window(a_.surge),
      t_guard(a_.o.tangential_start_guard),
      x_period(a_.x),
      x_window(a_.x),
      tan_g(a_.tan.carry ? force_gradient(a_.k, a_.seg, a_.x, 0.0, 1.0) : ForceGradient{}),
      X_period(a_.tan.X) {
  stepper.initialize(a.x, 0.0, 0.25 * max_dt);
  std::copy(a.seg.slide, a.seg.slide + max_feet, slide_prev_period);
  start();
}

// The first samples: each foot's value at 0 (divided, or guarded, if its event was
// there), its force, the peak.
void ContactPhase::start() {
  const Vec& x = a.x;
  Vec dx;
  rhs(x, dx, 0.0);
  for (int i = 0; i < k.feet; ++i) {
    last[i].s = foot_point(x, 0.0, 0.0, 1.0, i);
    if (std::fabs(last[i].s.v) <= 1e3 * k.gap_tol) {
      if (last[i].s.d > t_guard) {
        // v''(0): the gap's acceleration, y'' + r p'' + u'' (u'' = -u), signed like v.
        const double g2 = dx[iV] + k.lever[i] * dx[iQ] - a.seg.C[i];
        divided[i] = true;
        // Certified over the first step as v - min(v(0), 0): a start below 0 within the
        // touching tolerance is this same event at 0.
        start_offset[i] = std::max(-last[i].s.v, 0.0);
        last[i].s = Point{0.0, last[i].s.d, 0.5 * (a.on[i] ? -g2 : g2)};
      } else {
        guard[i] = t_guard;
      }
    }
    const double f = force_of(k, a.seg, x, i, 0.0, 1.0);
    fl_t[i][0] = fl_t[i][1] = 0.0;
    fl_f[i][0] = fl_f[i][1] = f;
    a.peak[i] = f;
  }
  if (k.mindlin) {
    margins_at_start(x);
    // a margin that starts at zero (a spring holding from an unloaded onset) must rise first
    for (int i = 0; i < k.feet; ++i) a.fresh[i] = a.on[i] && std::fabs(tm_v[i]) <= fresh_tolerance;
  }
}

double ContactPhase::margin_of(const Vec& xv, double t, int i) {
  double sn, cs;
  step_angles.at(t, sn, cs);
  rhs.eval(xv, dxt_, sn, cs);
  return tangential_margin(k, a.seg, xv, dxt_, i, sn, cs);
}
// The margins and their rates at a sample (state xv, its RHS dx, sin and cos of its time).
void ContactPhase::margins_of(const Vec& xv, const Vec& dx, double sn, double cs, double* v, double* r) {
  for (int i = 0; i < k.feet; ++i) {
    v[i] = tangential_margin(k, a.seg, xv, dx, i, sn, cs);
    r[i] = tangential_margin_rate(k, a.seg, xv, dx, i, sn, cs);
  }
}
double ContactPhase::margin_at(double t, int i) {
  stepper.calc_state(t, xt_);
  return margin_of(xt_, t, i);
}
double ContactPhase::margin_rate_at(double t, int i) {
  stepper.calc_state(t, xt_);
  double sn, cs;
  step_angles.at(t, sn, cs);
  rhs.eval(xt_, dxt_, sn, cs);
  return tangential_margin_rate(k, a.seg, xt_, dxt_, i, sn, cs);
}
void ContactPhase::margins_at_start(const Vec& x0) {
  tm_t = stepper.current_time();
  const double sn = std::sin(tm_t), cs = std::cos(tm_t);
  rhs.eval(x0, dxt_, sn, cs);
  margins_of(x0, dxt_, sn, cs, tm_v, tm_r);
}

// Foot i's first margin zero in (ta, tb], its margin vb at tb (docs/compliant_engine.md,
// "Mindlin"): a sign change, located by bisection; or a dip that returns between the two
// samples: the rate rising through zero there brackets the minimum, whose value is tested.
std::optional<double> ContactPhase::margin_zero(int i, double ta, double tb, double vb, double rb) {
  // The first crossing of `floor` in (lo, hi], the margin above it at lo and not at hi: Illinois.
  const auto bisect = [&](double lo, double hi, double floor) {
    const auto f = [&](double t) { return margin_at(t, i) - floor; };
    return locate(f, lo, f(lo), hi, f(hi));
  };
  if (!a.on[i] || !(tb > ta)) return std::nullopt;
  if (a.fresh[i]) {  // starts at zero: an event only if it falls clearly below instead of rising
    if (vb > 0) a.fresh[i] = false;
    if (vb >= -fresh_tolerance) return std::nullopt;
    return bisect(ta, tb, -fresh_tolerance);
  }
  if (!(vb > 0)) return bisect(ta, tb, 0.0);
  if (!(rb > 0)) return std::nullopt;
  const double va = tm_v[i], ra = tm_r[i];
  if (!(ra < 0)) return std::nullopt;
  // The cubic through the values and rates: a minimum well above zero (a quarter of the
  // smaller end value) is not searched; the cubic is within h^4 |m^(4)| / 384 of the margin.
  const double h = tb - ta;
  double low = std::min(va, vb);
  for (int j = 1; j < 8; ++j) {
    const double u = j / 8.0, u2 = u * u, u3 = u2 * u;
    low = std::min(low, (2 * u3 - 3 * u2 + 1) * va + (u3 - 2 * u2 + u) * h * ra + (-2 * u3 + 3 * u2) * vb +
                            (u3 - u2) * h * rb);
  }
  if (low > 0.25 * std::min(va, vb)) return std::nullopt;
  const auto falling = [&](double t) { return -margin_rate_at(t, i); };
  const double t_min = locate(falling, ta, -ra, tb, -rb);
  if (margin_at(t_min, i) > 0) return std::nullopt;
  return bisect(ta, t_min, 0.0);
}

// Foot's spring holds or slips at t (mindlin.hpp, switched_mode): the integration
// restarts there with the new mode.
void ContactPhase::switch_tangential(int foot, double t) {
  stepper.calc_state(t, xs);
  Vec x = xs;
  rhs(x, dxt_, t);
  const double sn = std::sin(t), cs = std::cos(t);
  const TangentialMode m = switched_mode(k, a.seg, x, foot, dxt_[iJ(foot)], sn, cs);
  x[iD(foot)] = spring_state(a.seg, m.delta, foot, sn, cs);
  if (m.slide == 0 && a.seg.slide[foot] != 0)
    a.tan.hold_at_cone(k, a.seg, foot, a.seg.slide[foot], x, sn, cs, gap_acceleration(k, a.seg, dxt_, foot, sn, cs));
  a.slide[foot] = a.seg.slide[foot] = m.slide;
  a.fresh[foot] = m.fresh;
  const double dt = std::min(max_dt, stepper.current_time_step());
  stepper.initialize(x, t, dt);
  sn0 = sn, cs0 = cs;
  margins_at_start(x);
}

void ContactPhase::note_force(int i, double t, double f) {
  double* peak = a.peak;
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
}

// From tan_t to t (in the current step, state xt there) by RK4 along the dense output,
// in pieces no longer than the step over samples_per_step.
void ContactPhase::carry_to(double t, const Vec& xt, double sn, double cs) {
  if (!a.tan.carry || !(t > tan_t)) return;
  // t - tan_t is within the step: at most samples_per_step pieces
  const double h_max = (stepper.current_time() - stepper.previous_time()) / o.samples_per_step;
  const int pieces = h_max > 0 ? std::clamp(static_cast<int>(std::ceil((t - tan_t) / h_max * (1 - 1e-12))), 1,
                                            o.samples_per_step)
                               : 1;
  const double t_start = tan_t, h = (t - t_start) / pieces;
  for (int j = 1; j <= pieces; ++j) {
    const double tb = j == pieces ? t : t_start + j * h, tm = 0.5 * (tan_t + tb);
    stepper.calc_state(tm, xm);
    double sm, cm;
    step_angles.at(tm, sm, cm);
    const ForceGradient gm = force_gradient(k, a.seg, xm, sm, cm);
    ForceGradient gb;
    if (j == pieces) {
      gb = force_gradient(k, a.seg, xt, sn, cs);
    } else {
      stepper.calc_state(tb, xm);
      step_angles.at(tb, sm, cm);
      gb = force_gradient(k, a.seg, xm, sm, cm);
    }
    tangent_rk4(k, a.seg, a.tan.X, a.tan.columns, tb - tan_t, tan_g, gm, gb);
    tan_t = tb;
    tan_g = gb;
  }
}

// The whole step [t0, t1] by tangent_rk6 on the fit's nodes 1/3, 2/3 (xa, xb) and the
// dense output's midpoint, when the tangents are at its start, the fit's nodes are those
// (samples_per_step 3) and the forces are smooth over the step; otherwise by carry_to.
void ContactPhase::carry_step(double t0, double t1) {
  if (!a.tan.carry || !(t1 > tan_t)) return;
  const Vec& x1 = stepper.current_state();
  double sn, cs;
  step_angles.at(t1, sn, cs);
  const bool whole =
      tan_t == t0 && k.fit_of == 3 && k.fit_at[0] == 1 &&
      smooth_over(k, a.seg, stepper.previous_state(), step_angles.sn0, step_angles.cs0, x1, sn, cs, t1 - t0);
  if (!whole) return carry_to(t1, x1, sn, cs);
  const double ta = t0 + (t1 - t0) * k.fit_at[0] / k.fit_of, tb = t0 + (t1 - t0) * k.fit_at[1] / k.fit_of;
  const double tm = 0.5 * (t0 + t1);
  stepper.calc_state(tm, xm);
  double sa, ca, sb, cb, sm, cm;
  step_angles.at(ta, sa, ca);
  step_angles.at(tb, sb, cb);
  step_angles.at(tm, sm, cm);
  const ForceGradient g1 = force_gradient(k, a.seg, x1, sn, cs);
  tangent_rk6(k, a.seg, a.tan.X, a.tan.columns, t1 - t0, tan_g, force_gradient(k, a.seg, xa, sa, ca),
              force_gradient(k, a.seg, xb, sb, cb), force_gradient(k, a.seg, xm, sm, cm), g1);
  tan_t = t1;
  tan_g = g1;
}

Event ContactPhase::run() {
  for (long steps = 0;; ++steps) {
    if (steps >= o.max_steps) {  // give up: a horizon event that says so (the run ends step_limit)
      const Vec xe = stepper.current_state();
      const double t = stepper.current_time();
      carry_to(t, xe, std::sin(t), std::cos(t));  // (a no-op: the samples carried it to the step's end)
      Event ev = a.emit(EventKind::horizon, -1, t, xe);
      ev.step_limit = true;
      return ev;
    }
    const auto [t0, t1] = take_step();
    const StepSearch found = search_step(t0, t1);
    if (found.foot_event >= 0) {
      const double t_event = found.t_event;
      stepper.calc_state(t_event, xs);
      const Vec xe = xs;
      carry_to(t_event, xe, std::sin(t_event), std::cos(t_event));
      if (a.friction) a.surge.track_to(t_event, xe, dense());
      return a.emit(a.on[found.foot_event] ? EventKind::liftoff : EventKind::impact, found.foot_event, t_event, xe);
    }
    if (found.foot_switch >= 0) {
      restarted = false;
      if (found.t_switch >= t_period)
        if (auto ev = period_end(t0, found.t_switch)) return *ev;
      if (!restarted) switch_tangential(found.foot_switch, found.t_switch);  // else it is found again
      continue;
    }
    if (found.at_horizon) {
      stepper.calc_state(a.t_h, xs);
      const Vec xe = xs;
      if (a.friction) a.surge.track_to(a.t_h, xe, dense());
      return a.emit(EventKind::horizon, -1, a.t_h, xe);
    }
    if (t1 >= t_period)
      if (auto ev = period_end(t0, t1)) return *ev;
  }
}

// One controlled step, and its quintics for the certified test.
std::pair<double, double> ContactPhase::take_step() {
  std::pair<double, double> span;
  try {
    // the last RHS a step evaluates is its last stage, at the accepted step's end (FSAL)
    step_angles = AngleFrom{stepper.current_time(), sn0, cs0};
    span = stepper.do_step([this](const Vec& x, Vec& dx, double t) {
      double sn, cs;
      step_angles.at(t, sn, cs);
      rhs.eval(x, dx, sn, cs);
      last_dx = &dx;
    });
    dx_end = *last_dx;
  } catch (const odeint::step_adjustment_error&) {
    throw NumericalError("compliant engine: step size control failed");
  }
  const double t0 = span.first, t1 = span.second;
  // The fit's nodes (the same expressions as the samples', so that those can be reused).
  const double ta = t0 + (t1 - t0) * k.fit_at[0] / k.fit_of, tb = t0 + (t1 - t0) * k.fit_at[1] / k.fit_of;
  stepper.calc_state(ta, xa);
  stepper.calc_state(tb, xb);
  fit_step(k, poly, t0, t1, stepper.previous_state(), xa, xb, stepper.current_state());
  for (int i = 0; i < k.feet; ++i) {
    poly.offset[i] = (divided[i] && t0 == 0) ? start_offset[i] : 0.0;
    if (last[i].s.t == t0) last[i].c = cert_point(poly, a.seg, i, t0, sn0, cs0);
  }
  return span;
}

// The step's samples: each foot searched from its last sample to this one; where none
// has an event, the peaks, the reported integrals, the tangents and the surge follow.
ContactPhase::StepSearch ContactPhase::search_step(double t0, double t1) {
  const int ns = o.samples_per_step;
  const double ta = t0 + (t1 - t0) * k.fit_at[0] / k.fit_of, tb = t0 + (t1 - t0) * k.fit_at[1] / k.fit_of;
  StepSearch found;
  for (int j = 1; j <= ns && found.foot_event < 0 && !found.at_horizon; ++j) {
    double t = j == ns ? t1 : t0 + (t1 - t0) * j / ns;
    if (t >= a.t_h) { t = a.t_h; found.at_horizon = true; }
    if (t == t1) xs = stepper.current_state();
    else if (t == ta) xs = xa;
    else if (t == tb) xs = xb;
    else stepper.calc_state(t, xs);
    double sn, cs;
    step_angles.at(t, sn, cs);
    // Mindlin: the sample's RHS, shared by the margins and the forces (at the step's end, its last stage's)
    const Vec* dxj = nullptr;
    if (k.mindlin) {
      if (t == t1) dxj = &dx_end;
      else {
        rhs.eval(xs, dx_sample, sn, cs);
        dxj = &dx_sample;
      }
      if (search_switch(t, *dxj, sn, cs, found)) {  // a spring holds or slips first: the step ends there
        t = found.t_switch;
        stepper.calc_state(t, xs);
        step_angles.at(t, sn, cs);
        dxj = nullptr;
      }
    }
    const Vec xj = xs;
    if (t == t1) sn0 = std::sin(t), cs0 = std::cos(t);  // the next step's start (afresh: no drift over steps)
    ContactNode nj[max_feet];
    for (int i = 0; i < k.feet; ++i) search_foot(i, t, xj, sn, cs, nj[i], found);
    if (found.foot_event >= 0) {
      found.at_horizon = false;
      found.foot_switch = -1;
      break;
    }
    for (int i = 0; i < k.feet; ++i) {
      if (t > guard[i]) last[i] = nj[i];
      note_force(i, t, dxj ? (*dxj)[iJ(i)] : force_of(k, a.seg, xj, i, sn, cs));
    }
    cross_period(t, xj, sn, cs);
    a.sample_to(t, xj, sn, cs);
    // the tangents once a step; to a sample only where the step ends early (a switch, the horizon)
    if (found.foot_switch >= 0 || found.at_horizon) carry_to(t, xj, sn, cs);
    else if (t == t1) carry_step(t0, t1);
    if (a.friction) a.surge.track_to(t, xj, dense());
    if (found.foot_switch >= 0) break;
  }
  return found;
}

// Mindlin: the first margin zero of any foot from the last sample to t (state xs there,
// its RHS dx, sn and cs the sine and cosine of t);
// none: the margins at t become the last sample's.
bool ContactPhase::search_switch(double t, const Vec& dx, double sn, double cs, StepSearch& found) {
  double vb[max_feet] = {}, rb[max_feet] = {};
  margins_of(xs, dx, sn, cs, vb, rb);
  for (int i = 0; i < k.feet; ++i) {
    if (const auto r = margin_zero(i, tm_t, t, vb[i], rb[i]))
      if (found.foot_switch < 0 || *r < found.t_switch) found.t_switch = *r, found.foot_switch = i;
  }
  if (found.foot_switch >= 0) {
    found.at_horizon = false;
    return true;
  }
  tm_t = t;
  for (int i = 0; i < k.feet; ++i) tm_v[i] = vb[i], tm_r[i] = rb[i];
  return false;
}

// Foot i's first event between its last sample and the sample at t (state xj), if
// before the earliest found so far; nj: its node at t.
void ContactPhase::search_foot(int i, double t, const Vec& xj, double sn, double cs, ContactNode& nj,
                               StepSearch& found) {
  if (t <= guard[i]) return;
  if (guard[i] > 0) {  // first sample past the guard: search from the guard on
    last[i] = dense_node(guard[i], i);
    if (last[i].s.v <= 0) {
      if (found.foot_event < 0 || guard[i] < found.t_event) { found.t_event = guard[i]; found.foot_event = i; }
      return;
    }
    guard[i] = 0;
  }
  nj = ContactNode{eval_point(xj, t, sn, cs, i), cert_point(poly, a.seg, i, t, sn, cs)};
  const ContactTest test{poly, a.seg, i, k.amplitude[i], k.sampled_B4[i], k.search_slack,
                         k.finest_step, o.graze_tolerance, o.max_bisections};
  const std::optional<double> r = first_root([&](double tt) { return dense_node(tt, i); },
                                             [&](double tt) { return dense_value(tt, i); }, last[i], nj, test);
  if (r && (found.foot_event < 0 || *r < found.t_event)) {
    found.t_event = *r;
    found.foot_event = i;
  }
}

// A period boundary in the sample interval ending at t: the reported integrals and the
// tangent vectors are taken there too (a steady skip or a re-anchoring restarts from it).
void ContactPhase::cross_period(double t, const Vec& xj, double sn, double cs) {
  const bool report_boundary = a.sample_t < t_period && t_period <= t;
  const bool carry_boundary = a.tan.carry && t_period > tan_t && t_period <= t;
  if (!(report_boundary || carry_boundary)) return;
  Vec xq = xj;
  double sq = sn, cq = cs;
  if (t_period < t) {
    stepper.calc_state(t_period, xq);
    step_angles.at(t_period, sq, cq);
  }
  if (report_boundary) {
    a.sample_to(t_period, xq, sq, cq);
    std::copy(a.sunk, a.sunk + max_feet, a.sunk_at_period);
    if (a.friction) {
      a.surge.track_to(t_period, xq, dense());
      a.surge.rebase(xq, t_period);
    }
    surge_at_period = a.surge;
  }
  if (carry_boundary) {
    carry_to(t_period, xq, sq, cq);
    X_period = a.tan.X;
  }
}

// Whole periods passed in the step [t0, t1]: steady-state test, skip, re-anchor. An
// event only if the horizon is reached at a restart.
std::optional<Event> ContactPhase::period_end(double t0, double t1) {
  stepper.calc_state(t_period, xs);
  Vec xp = xs;
  double diff = 0;
  for (int c = 0; c < 4; ++c) diff += std::fabs(xp[c] - x_period[c]);
  if (a.friction) {  // the surge must repeat too before periods are skipped
    diff += std::fabs(surge_at_period.v - surge_prev_period.v);
    if (surge_at_period.slip != surge_prev_period.slip) diff = std::numeric_limits<double>::infinity();
  }
  if (k.mindlin) {  // so must the surge velocity, the springs and their modes
    diff += std::fabs(xp[iU] - x_period[iU]);
    for (int i = 0; i < k.feet; ++i) {
      diff += std::fabs(xp[iD(i)] - x_period[iD(i)]);
      if (a.seg.slide[i] != slide_prev_period[i]) diff = std::numeric_limits<double>::infinity();
    }
  }
  if (diff <= o.steady_tolerance) {
    if (steady == 0) {
      x_window = x_period;
      surge_window = surge_prev_period;
      for (int i = 0; i < k.feet; ++i) peak_window[i] = 0, a.sunk_window[i] = a.sunk_prev_period[i];
      a.top_window = -std::numeric_limits<double>::infinity();
    }
    for (int i = 0; i < k.feet; ++i) peak_window[i] = std::max(peak_window[i], peak_period[i]);
    a.top_window = std::max(a.top_window, a.top_period);
    ++steady;
  } else {
    steady = 0;
  }
  for (int i = 0; i < k.feet; ++i) peak_period[i] = 0;
  a.top_period = xp[iY];
  double restart_at = -1;
  bool skipped = false;
  if (o.steady_skip && steady >= o.steady_periods && skip_steady(xp)) {
    restart_at = t_period;
    skipped = true;
  }
  if (restart_at < 0 && t_period >= two_pi * o.reanchor_periods - 1e-9) {
    a.anchor = a.anchor.shifted(t_period);
    restart_at = t_period;
  }
  if (restart_at >= 0) {
    restarted = true;
    std::copy(a.seg.slide, a.seg.slide + max_feet, slide_prev_period);
    return restart(xp, t0, t1, skipped);
  }
  x_period = xp;
  t_period += two_pi;
  std::copy(a.seg.slide, a.seg.slide + max_feet, slide_prev_period);
  std::copy(a.sunk_at_period, a.sunk_at_period + max_feet, a.sunk_prev_period);
  surge_prev_period = surge_at_period;
  return std::nullopt;
}

// Every period of the window repeated, and the state did not drift over the whole window
// either (a slow contraction would): a periodic steady state, to the tolerance. Skip the
// whole periods left to the horizon but one (xp: the state at t_period, its impulses
// extrapolated), and say whether it did.
bool ContactPhase::skip_steady(Vec& xp) {
  double drift = 0;
  for (int c = 0; c < 4; ++c) drift += std::fabs(xp[c] - x_window[c]);
  if (k.mindlin) {
    drift += std::fabs(xp[iU] - x_window[iU]);
    for (int i = 0; i < k.feet; ++i) drift += std::fabs(xp[iD(i)] - x_window[iD(i)]);
  }
  const double whole = std::floor((a.t_h - t_period) / two_pi) - 1;
  if (drift > o.steady_tolerance) {
    steady = 0;
    return false;
  }
  if (!(whole >= 1)) return false;
  surge_at_period.x += whole * (surge_at_period.x - surge_window.x) / steady;
  for (int i = 0; i < k.feet; ++i)
    surge_at_period.slid[i] += whole * (surge_at_period.slid[i] - surge_window.slid[i]) / steady;
  if (k.mindlin) xp[iX] += whole * (xp[iX] - x_window[iX]) / steady;
  for (int i = 0; i < k.feet; ++i) {
    xp[iJ(i)] += whole * (xp[iJ(i)] - x_window[iJ(i)]) / steady;
    if (k.mindlin) xp[iS(i)] += whole * (xp[iS(i)] - x_window[iS(i)]) / steady;
    a.sunk_at_period[i] += whole * (a.sunk_at_period[i] - a.sunk_window[i]) / steady;
    // The skipped periods repeat the steady window: the peak reported from here on
    // is theirs, not that of the decay which led to them (so is the highest point).
    a.peak[i] = peak_window[i];
  }
  a.top = a.top_window;
  a.anchor = a.anchor.shifted(t_period + whole * two_pi);
  steady = 0;
  return true;
}

// New local origin at this period boundary (same phase modulo 2 pi when skipping): the
// integration, the surge, the samples and the reported integrals restart from xp.
std::optional<Event> ContactPhase::restart(const Vec& xp, double t0, double t1, bool skipped) {
  a.t_h = a.horizon.phase_since(a.anchor);
  a.seg = make_segment(k, a.anchor.phase, a.on, a.w, a.slide);
  // The surge restarts from the boundary too (the samples past it are integrated again).
  SurgeTracker& surge = a.surge;
  surge = surge_at_period;
  surge.t_ref = surge.t_last = 0;
  for (int i = 0; i < k.feet; ++i) surge.J_ref[i] = xp[iJ(i)], surge.IJ[i] = 0;
  surge_prev_period = surge_at_period = surge;
  stepper.initialize(xp, 0.0, std::min(max_dt, t1 - t0));
  for (int i = 0; i < k.feet; ++i) {
    divided[i] = false;
    guard[i] = 0;
    last[i].s = foot_point(xp, 0.0, 0.0, 1.0, i);
    fl_t[i][0] = fl_t[i][1] = 0.0;
    fl_f[i][0] = fl_f[i][1] = force_of(k, a.seg, xp, i, 0.0, 1.0);
  }
  t_period = two_pi;
  x_period = xp;
  sn0 = 0, cs0 = 1;
  if (k.mindlin) margins_at_start(xp);
  // The integration restarts at the boundary: so do the reported integrals.
  for (int i = 0; i < k.feet; ++i) {
    a.sunk[i] = a.sunk_prev_period[i] = a.sunk_at_period[i];
    a.sample_d[i] = a.indentation(xp, i, 0.0, 1.0);
  }
  a.sample_t = 0;
  if (a.tan.carry && skipped) {
    a.tan.carry = false;  // the periods skipped were not integrated
    a.tangent->valid = false;
  } else if (a.tan.carry) {
    a.tan.X = X_period;
    tan_t = 0;
    tan_g = force_gradient(k, a.seg, xp, 0.0, 1.0);
  }
  if (!(a.t_h > 0)) return a.emit(EventKind::horizon, -1, 0.0, xp);
  return std::nullopt;
}

}  // namespace

Event integrate_contact(Advance& a) { return ContactPhase(a).run(); }

}  // namespace gallop::compliant
