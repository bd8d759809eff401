#pragma once
// A confirmed stable periodic orbit, replayed instead of integrated (issue 29). Once the
// section repeats to a tolerance far below the classifier's and the pattern's Floquet
// multipliers lie inside the unit circle (StabilityObserver decides), the rest of the
// run is the pattern's events again, each round shifted by the K whole drive periods
// the pattern spans (and the surge it advances): exact to that tolerance, since a
// stable orbit only contracts further. The observers see the same kinds of events as
// from the engine; the engine takes over again if a replayed event would pass the
// horizon (every State is self-contained).
#include <cstdint>
#include <utility>
#include <vector>

#include "gallop/engine/engine_concept.hpp"
#include "gallop/engine/event.hpp"

namespace gallop {

class PatternReplay {
 public:
  bool active() const { return !pattern_.empty(); }
  // Replay `events` (one whole pattern, the last events of the run, in order), spanning
  // `cycles` drive periods and advancing the surge by `surge_step` m.
  void start(std::vector<Event> events, std::int64_t cycles, double surge_step) {
    pattern_ = std::move(events);
    cycles_ = cycles;
    surge_step_ = surge_step;
    next_ = 0;
    round_ = 1;
  }
  void stop() { pattern_.clear(); }
  // The next replayed event into `ev`; false (and nothing changed) if it lies past `horizon`.
  bool next_event(const SimTime& horizon, Event& ev) {
    ev = pattern_[next_];
    const std::int64_t shift = round_ * cycles_;
    ev.time.cycle += shift;
    if (horizon < ev.time) return false;
    ev.state.time.cycle += shift;
    ev.state.body.surge += static_cast<double>(round_) * surge_step_;
    if (++next_ == pattern_.size()) next_ = 0, ++round_;
    ++replayed_;
    return true;
  }
  std::int64_t replayed() const { return replayed_; }

 private:
  std::vector<Event> pattern_;
  std::int64_t cycles_ = 0;
  double surge_step_ = 0;
  std::size_t next_ = 0;
  std::int64_t round_ = 1;
  std::int64_t replayed_ = 0;
};

// `engine`'s events until `replay` is started, then the replayed ones.
template <ContactEngine Engine>
struct ReplayingEngine {
  static constexpr bool compliant = Engine::compliant;
  const Engine* engine;
  PatternReplay* replay;
  Event advance(State& state, const SimTime& horizon) const {
    if (replay->active()) {
      Event ev;
      if (replay->next_event(horizon, ev)) {
        state = ev.state;
        return ev;
      }
      replay->stop();
    }
    return engine->advance(state, horizon);
  }
  const ContactSystem& system() const { return engine->system(); }
};

}  // namespace gallop
