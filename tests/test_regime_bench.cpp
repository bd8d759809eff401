// The bench's regimes: the lab-frame Odeint peer finds the engine's events, to its
// tolerance, on the same flights (a cross-check of both), the engine outruns it by what
// the methods imply, and the engine rate counts the trajectory's impacts (the rates'
// values are a benchmark, gallop bench, not a unit test).
#include "catch_compat.hpp"

#include "gallop/beam/beam.hpp"
#include "gallop/bench/compliant_regime_bench.hpp"
#include "gallop/bench/engine_bench.hpp"
#include "gallop/bench/regime_bench.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/engine/engine_factory.hpp"

#include <fstream>
#include <iterator>
#include <variant>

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

TEST_CASE("bench compliant regimes: their designs are the regimes they name", "[bench]") {
  // The definitions only (their rates are gallop bench's): each regime is its keys on the
  // defaults, the compliant engine on the named floor, and tools/bench_compliant_binaries.sh
  // passes the same keys to both binaries.
  const std::vector<CompliantRegime> regimes = compliant_regimes();
  REQUIRE(regimes.size() == 5);
  std::ifstream in(std::string(GALLOP_SOURCE_DIR) + "/tools/bench_compliant_binaries.sh");
  REQUIRE(in);
  const std::string script((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const CompliantRegime& r : regimes) {
    INFO(r.name);
    CHECK(r.design.contact.model == ContactModel::compliant);
    std::string keys;
    for (const std::string& a : r.assignments) keys += (keys.empty() ? "" : " ") + a;
    CHECK(script.find("regime(\"" + r.name + "\", \"" + keys + "\", ") != std::string::npos);
  }
  // The calibrated amplitude as a drive voltage: the feet of drive.amplitude_scale
  // 0.17454867847972394 at 30 V (the response is linear in the drive).
  Design scaled;
  scaled.drive.amplitude_scale = 0.17454867847972394;
  const Plant a = analyze(scaled).plant, b = analyze(regimes[0].design).plant;
  for (int i = 0; i < 2; ++i) CHECK(b.feet[i].amplitude_m == Approx(a.feet[i].amplitude_m).epsilon(1e-12));
  CHECK(regimes[0].design.contact.tangential != TangentialModel::rigid);
  CHECK(regimes[1].design.contact.tangential == TangentialModel::rigid);
  CHECK(regimes[2].design.model.pitch);
  CHECK(friction_coefficient(regimes[2].design) == 0.25);
  CHECK(regimes[3].design.floor.material == "steel");
  CHECK(regimes[4].design.model.beam == BeamKind::fe);
  CHECK(regimes[4].design.drive.mode == 3);
}

TEST_CASE("bench compliant regimes: steel and the reverse drive stay in contact", "[bench]") {
  // Permanent contact: after the release's first drive periods no foot leaves the floor
  // over the bench's 2000 periods a run (the engine's own events).
  const std::vector<CompliantRegime> regimes = compliant_regimes();
  for (const std::size_t i : {std::size_t{3}, std::size_t{4}}) {
    INFO(regimes[i].name);
    const Design& d = regimes[i].design;
    const CompliantEngine engine = std::get<CompliantEngine>(make_engine(d, analyze(d)));
    State s = initial_state(d, engine.system());
    const SimTime horizon{s.time.cycle + 2000, s.time.phase};
    std::int64_t last_liftoff = -1, events = 0;
    for (;;) {
      const Event ev = engine.advance(s, horizon);
      if (ev.kind == EventKind::horizon) break;
      ++events;
      if (ev.kind == EventKind::liftoff) last_liftoff = ev.time.cycle;
    }
    CHECK(events <= 20);
    CHECK(last_liftoff < 10);  // steel: the release's bounces end in period 2, the reverse drive's in 4
    CHECK(s.contact[0] == FootContact::stuck);
    CHECK(s.contact[1] == FootContact::stuck);
  }
}
