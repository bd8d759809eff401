#pragma once
// The adaptive window of simulate() (docs/windows.md), as a controller fed the run's
// section events: it says when the transient ends (MSER-5 on the section's series, or a
// periodic orbit already repeating, or max_transient) and when the kept window has
// enough (the class the same on two successive checks and the speed's batch-means
// standard error within speed_tolerance; a periodic orbit at once; or max_impacts). It
// also follows a slowly contracting orbit: the section's distance to its own repeat
// decaying geometrically keeps the window open and, at the bound, names it `slow`.
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "gallop/analysis/classify.hpp"
#include "gallop/analysis/lyapunov.hpp"
#include "gallop/analysis/section_point.hpp"
#include "gallop/analysis/window.hpp"

namespace gallop {

struct SimulateOptions;

// What ended each part of a window.
enum class WindowRule : std::uint8_t {
  fixed,          // --transient / --impacts (or a study's [run] transient / impacts)
  mser5,          // transient: MSER-5 found every series stationary
  periodic,       // a periodic orbit repeats (the transient's tail, or the kept window)
  converged,      // kept: the class twice the same and the speed's error within tolerance
  max_transient,  // transient: its bound
  max_impacts,    // kept: its bound
  run_ended,      // a run bound (events, periods, step budget) or the run's rest ended it
  contact,        // transient: the feet stayed on the floor a checkpoint interval without
                  // an event (permanent contact): the window starts there, timed by checkpoints
  max_contact,    // kept, permanent contact: max_contact_marks checkpoints
};
const char* to_string(WindowRule r);

// The window a run used: counts in section points, spans in drive periods.
struct WindowReport {
  bool adaptive = false;
  std::int64_t transient_points = 0;
  double transient_periods = 0;
  WindowRule transient_rule = WindowRule::fixed;
  std::int64_t kept_points = 0;
  double kept_periods = 0;
  WindowRule kept_rule = WindowRule::fixed;
};

// The least distance, in tolerance units (phase / phase_tolerance, velocity /
// (velocity_tolerance x the largest |velocity|)), of each of the last section events to
// the event `p` before it, for the p whose last such distances are smallest; the
// sequence's geometric decay (window.hpp) over the second half of `section`.
// `slowly_contracting` is true when it decays (r2 >= 0.8, by a factor >= 2 over the
// stretch) but is still above 1 (no repeat yet).
struct Contraction {
  int p = 0;
  Decay decay;
  double last_distance = std::numeric_limits<double>::infinity();
  bool slowly_contracting = false;
};
Contraction section_contraction(const std::vector<SectionPoint>& section, const ClassifyOptions& options);

class WindowControl {
 public:
  WindowControl(const SimulateOptions& options, bool has_speed);

  // A transient section event (with its drive-period count since the previous point);
  // true when the transient ends after it (transient_rule() says why).
  bool transient_event(const SectionPoint& p, std::int64_t points_seen);
  // A kept section event at `seconds` since the window's start with surge `surge` (the
  // window's start mark comes from start()); `section` the kept events so far;
  // `lyapunov` the analysis' estimate over them. True when the window ends.
  void start(double surge);
  bool kept_event(const std::vector<SectionPoint>& section, double seconds, double surge, std::int64_t kept_points,
                  const std::function<LyapunovEstimate()>& lyapunov);

  // Permanent contact (a window without section points, timed by the run's
  // checkpoints): a mark at `seconds` since the window's start with surge `surge`. True
  // when the window ends: the speed's batch-means error within tolerance over at least
  // min_contact_marks (without a speed: at min_contact_marks), or max_contact_marks.
  bool contact_mark(double seconds, double surge);

  WindowRule transient_rule() const { return transient_rule_; }
  WindowRule kept_rule() const { return kept_rule_; }
  // The last check saw a slowly contracting section (and no repeat).
  bool slow() const { return slow_; }
  // The speed (m/s) and its standard error: over the last whole patterns of a periodic
  // orbit (kept_rule periodic), else over the window by batch means (16 batches).
  BatchMeans speed() const;

  // Batch means (Schmeiser 1982, Oper. Res. 30:556: 10 to 30 batches; fewer leave the
  // error's own error large, more make the batches short against the correlation).
  static constexpr int speed_batches = 16;
  // An aperiodic verdict needs this many kept points (today's fixed window, 200, and
  // more: the exponent's split and the batches need them) and batches whose lag-1
  // correlation is at most max_batch_correlation (their means nearly independent).
  static constexpr std::int64_t min_converged_points = 256;
  static constexpr double max_batch_correlation = 0.3;
  // Permanent contact: the run's checkpoint interval (RunLimits::checkpoint_periods),
  // drive periods, and the window's least and most checkpoints (8192 and 65536 periods:
  // a steady contact repeats long before, and its speed's batches need 16 of them).
  static constexpr std::int64_t checkpoint_periods = 256;
  static constexpr int min_contact_marks = 32;
  static constexpr int max_contact_marks = 256;

 private:
  // The speed's batch-means error within speed_tolerance, its batches nearly independent
  // (steady_contact: or the error so small that their correlation cannot matter).
  bool speed_converged(bool steady_contact) const;

  const SimulateOptions& options_;
  bool has_speed_;
  std::vector<double> velocity_, interval_, surge_velocity_;  // the transient's series
  std::vector<SectionPoint> transient_tail_;                   // its last events
  SectionPoint last_point_{};
  bool have_last_ = false;
  std::int64_t next_transient_check_ = 50;
  std::vector<double> mark_t_, mark_s_;  // the kept window's marks: its start, then every event
  std::int64_t next_kept_check_ = 8;
  Classification previous_;
  bool have_previous_ = false;
  bool slow_ = false;
  int periodic_events_ = 0;  // kept_rule periodic: the events the speed is taken over
  int periodic_repeats_ = 0;
  WindowRule transient_rule_ = WindowRule::max_transient, kept_rule_ = WindowRule::max_impacts;
};

}  // namespace gallop
