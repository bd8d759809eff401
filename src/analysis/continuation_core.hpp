#pragma once
// Internal to the continuation (continuation.cpp, special_point_curve.cpp): the orbit
// equations G(z, lambda) = 0 in scaled unknowns, the Newton corrector on them plus one
// linear constraint, the tangent of the solution curve and the predictor-corrector step
// along it. continuation.hpp states the method.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "gallop/analysis/continuation.hpp"
#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/design/errors.hpp"

namespace gallop::continuation_detail {

inline constexpr double two_pi = 2 * std::numbers::pi;
// The largest rounding floor (rad; scaled velocity) a converged orbit may claim.
inline constexpr double rounding_cap = 1e-6;

// The change of f over one step h from f(+h), f(-h), f(0): central, (f(+h) - f(-h)) / 2,
// or one-sided where a side is missing or the two sides disagree (a side across a
// grazing, where the map jumps): then the side that changes least.
inline std::optional<Eigen::VectorXd> difference(const std::optional<Eigen::VectorXd>& fp,
                                                 const std::optional<Eigen::VectorXd>& fm, const Eigen::VectorXd& f0) {
  if (fp && fm) {
    const Eigen::VectorXd up = *fp - f0, down = f0 - *fm;
    const double scale = std::max(up.cwiseAbs().maxCoeff(), down.cwiseAbs().maxCoeff());
    if ((up - down).cwiseAbs().maxCoeff() <= 0.5 * scale + 1e-300) return Eigen::VectorXd(0.5 * (up + down));
    return up.cwiseAbs().maxCoeff() <= down.cwiseAbs().maxCoeff() ? up : down;
  }
  if (fp) return Eigen::VectorXd(*fp - f0);
  if (fm) return Eigen::VectorXd(f0 - *fm);
  return std::nullopt;
}

// One evaluation of a system at the scaled unknowns x.
struct Sample {
  bool ok = false;
  Eigen::VectorXd x;   // scaled unknowns
  Eigen::VectorXd h;   // scaled residual (n - 1 equations)
  Eigen::MatrixXd dh;  // its Jacobian, (n - 1) x n (when asked for)
  ReturnMap map;       // the orbit's return map at x (DF, itinerary, sticking)
  double norm = std::numeric_limits<double>::infinity();  // max |h_i| / tolerance_i (<= 1: converged)
};

// G(z, lambda) = F^P(z; lambda) - z - (2 pi K, 0, ...), scaled: unknowns x = (z_i / s_i,
// lambda / s_lambda), s_0 = 1 (phase in rad), s_i = v_s / w_i (velocity-like components in
// units of v_s = g / omega, with the tangent weights w), equations G_i / s_i.
template <class Engine>
class OrbitSystem {
 public:
  OrbitSystem(const EngineFamily<Engine>& family, const TangentModel& model0, int foot, int impacts,
              std::int64_t cycles, double lambda_scale, double lo, double hi,
              const ContinuationOptions& o)
      : family_(&family), foot_(foot), impacts_(impacts), cycles_(cycles), d_(model0.dim()), ls_(lambda_scale),
        lo_(lo), hi_(hi), o_(&o) {
    // Velocities in units of g / omega, the table limit's (Gamma, phase and velocity then
    // enter the impact map with entries of order one near its windows, whatever K).
    const double vs = model0.gravity() / model0.omega();
    scale_ = Eigen::VectorXd::Ones(d_);
    for (int i = 1; i < d_; ++i) scale_(i) = vs / model0.weights()(i);
    system_ = model0.system();
    set_tolerances();
  }

  // The same orbit equations for `impacts` impacts over the same K periods (a chattering
  // orbit whose resolved chatter count changed).
  OrbitSystem with_impacts(int impacts) const {
    OrbitSystem s = *this;
    s.impacts_ = impacts;
    s.set_tolerances();
    return s;
  }

