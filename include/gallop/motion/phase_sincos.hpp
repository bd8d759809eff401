#pragma once
// sin and cos of a drive phase, remembered for the last two phases asked for on this
// thread: an event's phase is wanted when the engine ends an interval there, again when
// the next interval starts, and by the tangent map and the observers at that event; one
// libm evaluation serves them all, with the same bits as std::sin and std::cos.
#include <cmath>
#include <limits>

namespace gallop {

inline void phase_sincos(double phase, double& s, double& c) {
  struct Entry {
    double phase = std::numeric_limits<double>::quiet_NaN(), s = 0, c = 1;
  };
  thread_local Entry cache[2];
  thread_local int next = 0;
  for (const Entry& e : cache)
    if (e.phase == phase) {
      s = e.s;
      c = e.c;
      return;
    }
  s = std::sin(phase);
  c = std::cos(phase);
  cache[next] = Entry{phase, s, c};
  next ^= 1;
}

}  // namespace gallop
