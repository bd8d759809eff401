#pragma once
// The one parser of range options: KEY=FROM:TO:COUNT (orbit's and basins' --vary,
// basins' --grid) and KEY=FROM:TO (basins' --range, continue's --vary and --vary2), with
// one set of messages. A shape error names the option; a bad part names the option and
// its key, and the part (FROM, TO, STEPS, N) as the option's syntax calls it.
#include <cstdint>
#include <string>
#include <string_view>

#include "gallop/analysis/orbit_diagram.hpp"

namespace gallop::cli {

struct RangeForm {
  const char* count_name = nullptr;  // "STEPS", "N"; nullptr: KEY=FROM:TO
  std::int64_t min_count = 1, max_count = 0;
  const char* example = "";          // a KEY=... that fits, for the shape error
};

// orbit --vary and basins --vary: KEY=FROM:TO:STEPS.
inline constexpr RangeForm vary_steps_form{"STEPS", 1, max_orbit_steps, "table.gamma=1:2:101"};

struct RangeText {
  std::string key;
  double from = 0, to = 0;
  std::int64_t count = 0;  // the form's count (0 without one)
};

// Throws InputError: the shape (option), a number that is not finite, a count that is
// not an integer or is outside [min_count, max_count] (option KEY).
RangeText parse_range_text(const std::string& option, const std::string& text, const RangeForm& form);

// KEY=FROM:TO:STEPS as an OrbitVary.
OrbitVary parse_orbit_vary(const std::string& option, const std::string& text, bool down);

// A finite number, a leading '+' allowed; else InputError(culprit, "WHAT 'S' is not a finite number").
double parse_finite(std::string_view s, const std::string& culprit, const char* what);

}  // namespace gallop::cli
