// gallop params: every design key with its default, unit and meaning.
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "provenance.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/floor_presets.hpp"
#include <nlohmann/json.hpp>

namespace gallop::cli {

void add_params_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("params", "list every design key with its default, unit and meaning");
  static bool json = false;
  cmd->add_flag("--json", json, "one JSON object instead of the table");
  cmd->callback([&action] {
    action = [] {
      auto keys = design_keys();
      if (json) {
        nlohmann::json j = nlohmann::json::array();
        for (const auto& k : keys)
          j.push_back({{"key", k.name}, {"default", k.default_value}, {"unit", k.unit}, {"meaning", k.meaning}});
        nlohmann::json floors = nlohmann::json::array();
        for (const auto& f : floor_presets)
          floors.push_back({{"material", f.name}, {"youngs_modulus_pa", f.youngs_modulus}, {"poisson", f.poisson}, {"source", f.source}});
        std::cout << nlohmann::json{{"keys", j}, {"floor_presets", floors}, {"provenance", provenance_json(nullptr)}}.dump(2) << "\n";
        return 0;
      }
      std::cout << std::left << std::setw(24) << "key" << std::setw(22) << "default" << std::setw(9) << "unit"
                << "meaning\n";
      for (const auto& k : keys) {
        std::string def = k.default_value.empty() ? "(unset)" : k.default_value;
        std::cout << std::setw(24) << k.name << std::setw(22) << def + " " << std::setw(9) << k.unit << k.meaning << "\n";
      }
      std::cout << "\nfloor.material presets (SI):\n";
      for (const auto& f : floor_presets)
        std::cout << "  " << std::setw(10) << f.name << " E = " << std::setw(8) << f.youngs_modulus << " nu = "
                  << std::setw(5) << f.poisson << "  " << f.source << "\n";
      std::cout << "\nSet keys with --set KEY=VALUE or --config FILE.toml ([stator] length = 0.028).\n";
      return 0;
    };
  });
}

}  // namespace gallop::cli
