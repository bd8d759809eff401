// Two-parameter continuation (special_point_curve.hpp) against the closed forms of the
// bouncing ball (model.md s.4): the flip of the n = 1 period-1 orbit traced over the
// restitution e lies on Gamma_1,PD(e) = sqrt(Gamma_1^2 + (2 (1 + e^2) / (1 + e)^2)^2),
// its fold on Gamma_1(e) = pi (1 - e) / (1 + e).
#include "catch_compat.hpp"

#include <cmath>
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
