#pragma once
// Known stable points (results/known_stable_points.csv, `gallop regress`): designs whose
// motion is known to be periodic and stable, with the expected class, P, K and Floquet
// multipliers. Parsing the file and checking one row against a simulation are here (no
// I/O); `gallop regress` runs the rows.
//
// Format: CSV, '#' lines are comments (anywhere; blank lines are ignored). The first
// other line is the header, naming exactly these columns in any order:
//
//     keys,transient,impacts,class,period,cycles,multipliers,tolerance
//
//   keys         space-separated KEY=VALUE design assignments (as --set takes them);
//                a value with a comma (feet.positions=0.007,0.022) needs the field
//                double-quoted ("" inside quotes is a literal quote)
//   transient    section points discarded (SimulateOptions::transient), >= 0
//   impacts      section points kept and classified, >= 1
//   class        periodic | resting | chaotic | quasiperiodic | unsettled | aperiodic |
//                out_of_model (heave + pitch past the default small-angle bound; P = K = 0)
//   period       P, impacts in the repeating pattern (0 unless periodic)
//   cycles       K, drive periods the pattern spans (0 unless periodic)
//   multipliers  space-separated expected Floquet multipliers as complex numbers, each
//                RE or RE:IM (RE:IM = RE + i IM); required when class is periodic,
//                empty otherwise. Compared with the computed ones by the pairing that
//                minimises the largest |expected - computed| (so the order in the file
//                does not matter; a conjugate pair may be listed either way round).
//   tolerance    absolute, on |expected - computed| of every multiplier, > 0
//
// Every data row must be preceded (after the header or the previous row) by at least
// one comment line saying where it came from: a closed form, or the command that found
// it stable. Rows carry their 1-based line number for messages.
#include <complex>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "gallop/analysis/classify.hpp"
#include "gallop/design/design.hpp"
#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/analysis/simulate.hpp"

namespace gallop {

struct RegressionRow {
  int line = 0;                          // 1-based line of the row in its file
  std::string provenance;                // the comment lines before it, joined by '\n' ('#' stripped)
  std::vector<std::string> assignments;  // KEY=VALUE
  std::int64_t transient = 0;
  std::int64_t impacts = 0;
  MotionClass motion = MotionClass::periodic;
  int period = 0;
  std::int64_t cycles = 0;
  std::vector<std::complex<double>> multipliers;
  double tolerance = 0;
};

// Parses the whole file. `source` names it in errors, which are InputError with culprit
// "SOURCE:LINE" and a reason naming the field ("field 'period': ..."). Every row's
// design is built and validated here too, so a bad key fails before anything runs.
std::vector<RegressionRow> parse_regression(std::string_view text, const std::string& source);

// The design of a row: the defaults with its assignments applied, validated. Throws
// InputError("SOURCE:LINE", "field 'keys': ...") naming the key.
Design regression_design(const RegressionRow& row, const std::string& source);

// The SimulateOptions of a row (transient, impacts, stability on).
SimulateOptions regression_options(const RegressionRow& row);

// MotionClass from its to_string() name; false if there is none.
bool parse_motion_class(std::string_view name, MotionClass& out);

// The largest |expected - computed| over the best pairing of two multiplier lists (of
// equal length; +infinity when the lengths differ).
double multiplier_distance(const std::vector<std::complex<double>>& expected,
                           const std::vector<std::complex<double>>& computed);

struct RowCheck {
  bool pass = false;
  std::vector<std::string> mismatches;  // one phrase per mismatch ("class chaotic, expected periodic")
  double multiplier_difference = 0;     // multiplier_distance (NaN when not compared)
  std::vector<std::complex<double>> computed;  // the multipliers compared
};

// Checks a simulation of the row's design: class, P, K and (periodic rows) the Floquet
// multipliers within the row's tolerance.
RowCheck check_row(const RegressionRow& row, const SimulationSummary& summary);
// Checks a Newton-solved periodic orbit: converged, P impacts over K periods, multipliers.
RowCheck check_row(const RegressionRow& row, const PeriodicOrbit& orbit);

}  // namespace gallop
