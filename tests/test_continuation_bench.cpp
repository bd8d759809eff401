// The continuation benchmark (continuation_bench.hpp): on the nominal crawler a
// 1000-point branch of its 1/K orbit is computed within 10 s (issue 12), K from the
// table-limit estimate.
#include "catch_compat.hpp"

#include <cmath>
#include <numbers>

#include "gallop/beam/beam.hpp"
#include "gallop/bench/continuation_bench.hpp"
#include "gallop/design/design.hpp"

using namespace gallop;

TEST_CASE("the nominal crawler's 1/K branch reaches 1000 points within 10 s", "[continuation][bench]") {
  const Design nominal;
  const ContinuationRate r = measure_continuation_rate(nominal, 1000);
  CHECK(r.points == 1000);
  CHECK(r.end == "max_steps");
  CHECK(r.seconds < 10);
  // K = floor(Gamma_0 (1 + e) / (pi (1 - e))) - 10 from foot 0's Gamma.
  const Plant p = analyze(nominal).plant;
  const double gamma0 = p.feet[0].amplitude_m * p.omega_rad_s * p.omega_rad_s / p.gravity;
  const double e = nominal.contact.restitution;
  CHECK(r.cycles == static_cast<std::int64_t>(std::floor(gamma0 * (1 + e) / (std::numbers::pi * (1 - e)))) - 10);
}
