#pragma once
// Internal to the rigid engine: the next event of an interval with a fixed stuck set, from
// the closed forms (model.md s.6): a stuck foot's lift-off (the first zero of its force,
// constant + sinusoid) and a free foot's first contact (the guaranteed first root of its
// gap, a quadratic plus a sinusoid: Motion's first_root).
#include "gallop/motion/motion.hpp"
#include "modes.hpp"

namespace gallop::rigid {

// How the feet stand at the start of an interval.
struct Configuration {
  unsigned stuck = 0, approaching = 0, resting = 0, rising = 0;
  std::array<double, max_feet> rate{};  // a free foot's gap rate, on the floor
  std::array<Start, max_feet> start{};
};
Configuration configuration(const Konst& k, const State& st, double sp0, double cp0);

// The gap of free foot j in mode m as a Motion in tau.
Motion gap_motion(const Konst& k, const Mode& m, int j, double Phi0);
// First contact of free foot j within (0, hi] (gap f in mode m), or inf. `resolution`
// is the rounding level of the gap at tau = 0 (gap_resolution).
// sp0, cp0: sin and cos of Phi0.
double search_gap(const Konst& k, const Mode& m, int j, Start start, double Phi0, double hi, double resolution,
                  const Motion& f, double sp0, double cp0);

// The first lift-off or contact after st.time within T seconds (time inf: none).
struct NextEvent {
  double time = inf;
  int foot = -1;
  bool liftoff = false;
  std::array<double, max_feet> hit{inf, inf};  // each free foot's first contact
};
NextEvent next_event(const Konst& k, const State& st, const Configuration& c, const Mode& m,
                     const std::array<Arc, max_feet>& arcS, double T, double sp0, double cp0);

}  // namespace gallop::rigid
