#pragma once
// The basin benchmark (`gallop bench`: basin_states_per_second): release states of a
// census simulated and named per second of wall time, on the table limit at e = 0.7,
// Gamma = 1.14 (where two period-1 windows overlap) and on the nominal crawler (release
// heights 5-50 um and phases, 200 + 200 section points each).
#include <cstdint>

#include "gallop/design/design.hpp"

namespace gallop {

struct BasinRate {
  std::int64_t states = 0;
  int threads = 0;
  int attractors = 0;
  double seconds = 0;
  double states_per_second() const { return seconds > 0 ? static_cast<double>(states) / seconds : 0; }
};

// A census of `states` random release states of the bench's table-limit design
// (table = true) or of `crawler` (its release heights 5-50 um, all phases), on `threads`.
BasinRate measure_basin_rate(bool table, const Design& crawler, std::int64_t states, int threads);

}  // namespace gallop