  // The same orbit equations for 2P impacts over 2K periods (branch switching at a flip).
  OrbitSystem doubled() const {
    OrbitSystem s = *this;
    s.impacts_ *= 2;
    s.cycles_ *= 2;
    s.set_tolerances();
    return s;
  }

  int dim() const { return d_; }
  int n() const { return d_ + 1; }
  int foot() const { return foot_; }
  int impacts() const { return impacts_; }
  std::int64_t cycles() const { return cycles_; }
  // max |g_i| / tolerance_i of the residual g of map r: at most 1 when converged (see
  // set_tolerances).
  double weighted_norm(const Eigen::VectorXd& g, const ReturnMap& r) const {
    double n = std::fabs(g(0)) / tol_phase_;
    // The impact time's rounding moves the post-impact velocity by the struck foot's
    // acceleration (times 1 + e) plus gravity, per unit of time.
    const double a = std::fabs(system_.foot_acceleration(foot_, std::sin(r.end.phase), std::cos(r.end.phase)));
    const double per_phase = ((1 + system_.restitution) * a + system_.gravity) / system_.omega / scale_(1);
    // And a post-impact velocity is a sum of speeds of the size of the flight's |Y'|
    // (measured: about 100 eps |Y'| after 1e4 periods): 256 eps |Y'| allowed.
    const double rounding = 256 * std::numeric_limits<double>::epsilon() * std::fabs(r.z.velocity) / scale_(1);
    const double tv = std::max({o_->tolerance, tol_phase_ * per_phase, rounding});
    for (int i = 1; i < d_; ++i) n = std::max(n, std::fabs(g(i)) / tv);
    // Where DF amplifies the rounding of the inputs and of intermediate impact times more
    // than these allow (an orbit of several impacts: the alternating two-foot gaits), that
    // floor (periodic_orbit.hpp), at most rounding_cap: near a grazing DF grows without
    // bound, and the linear estimate with it.
    if (impacts_ > 1 && r.jacobian.rows() == d_) {
      const TangentVector f = rounding_floor(r.jacobian, r.z, cycles_, r.events);
      double m = std::fabs(g(0)) / std::clamp(f(0), tol_phase_, std::max(tol_phase_, rounding_cap));
      for (int i = 1; i < d_; ++i)
        m = std::max(m, std::fabs(g(i)) / std::clamp(f(i) / scale_(i), tv, std::max(tv, rounding_cap)));
      n = std::min(n, m);
    }
    return n;
  }
  double lambda_scale() const { return ls_; }
  const Eigen::VectorXd& scale() const { return scale_; }
  double lambda_of(const Eigen::VectorXd& x) const { return x(d_) * ls_; }
  SectionState z_of(const Eigen::VectorXd& x) const {
    SectionState z;
    z.phase = x(0);
    z.velocity = x(1) * scale_(1);
    if (d_ == 4) {
      z.pitch = x(2) * scale_(2);
      z.pitch_rate = x(3) * scale_(3);
    }
    return z;
  }
  Eigen::VectorXd x_of(const SectionState& z, double lambda) const {
    Eigen::VectorXd x(n());
    x(0) = z.phase;
    x(1) = z.velocity / scale_(1);
    if (d_ == 4) {
      x(2) = z.pitch / scale_(2);
      x(3) = z.pitch_rate / scale_(3);
    }
    x(d_) = lambda / ls_;
    return x;
  }
  // S^-1 DF S: DF in the scaled unknowns (same multipliers).
  Eigen::MatrixXd scaled_df(const Sample& s) const {
    return scale_.cwiseInverse().asDiagonal() * Eigen::MatrixXd(s.map.jacobian) * scale_.asDiagonal();
  }

  // The scaled residual of the map r started from z (unscaled).
  Eigen::VectorXd residual(const SectionState& z, const ReturnMap& r) const {
    Eigen::VectorXd g(d_);
    g(0) = two_pi * static_cast<double>(r.end.cycle - r.start.cycle - cycles_) + (r.end.phase - r.start.phase);
    g(1) = (r.z.velocity - z.velocity) / scale_(1);
    if (d_ == 4) {
      g(2) = (r.z.pitch - z.pitch) / scale_(2);
      g(3) = (r.z.pitch_rate - z.pitch_rate) / scale_(3);
    }
    return g;
  }

