#include "gallop/bench/engine_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "gallop/beam/beam.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/engine/reference/odeint_rigid.hpp"
#include "gallop/engine/run.hpp"

namespace gallop {
namespace {

using Clock = std::chrono::steady_clock;

// Runs `engine` for `events` events, recording them when `log` is given.
template <class Engine>
EngineRate timed_run(const Engine& engine, State state, std::int64_t events, std::vector<Event>* log) {
  RunLimits limits;
  limits.max_events = events;
  limits.max_periods = 1'000'000'000'000LL;
  auto t0 = Clock::now();
  RunResult r = run(engine, state, limits, [log](const Event& ev) {
    if (log && ev.kind != EventKind::horizon) log->push_back(ev);
    return true;
  });
  EngineRate rate;
  rate.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  rate.impacts = r.impacts;
  rate.events = r.events;
  return rate;
}

}  // namespace

EngineRate measure_engine_rate(const Design& design, std::int64_t min_impacts, double min_seconds) {
  const BeamResponse beam = analyze(design);
  const RigidEngine engine = make_rigid_engine(design, beam);
  State state = initial_state(design, engine.system());
  EngineRate total;
  // Chunks of events until both bounds are met; the state carries on between chunks.
  const std::int64_t chunk = std::max<std::int64_t>(min_impacts / 4, 1000);
  while (total.impacts < min_impacts || total.seconds < min_seconds) {
    RunLimits limits;
    limits.max_events = chunk;
    limits.max_periods = 1'000'000'000'000LL;
    auto t0 = Clock::now();
    RunResult r = run(engine, state, limits, [](const Event&) { return true; });
    total.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    total.impacts += r.impacts;
    total.events += r.events;
    if (r.end != RunEnd::max_events) break;  // came to rest or hit the time bound
  }
  return total;
}

OdeintComparison compare_with_odeint(const Design& design, std::int64_t events) {
  const BeamResponse beam = analyze(design);
  const RigidEngine engine = make_rigid_engine(design, beam);
  const OdeintRigid odeint(engine.system());  // default tolerances: event times to ~1e-9 period
  const double omega = engine.system().omega;
  const SimTime horizon{std::int64_t{1} << 50, 0.0};

  // Event by event: both integrators start every step from the engine's state, so the
  // comparison measures each one's event accuracy and cost on the same flights (the
  // nominal crawler is chaotic: whole trajectories cannot be compared).
  OdeintComparison out;
  State state = initial_state(design, engine.system());
  for (std::int64_t i = 0; i < events; ++i) {
    State a = state, b = state;
    auto t0 = Clock::now();
    Event ea = engine.advance(a, horizon);
    auto t1 = Clock::now();
    Event eb = odeint.advance(b, horizon);
    auto t2 = Clock::now();
    out.engine.seconds += std::chrono::duration<double>(t1 - t0).count();
    out.odeint.seconds += std::chrono::duration<double>(t2 - t1).count();
    for (const Event* ev : {&ea, &eb}) {
      EngineRate& r = ev == &ea ? out.engine : out.odeint;
      ++r.events;
      if (ev->kind == EventKind::impact) ++r.impacts;
    }
    if (ea.kind != eb.kind || ea.foot != eb.foot) break;
    double dt_periods = std::fabs(ea.time.seconds_since(eb.time, omega)) * omega / (2 * M_PI);
    out.max_time_error_periods = std::max(out.max_time_error_periods, dt_periods);
    double scale = std::max(std::fabs(ea.velocity_before), 1e-300);
    out.max_velocity_error = std::max(out.max_velocity_error, std::fabs(ea.velocity_before - eb.velocity_before) / scale);
    ++out.compared_events;
    state = a;
    if (ea.kind == EventKind::horizon) break;
  }
  // One engine event is too short to time alone: its rate comes from a long run of
  // the same trajectory.
  EngineRate longer = timed_run(engine, initial_state(design, engine.system()), 200'000, nullptr);
  if (longer.seconds > 0) out.engine = longer;
  return out;
}

CompliantRate measure_compliant_rate(const Design& design, double min_seconds, std::int64_t periods_per_run) {
  Design d = design;
  d.contact.model = ContactModel::compliant;
  const BeamResponse beam = analyze(d);
  CompliantOptions co = compliant_options(d);
  co.steady_skip = false;  // integrate every period: a skipped steady state would flatter the rate
  const CompliantEngine engine(contact_system(d, beam), co);
  CompliantRate out;
  const auto start = Clock::now();
  do {
    State s = initial_state(d, engine.system());
    const SimTime t0 = s.time;
    const SimTime horizon{s.time.cycle + std::max<std::int64_t>(periods_per_run, 1), s.time.phase};
    for (;;) {
      const Event ev = engine.advance(s, horizon);
      if (ev.kind == EventKind::horizon) break;
      if (ev.kind == EventKind::impact) ++out.onsets;
    }
    out.periods += static_cast<double>(s.time.cycle - t0.cycle) + (s.time.phase - t0.phase) / (2 * M_PI);
    ++out.runs;
    out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  } while (out.seconds < min_seconds);
  return out;
}

}  // namespace gallop
