// Two-parameter continuation (special_point_curve.hpp) against the closed forms of the
// bouncing ball (model.md s.4): the flip of the n = 1 period-1 orbit traced over the
// restitution e lies on Gamma_1,PD(e) = sqrt(Gamma_1^2 + (2 (1 + e^2) / (1 + e)^2)^2),
// its fold on Gamma_1(e) = pi (1 - e) / (1 + e), the grazing of its saddle where the
// closed-form flight gap first touches zero.
#include "catch_compat.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "gallop/analysis/continuation.hpp"
#include "gallop/analysis/special_point_curve.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

EngineFamily2<RigidEngine> table_family2() {
  return [](double gamma, double e) {
    const Design d = table_design(gamma, e);
    return make_rigid_engine(d, analyze(d));
  };
}

// The fold or flip of n = 1 at restitution e, from a branch continued over Gamma.
BranchPoint special_of(double e, SpecialPoint type) {
  const double gn = gamma_n(1, e), pd = gamma_pd(1, e), start = gn + 0.3 * (pd - gn);
  const EngineFamily<RigidEngine> family = [e](double gamma) {
    const Design d = table_design(gamma, e);
    return make_rigid_engine(d, analyze(d));
  };
  const RigidEngine engine = family(start);
  const TangentModel model = engine.linearisation();
  SectionState guess;
  guess.phase = std::acos(gn / start);
  guess.velocity = std::numbers::pi * model.gravity() / model.omega();
  const PeriodicOrbit orbit = solve_periodic_orbit(engine, model, 0, guess, 1, 1);
  REQUIRE(orbit.converged);
  ContinuationOptions o;
  o.from = start;
  o.to = type == SpecialPoint::fold ? 0.5 * gn : 1.5 * pd;
  const ContinuationResult r = continue_orbit(family, orbit, start, o);
  for (const BranchPoint& p : r.points)
    if (p.special == type) return p;
  FAIL("no special point on the branch");
  return {};
}

}  // namespace

TEST_CASE("the flip curve of the n = 1 orbit over e is Gamma_1_PD(e)", "[continuation][two_parameter][table]") {
  const BranchPoint flip = special_of(0.3, SpecialPoint::flip);
  CurveOptions o;
  o.from = 0.5;
  o.to = 3.0;
  o.from2 = 0.3;
  o.to2 = 0.85;
  const SpecialPointCurve c = follow_special_point(table_family2(), flip, 0.3, o);
  INFO(c.end);
  CHECK(c.end == "interval");
  CHECK(c.points.size() >= 10);
  CHECK(c.points.back().value2 == Approx(0.85).epsilon(1e-12));
  for (const CurvePoint& p : c.points) {
    CAPTURE(p.value2, p.value);
    const double pd = gamma_pd(1, p.value2);
    CHECK(std::fabs(p.value - pd) / pd < 1e-8);
    // On the curve the multipliers are -1 and -e^2.
    REQUIRE(p.multipliers.size() == 2);
    CHECK(std::abs(p.multipliers[0] + 1.0) < 1e-6);
    CHECK(std::abs(p.multipliers[1] + p.value2 * p.value2) < 1e-6);
  }
}

TEST_CASE("the fold curve of the n = 1 orbit over e is Gamma_1(e)", "[continuation][two_parameter][table]") {
  const BranchPoint fold = special_of(0.5, SpecialPoint::fold);
  CurveOptions o;
  o.from = 0.1;
  o.to = 2.0;
  o.from2 = 0.5;
  o.to2 = 0.2;
  const SpecialPointCurve c = follow_special_point(table_family2(), fold, 0.5, o);
  INFO(c.end);
  CHECK(c.end == "interval");
  CHECK(c.points.size() >= 10);
  for (const CurvePoint& p : c.points) {
    CAPTURE(p.value2, p.value);
    CHECK(std::fabs(p.value - gamma_n(1, p.value2)) / gamma_n(1, p.value2) < 1e-8);
    CHECK(std::abs(p.multipliers[0] - 1.0) < 1e-6);
  }
}

namespace {

// The interior minimum of the n = 1 saddle's flight gap (test_flight_clearance.cpp), and
// the Gamma where it first reaches zero: the saddle's grazing at restitution e.
double saddle_clearance(double gamma, double e) {
  constexpr double pi = std::numbers::pi;
  const double p0 = -std::acos(gamma_n(1, e) / gamma);
  auto gap = [&](double t) { return gamma * std::sin(p0) + pi * t - t * t / 2 - gamma * std::sin(p0 + t); };
  auto d1 = [&](double t) { return pi - t - gamma * std::cos(p0 + t); };
  auto d2 = [&](double t) { return -1 + gamma * std::sin(p0 + t); };
  double best = std::numeric_limits<double>::infinity(), at = 0;
  for (int i = 1; i < 4000; ++i) {
    const double t = 2 * pi * i / 4000;
    if (d1(t - 2 * pi / 4000) < 0 && d1(t) >= 0 && gap(t) < best) best = gap(t), at = t;
  }
  if (!std::isfinite(best)) return best;
  for (int it = 0; it < 50; ++it) at -= d1(at) / d2(at);
  return gap(at);
}
double saddle_grazing(double e) {
  double lo = gamma_n(1, e) * 1.01, hi = lo;
  for (; hi < 10; lo = hi, hi += 0.01) {
    const double c = saddle_clearance(hi, e);
    if (std::isfinite(c) && c < 0) break;
  }
  REQUIRE(hi < 10);
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi), c = saddle_clearance(mid, e);
    (std::isfinite(c) && c < 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TEST_CASE("the grazing curve of the n = 1 saddle over e is where its flight gap touches zero",
          "[continuation][two_parameter][grazing][table]") {
  // The saddle continued up in Gamma at e = 0.5 ends grazing the table; that point
  // followed over e stays on the closed-form grazing (held 1e-8 g / omega^2 of clearance
  // on the orbit's side: 2e-9 relative in Gamma).
  const double e = 0.5, start = 1.3;
  const EngineFamily<RigidEngine> family = [e](double gamma) {
    const Design d = table_design(gamma, e);
    return make_rigid_engine(d, analyze(d));
  };
  const RigidEngine engine = family(start);
  const TangentModel model = engine.linearisation();
  SectionState guess;
  guess.phase = 2 * std::numbers::pi - std::acos(gamma_n(1, e) / start);
  guess.velocity = std::numbers::pi * model.gravity() / model.omega();
  const PeriodicOrbit orbit = solve_periodic_orbit(engine, model, 0, guess, 1, 1);
  REQUIRE(orbit.converged);
  ContinuationOptions bo;
  bo.from = start;
  bo.to = 4.0;
  const ContinuationResult r = continue_orbit(family, orbit, start, bo);
  REQUIRE(r.points.back().special == SpecialPoint::grazing);
  CurveOptions o;
  o.from = 1.0;
  o.to = 4.0;
  o.from2 = 0.5;
  o.to2 = 0.8;
  const SpecialPointCurve c = follow_special_point(table_family2(), r.points.back(), 0.5, o);
  INFO(c.end);
  CHECK(c.end == "interval");
  CHECK(c.points.size() >= 10);
  CHECK(c.points.back().value2 > 0.79);  // the last point within a step of the bound
  for (const CurvePoint& p : c.points) {
    CAPTURE(p.value2, p.value);
    const double g = saddle_grazing(p.value2);
    CHECK(std::fabs(p.value - g) / g < 1e-8);
  }
}
