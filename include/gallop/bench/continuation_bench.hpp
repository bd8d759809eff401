#pragma once
// The continuation benchmark (`gallop bench`: continuation_points_per_second): branch
// points of pseudo-arclength continuation (continuation.hpp) per second of wall time on
// the crawler at its nominal drive: the 1/K orbit of foot 0 (one impact every K drive
// periods), K ten below the table-limit estimate of the longest such orbit,
// K = floor(Gamma_0 (1 + e) / (pi (1 - e))) - 10 (model.md s.4, Gamma_0 foot 0's), found
// by a phase scan at the design's drive.voltage and continued over drive.voltage from
// there to +1 V with steps of at most 1e-3 (scaled arclength), up to `points` points.
#include <cstdint>
#include <string>

#include "gallop/design/design.hpp"

namespace gallop {

struct ContinuationRate {
  std::int64_t points = 0;   // branch points computed
  std::int64_t cycles = 0;   // K of the orbit
  double seconds = 0;        // wall time of the continuation (the phase scan apart)
  std::string end;           // how the branch ended
  double points_per_second() const { return seconds > 0 ? static_cast<double>(points) / seconds : 0; }
};

// Throws NumericalError when no 1/K orbit is found at the design's drive.
ContinuationRate measure_continuation_rate(const Design& crawler, std::int64_t points);

}  // namespace gallop
