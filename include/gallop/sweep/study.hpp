#pragma once
// A study: a grid over design keys (the axes), the design keys held fixed, the run
// options every point is simulated with, and where the map goes. Parsed from TOML text
// (the schema is documented at the top of studies/quickstart.toml); the caller reads
// the file. Points are generated on the fly from their index, the grid is never
// materialised: point i has coordinates i = c_0 n_1 n_2 ... + c_1 n_2 ... + c_last,
// the first axis varying slowest (nested loops in the order the axes are written).
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "gallop/design/design.hpp"
#include "gallop/sweep/sweep_point.hpp"

namespace gallop {

enum class AxisScale : std::uint8_t { linear, log, list };
const char* to_string(AxisScale s);

struct Axis {
  std::string key;            // a design key (design_keys.hpp)
  AxisScale scale = AxisScale::linear;
  double from = 0, to = 0;    // linear and log axes
  std::int64_t steps = 0;     // linear and log axes: values from..to inclusive
  // Every value as set_key text (and CSV field). List axes: as written. Linear and log
  // axes: both ends exactly `from` and `to`; between them the shortest decimal within
  // the rounding noise of the computed value (a few ulps), so 0.3..0.9 in 7 steps reads
  // 0.4, not 0.39999999999999997.
  std::vector<std::string> values;
  int line = 0;               // where the axis is written
  std::vector<int> value_lines;  // list axes: where each value is written

  std::int64_t size() const { return static_cast<std::int64_t>(values.size()); }
  const std::string& value(std::int64_t i) const { return values[static_cast<std::size_t>(i)]; }
};

struct Study {
  std::string source;          // the file name, for messages
  std::string description;
  std::vector<Axis> axes;      // at least one; the first varies slowest
  Design base;                 // the `base` design (device_design() unless named) with the [fixed] keys applied (not validated alone)
  std::map<std::string, int> fixed_lines;  // each [fixed] key and the line it is set on
  RunOptions run;              // with the [basins] and [tolerance] tables
  std::map<std::string, int> tolerance_lines;  // each [tolerance] key and its line
  std::string output_csv;      // [output] csv as written (relative to the study's folder); may be empty
  std::int64_t points = 0;     // product of the axis sizes
  std::uint64_t fingerprint = 0;  // of everything that determines the results (not source, description, output)
};

// Largest grid accepted (every point is validated before a sweep starts), largest axis.
inline constexpr std::int64_t max_study_points = 10'000'000'000LL;
inline constexpr std::int64_t max_axis_steps = 1'000'000;

// Parse and check a study. Throws InputError("SOURCE:LINE: WHAT", reason) for malformed
// TOML, an unknown table or field, a wrong type, an empty axis, steps < 1, a log axis
// with a non-positive bound, an unknown or repeated key, a value set_key rejects.
Study parse_study(std::string_view toml_text, const std::string& source);

// Coordinates of point `index` along each axis.
std::vector<std::int64_t> point_coordinates(const Study& study, std::int64_t index);
// The design of point `index`: `out` = study.base with every axis key set. Reuses `out`'s storage.
void point_design(const Study& study, std::int64_t index, Design& out);
Design point_design(const Study& study, std::int64_t index);

// Validate the design of every grid point (in parallel on `threads` threads, 0 = all
// cores) and throw InputError for the first bad point in grid order, naming the file,
// the line of the culprit key (its axis or its [fixed] entry) and the key. An axis over
// a key validated_alone() is checked once per value; only the sub-grid of the other
// axes is checked point by point. Then grid point 0 and the axes through it (up to 256
// values each) must also start a run (check_point_starts: derived quantities, feet above
// the floor at release). `progress` (if set) is called now and then, from any
// thread but never concurrently, with the designs checked and the total to check.
using GridCheckProgress = std::function<void(std::int64_t checked, std::int64_t total)>;
void check_grid(const Study& study, int threads = 0, const GridCheckProgress& progress = {});

}  // namespace gallop
