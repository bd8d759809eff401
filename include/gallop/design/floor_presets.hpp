#pragma once
// Floor materials: elastic constants from datasheets (compliant contact) and the
// friction coefficient against the steel feet.
#include <string>
#include <string_view>

namespace gallop {

struct FloorPreset {
  std::string_view name;
  double youngs_modulus;  // Pa
  double poisson;         // -
  std::string_view source;
  double friction;        // Coulomb coefficient against the stator's steel feet, -
  std::string_view friction_source;
};

// Room-temperature values; polymers vary by grade, so every value is overridable.
inline constexpr FloorPreset floor_presets[] = {
    {"delrin", 3.1e9, 0.35, "DuPont Delrin 100 acetal homopolymer datasheet (tensile modulus 3.1 GPa)", 0.25,
     "thesis Paper II Table 4 (tilt test)"},
    {"nylon", 2.9e9, 0.39, "DuPont Zytel 101 nylon 6/6 datasheet, dry as moulded (2.9 GPa)", 0.30,
     "thesis Paper II Table 4 (tilt test)"},
    {"plexiglas", 3.3e9, 0.37, "Evonik PLEXIGLAS GS cast PMMA datasheet (3.3 GPa)", 0.50,
     "thesis Paper II Table 4 (tilt test)"},
    {"steel", 200e9, 0.29, "AISI 1018 carbon steel, ASM handbook (200 GPa)", 0.57,
     "CRC Handbook of Chemistry and Physics, coefficients of friction: mild steel on mild steel, dry, sliding"},
    // The thesis' contact plates (its duty cycles were measured on them: Paper II s.7).
    {"copper", 117e9, 0.34,
     "C11000 electrolytic tough pitch copper, Copper Development Association datasheet (17,000 ksi = 117 GPa); "
     "Poisson 0.34, ASM handbook",
     0.36, "CRC Handbook of Chemistry and Physics, coefficients of friction: copper on mild steel, dry, sliding"},
    // The very smooth surface the reverse drive was measured on (Paper II s.7).
    {"graphite", 10e9, 0.2,
     "fine-grain isostatic graphite (e.g. Toyo Tanso IG-11 datasheet: 9.8 GPa); Poisson 0.2, typical of polycrystalline "
     "graphite",
     0.1, "CRC Handbook of Chemistry and Physics, coefficients of friction: graphite on steel, dry"},
};

// "delrin | nylon | ..." with `separator` between the names, in the table's order.
inline std::string floor_preset_names(std::string_view separator) {
  std::string names;
  for (const auto& p : floor_presets) {
    if (!names.empty()) names += separator;
    names += p.name;
  }
  return names;
}

inline const FloorPreset* find_floor_preset(std::string_view name) {
  for (const auto& p : floor_presets)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace gallop
