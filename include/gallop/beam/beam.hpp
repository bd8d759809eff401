#pragma once
// Beam layer entry point: a design in, its modes and the feet's steady motion out.
// Dispatches on model.kind (crawler | table) and model.beam (analytic | fe).
#include <string>
#include <vector>

#include "gallop/design/design.hpp"
#include "gallop/beam/plant.hpp"

namespace gallop {

enum class ModeKind { bending, axial };
inline const char* to_string(ModeKind k) { return k == ModeKind::bending ? "bending" : "axial"; }

struct ModeInfo {
  int n = 0;                      // 1-based, frequency order
  double frequency_hz = 0;
  ModeKind kind = ModeKind::bending;
  std::vector<double> nodes_m;    // zeros of the transverse mode shape inside (0, L)
};

struct BeamResponse {
  std::vector<ModeInfo> modes;    // empty for model.kind = table
  double drive_frequency_hz = 0;
  Plant plant;                    // feet motion at the drive frequency, and the body
};

// Validates the design first (validate(), design_keys.hpp: the same InputError); beyond
// that throws InputError only for what needs the computed modes (drive.mode beyond them,
// an FE mesh with fewer elastic modes than model.modes).
BeamResponse analyze(const Design& design);

}  // namespace gallop
