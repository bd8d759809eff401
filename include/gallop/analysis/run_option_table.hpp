#pragma once
// The run options of a simulation (SimulateOptions), declared once as data: each one's
// name, where it lives, its limits and its help line. The command-line options of every
// simulating command, a study's [run] table, the provenance `run` lines and the help
// text are all generated from this table (src/cli, src/sweep); nothing here parses.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "gallop/analysis/simulate.hpp"

namespace gallop {

struct RunOption {
  enum class Type : std::uint8_t { count, real };

  const char* name;        // study [run] field and provenance key: "max_events"
  const char* flag;        // command-line option, "--max-events"; nullptr: a study's [run] only
  const char* value_name;  // in help: "N", "RAD"
  const char* unit;        // after a value in messages ("rad"), or ""
  const char* help;        // one line, the same wherever the option is taken
  Type type;
  // Where the value lives: exactly one is set.
  std::int64_t SimulateOptions::*count_field = nullptr;
  int ClassifyOptions::*classify_count_field = nullptr;
  double ClassifyOptions::*classify_real_field = nullptr;
  double SimulateOptions::*real_field = nullptr;
  // A count that may be "auto" (SimulateOptions::automatic, -1): the adaptive window's.
  bool automatic = false;
  // Read only by the adaptive window (max_transient, max_impacts, speed_tolerance).
  bool adaptive_only = false;
  // count: in [min_count, max_count]; real: finite, above min_real (or at it unless
  // min_open), at most max_real (infinite: no upper bound).
  std::int64_t min_count = 0, max_count = 0;
  double min_real = 0, max_real = 0;
  bool min_open = true;
  const char* limit_note = "";  // why the upper limit is what it is, appended to a refusal above it

  std::int64_t get_count(const SimulateOptions& o) const;
  void set_count(SimulateOptions& o, std::int64_t v) const;
  double get_real(const SimulateOptions& o) const;
  void set_real(SimulateOptions& o, double v) const;
  // The value as provenance and fingerprint text: decimal integers ("auto" for an
  // automatic count of an adaptive window; a fixed window's own: the 200 it stands for),
  // shortest round-trip reals.
  std::string text(const SimulateOptions& o) const;
  // Whether the option means anything for `o`: provenance, a sweep's `# run:` line and
  // its fingerprint leave adaptive-only options out of a fixed window (whose lines stay
  // those of earlier versions, byte for byte).
  bool applies(const SimulateOptions& o) const { return !adaptive_only || !o.fixed_window(); }
  // The limits as text: "[0, 1000000000]", "(0, 1]", "> 0 and finite".
  std::string limits() const;
  // Why a value is refused, without the option's name ("" if it is within the limits;
  // an automatic count also takes -1).
  std::string refusal(std::int64_t v) const;
  std::string refusal(double v) const;
  // The value held in `o`, checked.
  std::string refusal(const SimulateOptions& o) const;
};

// Every run option, in the order provenance lines, a sweep's `# run:` line and a study's
// fingerprint list them.
std::span<const RunOption> run_options();
// The option named `name` (a [run] field), or nullptr.
const RunOption* find_run_option(std::string_view name);

}  // namespace gallop
