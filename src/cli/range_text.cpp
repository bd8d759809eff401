#include "range_text.hpp"

#include <charconv>
#include <cmath>
#include <vector>

#include "gallop/design/errors.hpp"

namespace gallop::cli {

double parse_finite(std::string_view s, const std::string& culprit, const char* what) {
  const std::string written(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double x = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size() || !std::isfinite(x))
    throw InputError(culprit, std::string(what) + " '" + written + "' is not a finite number");
  return x;
}

namespace {

std::int64_t parse_count(std::string_view s, const std::string& culprit, const RangeForm& form) {
  const std::string written(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  std::int64_t n = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
  if (s.empty() || p != s.data() + s.size() || ec == std::errc::invalid_argument)
    throw InputError(culprit, std::string(form.count_name) + " '" + written + "' is not an integer");
  if (ec == std::errc::result_out_of_range || n < form.min_count || n > form.max_count)
    throw InputError(culprit, std::string(form.count_name) + " " + written + " is out of range: must be in [" +
                                  std::to_string(form.min_count) + ", " + std::to_string(form.max_count) + "]");
  return n;
}

}  // namespace

RangeText parse_range_text(const std::string& option, const std::string& text, const RangeForm& form) {
  const std::string shape = form.count_name ? std::string("KEY=FROM:TO:") + form.count_name : "KEY=FROM:TO";
  const auto eq = text.find('=');
  std::vector<std::string_view> parts;
  if (eq != std::string::npos && eq > 0) {
    std::string_view rest = std::string_view(text).substr(eq + 1);
    for (;;) {
      const auto c = rest.find(':');
      parts.push_back(rest.substr(0, c));
      if (c == std::string_view::npos) break;
      rest.remove_prefix(c + 1);
    }
  }
  if (parts.size() != (form.count_name ? 3u : 2u))
    throw InputError(option, "'" + text + "' is not " + shape + " (e.g. " + form.example + ")");
  RangeText r;
  r.key = text.substr(0, eq);
  const std::string culprit = option + " " + r.key;
  r.from = parse_finite(parts[0], culprit, "FROM");
  r.to = parse_finite(parts[1], culprit, "TO");
  if (form.count_name) r.count = parse_count(parts[2], culprit, form);
  return r;
}

OrbitVary parse_orbit_vary(const std::string& option, const std::string& text, bool down) {
  const RangeText r = parse_range_text(option, text, vary_steps_form);
  OrbitVary v;
  v.key = r.key;
  v.from = r.from;
  v.to = r.to;
  v.steps = r.count;
  v.down = down;
  return v;
}

}  // namespace gallop::cli
