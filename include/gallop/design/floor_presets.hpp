#pragma once
// Floor materials: elastic constants from datasheets (compliant contact) and the
// friction coefficient against the steel feet.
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
};

inline const FloorPreset* find_floor_preset(std::string_view name) {
  for (const auto& p : floor_presets)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace gallop
