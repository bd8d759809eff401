#pragma once
// Where the model's premises hold, for one design (issue 27, docs/model.md "Which contact
// model applies"): the rigid floor's (the feet's static Hertz sink small against their
// vibration), the amplitude's calibration against the thesis' LDV scan, and, after a run,
// the small-angle pitch's margin. Numerics only: the CLI words the warnings.
#include <array>
#include <limits>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design.hpp"
#include "gallop/engine/contact_system.hpp"

namespace gallop {

// Above this ratio of static sink to vibration amplitude the rigid floor is not the
// device: a foot spends a large part of its stroke inside the floor's elastic range, and
// where the ratio reaches 1 it cannot leave the floor at all (docs/model.md).
inline constexpr double rigid_sink_limit = 0.5;
// The thesis' LDV scan at 30 V: feet 0.3-0.6 um (model.md s.7, "Amplitude").
inline constexpr double ldv_feet_amplitude_min_m = 0.3e-6, ldv_feet_amplitude_max_m = 0.6e-6;
inline constexpr double ldv_drive_voltage = 30.0;

struct ModelValidity {
  static constexpr double none = std::numeric_limits<double>::quiet_NaN();
  int feet = 0;
  // Each foot's Hertz sink (m) under its lever-rule share of the weight, on this floor
  // (contact.stiffness when set), and its vertical vibration amplitude (m, the beam's).
  std::array<double, max_feet> static_sink_m{none, none};
  std::array<double, max_feet> amplitude_m{none, none};
  double rigid_sink_ratio = none;  // the largest sink / amplitude over the feet (inf: a foot does not move)
  bool rigid_contact = false;      // contact.model = rigid
  // The crawler (the device); the table is the bouncing-ball abstraction whose floor is
  // rigid by definition: its ratio is reported, never held against it.
  bool crawler = false;
  // Crawler: every foot's amplitude, scaled linearly to 30 V, inside the LDV's 0.3-0.6 um
  // (whichever key calibrated it); false for the table.
  bool amplitude_calibrated = false;
  // The rigid engine runs where its premise fails.
  bool rigid_outside() const { return crawler && rigid_contact && !(rigid_sink_ratio <= rigid_sink_limit); }

  // Geometry (crawler): positions are absolute, so a changed stator.length moves neither the
  // feet nor the patch. The patch is meant to span the first bending mode's nodes (there the
  // bending moment changes sign, so a patch past a node drives against itself); the feet
  // keep clear of the ends.
  double stator_length_m = none;
  double patch_start_m = none, patch_end_m = none;
  double node_left_m = none, node_right_m = none;  // the first bending mode's two nodes (NaN: not two)
  double patch_node_offset_m = none;  // the larger of |patch start - left node|, |patch end - right node|
  int nearest_end_foot = -1;
  double feet_end_margin_m = none;    // the smallest distance of a foot to a stator end
  bool patch_off_nodes() const { return crawler && patch_node_offset_m > patch_node_tolerance * stator_length_m; }
  bool foot_near_end() const { return crawler && feet_end_margin_m < foot_end_margin * stator_length_m; }
  static constexpr double patch_node_tolerance = 0.02;  // of the length (nominal: 5e-5)
  static constexpr double foot_end_margin = 0.10;       // of the length (nominal: 0.175)
};

ModelValidity model_validity(const Design& design, const BeamResponse& beam);

// 1 - (largest |theta| of the run) / (small-angle bound): 1 at rest, 0 at the bound, below
// 0 past it (out_of_model); NaN heave-only.
double small_angle_margin(bool pitch, double max_pitch_run_rad, double small_angle_limit_rad);

}  // namespace gallop
