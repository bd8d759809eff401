#pragma once
// Floor materials for the compliant contact: elastic constants from datasheets.
#include <string_view>

namespace gallop {

struct FloorPreset {
  std::string_view name;
  double youngs_modulus;  // Pa
  double poisson;         // -
  std::string_view source;
};

// Room-temperature values; polymers vary by grade, so every value is overridable.
inline constexpr FloorPreset floor_presets[] = {
    {"delrin", 3.1e9, 0.35, "DuPont Delrin 100 acetal homopolymer datasheet (tensile modulus 3.1 GPa)"},
    {"nylon", 2.9e9, 0.39, "DuPont Zytel 101 nylon 6/6 datasheet, dry as moulded (2.9 GPa)"},
    {"plexiglas", 3.3e9, 0.37, "Evonik PLEXIGLAS GS cast PMMA datasheet (3.3 GPa)"},
    {"steel", 200e9, 0.29, "AISI 1018 carbon steel, ASM handbook (200 GPa)"},
};

inline const FloorPreset* find_floor_preset(std::string_view name) {
  for (const auto& p : floor_presets)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace gallop
