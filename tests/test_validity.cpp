// Where the model's premises hold (validity.hpp): the feet's static Hertz sink from the
// statics of a body on two springs (forces and moments balance, Hertz's d = (W/K)^(2/3)),
// its scaling with the floor and the drive, and what the CLI says of it: one warning line
// for a rigid run outside the limit, silence inside it, the JSON block, the sweep's
// columns and its closing count.
#include "catch_compat.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "gallop/analysis/validity.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {
constexpr double calibrated_scale = 0.17454867847972394;  // gallop calibrate at 30 V (README)
}

TEST_CASE("validity: the static sink balances the weight and its moment, and scales as Hertz's law", "[validity]") {
  Design d;
  d.contact.stiffness = 2e8;  // N/m^1.5, set directly
  const BeamResponse beam = analyze(d);
  const ModelValidity v = model_validity(d, beam);
  REQUIRE(v.feet == 2);
  // The loads a sink carries, back from Hertz: W_i = K d_i^1.5.
  const double w0 = d.contact.stiffness * std::pow(v.static_sink_m[0], 1.5);
  const double w1 = d.contact.stiffness * std::pow(v.static_sink_m[1], 1.5);
  const double weight = beam.plant.body.mass_kg * beam.plant.gravity;
  CHECK(w0 + w1 == Approx(weight).epsilon(1e-12));  // vertical balance
  const double r0 = beam.plant.feet[0].lever_m, r1 = beam.plant.feet[1].lever_m;
  REQUIRE(r0 * r1 < 0);  // the centre of mass between the feet
  CHECK(w0 * r0 + w1 * r1 == Approx(0).margin(1e-12 * weight * std::fabs(r0)));  // no moment about G
  for (int i = 0; i < 2; ++i) CHECK(v.amplitude_m[i] == std::fabs(beam.plant.feet[i].amplitude_m));
  CHECK(v.rigid_sink_ratio == Approx(std::max(v.static_sink_m[0] / v.amplitude_m[0],
                                              v.static_sink_m[1] / v.amplitude_m[1])).epsilon(1e-15));
  // Eight times stiffer: the sink falls by 8^(2/3) = 4; twice the drive: the ratio halves.
  Design stiff = d;
  stiff.contact.stiffness = 8 * d.contact.stiffness;
  CHECK(model_validity(stiff, analyze(stiff)).rigid_sink_ratio == Approx(v.rigid_sink_ratio / 4).epsilon(1e-12));
  Design louder = d;
  louder.drive.voltage = 2 * d.drive.voltage;
  CHECK(model_validity(louder, analyze(louder)).rigid_sink_ratio == Approx(v.rigid_sink_ratio / 2).epsilon(1e-9));
}

TEST_CASE("validity: the LDV-calibrated feet are calibrated whichever key scaled them, the nominal ones are not",
          "[validity]") {
  Design nominal;
  CHECK_FALSE(model_validity(nominal, analyze(nominal)).amplitude_calibrated);
  Design by_scale = nominal;
  by_scale.drive.amplitude_scale = calibrated_scale;
  CHECK(model_validity(by_scale, analyze(by_scale)).amplitude_calibrated);
  // The same feet at 5.2 V and scale 1: the amplitude per volt is what is calibrated, not.
  Design low_voltage = nominal;
  low_voltage.drive.voltage = 30 * calibrated_scale;
  CHECK_FALSE(model_validity(low_voltage, analyze(low_voltage)).amplitude_calibrated);
  // Scaled by the damping instead (the response at resonance goes as 1/zeta).
  Design by_damping = nominal;
  by_damping.damping.zeta = nominal.damping.zeta / calibrated_scale;
  CHECK(model_validity(by_damping, analyze(by_damping)).amplitude_calibrated);
}

