#include "gallop/bench/regime_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/bench/engine_bench.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/engine/reference/odeint_rigid.hpp"

namespace gallop {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

Design table_regime(double gamma, double restitution) {
  Design d;
  d.model.kind = ModelKind::table;
  d.table.gamma = gamma;
  d.table.frequency = 50;
  d.contact.restitution = restitution;
  d.init.height = 1e-9;
  d.init.velocity = 0.1;
  return d;
}

}  // namespace

std::vector<BenchRegime> bench_regimes() {
  std::vector<BenchRegime> out;
  out.push_back({"table gamma=1.2 e=0.3", table_regime(1.2, 0.3)});
  for (double gamma : {1.4, 10.0, 1e3, 1e4}) {
    char name[64];
    std::snprintf(name, sizeof name, "table gamma=%g e=0.5", gamma);
    out.push_back({name, table_regime(gamma, 0.5)});
  }
  Design crawler;
  crawler.model.pitch = false;
  out.push_back({"crawler heave-only", crawler});
  crawler.model.pitch = true;
  out.push_back({"crawler heave+pitch", crawler});
  return out;
}

RegimeRate measure_regime(const BenchRegime& regime, double seconds) {
  const Design& design = regime.design;
  RegimeRate out;
  out.name = regime.name;
  const EngineRate engine = measure_engine_rate(design, 100'000, seconds);
  out.engine_impacts_per_second = engine.impacts_per_second();

  // simulate(): runs of transient + kept impacts sized to take about `seconds` in all.
  const BeamResponse beam = analyze(design);
  SimulateOptions so;
  so.impacts = std::clamp<std::int64_t>(static_cast<std::int64_t>(engine.impacts_per_second() * seconds / 8), 1000,
                                        max_kept_points);
  so.transient = so.impacts;
  for (const bool replay : {false, true}) {
    so.replay_periodic = replay;
    std::int64_t impacts = 0, events = 0, replayed = 0;
    double simulate_seconds = 0;
    const auto t0 = Clock::now();
    do {
      const auto t1 = Clock::now();
      const SimulationSummary s = simulate(design, beam, so);
      simulate_seconds += since(t1);
      impacts += s.impacts;
      events += s.events;
      replayed += s.replayed_events;
    } while (since(t0) < seconds);
    const double rate = simulate_seconds > 0 ? static_cast<double>(impacts) / simulate_seconds : 0;
    (replay ? out.simulate_replaying_impacts_per_second : out.simulate_impacts_per_second) = rate;
    if (replay && events > 0) out.replayed_share = static_cast<double>(replayed) / static_cast<double>(events);
  }

  // The peer, event by event from the engine's states.
  const RigidEngine rigid = make_rigid_engine(design, beam);
  OdeintOptions po;
  po.integrate_feet = false;
  po.abs_tolerance = po.rel_tolerance = 1e-10;
  const OdeintRigid peer(rigid.system(), po);
  const SimTime horizon{std::int64_t{1} << 50, 0.0};
  State state = initial_state(design, rigid.system());
  std::int64_t peer_impacts = 0;
  double peer_seconds = 0;
  const auto t2 = Clock::now();
  while (since(t2) < seconds) {
    State a = state, b = state;
    const Event ea = rigid.advance(a, horizon);
    const auto t3 = Clock::now();
    const Event eb = peer.advance(b, horizon);
    peer_seconds += since(t3);
    if (eb.kind == EventKind::impact) ++peer_impacts;
    if (ea.kind == EventKind::horizon) break;
    state = a;
    // Both go on from the engine's state; only events found alike are compared (the peer
    // cuts a chatter tail the engine sums, so near sticking their sequences differ).
    if (ea.kind != eb.kind || ea.foot != eb.foot) continue;
    out.max_phase_error_rad =
        std::max(out.max_phase_error_rad, std::fabs(ea.time.seconds_since(eb.time, rigid.system().omega)) *
                                              rigid.system().omega);
    if (ea.kind == EventKind::impact)
      out.max_velocity_error_relative =
          std::max(out.max_velocity_error_relative,
                   std::fabs(ea.velocity_before - eb.velocity_before) / std::max(std::fabs(ea.velocity_before), 1e-300));
    ++out.compared_events;
  }
  out.peer_impacts_per_second = peer_seconds > 0 ? static_cast<double>(peer_impacts) / peer_seconds : 0;
  out.peer_ratio = out.peer_impacts_per_second > 0 ? out.engine_impacts_per_second / out.peer_impacts_per_second : 0;
  return out;
}

}  // namespace gallop
