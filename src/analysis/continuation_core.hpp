#pragma once
// Internal to the continuation (continuation.cpp, special_point_curve.cpp): the orbit
// equations G(z, lambda) = 0 in scaled unknowns, the Newton corrector on them plus one
// linear constraint, and the tangent of the solution curve. continuation.hpp states
// the method.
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

// One evaluation of a system at the scaled unknowns x.
struct Sample {
  bool ok = false;
  Eigen::VectorXd x;   // scaled unknowns
  Eigen::VectorXd h;   // scaled residual (n - 1 equations)
  Eigen::MatrixXd dh;  // its Jacobian, (n - 1) x n (when asked for)
  ReturnMap map;       // the orbit's return map at x (DF, itinerary, sticking)
  double norm = std::numeric_limits<double>::infinity();  // max |h_i|
};

// G(z, lambda) = F^P(z; lambda) - z - (2 pi K, 0, ...), scaled: unknowns x = (z_i / s_i,
// lambda / s_lambda), s_0 = 1 (phase in rad), s_i = v_s / w_i (velocity-like over the speed
// scale v_s with the tangent weights w), equations G_i / s_i.
template <class Engine>
class OrbitSystem {
 public:
  OrbitSystem(const EngineFamily<Engine>& family, const TangentModel& model0, int foot, int impacts,
              std::int64_t cycles, double velocity0, double lambda_scale, double lo, double hi,
              const ContinuationOptions& o)
      : family_(&family), foot_(foot), impacts_(impacts), cycles_(cycles), d_(model0.dim()), ls_(lambda_scale),
        lo_(lo), hi_(hi), o_(&o) {
    const double vs = std::max(std::fabs(velocity0), model0.gravity() / model0.omega());
    scale_ = Eigen::VectorXd::Ones(d_);
    for (int i = 1; i < d_; ++i) scale_(i) = vs / model0.weights()(i);
    tol_ = std::max(o.tolerance, 32 * std::numeric_limits<double>::epsilon() * two_pi * static_cast<double>(cycles));
  }

  // The same orbit equations for 2P impacts over 2K periods (branch switching at a flip).
  OrbitSystem doubled() const {
    OrbitSystem s = *this;
    s.impacts_ *= 2;
    s.cycles_ *= 2;
    s.tol_ = std::max(o_->tolerance, 32 * std::numeric_limits<double>::epsilon() * two_pi * static_cast<double>(s.cycles_));
    return s;
  }

  int dim() const { return d_; }
  int n() const { return d_ + 1; }
  int foot() const { return foot_; }
  int impacts() const { return impacts_; }
  std::int64_t cycles() const { return cycles_; }
  double tolerance() const { return tol_; }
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
    s.norm = s.h.cwiseAbs().maxCoeff();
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
      Eigen::VectorXd diff;
      double span = 0;
      if (gp && gm) diff = *gp - *gm, span = 2 * h;
      else if (gp) diff = *gp - g0, span = h;
      else if (gm) diff = g0 - *gm, span = h;
      else continue;
      if (diff.cwiseAbs().maxCoeff() > 1e-2 && shrink < 8) continue;
      return Eigen::VectorXd(diff / span * ls_);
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
  double tol_ = 0;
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
  Corrector(const System& sys, int iterations, double tolerance) : sys_(sys), it_(iterations), tol_(tolerance) {}
  const System& system() const { return sys_; }

  Attempt solve(const Eigen::VectorXd& x0, const Eigen::VectorXd& c, double target) const {
    Attempt a;
    Eigen::VectorXd x = x0;
    const int n = static_cast<int>(x.size());
    double last = std::numeric_limits<double>::infinity();
    for (int it = 0; it <= it_; ++it) {
      a.s = sys_.sample(x, true);
      if (it == 0) {
        a.first_map_ok = a.s.map.ok;
        a.first_itinerary = a.s.map.itinerary;
        a.first_sticks = a.s.map.sticks;
        if (a.s.map.ok) a.first_phase_residual = a.s.h(0);
      }
      if (!a.s.ok) {
        a.failure = a.s.map.ok ? "no parameter derivative" : a.s.map.failure;
        return a;
      }
      const double constraint = c.dot(x) - target;
      const double norm = std::max(a.s.norm, std::fabs(constraint));
      a.iterations = it;
      if (norm <= tol_) {
        a.ok = true;
        return a;
      }
      if (it == it_ || !(norm < 1e6 * last) ) break;
      last = std::min(last, norm);
      Eigen::MatrixXd A(n, n);
      A.topRows(n - 1) = a.s.dh;
      A.row(n - 1) = c.transpose();
      Eigen::VectorXd r(n);
      r.head(n - 1) = a.s.h;
      r(n - 1) = constraint;
      const Eigen::VectorXd dx = A.colPivHouseholderQr().solve(-r);
      if (!dx.allFinite()) {
        a.failure = "singular corrector system";
        return a;
      }
      x += dx;
      // At the rounding floor: a step that no longer moves x counts as converged.
      if (dx.cwiseAbs().maxCoeff() <= 1e-15 * std::max(1.0, x.cwiseAbs().maxCoeff()) && norm <= 1e3 * tol_) {
        a.s = sys_.sample(x, true);
        a.ok = a.s.ok;
        return a;
      }
    }
    a.failure = "no convergence (residual " + std::to_string(a.s.norm) + ")";
    return a;
  }

 private:
  const System& sys_;
  int it_;
  double tol_;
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

}  // namespace gallop::continuation_detail
