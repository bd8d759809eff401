#include "gallop/design/decimal_text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace gallop {

std::string shortest_decimal(double v) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, p);
}

std::string nice_decimal(double v, double tolerance) {
  char buf[64];
  for (int precision = 1; precision <= 17; ++precision) {
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision);
    double x = 0;
    std::from_chars(buf, p, x);
    if (std::abs(x - v) <= tolerance) return shortest_decimal(x);
  }
  return shortest_decimal(v);
}

std::string linear_step_text(double from, double to, std::int64_t i, std::int64_t steps) {
  const std::int64_t last = steps - 1;
  if (i <= 0 || last <= 0) return shortest_decimal(from);
  if (i >= last) return shortest_decimal(to);
  // Weighted mean rather than from + i * step: both ends exact, integer grids exact.
  const double w0 = static_cast<double>(last - i), w1 = static_cast<double>(i), n = static_cast<double>(last);
  const double x = (from * w0 + to * w1) / n;
  const double step = std::abs(to - from) / n;
  constexpr double noise = 4 * std::numeric_limits<double>::epsilon();
  return nice_decimal(x, std::min(noise * std::max(std::abs(from), std::abs(to)), 1e-3 * step));
}

}  // namespace gallop