  // The map at (z, lambda), with its Jacobian when `jacobian`.
  ReturnMap map_at(const SectionState& z, double lambda, bool jacobian) const {
    const Engine engine = (*family_)(lambda);
    const TangentModel model = engine.linearisation();
    return return_map(engine, model, foot_, z, impacts_, jacobian, o_->max_events);
  }

  // The orbit's impacts from z at lambda: the engine run on from the section state,
  // each Newton impact recorded until P of them.
  std::vector<OrbitImpact> impacts_at(const SectionState& z, double lambda) const {
    std::vector<OrbitImpact> out;
    const Engine engine = (*family_)(lambda);
    const TangentModel model = engine.linearisation();
    State st = section_to_state(model, foot_, z);
    out.push_back({z, foot_});
    out.back().z.phase = st.time.phase;
    const SimTime horizon{st.time.cycle + 4 * cycles_ + 4, st.time.phase};
    for (std::int64_t n = 0; n < o_->max_events && static_cast<int>(out.size()) < impacts_; ++n) {
      const Event ev = engine.advance(st, horizon);
      if (ev.kind == EventKind::horizon) break;
      if (ev.kind != EventKind::impact) continue;
      SectionState zi{ev.time.phase, ev.state.body.velocity, ev.state.body.pitch, ev.state.body.pitch_rate};
      if (d_ == 2) zi.pitch = zi.pitch_rate = 0;
      out.push_back({zi, ev.foot});
    }
    return out;
  }

  Sample sample(const Eigen::VectorXd& x, bool derivatives) const {
    Sample s;
    s.x = x;
    const double lambda = lambda_of(x);
    const SectionState z = z_of(x);
    // A Newton iterate far outside the interval is a failed trial, not a design to build
    // (the family may refuse it: a negative Gamma, e >= 1).
    if (!(lambda >= lo_ - 0.5 * ls_ && lambda <= hi_ + 0.5 * ls_)) {
      s.map.failure = "the parameter left the interval";
      return s;
    }
    try {
      s.map = map_at(z, lambda, true);
    } catch (const InputError& e) {
      s.map.failure = e.what();
      return s;
    }
    if (!s.map.ok) return s;
    s.h = residual(z, s.map);
    s.norm = weighted_norm(s.h, s.map);
    if (!derivatives) {
      s.ok = true;
      return s;
    }
    s.dh.resize(d_, n());
    s.dh.leftCols(d_) = scaled_df(s) - Eigen::MatrixXd::Identity(d_, d_);
    const auto dl = lambda_derivative(z, lambda, s.h);
    if (!dl) return s;
    s.dh.col(d_) = *dl;
    s.ok = true;
    return s;
  }

  // dG_s / d(lambda / s_lambda) by a central difference (continuation.hpp), one-sided
  // at the interval's ends; g0 is the residual at lambda.
  std::optional<Eigen::VectorXd> lambda_derivative(const SectionState& z, double lambda,
                                                   const Eigen::VectorXd& g0) const {
    double h = o_->difference_step * ls_;
    for (int shrink = 0; shrink < 9; ++shrink, h *= 0.1) {
      const bool up = lambda + h <= hi_, down = lambda - h >= lo_;
      std::optional<Eigen::VectorXd> gp, gm;
      try {
        if (up) {
          const ReturnMap r = map_at(z, lambda + h, false);
          if (r.ok) gp = residual(z, r);
        }
        if (down) {
          const ReturnMap r = map_at(z, lambda - h, false);
          if (r.ok) gm = residual(z, r);
        }
      } catch (const InputError&) {
        return std::nullopt;
      }
      const auto diff = difference(gp, gm, g0);
      if (!diff) continue;
      if (diff->cwiseAbs().maxCoeff() > 1e-2 && shrink < 8) continue;
      return Eigen::VectorXd(*diff / h * ls_);
    }
    return std::nullopt;
  }

