// Amplitude calibration against the beam's own physics: the amplitude is linear in
// drive.amplitude_scale (so the solved scale reproduces the target to rounding), falls as
// 1/zeta at resonance (half the amplitude, twice the damping), and the ends and the centre
// of the free-free beam at its first bending resonance move in the ratio of the mode
// shape there. Unreachable targets name themselves.
#include "catch_compat.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "gallop/beam/calibrate.hpp"
#include "gallop/design/errors.hpp"

using namespace gallop;

TEST_CASE("calibrate: drive.amplitude_scale reproduces every kind of target to rounding", "[beam][calibrate]") {
  const Design nominal;
  for (const char* quantity : {"feet.amplitude", "feet.amplitude[1]", "end.amplitude", "centre.amplitude"}) {
    for (double metres : {0.17e-6, 0.45e-6, 3e-6}) {
      INFO(quantity << " = " << metres);
      const AmplitudeTarget t = parse_amplitude_target(quantity, metres);
      const Calibration c = calibrate_amplitude(nominal, t, "drive.amplitude_scale");
      CHECK(c.key == "drive.amplitude_scale");
      CHECK(c.previous == 1);
      CHECK(c.amplitude_m == Approx(metres).epsilon(1e-12));
      CHECK(measured_amplitude(c.design, t) == Approx(metres).epsilon(1e-12));
      // Linear: the scale is the target over the amplitude at scale 1.
      CHECK(c.value == Approx(metres / measured_amplitude(nominal, t)).epsilon(1e-12));
    }
  }
}

TEST_CASE("calibrate: damping.zeta hits the target, and halving the amplitude doubles zeta at resonance", "[beam][calibrate]") {
  const Design nominal;  // zeta = 0.001, driven at the first bending mode
  const double a0 = measured_amplitude(nominal, parse_amplitude_target("feet.amplitude", 1));
  for (double factor : {0.5, 0.25, 2.0}) {
    INFO("target " << factor << " x the nominal amplitude");
    const AmplitudeTarget t = parse_amplitude_target("feet.amplitude", factor * a0);
    const Calibration c = calibrate_amplitude(nominal, t, "damping.zeta");
    CHECK(c.amplitude_m == Approx(factor * a0).epsilon(1e-9));
    // The resonant term ~ 1 / zeta dominates (the other modes add ~ zeta of it).
    CHECK(c.value == Approx(nominal.damping.zeta / factor).epsilon(0.01));
  }
}

TEST_CASE("calibrate: the ends and the centre move as the free-free mode shape at resonance", "[beam][calibrate]") {
  // phi(x) = cosh bx + cos bx - s (sinh bx + sin bx), bL = 4.73004074, s = (cosh bL - cos bL) /
  // (sinh bL - sin bL): |phi(0)| = |phi(L)| = 2, and at L/2 the antinode.
  const double bL = 4.730040744862704, s = (std::cosh(bL) - std::cos(bL)) / (std::sinh(bL) - std::sin(bL));
  const double h = bL / 2, centre = std::cosh(h) + std::cos(h) - s * (std::sinh(h) + std::sin(h));
  const Design nominal;
  const double ends = measured_amplitude(nominal, parse_amplitude_target("end.amplitude", 1));
  const double mid = measured_amplitude(nominal, parse_amplitude_target("centre.amplitude", 1));
  CHECK(ends / mid == Approx(2 / std::fabs(centre)).epsilon(0.01));
}

TEST_CASE("calibrate: targets out of reach or malformed are refused naming them", "[beam][calibrate][input]") {
  const Design nominal;
  const auto culprit = [&](const char* quantity, double metres, const char* adjust) {
    try {
      (void)calibrate_amplitude(nominal, parse_amplitude_target(quantity, metres), adjust);
    } catch (const InputError& e) {
      return e.culprit();
    }
    return std::string("(no error)");
  };
  CHECK(culprit("feet.amplitude", 1.0, "drive.amplitude_scale").rfind("--target feet.amplitude", 0) == 0);  // > 1e3 x
  CHECK(culprit("feet.amplitude", 1.0, "damping.zeta").rfind("--target feet.amplitude", 0) == 0);
  CHECK(culprit("feet.amplitude", 1e-12, "damping.zeta").rfind("--target feet.amplitude", 0) == 0);  // zeta > 1
  CHECK(culprit("feet.amplitude", 1e-7, "drive.voltage") == "--adjust drive.voltage");
  CHECK_THROWS_AS(parse_amplitude_target("feet.speed", 1e-7), InputError);
  CHECK_THROWS_AS(parse_amplitude_target("feet.amplitude", -1e-7), InputError);
  Design table;
  table.model.kind = ModelKind::table;
  CHECK_THROWS_AS(measured_amplitude(table, parse_amplitude_target("feet.amplitude", 1e-7)), InputError);
}

TEST_CASE("calibrate cli: the written config reproduces the target, bad input exits 2 touching nothing", "[cli][calibrate]") {
  using namespace gallop::test;
  const std::string dir = scratch_dir();
  const std::string out = dir + "/calibrated.toml";
  const CliResult r = run_cli("calibrate --target feet.amplitude=0.45e-6 --out " + out);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, contains_text("damping.added_zeta = "));  // the default --adjust: the added loss
  const std::string toml = slurp(out);
  CHECK(toml.rfind("# gallop calibrate", 0) == 0);  // says what made it
  const CliResult m = run_cli("modes --json --config " + out);
  REQUIRE(m.exit_code == 0);
  const auto j = nlohmann::json::parse(m.out);
  const double mean = 0.5 * (j["feet"][0]["amplitude_m"].get<double>() + j["feet"][1]["amplitude_m"].get<double>());
  CHECK(mean == Approx(0.45e-6).epsilon(1e-12));
  for (const std::string& bad : {std::string("--target feet.amplitude=1 --adjust damping.zeta"),
                                 std::string("--target feet.amplitude=abc"), std::string("--target nothing=1e-7"),
                                 std::string("--target feet.amplitude=1e-7 --adjust drive.voltage")}) {
    INFO(bad);
    const CliResult b = run_cli("calibrate " + bad + " --out " + dir + "/never.toml");
    CHECK(b.exit_code == 2);
    CHECK(count_lines(b.err) == 1);
    CHECK_FALSE(std::filesystem::exists(dir + "/never.toml"));
  }
}
