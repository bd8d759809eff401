#pragma once
// sin and cos of a drive phase, remembered for the last two phases asked for on this
// thread: an event's phase is wanted when the engine ends an interval there, again when
// the next interval starts, and by the tangent map and the observers at that event; one
// libm evaluation serves them all, with the same bits as std::sin and std::cos.
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace gallop {

inline void phase_sincos(double phase, double& s, double& c) {
  // Keyed on the bits (-0 and +0 have different sines; a NaN is looked up like any value).
  struct Entry {
    std::uint64_t key = std::bit_cast<std::uint64_t>(std::numeric_limits<double>::quiet_NaN());
    double s = std::numeric_limits<double>::quiet_NaN(), c = std::numeric_limits<double>::quiet_NaN();
  };
  thread_local Entry cache[2];
  thread_local int next = 0;
  const std::uint64_t key = std::bit_cast<std::uint64_t>(phase);
  for (const Entry& e : cache)
    if (e.key == key) {
      s = e.s;
      c = e.c;
      return;
    }
  s = std::sin(phase);
  c = std::cos(phase);
  cache[next] = Entry{key, s, c};
  next ^= 1;
}

}  // namespace gallop