 private:
  const EngineFamily<Engine>* family_;
  int foot_, impacts_;
  std::int64_t cycles_;
  int d_;
  double ls_, lo_, hi_;
  const ContinuationOptions* o_;
  Eigen::VectorXd scale_;
  double tol_phase_ = 0;
  ContactSystem system_;

  // The options' tolerance, raised to the rounding floor of the map: the end time of a
  // flight of K periods is a double of seconds, good to about eps 2 pi K rad of phase
  // (8 eps 2 pi (K + P) allowed), and the velocities follow it (weighted_norm).
  void set_tolerances() {
    tol_phase_ = std::max(o_->tolerance, 8 * std::numeric_limits<double>::epsilon() * two_pi *
                                             (static_cast<double>(cycles_) + impacts_));
  }
};

struct Attempt {
  bool ok = false;
  std::string failure;
  int iterations = 0;
  Sample s;  // the last sample (the solution when ok)
  // The first sample's map (at the predictor): did the impact sequence differ there?
  bool first_map_ok = false;
  std::uint64_t first_itinerary = 0;
  bool first_sticks = false;
  double first_phase_residual = 0;  // rad
  bool first_changed(const Sample& ref) const {
    return !first_map_ok || first_itinerary != ref.map.itinerary || first_sticks != ref.map.sticks;
  }
};

// Newton on [h(x); c . x - target] = 0 from x0 (c a scaled unknown vector: the
// tangent for the arclength constraint, e_lambda for a fixed parameter).
template <class System>
class Corrector {
 public:
  // The system's samples carry the tolerance-weighted norm of their residual (<= 1: converged).
  Corrector(const System& sys, int iterations) : sys_(sys), it_(iterations) {}
  const System& system() const { return sys_; }

  Attempt solve(const Eigen::VectorXd& x0, const Eigen::VectorXd& c, double target) const {
    Attempt a;
    Eigen::VectorXd x = x0;
    double last = std::numeric_limits<double>::infinity();
    std::optional<Sample> best;
    constexpr double stall = 10;
    const double ctol = 1e-12 * std::max(1.0, std::fabs(target));
    Eigen::VectorXd dx;
    for (int it = 0; it <= it_; ++it) {
      a.s = sys_.sample(x, true);
      // A Newton step onto a map that fails (a foot struck first, or one through the
      // floor: the iterate left the orbit's sequence of events): halved back towards the
      // last iterate, whose map ran.
      bool backtracked = false;
      for (int h = 0; it > 0 && !a.s.map.ok && h < backtracks; ++h) {
        dx *= 0.5;
        x -= dx;
        a.s = sys_.sample(x, true);
        backtracked = true;
      }
      if (it == 0) {
        a.first_map_ok = a.s.map.ok;
        a.first_itinerary = a.s.map.itinerary;
        a.first_sticks = a.s.map.sticks;
        if (a.s.map.ok && a.s.h.size() > 0) a.first_phase_residual = a.s.h(0);
      }
      if (!a.s.ok) {
        a.failure = a.s.map.ok ? "no parameter derivative" : a.s.map.failure;
        return a;
      }
      const double constraint = c.dot(x) - target;
      a.iterations = it;
      if (a.s.norm <= 1 && std::fabs(constraint) <= ctol) {
        polish(a, c, target);
        a.ok = true;
        return a;
      }
      // At the rounding floor (near a fold the map's rounding moves the orbit most):
      // Newton no longer gains, within a factor `stall` of the tolerance: take the best.
      // (Not where the step was cut short to keep the map running: that is the edge of the
      // orbit's domain, not a rounding floor.)
      if (!backtracked && best && a.s.norm > 0.5 * best->norm && best->norm <= stall) {
        a.s = std::move(*best);
        a.ok = true;
        return a;
      }
      if (!best || a.s.norm < best->norm) best = a.s;
      if (it == it_ || !(a.s.norm < 1e6 * last)) break;
      last = std::min(last, a.s.norm);
      dx = step(a.s, c, constraint);
      if (!dx.allFinite()) {
        a.failure = "singular corrector system";
        return a;
      }
      x += dx;
    }
    a.failure = "no convergence (weighted residual " + std::to_string(a.s.norm) + ")";
    return a;
  }

