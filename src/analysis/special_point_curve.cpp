#include "gallop/analysis/special_point_curve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "continuation_core.hpp"
#include "gallop/analysis/flight_clearance.hpp"
#include "gallop/design/errors.hpp"

namespace gallop {
namespace {

using namespace continuation_detail;

// A grazing curve is held this clearance (units of g / omega^2) on the orbit's side: past
// it the map has the extra impact and the orbit equations jump, so Newton must not cross.
constexpr double grazing_margin = 1e-8;

// The branch options of a curve point's orbit: the curve's interval, tolerances and event
// bound; the branch's own step controls stay at their defaults.
ContinuationOptions as_branch_options(const CurveOptions& o) {
  ContinuationOptions c;
  static_cast<ArclengthOptions&>(c) = ArclengthOptions{.from = o.from, .to = o.to, .tolerance = o.tolerance,
                                                       .difference_step = o.difference_step,
                                                       .max_events = o.max_events};
  return c;
}

// The extended system of special_point_curve.hpp. The orbit equations and their scaling
// are an OrbitSystem's (its family is never called: the maps come from the 2-parameter one).
template <class Engine>
class CurveSystem {
 public:
  CurveSystem(const EngineFamily2<Engine>& family, const TangentModel& model0, const BranchPoint& p, SpecialPoint kind,
              const CurveOptions& o)
      : family_(&family),
        kind_(kind),
        o_(o),
        branch_options_(as_branch_options(o)),
        orbit_(unused_, model0, p.foot, p.impacts, p.cycles, scale_of(o.scale, o.from, o.to),
               std::min(o.from, o.to), std::max(o.from, o.to), branch_options_),
        ls_(scale_of(o.scale, o.from, o.to)),
        ms_(scale_of(o.scale2, o.from2, o.to2)),
        lo_(std::min(o.from, o.to)), hi_(std::max(o.from, o.to)),
        lo2_(std::min(o.from2, o.to2)), hi2_(std::max(o.from2, o.to2)) {}

  int dim() const { return orbit_.dim(); }
  int n() const { return orbit_.dim() + 2; }
  const OrbitSystem<Engine>& orbit() const { return orbit_; }
  double lambda_of(const Eigen::VectorXd& x) const { return x(dim()) * ls_; }
  double mu_of(const Eigen::VectorXd& x) const { return x(dim() + 1) * ms_; }
  double lambda_scale() const { return ls_; }
  double mu_scale() const { return ms_; }
  bool inside(const Eigen::VectorXd& x) const {
    const double l = lambda_of(x), m = mu_of(x);
    return l >= lo_ && l <= hi_ && m >= lo2_ && m <= hi2_;
  }
  Eigen::VectorXd x_of(const SectionState& z, double lambda, double mu) const {
    Eigen::VectorXd x(n());
    x.head(dim() + 1) = orbit_.x_of(z, lambda);
    x(dim() + 1) = mu / ms_;
    return x;
  }
  SectionState z_of(const Eigen::VectorXd& x) const { return orbit_.z_of(x); }

  // The test function: det(DF_s -/+ I) (fold, flip) or the flight clearance (grazing).
  double psi(const Engine& engine, const TangentModel& model, const SectionState& z, const ReturnMap& r) const {
    if (kind_ == SpecialPoint::grazing) {
      const Clearance c = flight_clearance(engine, model, orbit_.foot(), z, orbit_.impacts(), o_.max_events);
      // Held a hair on the orbit's side (the far side's map has the extra impact).
      return c.ok ? c.gap - grazing_margin : std::numeric_limits<double>::quiet_NaN();
    }
    const Eigen::VectorXd& s = orbit_.scale();
    const Eigen::MatrixXd df = s.cwiseInverse().asDiagonal() * Eigen::MatrixXd(r.jacobian) * s.asDiagonal();
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(dim(), dim());
    return (kind_ == SpecialPoint::flip ? Eigen::MatrixXd(df + I) : Eigen::MatrixXd(df - I)).determinant();
  }

