#pragma once
// The flat key space over Design (`stator.length`, `contact.restitution`, ...): the
// one place that knows every key's name, unit, meaning and physical range. Used by
// `--set KEY=VALUE`, `--config FILE.toml`, study files and `gallop params`.
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gallop/design/design.hpp"

namespace gallop {

struct KeyInfo {
  std::string name;
  std::string unit;
  std::string meaning;
  std::string default_value;  // as `--set` would accept it
};

// Every key, in a stable documented order, with the tool's defaults (device_design(),
// device.hpp).
std::vector<KeyInfo> design_keys();
bool is_design_key(std::string_view key);

// The keys whose value in `design` differs from the tool's default (device_design()), in
// the order of design_keys(), as (key, value in set_key syntax): what a
// run's provenance records as its non-default design.
std::vector<std::pair<std::string, std::string>> non_default_keys(const Design& design);

// Parse `value` into `key`. Throws InputError(key, reason) for an unknown key, an
// unparsable value, NaN or infinity. Range checks that involve other keys are left
// to validate(), so keys can be set in any order.
void set_key(Design& design, std::string_view key, std::string_view value);
// "KEY=VALUE" as given to --set; throws InputError naming the argument when malformed.
void set_assignment(Design& design, std::string_view assignment);
// The current value of `key` in the same syntax set_key accepts.
std::string get_key(const Design& design, std::string_view key);

// drive.frequency's and table.frequency's range: below 1 Hz a drive period outlasts any
// run's horizon and the feet's velocities sink into the engines' resolution.
inline constexpr double min_frequency_hz = 1, max_frequency_hz = 1e8;
// "must be in [1, 1e8] Hz", as the refusals say it.
std::string frequency_range_text();

// Checks every key against its physical range and the keys against each other
// (feet and patch on the stator, ...). Throws InputError naming the first culprit.
void validate(const Design& design);

// Keys whose check in validate() reads no other key and that set_key stores in their own
// field only: a value of such a key is valid in every design or in none, so a sweep
// validates each such axis value once instead of at every grid point. Every other key
// (the stator length with the patch and feet on it, drive.mode with model.modes, the
// floor preset with its constants, ...) is checked together with the others.
bool validated_alone(std::string_view key);

// Why `key` cannot change anything `design` computes (nullopt when it can): a table key
// on the crawler or a crawler key on the table, drive.mode under a set drive.frequency,
// feet.positions under feet.fractions, a compliant-only key with rigid contact, ...
// `deciding` lists the keys that make it so: a study that also varies one of those keeps
// the key as an axis. `key` may be a list element (feet.positions[1]).
struct KeyWithoutEffect {
  std::string reason;
  std::vector<std::string> deciding;
};
std::optional<KeyWithoutEffect> key_without_effect(const Design& design, std::string_view key);

// Resolved floor constants (preset unless overridden).
double floor_youngs_modulus(const Design& design);
double floor_poisson(const Design& design);
// The Coulomb coefficient of the feet on the floor: friction.coefficient, else the floor
// preset's.
double friction_coefficient(const Design& design);
// Whether friction and the body's surge are modelled for this design: a heave-only body,
// rigid or compliant contact (mu from friction.coefficient or the floor preset); heave +
// pitch when friction.coefficient is set, on a rigid floor or on a compliant one with
// contact.tangential=mindlin (the friction moment then couples into the vertical motion,
// so the floor preset's mu is not applied unasked).
// Otherwise friction.coefficient has no effect and no speed is reported.
bool friction_modelled(const Design& design);

}  // namespace gallop
