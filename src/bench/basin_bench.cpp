#include "gallop/bench/basin_bench.hpp"

#include <chrono>
#include <numbers>

#include "gallop/sweep/basins.hpp"

namespace gallop {

BasinRate measure_basin_rate(bool table, const Design& crawler, std::int64_t states, int threads) {
  Design d = crawler;
  BasinSpec spec;
  spec.random = true;
  spec.samples = states;
  spec.seed = 1;
  const double two_pi = 2 * std::numbers::pi;
  if (table) {
    d = Design{};
    d.model.kind = ModelKind::table;
    d.table.frequency = 50;
    d.table.gamma = 1.14;
    d.contact.restitution = 0.7;
    d.init.height = 1.2e-4;
    spec.axes = {{"init.velocity", 0.02, 0.3, 1}, {"init.phase", 0.0, two_pi, 1}};
  } else {
    spec.axes = {{"init.height", 5e-6, 50e-6, 1}, {"init.phase", 0.0, two_pi, 1}};
  }
  validate_basin_spec(d, spec);
  const auto t0 = std::chrono::steady_clock::now();
  const BasinCensus c = run_basins(d, RunOptions{}, spec, threads);
  BasinRate r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.states = c.states;
  r.threads = threads;
  r.attractors = static_cast<int>(c.attractors.size());
  return r;
}

}  // namespace gallop
