#include "gallop/analysis/validity.hpp"

#include <algorithm>
#include <cmath>

#include "gallop/engine/hertz_contact.hpp"

namespace gallop {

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
  return v;
}

double small_angle_margin(bool pitch, double max_pitch_run_rad, double small_angle_limit_rad) {
  if (!pitch) return ModelValidity::none;
  return 1.0 - std::fabs(max_pitch_run_rad) / small_angle_limit_rad;
}

}  // namespace gallop
