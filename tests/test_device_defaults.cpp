// The tool's default design is the device as measured (device.hpp); the thesis' Paper I
// model is a design file over it. What must hold: the file is the library's Paper I design
// key for key; the default's amplitude is the LDV's, from a loss that transfers to another
// stator; and the validity of the rigid model is said where the defaults put it.
#include "catch_compat.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/beam/calibrate.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/design_toml.hpp"
#include "gallop/design/device.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {
std::string paper1_file() { return std::string(GALLOP_SOURCE_DIR) + "/studies/designs/thesis_paper1.toml"; }
}  // namespace

TEST_CASE("studies/designs/thesis_paper1.toml over the device is the Paper I design in every key", "[device]") {
  Design d = device_design();
  apply_design_toml(d, slurp(paper1_file()), paper1_file(), nullptr);
  const Design paper1 = thesis_paper1_design();
  int differing_from_device = 0;
  for (const KeyInfo& k : design_keys()) {
    INFO(k.name);
    CHECK(get_key(d, k.name) == get_key(paper1, k.name));
    differing_from_device += get_key(device_design(), k.name) != get_key(paper1, k.name);
  }
  // The file writes out every key that changes, and nothing else.
  CHECK(non_default_keys(paper1).size() == static_cast<std::size_t>(differing_from_device));
  CHECK(differing_from_device == 3);  // contact.model, damping.zeta, damping.added_zeta
}

TEST_CASE("the device's added damping is what gallop calibrate solves from the LDV's feet", "[device][calibrate]") {
  Design base = device_design();
  base.damping.added_zeta = 0;
  const AmplitudeTarget t = parse_amplitude_target("feet.amplitude", 0.45e-6);
  const Calibration c = calibrate_amplitude(base, t, "damping.added_zeta");
  CHECK(c.value == Approx(device_added_zeta).epsilon(1e-9));
  CHECK(c.design.damping.zeta == free_stator_zeta);  // the free stator's ratio is held
  // The free stator's 0.0012 alone leaves the feet five times the LDV's.
  CHECK(measured_amplitude(base, t) > 4 * 0.45e-6);
}

TEST_CASE("the default design's feet move within the LDV's 0.3-0.6 um and a shorter stator keeps the loss and not the factor",
          "[device][cli]") {
  const CliResult r = run_cli_device("modes --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& foot : j.at("feet")) {
    CHECK(foot.at("amplitude_m").get<double>() >= 0.3e-6);
    CHECK(foot.at("amplitude_m").get<double>() <= 0.6e-6);
  }
  // At 25 mm the same loss gives the 25 mm beam's own resonant amplitude: the product of
  // amplitude and total damping is that of the free stator driven at its damping alone
  // (the resonant term ~ 1/zeta), not the 28 mm calibration factor carried over.
  Design shorter = device_design();
  shorter.stator.length = 0.025;
  Design shorter_free = shorter;
  shorter_free.damping.added_zeta = 0;
  const AmplitudeTarget feet = parse_amplitude_target("feet.amplitude", 1e-6);
  const double a = measured_amplitude(shorter, feet), a_free = measured_amplitude(shorter_free, feet);
  CHECK(a * shorter.damping.total() == Approx(a_free * shorter_free.damping.total()).epsilon(0.05));
  const CliResult s = run_cli_device("modes --json --set stator.length=0.025");
  REQUIRE(s.exit_code == 0);
  double mean = 0;
  const auto js = nlohmann::json::parse(s.out);
  for (const auto& foot : js.at("feet")) mean += foot.at("amplitude_m").get<double>() / js.at("feet").size();
  CHECK(mean == Approx(a).epsilon(1e-12));
}

TEST_CASE("a rigid simulate at the defaults warns and says why while the Paper I model on steel is silent", "[device][cli][validity]") {
  const CliResult rigid = run_cli_device("simulate --json --transient 20 --impacts 20 --set contact.model=rigid");
  REQUIRE(rigid.exit_code == 0);
  const auto v = nlohmann::json::parse(rigid.out).at("validity");
  CHECK(v.at("rigid_sink_ratio").get<double>() > v.at("rigid_sink_limit").get<double>());
  CHECK_THAT(rigid.err, contains_text("contact.model=compliant"));
  const CliResult steel = run_cli("simulate --json --transient 20 --impacts 20 --set floor.material=steel");
  REQUIRE(steel.exit_code == 0);
  const auto vs = nlohmann::json::parse(steel.out).at("validity");
  CHECK(vs.at("rigid_sink_ratio").get<double>() < vs.at("rigid_sink_limit").get<double>());
  CHECK(steel.err.empty());
  // The default itself is the compliant model, inside its validity: no warning.
  const CliResult device = run_cli_device("simulate --json --transient 20 --impacts 20");
  REQUIRE(device.exit_code == 0);
  CHECK(nlohmann::json::parse(device.out).at("validity").at("contact_model") == "compliant");
  CHECK(device.err.empty());
}

TEST_CASE("off resonance the device's loss follows the damped resonance curve where a bare factor would not", "[device]") {
  // One dominant mode: A(omega) / A(omega_1) = 2 zeta r / sqrt((1 - r^2)^2 + (2 zeta r)^2)
  // (r = omega / omega_1). The loss broadens the resonance to zeta = 0.005729; a factor on
  // the free stator's amplitude keeps its zeta = 0.0012 peak, 4.5 times narrower.
  const AmplitudeTarget feet = parse_amplitude_target("feet.amplitude", 1e-6);
  const Design at_resonance = device_design();
  const double f1 = analyze(at_resonance).drive_frequency_hz;
  for (double r : {0.98, 0.99, 1.01}) {
    Design off = at_resonance;
    off.drive.frequency = r * f1;
    const double zeta = at_resonance.damping.total();
    const double curve = 2 * zeta * r / std::hypot(1 - r * r, 2 * zeta * r);
    INFO("r = " << r);
    CHECK(measured_amplitude(off, feet) / measured_amplitude(at_resonance, feet) == Approx(curve).epsilon(0.05));
    Design factor = thesis_paper1_design();  // the free stator's damping with a bare factor
    factor.damping.zeta = free_stator_zeta;
    Design factor_off = factor;
    factor_off.drive.frequency = r * f1;
    CHECK(measured_amplitude(factor_off, feet) / measured_amplitude(factor, feet) < 0.5 * curve);
  }
}