  // (G_s, psi) at (z, lambda, mu); nullopt when the map fails or the family refuses.
  std::optional<Eigen::VectorXd> equations(const SectionState& z, double lambda, double mu, ReturnMap* keep) const {
    if (!(lambda >= lo_ - 0.5 * ls_ && lambda <= hi_ + 0.5 * ls_ && mu >= lo2_ - 0.5 * ms_ && mu <= hi2_ + 0.5 * ms_))
      return std::nullopt;
    try {
      const Engine engine = (*family_)(lambda, mu);
      const TangentModel model = engine.linearisation();
      ReturnMap r = return_map(engine, model, orbit_.foot(), z, orbit_.impacts(), true, o_.max_events);
      if (!r.ok) {
        if (keep) *keep = std::move(r);
        return std::nullopt;
      }
      Eigen::VectorXd h(dim() + 1);
      h.head(dim()) = orbit_.residual(z, r);
      h(dim()) = psi(engine, model, z, r);
      if (!std::isfinite(h(dim()))) return std::nullopt;
      if (keep) *keep = std::move(r);
      return h;
    } catch (const InputError& e) {
      if (keep) keep->failure = e.what();
      return std::nullopt;
    }
  }

  Sample sample(const Eigen::VectorXd& x, bool derivatives) const {
    Sample s;
    s.x = x;
    const SectionState z = z_of(x);
    const double lambda = lambda_of(x), mu = mu_of(x);
    const auto h = equations(z, lambda, mu, &s.map);
    if (!h) {
      s.map.ok = false;
      if (s.map.failure.empty()) s.map.failure = "outside the parameter intervals";
      return s;
    }
    s.h = *h;
    // psi is a determinant of DF_s -/+ I, whose rounding grows with the entries squared,
    // or a gap in units of g / omega^2, a difference of heights of the flight's size.
    const double df = orbit_.scaled_df(s).cwiseAbs().maxCoeff();
    const double v = std::fabs(z.velocity) / orbit_.scale()(1);  // in units of g / omega
    const double psi_tol =
        kind_ == SpecialPoint::grazing
            ? std::max(o_.tolerance, 64 * std::numeric_limits<double>::epsilon() * (1 + v * v))
            : std::max(o_.tolerance, 64 * std::numeric_limits<double>::epsilon() * (1 + df * df));
    s.norm = std::max(orbit_.weighted_norm(s.h.head(dim()), s.map), std::fabs(s.h(dim())) / psi_tol);
    if (!derivatives) {
      s.ok = true;
      return s;
    }
    const int d = dim();
    s.dh.resize(d + 1, d + 2);
    s.dh.topLeftCorner(d, d) = orbit_.scaled_df(s) - Eigen::MatrixXd::Identity(d, d);
    // psi_z: psi from the analytic DF at z +/- h e_i (scaled).
    constexpr double hz = 1e-6;
    for (int i = 0; i < d; ++i) {
      Eigen::VectorXd xp = x, xm = x;
      xp(i) += hz;
      xm(i) -= hz;
      const auto diff = difference(equations(z_of(xp), lambda, mu, nullptr), equations(z_of(xm), lambda, mu, nullptr), s.h);
      if (!diff) return s;
      s.dh(d, i) = (*diff)(d) / hz;
    }
    // The parameters: central differences of (G, psi), shrunk while G moves too much.
    for (int k = 0; k < 2; ++k) {
      const double scale = k == 0 ? ls_ : ms_;
      double step = o_.difference_step * scale;
      bool done = false;
      for (int shrink = 0; shrink < 9 && !done; ++shrink, step *= 0.1) {
        const double dl = k == 0 ? step : 0, dm = k == 1 ? step : 0;
        const auto diff =
            difference(equations(z, lambda + dl, mu + dm, nullptr), equations(z, lambda - dl, mu - dm, nullptr), s.h);
        if (!diff) continue;
        if (diff->head(d).cwiseAbs().maxCoeff() > 1e-2 && shrink < 8) continue;
        s.dh.col(d + k) = *diff / step * scale;
        done = true;
      }
      if (!done) return s;
    }
    s.ok = true;
    return s;
  }

 private:
  static double scale_of(double given, double a, double b) { return given > 0 ? given : std::fabs(b - a); }

