#include "gallop/analysis/validity.hpp"

#include <algorithm>
#include <cmath>

#include "gallop/engine/hertz_contact.hpp"

namespace gallop {

namespace {

void geometry(const Design& design, const BeamResponse& beam, ModelValidity& v) {
  const double length = design.stator.length;
  v.stator_length_m = length;
  v.patch_start_m = design.patch_start();
  v.patch_end_m = v.patch_start_m + design.pzt.length;
  for (const ModeInfo& m : beam.modes) {
    if (m.kind != ModeKind::bending) continue;
    if (m.nodes_m.size() == 2) {
      v.node_left_m = m.nodes_m[0];
      v.node_right_m = m.nodes_m[1];
      v.patch_node_offset_m =
          std::fmax(std::fabs(v.patch_start_m - v.node_left_m), std::fabs(v.patch_end_m - v.node_right_m));
    }
    break;  // the first bending mode only
  }
  for (int i = 0; i < v.feet; ++i) {
    const double x = beam.plant.feet[static_cast<std::size_t>(i)].x_m;
    const double margin = std::fmin(x, length - x);
    if (v.nearest_end_foot < 0 || margin < v.feet_end_margin_m) v.nearest_end_foot = i, v.feet_end_margin_m = margin;
  }
}

}  // namespace

ModelValidity model_validity(const Design& design, const BeamResponse& beam) {
  ModelValidity v;
  const Plant& plant = beam.plant;
  v.feet = static_cast<int>(std::min<std::size_t>(plant.feet.size(), max_feet));
  v.rigid_contact = design.contact.model == ContactModel::rigid;
  const double stiffness = contact_stiffness(design);
  const double weight = plant.body.mass_kg * plant.gravity;
  double lever[max_feet] = {};
  for (int i = 0; i < v.feet; ++i) lever[i] = plant.feet[static_cast<std::size_t>(i)].lever_m;
  const double to_ldv_voltage = design.drive.voltage != 0 ? ldv_drive_voltage / std::fabs(design.drive.voltage) : 0;
  v.crawler = design.model.kind == ModelKind::crawler;
  v.amplitude_calibrated = v.crawler && v.feet > 0;
  v.rigid_sink_ratio = 0;
  for (int i = 0; i < v.feet; ++i) {
    const double sink = static_indentation(static_weight_share(lever, v.feet, i) * weight, stiffness);
    const double amplitude = std::fabs(plant.feet[static_cast<std::size_t>(i)].amplitude_m);
    v.static_sink_m[i] = sink;
    v.amplitude_m[i] = amplitude;
    const double ratio = amplitude > 0 ? sink / amplitude : (sink > 0 ? INFINITY : 0.0);
    v.rigid_sink_ratio = std::fmax(v.rigid_sink_ratio, ratio);
    const double at_ldv = amplitude * to_ldv_voltage;
    v.amplitude_calibrated =
        v.amplitude_calibrated && at_ldv >= ldv_feet_amplitude_min_m && at_ldv <= ldv_feet_amplitude_max_m;
  }
  if (v.crawler) geometry(design, beam, v);
  return v;
}

double small_angle_margin(bool pitch, double max_pitch_run_rad, double small_angle_limit_rad) {
  if (!pitch) return ModelValidity::none;
  return 1.0 - std::fabs(max_pitch_run_rad) / small_angle_limit_rad;
}

}  // namespace gallop
