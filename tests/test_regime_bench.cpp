// The bench's regimes: the lab-frame Odeint peer finds the engine's events, to its
// tolerance, on the same flights (a cross-check of both), the engine outruns it by what
// the methods imply, and the engine rate counts the trajectory's impacts (the rates'
// values are a benchmark, gallop bench, not a unit test).
#include "catch_compat.hpp"

#include "gallop/beam/beam.hpp"
#include "gallop/bench/engine_bench.hpp"
#include "gallop/bench/regime_bench.hpp"
#include "gallop/engine/engine_factory.hpp"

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
    // The rates themselves are a benchmark; the two methods' ratio is a property of the
    // methods: the closed-form engine outruns the time stepper at rtol 1e-10 some 10x on
    // the table and 2e4x on the crawler's long flights (README), whatever the machine.
    CHECK(r.peer_ratio > (i == 1 ? 2.0 : 100.0));
  }
}

TEST_CASE("bench engine rate: its impacts are the impact events of the same trajectory", "[bench]") {
  // measure_engine_rate runs the engine in chunks of events until it has min_impacts; the
  // impacts it counts are the impact events the engine produces from the design's release,
  // replayed here event by event.
  const std::vector<BenchRegime> regimes = bench_regimes();
  for (const std::size_t i : {std::size_t{0}, std::size_t{5}}) {  // the sticking table; the heave-only crawler
    INFO(regimes[i].name);
    const Design& d = regimes[i].design;
    const EngineRate r = measure_engine_rate(d, 5000, 0.0);
    CHECK(r.impacts >= 5000);
    CHECK(r.events % 1250 == 0);  // whole chunks of max(5000 / 4, 1000) events
    const RigidEngine engine = make_rigid_engine(d, analyze(d));
    State s = initial_state(d, engine.system());
    const SimTime horizon{s.time.cycle + 1'000'000'000'000LL, s.time.phase};
    std::int64_t impacts = 0;
    for (std::int64_t k = 0; k < r.events; ++k) impacts += engine.advance(s, horizon).kind == EventKind::impact;
    CHECK(impacts == r.impacts);
    CHECK(r.impacts - 1250 < 5000);
    if (i == 0) CHECK(r.impacts < r.events);  // sticks and lift-offs too  // the chunk that reached min_impacts was the last
  }
}
