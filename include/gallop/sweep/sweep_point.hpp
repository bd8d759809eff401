#pragma once
// One grid point of a sweep: its design in, the numbers of one CSV row out. This is the
// only place that knows how a point is evaluated (beam, simulation, later the Lyapunov
// exponent and Floquet multipliers), so the sweep machinery around it stays generic.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "gallop/analysis/classify.hpp"
#include "gallop/design/design.hpp"
#include "gallop/engine/event.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/sweep/basin_spec.hpp"

namespace gallop {

// The [run] table of a study: how every point is simulated.
struct RunOptions {
  SimulateOptions simulate;  // transient, impacts, event and time bounds, classifier tolerances
  // A study's [basins] table: with samples > 0 every point also runs a census of that
  // many random release states (the same states at every point), basins.hpp.
  BasinSpec basins;
  bool has_basins() const { return basins.samples > 0; }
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
};

struct PointResult {
  static constexpr double none = std::numeric_limits<double>::quiet_NaN();
  bool failed = false;               // evaluation threw: the row says `failed`, numbers empty
  MotionClass motion = MotionClass::unsettled;
  int period = 0;                    // P (0 unless periodic; out_of_model: 0)
  std::int64_t cycles = 0;           // K (0 unless periodic)
  double lyapunov = none;            // largest Lyapunov exponent of the impact map (NaN: not computed)
  double floquet_modulus = none;     // largest Floquet multiplier modulus when periodic (NaN: not computed)
  double max_height_m = none;
  int feet = 0;                      // feet of this design (1 or 2)
  std::array<double, max_feet> contact_fraction{none, none};
  std::array<double, max_feet> gamma{none, none};
  // Per foot over the kept window (SimulationSummary): the mean contact force (impulse /
  // window) and the peak force, N.
  std::array<double, max_feet> contact_force_mean{none, none};
  std::array<double, max_feet> contact_force_peak{none, none};
  // Largest |theta| in the kept window and over the whole run (0 heave-only); a pitch
  // point whose run value passes the small-angle bound is out_of_model (classify.hpp).
  double max_pitch_rad = none;
  double max_pitch_run_rad = none;
  std::int64_t impacts = 0;          // Newton impacts simulated
  bool sticks = false;               // periodic: a foot sticks on the orbit (Classification::sticks)
  std::string unsettled_reason;      // unsettled: why (unsettled_reason() of simulate.hpp), else ""
  // Compliant contact: each foot's mean indentation of the floor over the kept window, m
  // (NaN with rigid contact).
  std::array<double, max_feet> mean_indentation{none, none};
  // Friction (a heave-only body; NaN where not modelled): mean forward speed and
  // its standard error, m/s; each foot's sliding share of its persistent contact; whether
  // a periodic point's gait (surge velocity) repeats with it (Classification::gait_repeats).
  double speed_m_s = none;
  double speed_stderr_m_s = none;
  std::array<double, max_feet> slip_fraction{none, none};
  bool gait_repeats = false;
  PointBasins basins;                // RunOptions::has_basins()
};

// Analyse the beam, simulate, classify. Deterministic: the same design and options give
// the same bits on any thread. Thread-safe (every workspace is local). Throws what the
// layers below throw (InputError, NumericalError); the sweep records a failed point.
PointResult evaluate_point(const Design& design, const RunOptions& run);

// The checks a point's run makes before its first event, without the run: the beam's
// derived quantities, the engine (compliant: Hertz's premise), the release state above
// the floor (and, with [basins], every release state). Throws InputError naming the key.
void check_point_starts(const Design& design, const RunOptions& run);

}  // namespace gallop
