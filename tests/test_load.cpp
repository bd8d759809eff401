// The horizontal load on the body (load.force, docs/load_and_power.md), tested against
// physics: the ballistic drift X = -F t^2 / (2 m) wherever no tangential force acts (mu = 0,
// or a body in flight) in every engine; a body resting on a still floor holds a load below
// mu m g through friction and slides at (F - mu m g) / m above it; the load curve's ends
// (zero load: the free crawler's bits; the stall force interpolated from the curve: zero
// speed within its error; the output power zero at both).
#include <cmath>
#include <numbers>
#include <string>
#include <variant>
#include <vector>

#include "catch_compat.hpp"
#include "cli_runner.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/engine/engine_factory.hpp"

using namespace gallop;
using gallop::test::contains_text;
using gallop::test::run_cli;

namespace {

Design with(std::initializer_list<std::pair<const char*, const char*>> keys) {
  Design d;
  for (const auto& [k, v] : keys) set_key(d, k, v);
  validate(d);
  return d;
}

// The body's surge after `seconds` of the engine from the design's release, and its mass.
struct Drift {
  double surge = 0, surge_velocity = 0, mass = 0, seconds = 0;
};
Drift drift_after(const Design& d, std::int64_t periods) {
  const BeamResponse beam = analyze(d);
  const Engine engine = make_engine(d, beam);
  return std::visit(
      [&](const auto& e) {
        State s = initial_state(d, e.system());
        const SimTime start = s.time, horizon{s.time.cycle + periods, s.time.phase};
        for (int events = 0; s.time < horizon && events < 2'000'000; ++events) e.advance(s, horizon);
        return Drift{s.body.surge, s.body.surge_velocity, e.system().mass, horizon.seconds_since(start, e.system().omega)};
      },
      engine);
}

void check_ballistic(const Design& d, double F, std::int64_t periods) {
  const Drift r = drift_after(d, periods);
  REQUIRE(r.seconds > 0);
  const double a = -F / r.mass;
  CHECK(r.surge_velocity == Approx(a * r.seconds).epsilon(1e-9));
  CHECK(r.surge == Approx(0.5 * a * r.seconds * r.seconds).epsilon(1e-9));
}

}  // namespace

TEST_CASE("load: without friction every engine drifts ballistically with X = -F t^2 / 2m", "[load]") {
  const double F = 2e-4;  // N
  SECTION("rigid heave-only, bouncing and sticking") {
    check_ballistic(with({{"friction.coefficient", "0"}, {"load.force", "2e-4"}, {"drive.amplitude_scale", "0.17"}}), F,
                    20000);
  }
  SECTION("rigid heave + pitch") {
    check_ballistic(with({{"model.pitch", "true"}, {"friction.coefficient", "0"}, {"load.force", "2e-4"},
                          {"drive.amplitude_scale", "0.17"}}),
                    F, 20000);
  }
  SECTION("compliant, Mindlin asked for but mu = 0") {
    check_ballistic(with({{"contact.model", "compliant"}, {"friction.coefficient", "0"}, {"load.force", "2e-4"},
                          {"drive.amplitude_scale", "0.17"}}),
                    F, 3000);
  }
  SECTION("compliant heave + pitch in contact") {
    check_ballistic(with({{"contact.model", "compliant"}, {"model.pitch", "true"}, {"friction.coefficient", "0"},
                          {"load.force", "2e-4"}, {"drive.amplitude_scale", "0.17"}}),
                    F, 3000);
  }
  SECTION("the table") {
    check_ballistic(with({{"model.kind", "table"}, {"friction.coefficient", "0"}, {"load.force", "2e-4"},
                          {"table.tangential_gamma", "0.5"}}),
                    F, 20000);
  }
}

TEST_CASE("load: in flight the coupled and Mindlin engines drift ballistically with friction on", "[load]") {
  // Released 2 mm up: about 20 ms of flight, 600 drive periods, no contact before the horizon.
  const double F = -3e-4;  // a load pulling forward
  check_ballistic(with({{"model.pitch", "true"}, {"friction.coefficient", "0.3"}, {"load.force", "-3e-4"},
                        {"init.height", "2e-3"}}),
                  F, 300);
  check_ballistic(with({{"contact.model", "compliant"}, {"model.pitch", "true"}, {"friction.coefficient", "0.3"},
                        {"load.force", "-3e-4"}, {"init.height", "2e-3"}}),
                  F, 300);
  check_ballistic(with({{"contact.model", "compliant"}, {"contact.tangential", "rigid"}, {"friction.coefficient", "0.3"},
                        {"load.force", "-3e-4"}, {"init.height", "2e-3"}}),
                  F, 300);
}

