#include "simulate_json.hpp"

#include <cmath>
#include <cstdio>

#include "cli_stability.hpp"
#include "provenance.hpp"
#include "gallop/beam/stator_loading.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/design/design_keys.hpp"

namespace gallop::cli {

std::string friction_note(const Design&) {
  // friction_modelled() is false only for a pitching crawler without friction.coefficient
  // (compliant pitch with contact.tangential=rigid is refused before any run).
  return "with model.pitch=true friction acts only where friction.coefficient is set (its moment couples into the "
         "vertical motion)";
}

nlohmann::json json_value(const ColumnValue& value) {
  return std::visit(
      [](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::monostate>) return nlohmann::json(nullptr);
        else return nlohmann::json(v);  // a NaN double dumps as null
      },
      value);
}

void add_column_fields(nlohmann::json& j, const PointResult& point) {
  for (const OutputColumn& c : point_columns()) {
    if (c.in_json == InJson::no || c.in_json == InJson::stability) continue;
    const std::string key(c.json);
    if (!c.per_foot) {
      j[key] = json_value(c.value(point, 0));
      continue;
    }
    nlohmann::json feet = nlohmann::json::array();
    for (int foot = 0; foot < max_feet; ++foot) {
      const ColumnValue v = c.value(point, foot);
      if (!std::holds_alternative<std::monostate>(v)) feet.push_back(json_value(v));
    }
    if (!feet.empty() || c.in_json == InJson::yes) j[key] = feet;
    else if (c.in_json == InJson::null_if_none) j[key] = nullptr;
  }
}

nlohmann::json validity_json(const ModelValidity& v, const Design& design, const SimulationSummary& s) {
  nlohmann::json sink = nlohmann::json::array(), amplitude = nlohmann::json::array();
  for (int i = 0; i < v.feet; ++i) {
    sink.push_back(v.static_sink_m[i]);
    amplitude.push_back(v.amplitude_m[i]);
  }
  const double margin =
      small_angle_margin(design.model.pitch, s.max_pitch_run_rad, s.classification.options.small_angle_limit_rad);
  return {{"rigid_sink_ratio", v.rigid_sink_ratio},
          {"rigid_sink_limit", rigid_sink_limit},
          {"static_sink_m", sink},
          {"feet_amplitude_m", amplitude},
          {"contact_model", v.rigid_contact ? "rigid" : "compliant"},
          {"rigid_outside", v.rigid_outside()},
          {"small_angle_margin", std::isnan(margin) ? nlohmann::json(nullptr) : nlohmann::json(margin)},
          {"amplitude_calibrated", v.amplitude_calibrated},
          {"patch_node_offset_m", json_number(v.patch_node_offset_m)},
          {"patch_off_nodes", v.patch_off_nodes()},
          {"feet_end_margin_m", json_number(v.feet_end_margin_m)},
          {"foot_near_end", v.foot_near_end()}};
}

nlohmann::json stator_json(const Design& design, const BeamResponse& beam) {
  const StatorLoading s = stator_loading(design, beam.drive_frequency_hz);
  const bool crawler = design.model.kind == ModelKind::crawler;
  return {{"pzt_field_v_m", json_number(s.pzt_field_v_m)},
          {"pzt_field_limit_v_m", design.limits.pzt_field},
          {"peak_stress_pa", json_number(s.peak_stress_pa)},
          {"stator_stress_limit_pa", design.limits.stator_stress},
          {"drive_power_w", json_number(s.drive_power_w)},
          {"circuit_power_w", crawler ? json_number(circuit_input_power_w(design, beam.drive_frequency_hz))
                                      : nlohmann::json(nullptr)},
          {"power_input", design.power.input == InputPower::model ? "model" : "circuit"}};
}

nlohmann::json simulate_json(const Design& design, const BeamResponse& beam, const PointResult& point,
                             const nlohmann::json& run) {
  const SimulationSummary& s = point.run;
  const Classification& c = s.classification;
  const Classification& q = s.equations;
  nlohmann::json j{{"pattern_points", c.points},
                   {"chatter_impacts", s.chatter_impacts},
                   {"events", s.events},
                   {"replayed_events", s.replayed_events},
                   {"kept", s.kept},
                   {"small_angle_limit_rad", c.options.small_angle_limit_rad},
                   // What the small-angle equations did (the class itself unless
                   // out_of_model); lyapunov and floquet are of this motion.
                   {"equations", {{"class", to_string(q.motion)}, {"period", q.period}, {"cycles", q.cycles},
                                  {"pattern_points", q.points}, {"sticks", q.sticks}}},
                   {"simulated_s", s.simulated_s},
                   {"run_end", to_string(s.end)},
                   {"drive_frequency_hz", beam.drive_frequency_hz},
                   {"tolerance", {{"phase_rad", c.options.phase_tolerance}, {"velocity_relative", c.options.velocity_tolerance}}}};
  add_column_fields(j, point);
  // Friction: its coefficient, or why it is not modelled (pitch, compliant contact).
  if (friction_modelled(design)) j["friction_coefficient"] = friction_coefficient(design);
  else j["speed_note"] = friction_note(design);
  j["load_force_n"] = design.load.force;
  j["stator"] = stator_json(design, beam);
  add_stability_json(j, s);
  j["validity"] = validity_json(point.validity, design, s);
  j["provenance"] = provenance_json(&design, run);
  return j;
}

}  // namespace gallop::cli
