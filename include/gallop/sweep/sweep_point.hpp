#pragma once
// One grid point of a sweep: its design in, the numbers of one CSV row out. This is the
// only place that knows how a point is evaluated (beam, simulation, stability, the
// optional basin census), so the sweep machinery around it stays generic.
#include <array>
#include <cstdint>
#include <limits>

#include "gallop/analysis/classify.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design.hpp"
#include "gallop/engine/event.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/analysis/validity.hpp"
#include "gallop/sweep/basin_spec.hpp"
#include "gallop/sweep/tolerance_spec.hpp"

namespace gallop {

// The [run] table of a study: how every point is simulated.
struct RunOptions {
  SimulateOptions simulate;  // transient, impacts, event and time bounds, classifier tolerances
  // A study's [basins] table: with samples > 0 every point also runs a census of that
  // many random release states (the same states at every point), basins.hpp.
  BasinSpec basins;
  bool has_basins() const { return basins.samples > 0; }
  // A study's [tolerance] table: every point also runs its perturbed designs (the same
  // run options and release), tolerance.hpp.
  ToleranceSpec tolerance;
  bool has_tolerance() const { return tolerance.active(); }
};

// What a point's census found (PointResult::basins).
struct PointBasins {
  int attractors = 0;
  double periodic_fraction = 0, chaotic_fraction = 0;
  // The attractor most release states reach (the lowest id among equals).
  double top_fraction = 0;
  MotionClass top_class = MotionClass::unsettled;
  int top_period = 0;
  std::int64_t top_cycles = 0;
  // Friction: the speed over every release, m/s (NaN: not modelled).
  double speed_min_m_s = std::numeric_limits<double>::quiet_NaN();
  double speed_mean_m_s = std::numeric_limits<double>::quiet_NaN();
  double speed_max_m_s = std::numeric_limits<double>::quiet_NaN();
};

// What a point's perturbed designs gave (PointResult::tolerance).
struct PointTolerance {
  std::int64_t designs = 0;  // perturbed designs run
  // Share of them whose class is the point's (periodic: with the same P and K).
  double class_kept = std::numeric_limits<double>::quiet_NaN();
  // Friction: the speed's extremes over the point and its perturbed designs, m/s (NaN:
  // not modelled at any of them).
  double speed_min_m_s = std::numeric_limits<double>::quiet_NaN();
  double speed_max_m_s = std::numeric_limits<double>::quiet_NaN();
};

// One point's output row: what its run gave (output_columns.hpp reads the columns from it).
struct PointResult {
  static constexpr double none = std::numeric_limits<double>::quiet_NaN();
  bool failed = false;               // evaluation threw: the row says `failed`, numbers empty
  // The point's trajectory, summarised (simulate.hpp), without its kept section.
  SimulationSummary run;
  int feet = 0;                      // feet of this design (1 or 2)
  std::array<double, max_feet> gamma{none, none};  // each foot's peak acceleration / g (beam)
  PointBasins basins;                // RunOptions::has_basins()
  PointTolerance tolerance;          // RunOptions::has_tolerance()
  ModelValidity validity;            // where the model's premises hold (validity.hpp)
};

// The row of a simulated design: `summary` moved in (its section dropped), the feet's
// Gamma from `beam`, the design's validity. The sweep's rows and simulate's JSON are both made from it.
PointResult point_result(SimulationSummary summary, const Design& design, const BeamResponse& beam);

// Analyse the beam, simulate, classify. Deterministic: the same design and options give
// the same bits on any thread. Thread-safe (every workspace is local). Throws what the
// layers below throw (InputError, NumericalError); the sweep records a failed point.
PointResult evaluate_point(const Design& design, const RunOptions& run);

// The checks a point's run makes before its first event, without the run: the beam's
// derived quantities, the engine (compliant: Hertz's premise), the release state above
// the floor (and, with [basins], every release state). Throws InputError naming the key.
void check_point_starts(const Design& design, const RunOptions& run);

}  // namespace gallop
