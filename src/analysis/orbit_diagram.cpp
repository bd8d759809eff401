#include "gallop/analysis/orbit_diagram.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"

namespace gallop {
namespace {

std::string shortest(double v) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, p);
}

// The shortest decimal within `tolerance` of v.
std::string nice_decimal(double v, double tolerance) {
  char buf[64];
  for (int precision = 1; precision <= 17; ++precision) {
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision);
    double x = 0;
    std::from_chars(buf, p, x);
    if (std::abs(x - v) <= tolerance) return shortest(x);
  }
  return shortest(v);
}

bool accepts(const std::string& key, const char* text, std::string* read_back = nullptr) {
  Design d;
  try {
    set_key(d, key, text);
    if (read_back) *read_back = get_key(d, key);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace

bool is_numeric_key(const std::string& key) {
  if (!is_design_key(key)) return false;
  std::string back;
  // A number reads back as itself (a boolean reads "true"; a name is refused) and a
  // list of two is refused (list keys take one too).
  return accepts(key, "1", &back) && back == "1" && !accepts(key, "1,2");
}

std::string orbit_value_text(const OrbitVary& v, std::int64_t i) {
  const std::int64_t last = v.steps - 1;
  if (v.down) i = last - i;
  if (i <= 0 || last <= 0) return shortest(v.from);
  if (i >= last) return shortest(v.to);
  // Weighted mean: both ends exact; noise a few ulps, far below a step.
  const double w0 = static_cast<double>(last - i), w1 = static_cast<double>(i), n = static_cast<double>(last);
  const double x = (v.from * w0 + v.to * w1) / n;
  const double step = std::abs(v.to - v.from) / n;
  constexpr double noise = 4 * std::numeric_limits<double>::epsilon();
  return nice_decimal(x, std::min(noise * std::max(std::abs(v.from), std::abs(v.to)), 1e-3 * step));
}

void check_orbit_vary(const Design& base, const OrbitVary& v) {
  if (!is_design_key(v.key)) throw InputError(v.key, "unknown design key (gallop params lists them)");
  if (!is_numeric_key(v.key)) throw InputError(v.key, "is not a numeric key: an orbit diagram varies one number");
  if (v.steps < 1) throw InputError(v.key, "steps = " + std::to_string(v.steps) + " must be >= 1");
  if (v.steps > max_orbit_steps)
    throw InputError(v.key, "steps = " + std::to_string(v.steps) + " exceeds the limit " + std::to_string(max_orbit_steps));
  if (!std::isfinite(v.from) || !std::isfinite(v.to)) throw InputError(v.key, "the range bounds must be finite numbers");
  Design d = base;
  for (std::int64_t i = 0; i < v.steps; ++i) {
    const std::string text = orbit_value_text(v, i);
    try {
      set_key(d, v.key, text);
      validate(d);
    } catch (const InputError& e) {
      // Another key refused (pzt.length for a shorter stator) is named; the varied key is the culprit already.
      throw InputError(v.key, "value " + text + " (step " + std::to_string(i + 1) + " of " + std::to_string(v.steps) +
                                  ") is rejected: " + (e.culprit() == v.key ? e.reason() : std::string(e.what())));
    }
  }
}

State continuation_state(const State& s, const Plant& plant, bool pitch) {
  State out;
  out.time = SimTime{0, s.time.phase};
  out.body = s.body;
  if (!pitch) out.body.pitch = out.body.pitch_rate = 0;
  // Every foot free; no foot below the floor.
  double lowest = std::numeric_limits<double>::infinity();
  for (const FootMotion& f : plant.feet) {
    const double lever = pitch ? f.lever_m : 0.0;
    const double gap = out.body.height + lever * out.body.pitch + f.amplitude_m * std::sin(out.time.phase + f.phase_rad);
    lowest = std::min(lowest, gap);
  }
  if (lowest < 0) out.body.height -= lowest;
  return out;
}

std::int64_t orbit_diagram(const Design& base, const OrbitVary& vary, const SimulateOptions& options,
                           const OrbitStepCallback& on_step, const OrbitEventTap& tap) {
  check_orbit_vary(base, vary);
  SimulateOptions o = options;
  o.initial.reset();
  Design d = base;
  std::int64_t done = 0;
  for (std::int64_t i = 0; i < vary.steps; ++i) {
    OrbitStep step;
    step.index = i;
    step.value_text = orbit_value_text(vary, i);
    set_key(d, vary.key, step.value_text);
    std::from_chars(step.value_text.data(), step.value_text.data() + step.value_text.size(), step.value);
    const BeamResponse beam = analyze(d);
    if (i > 0) {
      Plant plant = beam.plant;
      const bool pitch = d.model.pitch && d.model.kind == ModelKind::crawler;
      o.initial = continuation_state(*o.initial, plant, pitch);
    }
    EventTap step_tap;
    const double omega = beam.plant.omega_rad_s;
    if (tap) step_tap = [&tap, i, &step, omega](const Event& ev) { tap(i, step.value_text, omega, ev); };
    step.summary = simulate(d, beam, o, step_tap);
    o.initial = step.summary.final_state;
    ++done;
    if (on_step && !on_step(step)) break;
  }
  return done;
}

}  // namespace gallop