TEST_CASE("load: a body resting on a still floor holds F below mu m g and slides at (F - mu m g) / m above it",
          "[load]") {
  const Design rest = with({{"drive.voltage", "0"}, {"init.height", "0"}, {"friction.coefficient", "0.3"}});
  const double m = analyze(rest).plant.body.mass_kg, mu_mg = 0.3 * m * standard_gravity;
  const auto loaded = [&](const Design& base, double F) {
    Design d = base;
    d.load.force = F;
    return d;
  };
  for (const char* pitch : {"false", "true"}) {
    INFO("model.pitch=" << pitch);
    Design base = rest;
    set_key(base, "model.pitch", pitch);
    // below the cone: the feet hold, nothing moves
    const Drift held = drift_after(loaded(base, 0.9 * mu_mg), 2000);
    CHECK(std::fabs(held.surge) < 1e-15);
    CHECK(std::fabs(held.surge_velocity) < 1e-12);
    // above: Coulomb's kinetic force mu m g against the load
    const double F = 1.5 * mu_mg;
    const Drift slid = drift_after(loaded(base, F), 2000);
    const double a = -(F - mu_mg) / m;
    CHECK(slid.surge_velocity == Approx(a * slid.seconds).epsilon(1e-9));
    CHECK(slid.surge == Approx(0.5 * a * slid.seconds * slid.seconds).epsilon(1e-9));
  }
  // On a compliant floor with Mindlin's spring: held, the spring stretches by F / (2 k_t)
  // and stays (no sliding); above the cone the mean deceleration is (F - mu m g) / m.
  Design soft = rest;
  set_key(soft, "contact.model", "compliant");
  set_key(soft, "init.height", "0");
  const Drift held = drift_after(loaded(soft, 0.5 * mu_mg), 3000);
  CHECK(std::fabs(held.surge) < 1e-6);  // the springs' stretch, well under a micrometre
  const double F = 2 * mu_mg;
  const Drift slid = drift_after(loaded(soft, F), 3000);
  CHECK(slid.surge_velocity == Approx(-(F - mu_mg) / m * slid.seconds).epsilon(2e-3));
}

TEST_CASE("load: the load curve's ends: free speed at zero load and zero speed and power at the stall force", "[load]") {
  // The heave-only rigid crawler with friction at the LDV amplitude (cheap, a steady gait).
  const Design free = with({{"drive.amplitude_scale", "0.17454867847972394"}, {"friction.coefficient", "0.3"}});
  SimulateOptions opt;
  opt.transient = 400;
  opt.impacts = 1600;
  const BeamResponse beam = analyze(free);
  const SimulationSummary s0 = simulate(free, beam, opt);
  REQUIRE(std::isfinite(s0.speed_m_s));
  REQUIRE(s0.speed_m_s > 0);
  CHECK(s0.output_power_w == 0);
  // zero load set explicitly is the free crawler, bit for bit
  Design zero = free;
  set_key(zero, "load.force", "0");
  const SimulationSummary z = simulate(zero, beam, opt);
  CHECK(z.speed_m_s == s0.speed_m_s);
  CHECK(z.speed_stderr_m_s == s0.speed_stderr_m_s);
  // the curve: speed falls with the load; the stall force where it crosses zero
  const double mu_mg = 0.3 * beam.plant.body.mass_kg * standard_gravity;
  std::vector<double> F, v;
  for (double f = 0; f <= 1.2 * mu_mg; f += 0.1 * mu_mg) {
    Design d = free;
    d.load.force = f;
    const SimulationSummary s = simulate(d, beam, opt);
    F.push_back(f), v.push_back(s.speed_m_s);
    if (s.speed_m_s < 0) break;
  }
  REQUIRE(v.back() < 0);
  const std::size_t n = v.size();
  const double stall = F[n - 2] + (F[n - 1] - F[n - 2]) * v[n - 2] / (v[n - 2] - v[n - 1]);
  INFO("stall force " << stall << " N, mu m g " << mu_mg << " N");
  CHECK(stall > 0);
  CHECK(stall <= mu_mg * (1 + 1e-9));  // friction cannot carry more than mu m g on average
  Design at_stall = free;
  at_stall.load.force = stall;
  const SimulationSummary s = simulate(at_stall, beam, opt);
  INFO("speed at stall " << s.speed_m_s << " +/- " << s.speed_stderr_m_s);
  // zero within its error, and small against the free speed (the interpolation's curvature)
  CHECK(std::fabs(s.speed_m_s) <= 3 * s.speed_stderr_m_s + 0.05 * s0.speed_m_s);
  CHECK(std::fabs(s.output_power_w) <= 3 * s.output_power_stderr_w + 0.05 * stall * s0.speed_m_s);
}

TEST_CASE("load: a load that is not finite or too large is refused naming load.force", "[load]") {
  for (const char* bad : {"inf", "nan", "-inf", "1e4"}) {
    const auto r = run_cli(std::string("simulate --set load.force=") + bad + " --impacts 10");
    INFO(bad << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, contains_text("load.force"));
  }
  const auto r = run_cli("simulate --set load.force=1e-4 --set friction.coefficient=0.3 --impacts 200 --json");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, contains_text("\"output_power_w\""));
}
