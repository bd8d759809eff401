#include "gallop/analysis/orbit_diagram.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "gallop/beam/beam.hpp"
#include "gallop/design/decimal_text.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"

namespace gallop {
namespace {

bool accepts(const Design& on, const std::string& key, const char* text, std::string* read_back = nullptr) {
  Design d = on;
  try {
    set_key(d, key, text);
    if (read_back) *read_back = get_key(d, key);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace

bool is_numeric_key(const std::string& key, const Design& on) {
  if (!is_design_key(key)) return false;
  std::string back;
  // A number reads back as itself (a boolean reads "true"; a name is refused) and a
  // list of two is refused (list keys take one too).
  return accepts(on, key, "1", &back) && back == "1" && !accepts(on, key, "1,2");
}

std::string orbit_value_text(const OrbitVary& v, std::int64_t i) {
  return linear_step_text(v.from, v.to, v.down ? v.steps - 1 - i : i, v.steps);
}

namespace {

// The key of a --vary: a numeric design key that can change something in `base`.
void check_vary_key(const Design& base, const std::string& key) {
  if (!is_design_key(key)) throw InputError(key, "unknown design key (gallop params lists them)");
  (void)get_key(base, key);  // a list element the design lacks (feet.positions[2]) says so
  if (!is_numeric_key(key, base)) throw InputError(key, "is not a numeric key: an orbit diagram varies one number");
  if (const auto dead = key_without_effect(base, key))
    throw InputError(key, "varying it cannot change anything: " + dead->reason);
}

// `d` with `key` at `text` passes validate() and, with `derived`, analyze()'s checks of the
// derived quantities (the drive frequency a mode gives, the feet's amplitudes). `at` says
// which value it is in the refusal ("value 1e-12 (step 3 of 3)", "TO 1e-12").
void check_vary_value(Design& d, const std::string& key, const std::string& text, const std::string& at, bool derived) {
  try {
    set_key(d, key, text);
    validate(d);
    if (derived) (void)analyze(d);
  } catch (const InputError& e) {
    // Another key refused (pzt.length for a shorter stator) is named; the varied key is the culprit already.
    throw InputError(key, at + " is rejected: " + (e.culprit() == key ? e.reason() : std::string(e.what())));
  }
}

}  // namespace

void check_orbit_vary(const Design& base, const OrbitVary& v) {
  check_vary_key(base, v.key);
  if (v.steps < 1 || v.steps > max_orbit_steps)
    throw InputError(v.key, "steps = " + std::to_string(v.steps) + " is out of range: must be in [1, " +
                                std::to_string(max_orbit_steps) + "]");
  if (!std::isfinite(v.from) || !std::isfinite(v.to)) throw InputError(v.key, "the range bounds must be finite numbers");
  Design d = base;
  for (std::int64_t i = 0; i < v.steps; ++i) {
    const std::string text = orbit_value_text(v, i);
    const bool end = i == 0 || i == v.steps - 1;
    check_vary_value(d, v.key, text,
                     "value " + text + " (step " + std::to_string(i + 1) + " of " + std::to_string(v.steps) + ")", end);
  }
}

void check_vary_interval(const Design& base, const std::string& key, double from, double to) {
  check_vary_key(base, key);
  if (!std::isfinite(from) || !std::isfinite(to)) throw InputError(key, "the range bounds must be finite numbers");
  Design d = base;
  for (const auto& [name, value] : {std::pair{"FROM ", from}, std::pair{"TO ", to}}) {
    const std::string text = shortest_decimal(value);
    check_vary_value(d, key, text, name + text, true);
  }
}

State continuation_state(const State& s, const ContactSystem& system) {
  State out;
  out.time = SimTime{0, s.time.phase};
  out.body = s.body;
  if (!system.pitch) out.body.pitch = out.body.pitch_rate = 0;
  // Every foot free; no foot below the floor.
  const double sp = std::sin(out.time.phase), cp = std::cos(out.time.phase);
  double lowest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < system.feet; ++i) lowest = std::min(lowest, system.gap(out.body, i, sp, cp));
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
    if (i > 0) o.initial = continuation_state(*o.initial, contact_system(d, beam));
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
