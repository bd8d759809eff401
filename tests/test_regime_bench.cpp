// The bench's regimes: the lab-frame Odeint peer finds the engine's events, to its
// tolerance, on the same flights (a cross-check of both), and the rates are measured
// (their values are a benchmark, gallop bench, not a unit test).
#include "catch_compat.hpp"

#include "gallop/bench/regime_bench.hpp"

using namespace gallop;

TEST_CASE("bench regimes: the peer agrees with the engine event by event", "[bench]") {
  const std::vector<BenchRegime> regimes = bench_regimes();
  REQUIRE(regimes.size() == 7);
  CHECK(regimes.front().design.model.kind == ModelKind::table);
  CHECK(regimes.back().design.model.pitch);
  for (const std::size_t i : {std::size_t{1}, std::size_t{5}}) {  // table Gamma = 1.4; the heave-only crawler
    INFO(regimes[i].name);
    const RegimeRate r = measure_regime(regimes[i], 0.2);
    CHECK(r.compared_events >= 3);  // the crawler's peer: ~60 events a second
    CHECK(r.max_phase_error_rad < 1e-8);  // rtol 1e-10 of the foot amplitude; the engine is exact
    CHECK(r.max_velocity_error_relative < 1e-6);
    CHECK(r.engine_impacts_per_second > 0);
    CHECK(r.simulate_impacts_per_second > 0);
    CHECK(r.peer_impacts_per_second > 0);
    CHECK(r.peer_ratio == Approx(r.engine_impacts_per_second / r.peer_impacts_per_second));
  }
}
