#pragma once
// `gallop bench`'s compliant_regimes: the compliant engine's drive periods per second
// where the device lives (issue 26), each regime a list of design-key assignments on
// the defaults (so tools/bench_compliant_binaries.sh can pass the same keys to any two
// binaries). The calibrated amplitude (gallop calibrate: drive.amplitude_scale
// 0.17454867847972394 at 30 V) is given as its drive voltage at amplitude_scale 1, the
// same feet (the response is linear in the drive), so the whole bench runs on it.
//
//   delrin heave-only            the calibrated crawler on Delrin (tangential default: mindlin)
//   delrin heave-only rigid tangential  the same with contact.tangential=rigid (the engine before Mindlin)
//   delrin pitch+friction+mindlin  heave + pitch, friction.coefficient 0.25, Mindlin's spring
//   steel permanent contact heave-only  steel at 1 V calibrated, released 30 nm up: 4 events in
//                                the first 3 periods, then the feet never leave the floor
//   reverse drive heave-only     the FE frame's axial mode 3 (damping 0.000466), e = 0.6,
//                                released 10 nm up on Delrin: 10 events in the first 5 periods, then none
#include <cstdint>
#include <string>
#include <vector>

#include "gallop/design/design.hpp"

namespace gallop {

struct CompliantRegime {
  std::string name;
  std::vector<std::string> assignments;  // "key=value", applied in order to the defaults
  Design design;                         // the defaults with them (validated)
};
std::vector<CompliantRegime> compliant_regimes();

struct CompliantRegimeRate {
  std::string name;
  // The engine alone (measure_compliant_rate: no tangents, no steady skip, releases
  // from design.init for `periods_per_run` periods): the same measurement as
  // compliant_periods_per_second, so older binaries' bench gives it on the same keys.
  double engine_periods_per_second = 0;
  double engine_periods = 0;
  double onsets_per_period = 0;
  // simulate() as a user runs it (tangent vectors, Lyapunov exponents, classification
  // and the steady skip), simulated drive periods per wall second.
  double simulate_periods_per_second = 0;
  double simulate_periods = 0;
};

// About `seconds` of wall time for each of the two measurements.
CompliantRegimeRate measure_compliant_regime(const CompliantRegime& regime, double seconds,
                                             std::int64_t periods_per_run = 2000);

}  // namespace gallop