TEST_CASE("validity: a rigid run where the sink is as large as the vibration warns once, elsewhere silence",
          "[validity][cli]") {
  const std::string calibrated = " --set drive.amplitude_scale=" + std::to_string(calibrated_scale) + " ";
  const CliResult rigid = run_cli("simulate --json --transient 20 --impacts 20" + calibrated);
  REQUIRE(rigid.exit_code == 0);
  CHECK(rigid.err.find("contact.model=compliant") != std::string::npos);
  CHECK(std::count(rigid.err.begin(), rigid.err.end(), '\n') == 1);
  const nlohmann::json j = nlohmann::json::parse(rigid.out);
  CHECK(j["validity"]["rigid_sink_ratio"].get<double>() > rigid_sink_limit);
  CHECK(j["validity"]["rigid_outside"] == true);
  CHECK(j["validity"]["amplitude_calibrated"] == true);
  CHECK(j["validity"]["small_angle_margin"].is_null());  // heave-only

  // The same feet on the compliant floor: the model that applies, no warning.
  const CliResult compliant =
      run_cli("simulate --json --transient 20 --impacts 20 --set contact.model=compliant" + calibrated);
  REQUIRE(compliant.exit_code == 0);
  CHECK(compliant.err.empty());
  CHECK(nlohmann::json::parse(compliant.out)["validity"]["rigid_outside"] == false);

  // Steel at the thesis' model amplitude: the sink is small, the rigid floor a fair limit.
  const CliResult steel = run_cli("simulate --json --transient 20 --impacts 20 --set floor.material=steel");
  REQUIRE(steel.exit_code == 0);
  CHECK(steel.err.empty());
  const nlohmann::json s = nlohmann::json::parse(steel.out);
  CHECK(s["validity"]["rigid_sink_ratio"].get<double>() < rigid_sink_limit);
  CHECK(s["validity"]["amplitude_calibrated"] == false);

  // With pitch: the small-angle margin, 1 - max |theta| / bound.
  const CliResult pitch = run_cli("simulate --json --transient 20 --impacts 20 --set model.pitch=true --set "
                                  "floor.material=steel --set drive.voltage=3");
  REQUIRE(pitch.exit_code == 0);
  const nlohmann::json p = nlohmann::json::parse(pitch.out);
  CHECK(p["validity"]["small_angle_margin"].get<double>() ==
        Approx(1 - p["max_pitch_run_rad"].get<double>() / p["small_angle_limit_rad"].get<double>()).epsilon(1e-12));
}

TEST_CASE("validity: a sweep writes the ratio and the flag per point and counts the points outside", "[validity][cli]") {
  const std::string dir = fresh_dir("validity_sweep");
  {
    std::ofstream study(dir + "/study.toml");
    study << "description = \"validity\"\n"
             "base = \"thesis_paper1\"\naxes = [\n"
             "  {key = \"drive.amplitude_scale\", values = [1.0, " << calibrated_scale << "]},\n"
             "  {key = \"contact.model\", values = [\"rigid\", \"compliant\"]},\n"
             "]\n[run]\ntransient = 10\nimpacts = 10\n[output]\ncsv = \"map.csv\"\n";
  }
  const CliResult r = run_cli("sweep " + dir + "/study.toml --threads 2");
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.find("1 point ran the rigid floor outside its validity") != std::string::npos);
  std::ifstream in(dir + "/map.csv");
  std::string line, header;
  std::vector<std::string> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) header = line;
    else rows.push_back(line);
  }
  REQUIRE(rows.size() == 4);
  CHECK(header.size() > 31);
  CHECK(header.substr(header.size() - 30) == "rigid_sink_ratio,rigid_outside");
  // Grid order: (1, rigid), (1, compliant), (calibrated, rigid), (calibrated, compliant).
  const bool outside[] = {false, false, true, false};
  for (int i = 0; i < 4; ++i) {
    const std::string& row = rows[static_cast<std::size_t>(i)];
    CHECK(row.substr(row.rfind(',') + 1) == (outside[i] ? "true" : "false"));
  }
}

TEST_CASE("validity: a shorter stator leaves the patch off the nodes and a foot near its end, and says so once each",
          "[validity][cli]") {
  // The nominal design: the patch is node to node (pzt.length's own definition), the feet
  // 4.9 mm (17.5 % of L) from the nearest end.
  Design nominal;
  const ModelValidity v = model_validity(nominal, analyze(nominal));
  CHECK(v.patch_node_offset_m < 1e-5);
  CHECK(v.feet_end_margin_m == Approx(nominal.stator.length - nominal.feet.positions[1]).epsilon(1e-12));
  CHECK_FALSE(v.patch_off_nodes());
  CHECK_FALSE(v.foot_near_end());
  // 25 mm with the same absolute positions: the nodes move in (free-free: at 0.224 L and
  // 0.776 L), the patch and the feet do not.
  Design shorter = nominal;
  shorter.stator.length = 0.025;
  const ModelValidity s = model_validity(shorter, analyze(shorter));
  CHECK(s.node_left_m / shorter.stator.length == Approx(v.node_left_m / nominal.stator.length).epsilon(0.02));
  CHECK(s.patch_off_nodes());
  CHECK(s.foot_near_end());
  CHECK(s.nearest_end_foot == 1);
  const CliResult r = run_cli("simulate --json --transient 5 --impacts 5 --set stator.length=0.025");
  REQUIRE(r.exit_code == 0);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 2);
  CHECK(r.err.find("pzt.length") != std::string::npos);
  CHECK(r.err.find("feet.fractions") != std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(r.out)["validity"];
  CHECK(j["patch_off_nodes"] == true);
  CHECK(j["foot_near_end"] == true);
  // Scaled with the length (feet as fractions, the patch node to node again): silence.
  const CliResult scaled = run_cli("simulate --transient 5 --impacts 5 --set stator.length=0.025 --set "
                                   "feet.fractions=0.2857,0.825 --set pzt.length=0.0138");
  REQUIRE(scaled.exit_code == 0);
  CHECK(scaled.err.empty());
}
