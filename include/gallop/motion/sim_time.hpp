#pragma once
// Simulated time kept as whole drive periods plus a phase: runs reach 1e2-1e3 s at
// omega ~ 2e5 rad/s, where sin(omega t) on a plain double t loses its digits (model.md s.6).
#include <cmath>
#include <cstdint>
#include <numbers>

namespace gallop {

struct SimTime {
  std::int64_t cycle = 0;  // whole drive periods since t = 0
  double phase = 0;        // omega t mod 2 pi, in [0, 2 pi)

  // Total phase omega t as a double (loses digits for long runs: use only for reporting).
  double total_phase() const { return 2 * std::numbers::pi * static_cast<double>(cycle) + phase; }
  double seconds(double omega) const { return total_phase() / omega; }

  // This time shifted by `dphase` rad of drive phase (of any sign), renormalised so that
  // phase is in [0, 2 pi): the one place a phase is split into whole periods.
  SimTime shifted(double dphase) const {
    constexpr double two_pi = 2 * std::numbers::pi;
    double p = phase + dphase;
    double whole = std::floor(p / two_pi);
    SimTime t{cycle + static_cast<std::int64_t>(whole), p - whole * two_pi};
    if (t.phase >= two_pi) { t.phase -= two_pi; ++t.cycle; }
    if (t.phase < 0) { t.phase += two_pi; --t.cycle; }
    return t;
  }
  // The time whose total phase omega t is `total` (cycle 0 plus any real phase).
  static SimTime from_phase(double total) { return SimTime{}.shifted(total); }
  // This time advanced by dt seconds.
  SimTime advanced(double dt, double omega) const { return shifted(omega * dt); }
  // Drive phase (rad) and seconds from `earlier` to this time.
  double phase_since(const SimTime& earlier) const {
    constexpr double two_pi = 2 * std::numbers::pi;
    return two_pi * static_cast<double>(cycle - earlier.cycle) + (phase - earlier.phase);
  }
  double seconds_since(const SimTime& earlier, double omega) const { return phase_since(earlier) / omega; }
  friend bool operator<(const SimTime& a, const SimTime& b) {
    return a.cycle < b.cycle || (a.cycle == b.cycle && a.phase < b.phase);
  }
};

}  // namespace gallop
