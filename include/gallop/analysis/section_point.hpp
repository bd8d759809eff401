#pragma once
// The impact map (model.md s.5), defined once: which events enter the Poincare section
// at impacts, and which of them count as its points.
//
//   section events  impacts, chatter-to-stick events and lift-offs: what the classifier
//                   compares (a periodic orbit repeats all of them)
//   section points  impacts and chatter-to-stick events: what P counts, what the
//                   Lyapunov exponent is per, and what the transient and the kept window
//                   are counted in (a lift-off is not an impact)
#include <algorithm>
#include <cmath>
#include <numbers>

#include "gallop/engine/event.hpp"

namespace gallop {

constexpr bool is_section_event(EventKind k) {
  return k == EventKind::impact || k == EventKind::stick || k == EventKind::liftoff;
}
constexpr bool is_section_point(EventKind k) { return k == EventKind::impact || k == EventKind::stick; }

// The distance of two drive phases (rad, in [0, 2 pi)) on the circle.
inline double phase_distance(double a, double b) {
  const double d = std::fabs(a - b);
  return std::min(d, 2 * std::numbers::pi - d);
}

struct SectionPoint {
  SimTime time;
  int foot = 0;
  EventKind kind = EventKind::impact;
  double velocity = 0;  // relative velocity before the event (impact: approach rate)
  // The body's surge velocity X' just after the event: a periodic gait repeats it too
  // (constant without friction).
  double surge_velocity = 0;
};

inline SectionPoint section_point(const Event& ev) {
  return {ev.time, ev.foot, ev.kind, ev.velocity_before, ev.state.body.surge_velocity};
}

}  // namespace gallop
