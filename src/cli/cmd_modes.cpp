// gallop modes: natural frequencies, nodes, and the feet's steady motion at the drive.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "simulate_json.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "provenance.hpp"
#include "gallop/beam/beam.hpp"

namespace gallop::cli {

void add_modes_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("modes", "natural frequencies, nodes, and the feet's amplitude, phase and Gamma");
  static DesignOptions design_opts;
  static bool json = false;
  design_opts.add_to(*cmd);
  cmd->add_flag("--json", json, "one JSON object instead of the table");
  cmd->callback([&action, cmd] {
    action = [cmd] {
      Design design = design_opts.build(*cmd);
      BeamResponse r = analyze(design);
      const Plant& p = r.plant;
      warn_drive_limits(design, r);
      if (json) {
        nlohmann::json modes = nlohmann::json::array();
        for (const auto& m : r.modes)
          modes.push_back({{"n", m.n}, {"frequency_hz", m.frequency_hz}, {"kind", to_string(m.kind)}, {"nodes_m", m.nodes_m}});
        nlohmann::json feet = nlohmann::json::array();
        for (const auto& f : p.feet)
          feet.push_back({{"x_m", f.x_m},
                          {"lever_m", f.lever_m},
                          {"amplitude_m", f.amplitude_m},
                          {"phase_rad", f.phase_rad},
                          {"gamma", f.gamma},
                          {"tangential_amplitude_m", f.tangential_amplitude_m},
                          {"tangential_phase_rad", f.tangential_phase_rad}});
        nlohmann::json j{{"modes", modes},
                         {"feet", feet},
                         {"drive_frequency_hz", r.drive_frequency_hz},
                         {"mass_kg", p.body.mass_kg},
                         {"com_x_m", p.body.com_x_m},
                         {"pitch_inertia_kgm2", p.body.pitch_inertia_kgm2},
                         {"stator", stator_json(design, r)},
                         {"provenance", provenance_json(&design)}};
        std::cout << j.dump(2) << "\n";
        return 0;
      }
      if (!r.modes.empty()) {
        std::printf("%3s %14s %8s  %s\n", "n", "frequency/kHz", "kind", "nodes/mm");
        for (const auto& m : r.modes) {
          std::printf("%3d %14.3f %8s ", m.n, m.frequency_hz / 1e3, to_string(m.kind));
          for (double x : m.nodes_m) std::printf(" %.3f", x * 1e3);
          std::printf("\n");
        }
        std::printf("\n");
      }
      std::printf("drive %.3f kHz;  body mass %.4g kg, centre of mass %.3f mm, pitch inertia %.4g kg m^2\n",
                  r.drive_frequency_hz / 1e3, p.body.mass_kg, p.body.com_x_m * 1e3, p.body.pitch_inertia_kgm2);
      std::printf("%5s %10s %14s %11s %10s %16s\n", "foot", "x/mm", "amplitude/um", "phase/rad", "Gamma", "tangential/um");
      for (size_t i = 0; i < p.feet.size(); ++i) {
        const auto& f = p.feet[i];
        std::printf("%5zu %10.3f %14.4f %11.4f %10.1f %16.4f\n", i, f.x_m * 1e3, f.amplitude_m * 1e6, f.phase_rad,
                    f.gamma, f.tangential_amplitude_m * 1e6);
      }
      return 0;
    };
  });
}

}  // namespace gallop::cli