  const EngineFamily2<Engine>* family_;
  SpecialPoint kind_;
  CurveOptions o_;
  ContinuationOptions branch_options_;
  EngineFamily<Engine> unused_;
  OrbitSystem<Engine> orbit_;
  double ls_, ms_, lo_, hi_, lo2_, hi2_;
};

}  // namespace

template <LinearisableEngine Engine>
SpecialPointCurve follow_special_point(const EngineFamily2<Engine>& engine_at, const BranchPoint& start, double mu0,
                                       const CurveOptions& options) {
  if (start.special != SpecialPoint::fold && start.special != SpecialPoint::flip &&
      start.special != SpecialPoint::grazing)
    throw std::invalid_argument("follow_special_point: the start is not a fold, a flip or a grazing");
  if (!(options.from != options.to) || !(options.from2 != options.to2))
    throw std::invalid_argument("follow_special_point: an empty parameter interval");
  SpecialPointCurve out;
  out.type = start.special;
  const Engine engine0 = engine_at(start.value, mu0);
  const TangentModel model0 = engine0.linearisation();
  const CurveSystem<Engine> sys(engine_at, model0, start, start.special, options);
  const Corrector<CurveSystem<Engine>> corr(sys, options.corrector_iterations);
  const int n = sys.n();
  Eigen::VectorXd e_mu = Eigen::VectorXd::Zero(n);
  e_mu(n - 1) = 1;
  Attempt a0 = corr.solve(sys.x_of(start.z, start.value, mu0), e_mu, mu0 / sys.mu_scale());
  if (!a0.ok) throw NumericalError("special point curve: no convergence at the start (" + a0.failure + ")");
  Sample s = std::move(a0.s);

  auto push = [&](const Sample& p) {
    CurvePoint c;
    c.value = sys.lambda_of(p.x);
    c.value2 = sys.mu_of(p.x);
    c.z = sys.z_of(p.x);
    c.z.phase = p.map.start.phase;
    c.foot = start.foot;
    c.impacts = start.impacts;
    c.cycles = start.cycles;
    c.multipliers = multipliers_of(p.map.jacobian);
    out.points.push_back(std::move(c));
    if (options.on_point) options.on_point(out.points.size());
  };
  push(s);
  std::optional<Eigen::VectorXd> t = tangent(s, (options.to2 > options.from2 ? 1.0 : -1.0) * e_mu);
  if (!t) {
    out.end = "failure: no tangent at the start";
    return out;
  }
  double ds = options.step;
  while (true) {
    if (static_cast<std::int64_t>(out.points.size()) >= options.max_steps) {
      out.end = "max_steps";
      break;
    }
    ArclengthStep step = arclength_step(corr, s, *t, ds);
    Attempt& a = step.a;
    if (!step.accepted()) {
      if (ds > options.min_step) {
        ds *= 0.5;
        continue;
      }
      const bool changed = a.first_changed(s) || std::fabs(a.first_phase_residual) > 1.0;
      out.end = !changed ? "failure: no corrector converges (" + a.failure + ")"
                : a.first_sticks != s.map.sticks ? "sticking"
                                                 : "grazing";
      break;
    }
    if (!sys.inside(a.s.x)) {
      // The end point on the bound it crossed.
      const double l = sys.lambda_of(a.s.x), m = sys.mu_of(a.s.x);
      Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
      double target = 0;
      const double lo = std::min(options.from, options.to), hi = std::max(options.from, options.to);
      const double lo2 = std::min(options.from2, options.to2), hi2 = std::max(options.from2, options.to2);
      if (m < lo2 || m > hi2) {
        c(n - 1) = 1;
        target = (m < lo2 ? lo2 : hi2) / sys.mu_scale();
      } else {
        c(n - 2) = 1;
        target = (l < lo ? lo : hi) / sys.lambda_scale();
      }
      Attempt ab = corr.solve(s.x + (a.s.x - s.x) * std::clamp((target - c.dot(s.x)) / (c.dot(a.s.x) - c.dot(s.x)), 0.0, 1.0),
                              c, target);
      if (ab.ok && ab.s.map.itinerary == s.map.itinerary) push(ab.s);
      out.end = "interval";
      break;
    }
    push(a.s);
    s = std::move(a.s);
    t = step.next_tangent;
    if (a.iterations <= 3) ds = std::min(1.5 * ds, options.max_step);
  }
  return out;
}

template SpecialPointCurve follow_special_point(const EngineFamily2<RigidEngine>&, const BranchPoint&, double,
                                                const CurveOptions&);

}  // namespace gallop
