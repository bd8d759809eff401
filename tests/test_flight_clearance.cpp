// The grazing margin of an orbit (flight_clearance.hpp) against the closed form of the
// bouncing ball (model.md s.4): on the n = 1 saddle, phi0 = -acos(Gamma_1 / Gamma), the
// flight's relative gap in units of g / omega^2 is
//     gap(tau) = Gamma sin phi0 + pi tau - tau^2/2 - Gamma sin(phi0 + tau),
// whose interior minimum (gap' = 0, gap'' > 0) is the clearance; it reaches zero at the
// grazing Gamma (test_continuation.cpp).
#include "catch_compat.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "gallop/analysis/flight_clearance.hpp"
#include "gallop/analysis/periodic_orbit.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

constexpr double pi = std::numbers::pi;

// The interior minimum of the closed-form gap, by Newton on gap' = 0 from a scan.
double closed_form_clearance(double gamma, double e) {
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

}  // namespace

TEST_CASE("the flight clearance of the table's n = 1 saddle is the closed-form interior minimum of its gap",
          "[continuation][grazing][table]") {
  const double e = 0.5;
  for (double gamma : {1.6, 1.8, 2.0, 2.3, 2.5}) {
    CAPTURE(gamma);
    const Design d = table_design(gamma, e);
    const RigidEngine engine = make_rigid_engine(d, analyze(d));
    const TangentModel model = engine.linearisation();
    SectionState guess;
    guess.phase = 2 * pi - std::acos(gamma_n(1, e) / gamma);
    guess.velocity = pi * model.gravity() / model.omega();
    const PeriodicOrbit orbit = solve_periodic_orbit(engine, model, 0, guess, 1, 1);
    REQUIRE(orbit.converged);
    const Clearance c = flight_clearance(engine, model, 0, orbit.z, 1);
    REQUIRE(c.ok);
    const double expected = closed_form_clearance(gamma, e);
    if (!std::isfinite(expected)) {  // no interior minimum yet
      CHECK(std::isinf(c.gap));
      continue;
    }
    CHECK(c.foot == 0);
    CHECK(c.gap == Approx(expected).margin(1e-9));
  }
  // The node (sin phi0 > 0) at Gamma = 1.3 leaves and lands without an interior minimum.
  const double gamma = 1.3;
  const Design d = table_design(gamma, e);
  const RigidEngine engine = make_rigid_engine(d, analyze(d));
  const TangentModel model = engine.linearisation();
  SectionState guess;
  guess.phase = std::acos(gamma_n(1, e) / gamma);
  guess.velocity = pi * model.gravity() / model.omega();
  const PeriodicOrbit orbit = solve_periodic_orbit(engine, model, 0, guess, 1, 1);
  REQUIRE(orbit.converged);
  const Clearance c = flight_clearance(engine, model, 0, orbit.z, 1);
  CHECK(c.ok);
  CHECK(std::isinf(c.gap));
}
