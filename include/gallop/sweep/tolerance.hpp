#pragma once
// A point's tolerance robustness: its perturbed designs (tolerance_spec.hpp) run with the
// point's run options and release, summarised as the speed's range and the share that
// keep the point's class; and the study-level check that every perturbed design stays in
// its keys' ranges before a sweep starts.
#include "gallop/analysis/simulate.hpp"
#include "gallop/design/design.hpp"
#include "gallop/sweep/study.hpp"
#include "gallop/sweep/sweep_point.hpp"

namespace gallop {

// Run every perturbed design of `run.tolerance` around `design` on this thread (the sweep's
// workers are the parallelism) and compare it with `nominal`, the point's own run.
// Deterministic. Throws what a run throws (the point is then a failed row), prefixed
// with the perturbed design's values.
PointTolerance evaluate_tolerance(const Design& design, const SimulationSummary& nominal, const RunOptions& run);

// Every perturbed design of every grid point valid (validate), in parallel on `threads`
// (0: all cores), else InputError("SOURCE:LINE: KEY", why) naming the tolerance key and
// the grid point; grids of more than max_tolerance_checks designs are checked at grid
// point 0 and along every axis through it (up to 256 values each). The perturbed designs
// of grid point 0 must also start a run (check_point_starts).
inline constexpr std::int64_t max_tolerance_checks = 4'000'000;
void check_tolerance(const Study& study, int threads = 0);

}  // namespace gallop