 private:
  Eigen::VectorXd step(const Sample& s, const Eigen::VectorXd& c, double constraint) const {
    const int n = static_cast<int>(s.x.size());
    Eigen::MatrixXd A(n, n);
    A.topRows(n - 1) = s.dh;
    A.row(n - 1) = c.transpose();
    Eigen::VectorXd r(n);
    r.head(n - 1) = s.h;
    r(n - 1) = constraint;
    return A.colPivHouseholderQr().solve(-r);
  }
  // Converged: Newton steps on while they still halve the residual (at most two), so a
  // point is as exact as the map's rounding allows, not merely within the tolerance.
  void polish(Attempt& a, const Eigen::VectorXd& c, double target) const {
    for (int k = 0; k < 2; ++k) {
      const Eigen::VectorXd dx = step(a.s, c, c.dot(a.s.x) - target);
      if (!dx.allFinite()) return;
      Sample t = sys_.sample(a.s.x + dx, true);
      if (!t.ok || !(t.norm < 0.5 * a.s.norm) || t.map.itinerary != a.s.map.itinerary) return;
      a.s = std::move(t);
    }
  }

  static constexpr int backtracks = 8;
  const System& sys_;
  int it_;
};

// The unit tangent of the solution curve at s: the kernel of s.dh, oriented along prev.
inline std::optional<Eigen::VectorXd> tangent(const Sample& s, const Eigen::VectorXd& prev) {
  const int n = static_cast<int>(s.x.size());
  Eigen::MatrixXd A(n, n);
  A.topRows(n - 1) = s.dh;
  A.row(n - 1) = prev.transpose();
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
  e(n - 1) = 1;
  Eigen::VectorXd t = A.colPivHouseholderQr().solve(e);
  if (!t.allFinite() || !(t.norm() > 0)) return std::nullopt;
  t.normalize();
  if (t.dot(prev) < 0) t = -t;
  return t;
}

// A corrected point that continues s0's orbit: converged on the same sequence of events
// (itinerary, sticking) and within `ds` of the predictor `pred` it started from.
inline bool keeps_sequence(const Attempt& a, const Sample& s0, const Eigen::VectorXd& pred, double ds) {
  return a.ok && a.s.map.itinerary == s0.map.itinerary && a.s.map.sticks == s0.map.sticks &&
         (a.s.x - pred).norm() <= ds;
}

// One pseudo-arclength step of `ds` from the converged sample s0 along its unit tangent t:
// the predictor s0.x + ds t corrected on the plane t . x = t . s0.x + ds, accepted when it
// keeps s0's sequence of events and the new tangent turns by less than acos(0.8).
struct ArclengthStep {
  Attempt a;                                    // the corrector's attempt
  std::optional<Eigen::VectorXd> next_tangent;  // set when the step is accepted
  bool accepted() const { return next_tangent.has_value(); }
};

template <class System>
ArclengthStep arclength_step(const Corrector<System>& corr, const Sample& s0, const Eigen::VectorXd& t, double ds) {
  ArclengthStep step;
  const Eigen::VectorXd pred = s0.x + ds * t;
  step.a = corr.solve(pred, t, t.dot(s0.x) + ds);
  if (!keeps_sequence(step.a, s0, pred, ds)) return step;
  std::optional<Eigen::VectorXd> tn = tangent(step.a.s, t);
  if (tn && tn->dot(t) >= 0.8) step.next_tangent = std::move(tn);
  return step;
}

}  // namespace gallop::continuation_detail
