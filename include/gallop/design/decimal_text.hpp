#pragma once
// Key values as text: the shortest decimal that reads back to the same double, and the
// decimals of an equally spaced range (a computed grid value carries rounding noise of
// ~1e-16 relative; the user wrote decimals, and the output should show theirs).
#include <cstdint>
#include <string>

namespace gallop {

// Shortest text that reads back to the same double (std::to_chars: locale independent).
std::string shortest_decimal(double v);
// The shortest decimal within `tolerance` of v.
std::string nice_decimal(double v, double tolerance);
// Step i of `steps` equally spaced values from `from` to `to`: both ends exactly as
// given, between them the weighted mean as the shortest decimal within its rounding
// (a few ulps, and far below a step).
std::string linear_step_text(double from, double to, std::int64_t i, std::int64_t steps);

}  // namespace gallop
