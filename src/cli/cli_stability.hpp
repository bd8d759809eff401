#pragma once
// How the CLI reports the stability of one simulated trajectory (Lyapunov exponents,
// Floquet multipliers): JSON fields for `simulate --json` and lines for its table.
#include <nlohmann/json.hpp>

#include "gallop/analysis/simulate.hpp"

namespace gallop::cli {

// JSON has no infinity: a finite number is a number, an infinite one the string "-inf"
// or "inf" (the CSV's text for it, so JSON and CSV agree: the -inf exponent of a
// superstable motion is "-inf" in both), NaN (not computed) null (an empty CSV field).
nlohmann::json json_number(double v);

// Adds `lyapunov` (largest exponent per section point, "-inf" when superstable, null
// when not computed), `lyapunov_per_period`,
// `lyapunov_error`, `lyapunov_spectrum`, `lyapunov_superstable`, `floquet` (a list of
// {re, im}, empty unless periodic), `floquet_modulus_max` (null unless periodic),
// `floquet_method`, and the classifier's Lyapunov thresholds under `tolerance`.
void add_stability_json(nlohmann::json& j, const SimulationSummary& s);

// The same as lines of the `simulate` table.
void print_stability(const SimulationSummary& s);

}  // namespace gallop::cli
