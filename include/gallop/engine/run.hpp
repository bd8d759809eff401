#pragma once
// The run loop shared by every contact engine: advance event by event, hand each
// event to an observer, stop on a bound. An engine is anything with
// `Event advance(State&, const SimTime& horizon) const`; an observer is any callable
// `bool(const Event&)` that returns false to stop the run (a classifier that has seen
// enough). Every run is bounded in events and in simulated periods.
#include <cstdint>

#include "gallop/engine/event.hpp"

namespace gallop {

struct RunLimits {
  std::int64_t max_events = 1'000'000;
  std::int64_t max_periods = 100'000'000;
  // > 0: the engine is never advanced more than this many drive periods past the last
  // event or checkpoint; reaching that time is an EventKind::checkpoint handed to the
  // observer (not counted in `events`) and the run goes on. The clock of an observer
  // whose motion has no events of its own (a body in permanent contact). 0: none.
  std::int64_t checkpoint_periods = 0;
};

enum class RunEnd : std::uint8_t { observer, max_events, horizon, step_limit };
// observer: the observer had seen enough; max_events / horizon: the event or time bound;
// step_limit: the engine's step budget for one advance ran out (Event::step_limit).
inline const char* to_string(RunEnd e) {
  switch (e) {
    case RunEnd::observer: return "observer";
    case RunEnd::max_events: return "max_events";
    case RunEnd::horizon: return "max_periods";
    case RunEnd::step_limit: return "step_limit";
  }
  return "?";
}

struct RunResult {
  RunEnd end = RunEnd::horizon;
  std::int64_t events = 0;
  std::int64_t impacts = 0;
};

template <class Engine, class Observer>
RunResult run(const Engine& engine, State& state, const RunLimits& limits, Observer&& observer) {
  RunResult result;
  SimTime horizon{state.time.cycle + limits.max_periods, state.time.phase};
  while (result.events < limits.max_events) {
    SimTime until = horizon;
    if (limits.checkpoint_periods > 0) {
      const SimTime checkpoint{state.time.cycle + limits.checkpoint_periods, state.time.phase};
      if (checkpoint < horizon) until = checkpoint;
    }
    Event ev = engine.advance(state, until);
    if (ev.kind == EventKind::horizon && !ev.step_limit && until < horizon) {
      ev.kind = EventKind::checkpoint;
      if (!observer(ev)) {
        result.end = RunEnd::observer;
        return result;
      }
      continue;
    }
    if (ev.kind == EventKind::horizon) {
      result.end = ev.step_limit ? RunEnd::step_limit : RunEnd::horizon;
      observer(ev);
      return result;
    }
    ++result.events;
    if (ev.kind == EventKind::impact) ++result.impacts;
    if (!observer(ev)) {
      result.end = RunEnd::observer;
      return result;
    }
  }
  result.end = RunEnd::max_events;
  return result;
}

}  // namespace gallop
