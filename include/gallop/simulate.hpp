#pragma once
// One trajectory of a design, summarised: run the contact engine from the initial
// state, discard a transient, keep a window of section points and classify them.
#include <cstdint>
#include <functional>
#include <vector>

#include "gallop/beam.hpp"
#include "gallop/classify.hpp"
#include "gallop/design.hpp"
#include "gallop/run.hpp"

namespace gallop {

struct SimulateOptions {
  std::int64_t transient = 200;  // section points (impacts, sticks) discarded first
  std::int64_t impacts = 200;    // section points kept and classified
  std::int64_t max_events = 0;   // 0: 8 (transient + impacts) + 1000
  std::int64_t max_periods = 100'000'000;  // simulated-time bound, drive periods
  ClassifyOptions classify;
};

struct SimulationSummary {
  Classification classification;
  std::int64_t events = 0;         // every event of the run
  std::int64_t impacts = 0;        // Newton impacts of the run (chatter tails not counted)
  std::int64_t chatter_impacts = 0;  // impacts summed analytically into stick events
  std::int64_t kept = 0;           // section points kept after the transient
  RunEnd end = RunEnd::horizon;
  double simulated_s = 0;          // simulated time of the whole run
  double max_height_m = 0;         // highest body position in the kept window
  std::vector<double> contact_fraction;  // per foot: time stuck / time of the kept window
  std::vector<SectionPoint> section;     // the kept impact map
};

// Optional tap that sees every event as it happens (the CLI's event log).
using EventTap = std::function<void(const Event&)>;

// The initial state from design.init at t = 0; throws InputError("init.height") when
// it puts a foot below the floor.
State initial_state(const Design& design, const Plant& plant);

SimulationSummary simulate(const Design& design, const BeamResponse& beam, const SimulateOptions& options,
                           const EventTap& tap = {});

}  // namespace gallop
