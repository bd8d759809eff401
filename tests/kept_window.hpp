#pragma once
// The kept window of a simulate() run, recovered from its event stream (the EventTap),
// and the momentum theorem over it (model.md s.3): from the state just after the
// window's first event to the state just after its last, W seconds, the floor's normal
// impulses J_i (simulate reports J_i / W as contact_force_mean_n[i]) satisfy
//     sum_i J_i = m g W + m (Y'_end - Y'_start).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "catch_compat.hpp"
#include "gallop/analysis/simulate.hpp"

namespace gallop::test {

// Section points: what the transient counts.
inline bool is_point(const Event& ev) { return ev.kind == EventKind::impact || ev.kind == EventKind::stick; }

struct Window {
  State start, end;
  double seconds = 0;
  std::ptrdiff_t first = -1;  // index of the start event in the stream (-1: the initial state)
  std::size_t last = 0;       // one past the last event of the window
};

// The window of a run released at `initial` that kept its points after `transient` of
// them and ended at s.final_state. When it came to rest within the transient (a horizon
// before `transient` points) the window is the stretch since the last event; in
// permanent contact (window rule `contact`) it starts at the checkpoint the summary's
// transient ends on.
inline Window kept_window(const std::vector<Event>& ev, const State& initial, const SimulationSummary& s,
                          std::int64_t transient, double omega) {
  Window w;
  w.start = initial;
  if (s.window.transient_rule == WindowRule::contact) {
    const double start_periods = s.window.transient_periods;
    for (std::size_t k = 0; k < ev.size(); ++k)
      if (ev[k].kind == EventKind::checkpoint &&
          std::fabs(ev[k].time.phase_since(initial.time) / (2 * 3.14159265358979323846) - start_periods) < 1e-6) {
        w.first = static_cast<std::ptrdiff_t>(k);
        w.start = ev[k].state;
      }
    REQUIRE(w.first >= 0);
    w.end = s.final_state;
    w.seconds = w.end.time.seconds_since(w.start.time, omega);
    w.last = ev.size();
    return w;
  }
  std::int64_t points = 0;
  bool found = transient == 0;
  for (std::size_t k = 0; k < ev.size() && !found; ++k) {
    if (is_point(ev[k]) && ++points == transient) {
      w.first = static_cast<std::ptrdiff_t>(k);
      w.start = ev[k].state;
      found = true;
    }
  }
  if (!found && !ev.empty() && ev.back().kind == EventKind::horizon && ev.size() >= 2) {
    w.first = static_cast<std::ptrdiff_t>(ev.size()) - 2;
    w.start = ev[ev.size() - 2].state;
    found = true;
  }
  REQUIRE(found);
  w.end = s.final_state;
  w.seconds = w.end.time.seconds_since(w.start.time, omega);
  w.last = ev.size();
  return w;
}

// The mean total normal force over the window that the theorem gives, N.
inline double momentum_mean_force(const Window& w, double mass, double gravity) {
  return mass * gravity + mass * (w.end.body.velocity - w.start.body.velocity) / w.seconds;
}

}  // namespace gallop::test
