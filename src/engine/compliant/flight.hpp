#pragma once
// Flight on a compliant floor (no foot indenting): closed form, and each foot's first
// onset found with a guarantee (docs/compliant_engine.md, "Flight").
#include <optional>

#include "rhs.hpp"

namespace gallop::compliant {

// The state at local time t of a flight from x0: y = y0 + v0 t - G t^2/2, p = p0 + q0 t,
// X = X0 + X0' t - load t^2/2 (the load's deceleration).
inline Vec flight_state(const K& k, const Vec& x0, double t) {
  Vec x = x0;
  x[iY] = x0[iY] + t * (x0[iV] - 0.5 * k.G * t);
  x[iV] = x0[iV] - k.G * t;
  x[iP] = x0[iP] + t * x0[iQ];
  // the surge under the load alone (0 without the Mindlin spring: the SurgeTracker has it)
  x[iX] = x0[iX] + t * (x0[iU] - 0.5 * k.load * t);
  x[iU] = x0[iU] - k.load * t;
  return x;
}

// First onset of foot i in (0, t_end] during flight from x0, or nullopt.
std::optional<double> flight_onset(const K& k, const Segment& seg, const Vec& x0, int i, double t_end);

}  // namespace gallop::compliant
