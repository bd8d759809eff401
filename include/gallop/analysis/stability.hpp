#pragma once
// Stability of one simulated rigid-contact trajectory: an observer of its events that
// estimates the Lyapunov exponents over the kept window (lyapunov.hpp) and remembers
// the last events, and, once the run is classified, the Floquet multipliers of a
// periodic motion (periodic_orbit.hpp: Newton shooting from the last impact of the
// pattern with every foot free, or the monodromy of the last simulated period), and the
// split of a non-repeating section into chaotic / quasi-periodic / unsettled
// (classify.hpp, split_aperiodic). A periodic pattern of only free impacts whose
// points also lie on a STABLE Newton orbit of a divisor q of its period (a slowly
// converging orbit near a flip, multiplier close to -1, repeats after 2q points within
// the tolerance first) is reported with that shorter period.
#include <cstdint>
#include <vector>

#include "gallop/analysis/lyapunov.hpp"
#include "gallop/analysis/pattern_replay.hpp"
#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/engine/engine_concept.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "gallop/engine/tangent_map.hpp"

namespace gallop {

// Written against the engine concept: any engine with a linearisation (instantiated,
// in stability.cpp, for the project's one: RigidEngine).
template <LinearisableEngine Engine>
class StabilityObserver {
 public:
  // `engine` must outlive the observer; `initial` is the run's first state.
  StabilityObserver(const Engine& engine, const State& initial, const SimulateOptions& options);
  StabilityObserver(const StabilityObserver&) = delete;
  StabilityObserver& operator=(const StabilityObserver&) = delete;

  bool operator()(const Event& ev);

  // Fill summary.lyapunov and summary.floquet and refine summary.classification (an
  // aperiodic one by the exponent). Call after the run, on its classified summary.
  void finish(SimulationSummary& summary, const SimulateOptions& options) const;
  // An adaptive window: its transient ended after the last event, and its estimate so far.
  void start_window() { lyapunov_.start_now(); }
  LyapunovEstimate lyapunov_so_far() const { return lyapunov_.estimate(); }
  // Start `replay` when the orbit is confirmed periodic and stable (it must outlive the run).
  void replay_into(PatternReplay* replay) { replay_ = replay; }

  // The repeat a replay needs, rad of phase and relative velocity: a thousand times the
  // classifier's default, and a thousand times above the engine's event accuracy (1e-12
  // rad), so that what is replayed differs from the integrated run in its last digits only.
  static constexpr double replay_tolerance = 1e-9;

 private:
  void consider_replay();

  const Engine* engine_;
  TangentModel model_;
  LyapunovObserver lyapunov_;
  // The last keep_ section events (no horizon) in a ring (an event is too large for a
  // deque's blocks: it allocated at every event): recent_[oldest_] is the oldest once full.
  std::vector<Event> recent_;
  std::size_t oldest_ = 0;
  State before_recent_;  // the state the oldest of them was reached from
  std::size_t keep_;
  std::vector<Event> recent_in_order() const;
  // The replay's watch: the last section events, checked at geometrically spaced counts.
  PatternReplay* replay_ = nullptr;
  ClassifyOptions replay_options_;
  std::size_t tail_keep_;  // the events a check classifies (trimmed to it past twice as many)
  std::vector<SectionPoint> tail_;
  bool tail_trimmed_ = false;
  std::int64_t points_ = 0, next_check_ = 16;
};

// Floquet multipliers of the periodic motion whose last `pattern` events are the end of
// `events` (reached from `start`): Newton from the last impact with every foot free,
// else the monodromy of the last pattern.
template <LinearisableEngine Engine>
FloquetResult floquet_of_pattern(const Engine& engine, const TangentModel& model, const State& start,
                                 const std::vector<Event>& events, int pattern, std::int64_t cycles);

extern template class StabilityObserver<RigidEngine>;
extern template FloquetResult floquet_of_pattern(const RigidEngine&, const TangentModel&, const State&,
                                                 const std::vector<Event>&, int, std::int64_t);

}  // namespace gallop
