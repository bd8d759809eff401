#pragma once
// The object `simulate --json` prints: the result columns (output_columns.hpp) under their
// JSON keys, and what only simulate reports (the run's counts, the equations' class, the
// tolerances, the stability block, provenance).
#include <nlohmann/json.hpp>
#include <string>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design.hpp"
#include "gallop/sweep/output_columns.hpp"
#include "gallop/sweep/sweep_point.hpp"

namespace gallop::cli {

// Why a design reports no speed (friction_modelled is false).
std::string friction_note(const Design& design);

// A column's field as JSON: nothing and NaN are null.
nlohmann::json json_value(const ColumnValue& value);

// The point's columns that simulate --json has from the table (InJson yes, null_if_none,
// omit_if_none), each under its JSON key; per-foot ones as arrays over the feet.
void add_column_fields(nlohmann::json& j, const PointResult& point);

// simulate --json's "validity" object (validity.hpp; the pitch margin from the run).
nlohmann::json validity_json(const ModelValidity& validity, const Design& design, const SimulationSummary& run);

// The drive's demands on the stator (stator_loading.hpp) beside their limits (limits.*),
// and the input power both ways: "stator" in simulate --json and modes --json.
nlohmann::json stator_json(const Design& design, const BeamResponse& beam);

// The whole object; `run` is the run options as provenance records them.
nlohmann::json simulate_json(const Design& design, const BeamResponse& beam, const PointResult& point,
                             const nlohmann::json& run);

}  // namespace gallop::cli
