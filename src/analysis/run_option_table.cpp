#include "gallop/analysis/run_option_table.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "gallop/design/decimal_text.hpp"

namespace gallop {
namespace {

constexpr std::int64_t max_count = 1'000'000'000LL;
constexpr double unbounded = std::numeric_limits<double>::infinity();

RunOption count(const char* name, const char* flag, const char* help, std::int64_t SimulateOptions::*field,
                std::int64_t lo, std::int64_t hi, const char* note = "") {
  RunOption o{name, flag, "N", "", help, RunOption::Type::count};
  o.count_field = field;
  o.min_count = lo;
  o.max_count = hi;
  o.limit_note = note;
  return o;
}

RunOption adaptive(RunOption o) {
  o.adaptive_only = true;
  return o;
}

// A count that is "auto" unless given: the window's.
RunOption window_count(const char* name, const char* flag, const char* help, std::int64_t SimulateOptions::*field,
                       std::int64_t lo, std::int64_t hi, const char* note = "") {
  RunOption o = count(name, flag, help, field, lo, hi, note);
  o.automatic = true;
  return o;
}

RunOption real(const char* name, const char* flag, const char* value_name, const char* help,
               double SimulateOptions::*field, double hi) {
  RunOption o{name, flag, value_name, "", help, RunOption::Type::real};
  o.real_field = field;
  o.adaptive_only = true;
  o.min_real = 0;
  o.max_real = hi;
  o.min_open = true;
  return o;
}

RunOption classify_count(const char* name, const char* help, int ClassifyOptions::*field, std::int64_t lo,
                         std::int64_t hi) {
  RunOption o{name, nullptr, "N", "", help, RunOption::Type::count};
  o.classify_count_field = field;
  o.min_count = lo;
  o.max_count = hi;
  return o;
}

RunOption classify_real(const char* name, const char* flag, const char* value_name, const char* unit,
                        const char* help, double ClassifyOptions::*field, double hi) {
  RunOption o{name, flag, value_name, unit, help, RunOption::Type::real};
  o.classify_real_field = field;
  o.min_real = 0;
  o.max_real = hi;
  o.min_open = true;
  return o;
}

// Kept-window memory: simulate.hpp's max_kept_points.
const std::string& impacts_note() {
  static const std::string note = " (the kept window is held in memory, up to " +
                                  std::to_string(kept_window_bytes_per_point) + " B a point, capped at 1 GiB)";
  return note;
}

const std::array<RunOption, 12>& table() {
  static const std::array<RunOption, 12> options{
      window_count("transient", "--transient",
                   "section points (impacts, sticks) discarded first (auto: until MSER-5 finds the section "
                   "stationary; a number: a fixed window, impacts 200 unless given)",
                   &SimulateOptions::transient, 0, max_count),
      window_count("impacts", "--impacts",
                   "section points kept and classified (auto: until the class and the speed's error converge or "
                   "the orbit repeats; a number: a fixed window, transient 200 unless given)",
                   &SimulateOptions::impacts, 1, max_kept_points, impacts_note().c_str()),
      adaptive(count("max_transient", "--max-transient", "adaptive window: bound on the transient, section points",
                     &SimulateOptions::max_transient, 1, max_count)),
      adaptive(count("max_impacts", "--max-impacts", "adaptive window: bound on the kept window, section points",
                     &SimulateOptions::max_impacts, 1, max_kept_points, impacts_note().c_str())),
      real("speed_tolerance", "--speed-tolerance", "REL",
           "adaptive window: the kept window ends once the speed's standard error is within this share of it",
           &SimulateOptions::speed_tolerance, 1),
      count("max_events", "--max-events", "bound on events (0: 8 x (transient + impacts) + 1000)",
            &SimulateOptions::max_events, 0, 10 * max_count),
      count("max_periods", "--max-periods",
            "bound on simulated drive periods (0: 1e5 per requested point, at least 1e8)",
            &SimulateOptions::max_periods, 0, 1000 * max_count),
      classify_count("max_period", "classifier: longest pattern searched, in points", &ClassifyOptions::max_period, 1,
                     4096),
      classify_count("repeats", "classifier: times the pattern must repeat at the end of the window",
                     &ClassifyOptions::repeats, 1, 1000),
      classify_real("phase_tolerance", nullptr, "RAD", "", "classifier: rad on omega t mod 2 pi",
                    &ClassifyOptions::phase_tolerance, 1),
      classify_real("velocity_tolerance", nullptr, "REL", "",
                    "classifier: relative to the largest |velocity| kept", &ClassifyOptions::velocity_tolerance, 1),
      classify_real("small_angle_limit", "--small-angle-limit", "RAD", "rad",
                    "rad: a heave + pitch run whose |theta| exceeds this anywhere is out_of_model",
                    &ClassifyOptions::small_angle_limit_rad, unbounded),
  };
  return options;
}

}  // namespace

std::int64_t RunOption::get_count(const SimulateOptions& o) const {
  return count_field ? o.*count_field : static_cast<std::int64_t>(o.classify.*classify_count_field);
}

void RunOption::set_count(SimulateOptions& o, std::int64_t v) const {
  if (count_field) o.*count_field = v;
  else o.classify.*classify_count_field = static_cast<int>(v);
}

double RunOption::get_real(const SimulateOptions& o) const {
  return real_field ? o.*real_field : o.classify.*classify_real_field;
}

void RunOption::set_real(SimulateOptions& o, double v) const {
  if (real_field) o.*real_field = v;
  else o.classify.*classify_real_field = v;
}

std::string RunOption::text(const SimulateOptions& o) const {
  if (type == Type::real) return shortest_decimal(get_real(o));
  const std::int64_t v = get_count(o);
  if (!automatic || v != SimulateOptions::automatic) return std::to_string(v);
  if (!o.fixed_window()) return "auto";
  return std::to_string(count_field == &SimulateOptions::impacts ? o.impacts_bound() : o.transient_bound());
}

std::string RunOption::limits() const {
  std::ostringstream s;  // (not string concatenation: GCC 12's -Wrestrict misfires on it here)
  if (type == Type::count) s << "[" << min_count << ", " << max_count << "]";
  else if (std::isinf(max_real)) s << (min_open ? "> " : ">= ") << shortest_decimal(min_real) << " and finite";
  else s << (min_open ? "(" : "[") << shortest_decimal(min_real) << ", " << shortest_decimal(max_real) << "]";
  return s.str();
}

std::string RunOption::refusal(std::int64_t v) const {
  if (type == Type::real) return refusal(static_cast<double>(v));
  if ((v >= min_count && v <= max_count) || (automatic && v == SimulateOptions::automatic)) return "";
  return std::to_string(v) + " is out of range: must be in " + limits() + (v > max_count ? limit_note : "");
}

std::string RunOption::refusal(double v) const {
  const bool above = min_open ? v > min_real : v >= min_real;
  if (std::isfinite(v) && above && v <= max_real) return "";
  return shortest_decimal(v) + (*unit ? std::string(" ") + unit : std::string()) + " is out of range: must be " +
         (std::isinf(max_real) ? "" : "in ") + limits() + (v > max_real ? limit_note : "");
}

std::string RunOption::refusal(const SimulateOptions& o) const {
  return type == Type::count ? refusal(get_count(o)) : refusal(get_real(o));
}

std::span<const RunOption> run_options() { return table(); }

const RunOption* find_run_option(std::string_view name) {
  for (const RunOption& o : table())
    if (name == o.name) return &o;
  return nullptr;
}

}  // namespace gallop
