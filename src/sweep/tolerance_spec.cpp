#include "gallop/sweep/tolerance_spec.hpp"
#include "gallop/sweep/counter_random.hpp"

#include <charconv>
#include <cmath>

#include "gallop/design/decimal_text.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"

namespace gallop {

const char* to_string(ToleranceDesigns d) {
  switch (d) {
    case ToleranceDesigns::one_at_a_time: return "one_at_a_time";
    case ToleranceDesigns::corners: return "corners";
    case ToleranceDesigns::random: return "random";
  }
  return "?";
}

namespace {

// Uniform in [0, 1) from (seed, design, key), as the basin census draws its release states.
double design_uniform(std::uint64_t seed, std::int64_t design, std::size_t key) {
  return counter_uniform(seed, static_cast<std::uint64_t>(design) * 64 + key + 1);
}

bool number_text(const std::string& text, double& v) {
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  return !text.empty() && ec == std::errc() && p == text.data() + text.size() && std::isfinite(v);
}

}  // namespace

std::int64_t tolerance_designs(const ToleranceSpec& spec) {
  const auto k = static_cast<std::int64_t>(spec.keys.size());
  switch (spec.designs) {
    case ToleranceDesigns::one_at_a_time: return 2 * k;
    case ToleranceDesigns::corners: return std::int64_t{1} << k;
    case ToleranceDesigns::random: return spec.samples;
  }
  return 0;
}

std::vector<double> tolerance_offsets(const ToleranceSpec& spec, std::int64_t j) {
  std::vector<double> u(spec.keys.size(), 0.0);
  for (std::size_t k = 0; k < u.size(); ++k) {
    switch (spec.designs) {
      case ToleranceDesigns::one_at_a_time:
        if (static_cast<std::size_t>(j / 2) == k) u[k] = j % 2 == 0 ? 1.0 : -1.0;
        break;
      case ToleranceDesigns::corners: u[k] = (j >> k) & 1 ? 1.0 : -1.0; break;
      case ToleranceDesigns::random: u[k] = 2 * design_uniform(spec.seed, j, k) - 1; break;
    }
  }
  return u;
}

void perturbed_design(const Design& nominal, const ToleranceSpec& spec, std::int64_t j, Design& out) {
  out = nominal;
  const std::vector<double> u = tolerance_offsets(spec, j);
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (u[k] == 0) continue;
    const ToleranceKey& t = spec.keys[k];
    double v = 0;
    const std::string text = get_key(nominal, t.key);
    if (!number_text(text, v)) throw InputError(t.key, "'" + text + "' is not a number to perturb");
    set_key(out, t.key, shortest_decimal(v + u[k] * t.delta));
  }
}

std::string tolerance_key_problem(const Design& design, std::string_view key_text,
                                  const std::vector<std::string>& deciding_axes) {
  const std::string key(key_text);
  Design scratch = design;
  if (!is_design_key(key)) {
    try {
      set_key(scratch, key, "0");
    } catch (const InputError& e) {
      return e.reason();
    }
    return "unknown key";
  }
  if (const auto dead = key_without_effect(design, key)) {
    bool decided_by_an_axis = false;
    for (const std::string& d : dead->deciding)
      for (const std::string& a : deciding_axes) decided_by_an_axis = decided_by_an_axis || a == d;
    if (!decided_by_an_axis) return "has no effect here: " + dead->reason;
  }
  std::string text;
  try {
    text = get_key(design, key);
  } catch (const InputError& e) {
    return e.reason();
  }
  double v = 0;
  if (key == "feet.positions" || key == "feet.fractions")
    return "is a list (" + text + "): give each foot its own tolerance, " + key + "[0] = ..., " + key + "[1] = ...";
  if (text.empty()) return "is not set here (its value follows from other keys): set it in [fixed] to give it a tolerance";
  if (!number_text(text, v))
    return "is not numeric (its value here is '" + text + "'): a tolerance perturbs real-valued keys";
  try {
    set_key(scratch, key, shortest_decimal(v + 0.5));
  } catch (const InputError&) {
    return "takes whole numbers only (its value here is " + text + "): a tolerance perturbs real-valued keys";
  }
  return "";
}

}  // namespace gallop
