#include "gallop/sweep/output_columns.hpp"

#include <cmath>
#include <string>

#include "gallop/engine/run.hpp"

namespace gallop {
namespace {

using V = ColumnValue;

bool periodic(const PointResult& r) { return r.run.classification.motion == MotionClass::periodic; }

// Foot `foot`'s entry of a per-foot summary vector: nothing beyond the design's feet or
// where the summary has none (mean_indentation_m on a rigid floor, slip_fraction without
// friction).
V foot_of(const std::vector<double>& v, const PointResult& r, int foot) {
  return foot < r.feet && static_cast<std::size_t>(foot) < v.size() ? V(v[static_cast<std::size_t>(foot)]) : V();
}

constexpr OutputColumn point_table[] = {
    {"class", "text", false, "class", InJson::yes,
     "periodic, resting (rigid: every foot stuck for good), permanent_contact (compliant: the feet never leave the "
     "floor), chaotic, quasiperiodic, aperiodic, unsettled, out_of_model (pitch past the small-angle bound) or failed "
     "(the point threw; its other fields empty)",
     [](const PointResult& r, int) { return V(std::string(to_string(r.run.classification.motion))); }},
    {"period", "impacts", false, "period", InJson::yes,
     "P, a count (not seconds): impacts (and chatter-to-stick events) in the repeating pattern; 0 unless periodic",
     [](const PointResult& r, int) { return V(std::int64_t{periodic(r) ? r.run.classification.period : 0}); }},
    {"cycles", "drive periods", false, "cycles", InJson::yes,
     "K, a count (not seconds): drive periods the repeating pattern spans; 0 unless periodic",
     [](const PointResult& r, int) { return V(periodic(r) ? r.run.classification.cycles : std::int64_t{0}); }},
    // -inf: superstable (a heave-only sticking phase); out_of_model: the small-angle
    // equations' exponent, kept as computed.
    {"lyapunov", "1/section point", false, "lyapunov", InJson::stability,
     "largest Lyapunov exponent of the impact map per section point (-inf: superstable; empty: not computed)",
     [](const PointResult& r, int) { return r.run.lyapunov.computed ? V(r.run.lyapunov.per_point) : V(); }},
    {"floquet_modulus_max", "1", false, "floquet_modulus_max", InJson::stability,
     "largest Floquet multiplier modulus of a periodic orbit, or of a permanent contact's one-period orbit (below 1: "
     "stable; empty otherwise or not computed)",
     [](const PointResult& r, int) {
       const bool orbit = periodic(r) || r.run.classification.motion == MotionClass::permanent_contact;
       return orbit && r.run.floquet.computed ? V(r.run.floquet.max_modulus) : V();
     }},
    {"max_height_m", "m", false, "max_height_m", InJson::yes,
     "the body's highest point in the kept window above its resting height on a rigid floor",
     [](const PointResult& r, int) { return V(r.run.max_height_m); }},
    {"contact_fraction", "1", true, "contact_fraction", InJson::yes,
     "share of the kept window the foot is stuck (compliant contact: indenting the floor)",
     [](const PointResult& r, int foot) { return foot_of(r.run.contact_fraction, r, foot); }},
    {"gamma", "1", true, "gamma", InJson::yes, "the foot's peak vertical acceleration / g (the beam's steady response)",
     [](const PointResult& r, int foot) { return foot < r.feet ? V(r.gamma[static_cast<std::size_t>(foot)]) : V(); }},
    {"impacts", "count", false, "impacts", InJson::yes, "Newton impacts of the whole run (chatter tails not counted)",
     [](const PointResult& r, int) { return V(r.run.impacts); }},
    {"contact_force_mean_n", "N", true, "contact_force_mean_n", InJson::yes,
     "the foot's mean contact force over the kept window (total impulse / window)",
     [](const PointResult& r, int foot) { return foot_of(r.run.contact_force_mean_n, r, foot); }},
    {"contact_force_peak_n", "N", true, "contact_force_peak_n", InJson::yes,
     "the foot's peak contact force in the kept window (rigid: of the sticking force; impacts are impulses)",
     [](const PointResult& r, int foot) { return foot_of(r.run.contact_force_peak_n, r, foot); }},
    {"max_pitch_rad", "rad", false, "max_pitch_rad", InJson::yes, "largest |theta| in the kept window (0 heave-only)",
     [](const PointResult& r, int) { return V(r.run.max_pitch_rad); }},
    {"max_pitch_run_rad", "rad", false, "max_pitch_run_rad", InJson::yes,
     "largest |theta| of the whole run; past the small-angle bound the class is out_of_model",
     [](const PointResult& r, int) { return V(r.run.max_pitch_run_rad); }},
    {"sticks", "bool", false, "sticks", InJson::yes,
     "periodic and a foot sticks on the orbit (false otherwise, and always on a compliant floor)",
     [](const PointResult& r, int) { return V(periodic(r) && r.run.classification.sticks); }},
    {"unsettled_reason", "text", false, "unsettled_reason", InJson::yes,
     "unsettled: the bound that ended the run (max_events, max_periods, step_limit), few_points, contracting, slow or "
     "superstable; empty otherwise",
     [](const PointResult& r, int) { return V(unsettled_reason(r.run)); }},
    {"mean_indentation_m", "m", true, "mean_indentation_m", InJson::omit_if_none,
     "compliant contact: the foot's indentation of the floor averaged over the kept window (empty when rigid)",
     [](const PointResult& r, int foot) { return foot_of(r.run.mean_indentation_m, r, foot); }},
    {"speed_m_s", "m/s", false, "speed_m_s", InJson::yes,
     "friction: mean forward speed over the kept window, along the stator's +x (empty where not modelled)",
     [](const PointResult& r, int) { return V(r.run.speed_m_s); }},
    {"speed_stderr_m_s", "m/s", false, "speed_stderr_m_s", InJson::yes,
     "friction: standard error of speed_m_s (batch means over 16 stretches of the kept window)",
     [](const PointResult& r, int) { return V(r.run.speed_stderr_m_s); }},
    {"output_power_w", "W", false, "output_power_w", InJson::yes,
     "friction: the power delivered against the load, load.force x speed_m_s (0 without a load)",
     [](const PointResult& r, int) { return V(r.run.output_power_w); }},
    {"output_power_stderr_w", "W", false, "output_power_stderr_w", InJson::yes,
     "friction: standard error of output_power_w (|load.force| x speed_stderr_m_s)",
     [](const PointResult& r, int) { return V(r.run.output_power_stderr_w); }},
    {"input_power_w", "W", false, "input_power_w", InJson::yes,
     "the drive's input power (power.input: model, the patch's work on the modes; circuit, the thesis' equivalent "
     "circuit)",
     [](const PointResult& r, int) { return V(r.run.input_power_w); }},
    {"efficiency", "1", false, "efficiency", InJson::yes, "output_power_w / input_power_w",
     [](const PointResult& r, int) { return V(r.run.efficiency); }},
    {"slip_fraction", "1", true, "slip_fraction", InJson::null_if_none,
     "friction: share of the foot's persistent contact spent sliding (empty: never in persistent contact)",
     [](const PointResult& r, int foot) { return foot_of(r.run.slip_fraction, r, foot); }},
    {"gait_repeats", "bool", false, "", InJson::no,
     "friction, periodic: the surge velocity repeats with the vertical motion (empty otherwise)",
     [](const PointResult& r, int) {
       return periodic(r) && !std::isnan(r.run.speed_m_s) ? V(r.run.classification.gait_repeats) : V();
     }},
    // Sticking orbits by what does not depend on the solver (classify.hpp).
    {"sticks_per_pattern", "count", false, "sticks_per_pattern", InJson::yes,
     "periodic: sticks in the repeating pattern, a chatter run summed to its stick counted once (0 otherwise)",
     [](const PointResult& r, int) { return V(std::int64_t{periodic(r) ? r.run.classification.sticks_per_pattern : 0}); }},
    {"resolved_impacts", "impacts", false, "resolved_impacts", InJson::yes,
     "periodic: impacts in the pattern outside the chatter runs that end in a stick (P without the solver's chatter "
     "count; 0 otherwise)",
     [](const PointResult& r, int) { return V(std::int64_t{periodic(r) ? r.run.classification.resolved_impacts : 0}); }},
    // The window used (docs/windows.md).
    {"window_transient_points", "count", false, "window_transient_points", InJson::yes,
     "section points discarded as the transient",
     [](const PointResult& r, int) { return V(r.run.window.transient_points); }},
    {"window_transient_periods", "periods", false, "window_transient_periods", InJson::yes,
     "drive periods the transient spanned (fractional)", [](const PointResult& r, int) { return V(r.run.window.transient_periods); }},
    {"window_transient_rule", "text", false, "window_transient_rule", InJson::yes,
     "what ended the transient: fixed (--transient/--impacts), mser5, periodic, max_transient, run_ended or contact "
     "(the feet stayed on the floor a checkpoint interval: permanent contact)",
     [](const PointResult& r, int) { return V(std::string(to_string(r.run.window.transient_rule))); }},
    {"window_kept_points", "count", false, "window_kept_points", InJson::yes, "section points kept and classified",
     [](const PointResult& r, int) { return V(r.run.window.kept_points); }},
    {"window_kept_periods", "periods", false, "window_kept_periods", InJson::yes,
     "drive periods the kept window spanned (fractional)", [](const PointResult& r, int) { return V(r.run.window.kept_periods); }},
    {"window_kept_rule", "text", false, "window_kept_rule", InJson::yes,
     "what ended the kept window: fixed, periodic, converged (class and speed error), max_impacts, max_contact (a "
     "permanent contact's 256 checkpoints) or run_ended",
     [](const PointResult& r, int) { return V(std::string(to_string(r.run.window.kept_rule))); }},
    {"rigid_sink_ratio", "1", false, "", InJson::no,
     "the feet's static Hertz sink on this floor (lever-rule share of the weight) over their vibration amplitude, the "
     "largest over the feet; above 0.5 the rigid floor is not the device (simulate --json: validity)",
     [](const PointResult& r, int) { return V(r.validity.rigid_sink_ratio); }},
    {"rigid_outside", "bool", false, "", InJson::no,
     "the point ran the rigid floor where rigid_sink_ratio is above 0.5 (contact.model=compliant applies there)",
     [](const PointResult& r, int) { return V(r.validity.rigid_outside()); }},
};

constexpr OutputColumn basin_table[] = {
    {"attractors", "count", false, "", InJson::no, "[basins]: distinct attractors the release states reached",
     [](const PointResult& r, int) { return V(std::int64_t{r.basins.attractors}); }},
    {"periodic_fraction", "1", false, "", InJson::no, "[basins]: share of release states that end periodic",
     [](const PointResult& r, int) { return V(r.basins.periodic_fraction); }},
    {"top_fraction", "1", false, "", InJson::no, "[basins]: share of release states reaching the commonest attractor",
     [](const PointResult& r, int) { return V(r.basins.top_fraction); }},
    {"top_class", "text", false, "", InJson::no, "[basins]: the commonest attractor's class",
     [](const PointResult& r, int) { return V(std::string(to_string(r.basins.top_class))); }},
    {"top_period", "impacts", false, "", InJson::no, "[basins]: the commonest attractor's P (impacts, a count)",
     [](const PointResult& r, int) { return V(std::int64_t{r.basins.top_period}); }},
    {"top_cycles", "drive periods", false, "", InJson::no, "[basins]: the commonest attractor's K (drive periods, a count)",
     [](const PointResult& r, int) { return V(r.basins.top_cycles); }},
    {"chaotic_fraction", "1", false, "", InJson::no, "[basins]: share of release states that end chaotic",
     [](const PointResult& r, int) { return V(r.basins.chaotic_fraction); }},
    {"speed_min_m_s", "m/s", false, "", InJson::no, "[basins], friction: the least mean speed over the release states",
     [](const PointResult& r, int) { return V(r.basins.speed_min_m_s); }},
    {"speed_mean_m_s", "m/s", false, "", InJson::no, "[basins], friction: the mean speed over the release states",
     [](const PointResult& r, int) { return V(r.basins.speed_mean_m_s); }},
    {"speed_max_m_s", "m/s", false, "", InJson::no, "[basins], friction: the greatest mean speed over the release states",
     [](const PointResult& r, int) { return V(r.basins.speed_max_m_s); }},
};

constexpr OutputColumn tolerance_table[] = {
    {"tolerance_speed_min_m_s", "m/s", false, "", InJson::no,
     "[tolerance], friction: the least mean speed over the point and its perturbed designs",
     [](const PointResult& r, int) { return V(r.tolerance.speed_min_m_s); }},
    {"tolerance_speed_max_m_s", "m/s", false, "", InJson::no,
     "[tolerance], friction: the greatest mean speed over the point and its perturbed designs",
     [](const PointResult& r, int) { return V(r.tolerance.speed_max_m_s); }},
    {"tolerance_class_kept", "1", false, "", InJson::no,
     "[tolerance]: share of the perturbed designs whose class is the point's (periodic: the same P and K)",
     [](const PointResult& r, int) { return V(r.tolerance.class_kept); }},
    {"tolerance_designs", "count", false, "", InJson::no, "[tolerance]: perturbed designs run at the point",
     [](const PointResult& r, int) { return V(r.tolerance.designs); }},
};

// Every name an enum's to_string gives (its switch is the single list; "?" past the last).
template <class Enum>
std::vector<std::string> enum_names() {
  std::vector<std::string> names;
  for (int i = 0; i < 256; ++i)
    if (const std::string n = to_string(static_cast<Enum>(i)); n != "?") names.push_back(n);
  return names;
}

// A point on which every accessor returns a value (two feet, periodic, stability computed,
// friction and compliant summaries filled): field_kind reads the alternative off it.
PointResult probe_point() {
  PointResult r;
  r.feet = max_feet;
  r.gamma.fill(1);
  SimulationSummary& s = r.run;
  s.classification.motion = MotionClass::periodic;
  s.lyapunov.computed = s.floquet.computed = true;
  s.lyapunov.per_point = s.floquet.max_modulus = s.speed_m_s = s.speed_stderr_m_s = 0;
  for (std::vector<double>* v : {&s.contact_fraction, &s.contact_force_mean_n, &s.contact_force_peak_n,
                                 &s.mean_indentation_m, &s.slip_fraction})
    v->assign(max_feet, 0.0);
  return r;
}

}  // namespace

FieldKind field_kind(const OutputColumn& column) {
  static const PointResult probe = probe_point();
  const ColumnValue v = column.value(probe, 0);
  if (std::holds_alternative<double>(v)) return FieldKind::real;
  if (std::holds_alternative<std::int64_t>(v)) return FieldKind::integer;
  if (std::holds_alternative<bool>(v)) return FieldKind::flag;
  return FieldKind::word;
}

std::vector<std::string> column_words(const OutputColumn& column) {
  if (column.name == "class" || column.name == "top_class") {
    std::vector<std::string> words = enum_names<MotionClass>();
    if (column.name == "class") words.emplace_back(failed_class);
    return words;
  }
  if (column.name == "unsettled_reason") {
    // unsettled_reason(): a bound that ended the run names the bound (RunEnd, except
    // observer: the run completed), any other reason itself (none: "").
    std::vector<std::string> words;
    for (const std::string& w : enum_names<UnsettledReason>())
      if (w != to_string(UnsettledReason::run_ended)) words.push_back(w);
    for (const std::string& w : enum_names<RunEnd>())
      if (w != to_string(RunEnd::observer)) words.push_back(w);
    return words;
  }
  if (column.name == "window_transient_rule" || column.name == "window_kept_rule") return enum_names<WindowRule>();
  return {};
}

std::span<const OutputColumn> point_columns() { return point_table; }
std::span<const OutputColumn> basin_columns() { return basin_table; }
std::span<const OutputColumn> tolerance_columns() { return tolerance_table; }

int field_count(std::span<const OutputColumn> columns) {
  int n = 0;
  for (const OutputColumn& c : columns) n += c.per_foot ? max_feet : 1;
  return n;
}

std::string field_name(const OutputColumn& column, int foot) {
  std::string name(column.name);
  if (column.per_foot) {  // two appends: GCC 12 warns (-Wrestrict, falsely) on "_" + std::string
    name += '_';
    name += std::to_string(foot);
  }
  return name;
}

}  // namespace gallop
