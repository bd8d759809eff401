// gallop calibrate: solve one design key (damping.added_zeta, drive.amplitude_scale or damping.zeta) so that a
// measured vibration amplitude is reproduced (calibrate.hpp), and print the design keys
// that do it, as TOML a --config reads (and, with --out, write them to that file).
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "provenance.hpp"
#include "gallop/beam/calibrate.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"

namespace gallop::cli {
namespace {

struct CalibrateArgs {
  DesignOptions design;
  std::string target;
  std::string adjust = "damping.added_zeta";
  std::string out;
  bool json = false, force = false;
};

// QUANTITY=METRES
AmplitudeTarget parse_target(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--target", "'" + text + "' is not QUANTITY=METRES (e.g. feet.amplitude=0.45e-6; QUANTITY one of " +
                                     amplitude_target_names() + ")");
  const std::string quantity = text.substr(0, eq);
  std::string_view value = std::string_view(text).substr(eq + 1);
  if (!value.empty() && value.front() == '+') value.remove_prefix(1);
  double metres = 0;
  auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), metres);
  if (value.empty() || ec != std::errc() || p != value.data() + value.size() || !std::isfinite(metres))
    throw InputError("--target " + quantity, "'" + std::string(value) + "' is not a number of metres");
  return parse_amplitude_target(quantity, metres);
}

int run_calibrate(CLI::App* cmd, const CalibrateArgs& a) {
  const Design base = a.design.build(*cmd);
  const AmplitudeTarget target = parse_target(a.target);
  OutputFile out;
  if (!a.out.empty()) out = OutputFile(a.out, "--out", made_by("calibrate", a.force));
  const Calibration c = calibrate_amplitude(base, target, a.adjust);
  const nlohmann::json run{{"target", a.target}, {"adjust", a.adjust}};

  // The keys a --config needs: every non-default key of the calibrated design.
  std::string toml;
  for (const auto& [key, value] : non_default_keys(c.design)) {
    const bool number = !value.empty() && (std::isdigit(static_cast<unsigned char>(value[0])) || value[0] == '-' ||
                                           value[0] == '.');
    const bool list = value.find(',') != std::string::npos;
    toml += "\"" + key + "\" = " + (list ? "[" + value + "]" : number || value == "true" || value == "false" ? value : "\"" + value + "\"") + "\n";
  }
  if (out.is_open()) {
    std::string header = provenance_comment("calibrate", &base, run);
    out.stream() << header << toml;
    out.commit();
  }
  const auto& feet = c.response.plant.feet;
  if (a.json) {
    nlohmann::json fj = nlohmann::json::array();
    for (const FootMotion& f : feet) fj.push_back({{"x_m", f.x_m}, {"amplitude_m", f.amplitude_m}, {"gamma", f.gamma}});
    nlohmann::json design = nlohmann::json::object();
    for (const auto& [key, value] : non_default_keys(c.design)) design[key] = value;
    const nlohmann::json j{{"key", c.key},
                           {"value", c.value},
                           {"previous", c.previous},
                           {"target", {{"quantity", target.name}, {"metres", target.metres}}},
                           {"amplitude_m", c.amplitude_m},
                           {"end_amplitude_m", measured_amplitude(c.design, parse_amplitude_target("end.amplitude", 1))},
                           {"centre_amplitude_m",
                            measured_amplitude(c.design, parse_amplitude_target("centre.amplitude", 1))},
                           {"feet", fj},
                           {"drive_frequency_hz", c.response.drive_frequency_hz},
                           {"design", design},
                           {"evaluations", c.evaluations},
                           {"provenance", provenance_json(&base, run)}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("%s = %.10g (was %.6g): %s = %.6g m (target %.6g m)\n", c.key.c_str(), c.value, c.previous,
              target.name.c_str(), c.amplitude_m, target.metres);
  std::printf("at %.3f kHz: ends %.4g m, centre %.4g m", c.response.drive_frequency_hz / 1e3,
              measured_amplitude(c.design, parse_amplitude_target("end.amplitude", 1)),
              measured_amplitude(c.design, parse_amplitude_target("centre.amplitude", 1)));
  for (std::size_t i = 0; i < feet.size(); ++i)
    std::printf("; foot %zu at %.2f mm %.4g m, Gamma %.1f", i, feet[i].x_m * 1e3, feet[i].amplitude_m, feet[i].gamma);
  std::printf("\n# the calibrated design, for --config%s:\n%s", a.out.empty() ? "" : (" (written to " + a.out + ")").c_str(),
              toml.c_str());
  return 0;
}

}  // namespace

void add_calibrate_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("calibrate",
                                 "solve damping.added_zeta (or drive.amplitude_scale, damping.zeta) so that a measured amplitude is reproduced");
  static CalibrateArgs args;
  args.design.add_to(*cmd);
  cmd->add_option("--target", args.target,
                  std::string("QUANTITY=METRES, QUANTITY one of ") + amplitude_target_names() +
                      " (the thesis' LDV: feet 0.45e-6, ends 3e-6, centre 0.17e-6)")
      ->required();
  cmd->add_option("--adjust", args.adjust, "the key solved: damping.added_zeta (the loss the device adds: transfers to a changed stator), drive.amplitude_scale (a bare factor on this design's amplitude) or damping.zeta")
      ->capture_default_str();
  cmd->add_option("--out", args.out, "also write the calibrated design keys to this TOML file (a --config)");
  cmd->add_flag("--json", args.json, "one JSON object instead of the text");
  add_force_flag(*cmd, args.force);
  cmd->callback([&action, cmd] { action = [cmd] { return run_calibrate(cmd, args); }; });
}

}  // namespace gallop::cli
