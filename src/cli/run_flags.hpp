#pragma once
// The RUN options of the simulating commands (simulate, orbit, basins, continue),
// generated from the run-option table (analysis/run_option_table.hpp): the same flags,
// help lines, limits and provenance keys on every command.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "gallop/analysis/simulate.hpp"

namespace gallop::cli {

// The defaults of SimulateOptions but for the section points kept (orbit and continue
// keep 64, simulate and basins 200).
inline SimulateOptions run_defaults_with_impacts(std::int64_t impacts) {
  SimulateOptions r;
  r.impacts = impacts;
  return r;
}

// Registers every command-line run option on `cmd`, bound to `run` (whose values are the
// command's defaults), under the help heading "RUN (`what`)".
void add_run_flags(CLI::App& cmd, SimulateOptions& run, const std::string& what);

// Throws InputError naming the first option (by its flag) outside its limits.
void check_run_flags(const SimulateOptions& run);

// The command-line run options as provenance's `run` object {name: value}.
nlohmann::json run_flags_json(const SimulateOptions& run);

// A study's [run] fields, one line each (name = default, help, limits): sweep's help.
std::string study_run_help();

}  // namespace gallop::cli
