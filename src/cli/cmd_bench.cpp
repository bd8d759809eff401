// gallop bench: the engine's impacts per second on the nominal crawler, its speed ratio
// against the Odeint integrator at matched accuracy, the compliant engine's drive
// periods per second (nominal crawler on the design's floor, Delrin by default), the
// periods per second where the device lives (compliant_regime_bench.hpp), the
// sweep's 2-thread speedup, the basin census rate and the continuation's branch points
// per second (continuation_bench.hpp), all measured in this one run.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_common.hpp"
#include "commands.hpp"
#include "provenance.hpp"
#include "gallop/bench/basin_bench.hpp"
#include "gallop/bench/compliant_regime_bench.hpp"
#include "gallop/bench/continuation_bench.hpp"
#include "gallop/bench/engine_bench.hpp"
#include "gallop/bench/regime_bench.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/bench/sweep_bench.hpp"

namespace gallop::cli {
namespace {

struct BenchArgs {
  DesignOptions design;
  bool json = false;
  double seconds = 2.0;
  long long odeint_events = 6;
  double regime_seconds = 0.5;
  bool compliant_regimes = true;
};

// Every rate of one bench run, measured in this order.
struct BenchRates {
  Design heave;  // the design heave-only, friction as given (the engine's and Odeint's)
  EngineRate rate, rate_frictionless, rate_sticking, rate_sticking_frictionless;
  EngineRate rate_pitch, rate_pitch_frictionless, rate_pitch_friction;
  OdeintComparison cmp;
  CompliantRate compliant;
  SweepSpeedup sweep;
  std::vector<RegimeRate> regimes;
  std::vector<CompliantRegimeRate> compliant_regimes;
  BasinRate basin_table, basin_crawler;
  ContinuationRate continuation;
};

BenchRates measure(const Design& design, const BenchArgs& a) {
  auto say = [&](const char* what) {
    if (!a.json) std::fprintf(stderr, "bench: %s...\n", what);
  };
  BenchRates m;
  say("event-driven engine, heave-only");
  m.heave = design;
  const Design& heave = m.heave;
  m.heave.model.pitch = false;
  m.rate = measure_engine_rate(heave, 1'000'000, a.seconds);
  // Friction's cost, measured against the same runs without it (mu = 0) in this run:
  // the nominal crawler (friction at impacts only: it never sticks) and a sticking one
  // (feet at L/4 and 3L/4, 8 mV: both feet slide in persistent contact 47 % of the time).
  say("event-driven engine, heave-only, friction off (mu = 0)");
  Design frictionless = heave;
  frictionless.friction.coefficient = 0.0;
  m.rate_frictionless = measure_engine_rate(frictionless, 500'000, a.seconds / 2);
  Design sticking = heave;
  sticking.feet.fractions = {0.25, 0.75};
  sticking.drive.voltage = 0.008;
  say("event-driven engine, sticking crawler, friction on and off");
  m.rate_sticking = measure_engine_rate(sticking, 100'000, a.seconds / 4);
  sticking.friction.coefficient = 0.0;
  m.rate_sticking_frictionless = measure_engine_rate(sticking, 100'000, a.seconds / 4);
  say("event-driven engine, heave + pitch");
  Design pitch = design;
  pitch.model.pitch = true;
  m.rate_pitch = measure_engine_rate(pitch, 200'000, a.seconds / 2);
  // With pitch, friction (set explicitly: the floor preset's mu, as heave-only) couples
  // into the vertical motion: stick-slip modes and Stronge's impact process.
  say("event-driven engine, heave + pitch with friction");
  Design pitch_friction = pitch;
  pitch_friction.friction.coefficient = friction_coefficient(heave);
  pitch.friction.coefficient = 0.0;
  m.rate_pitch_frictionless = measure_engine_rate(pitch, 200'000, a.seconds / 4);
  m.rate_pitch_friction = measure_engine_rate(pitch_friction, 200'000, a.seconds / 4);
  say("Odeint integrator over the same trajectory");
  m.cmp = compare_with_odeint(heave, a.odeint_events);
  say("compliant-contact engine");
  m.compliant = measure_compliant_rate(design, a.seconds / 4);
  say("sweep on 1 and 2 threads");
  m.sweep = measure_sweep_speedup(speedup_study(), 2);
  say("regimes: engine, simulate and the lab-frame Odeint peer");
  for (const BenchRegime& r : bench_regimes()) m.regimes.push_back(measure_regime(r, a.regime_seconds));
  if (a.compliant_regimes) {
    say("compliant regimes: engine and simulate, drive periods per second");
    for (const CompliantRegime& r : compliant_regimes())
      m.compliant_regimes.push_back(measure_compliant_regime(r, a.regime_seconds));
  }
  say("basin census, table limit and nominal crawler, 2 threads");
  m.basin_table = measure_basin_rate(true, design, 4000, 2);
  m.basin_crawler = measure_basin_rate(false, design, 2000, 2);
  say("continuation, nominal crawler");
  m.continuation = measure_continuation_rate(design, 1000);
  return m;
}

nlohmann::json bench_json(const Design& design, const BenchArgs& a, const BenchRates& m) {
  const Design& heave = m.heave;
  nlohmann::json j{
      {"impacts_per_second", m.rate.impacts_per_second()},
      {"impacts_per_second_pitch", m.rate_pitch.impacts_per_second()},
      {"engine_impacts", m.rate.impacts},
      {"engine_seconds", m.rate.seconds},
      {"friction_coefficient", friction_coefficient(heave)},
      {"impacts_per_second_no_friction", m.rate_frictionless.impacts_per_second()},
      {"friction_cost", m.rate_frictionless.impacts_per_second() / m.rate.impacts_per_second()},
      {"impacts_per_second_sticking", m.rate_sticking.impacts_per_second()},
      {"impacts_per_second_sticking_no_friction", m.rate_sticking_frictionless.impacts_per_second()},
      {"friction_cost_sticking",
       m.rate_sticking_frictionless.impacts_per_second() / m.rate_sticking.impacts_per_second()},
      {"impacts_per_second_pitch_friction", m.rate_pitch_friction.impacts_per_second()},
      {"friction_cost_pitch",
       m.rate_pitch_frictionless.impacts_per_second() / m.rate_pitch_friction.impacts_per_second()},
      {"odeint_ratio", m.cmp.ratio()},
      {"odeint_impacts_per_second", m.cmp.odeint.impacts_per_second()},
      {"odeint_compared_events", m.cmp.compared_events},
      {"odeint_max_time_error_periods", m.cmp.max_time_error_periods},
      {"odeint_max_velocity_error_relative", m.cmp.max_velocity_error},
      {"compliant_periods_per_second", m.compliant.periods_per_second()},
      {"compliant_periods", m.compliant.periods},
      {"compliant_onsets", m.compliant.onsets},
      {"compliant_seconds", m.compliant.seconds},
      {"compliant_floor", design.floor.material},
      {"sweep_speedup_2_threads", m.sweep.speedup},
      {"sweep_points", m.sweep.points},
      {"sweep_seconds_1_thread", m.sweep.seconds_1},
      {"sweep_seconds_2_threads", m.sweep.seconds_n},
      {"basin_states_per_second", m.basin_table.states_per_second()},
      {"basin_states", m.basin_table.states},
      {"basin_attractors", m.basin_table.attractors},
      {"basin_states_per_second_crawler", m.basin_crawler.states_per_second()},
      {"basin_states_crawler", m.basin_crawler.states},
      {"basin_threads", m.basin_table.threads},
      {"continuation_points_per_second", m.continuation.points_per_second()},
      {"continuation_points", m.continuation.points},
      {"continuation_seconds", m.continuation.seconds},
      {"continuation_cycles", m.continuation.cycles},
      {"continuation_end", m.continuation.end},
      {"hardware_threads", std::thread::hardware_concurrency()},
      {"provenance", provenance_json(&design, {{"seconds", a.seconds},
                                               {"odeint_events", a.odeint_events},
                                               {"regime_seconds", a.regime_seconds},
                                               {"compliant_regimes", a.compliant_regimes}})},
  };
  nlohmann::json rj = nlohmann::json::array();
  for (const RegimeRate& r : m.regimes)
    rj.push_back({{"regime", r.name},
                  {"engine_impacts_per_second", r.engine_impacts_per_second},
                  {"simulate_impacts_per_second", r.simulate_impacts_per_second},
                  {"simulate_replaying_impacts_per_second", r.simulate_replaying_impacts_per_second},
                  {"replayed_share", r.replayed_share},
                  {"peer_impacts_per_second", r.peer_impacts_per_second},
                  {"peer_ratio", r.peer_ratio},
                  {"peer_compared_events", r.compared_events},
                  {"peer_max_phase_error_rad", r.max_phase_error_rad},
                  {"peer_max_velocity_error_relative", r.max_velocity_error_relative}});
  j["regimes"] = rj;
  nlohmann::json cj = nlohmann::json::array();
  const std::vector<CompliantRegime> defined = compliant_regimes();
  for (std::size_t i = 0; i < m.compliant_regimes.size(); ++i) {
    const CompliantRegimeRate& r = m.compliant_regimes[i];
    cj.push_back({{"regime", r.name},
                  {"keys", defined[i].assignments},
                  {"engine_periods_per_second", r.engine_periods_per_second},
                  {"engine_periods", r.engine_periods},
                  {"onsets_per_period", r.onsets_per_period},
                  {"simulate_periods_per_second", r.simulate_periods_per_second},
                  {"simulate_periods", r.simulate_periods}});
  }
  j["compliant_regimes"] = cj;
  j["peer"] = "lab-frame Odeint dopri5 dense output, rtol = atol = 1e-10, max step T/20 (regime_bench.hpp)";
  return j;
}

void print_bench(const Design& design, const BenchRates& m) {
  const Design& heave = m.heave;
  std::printf("event-driven engine   %.3g impacts/s heave-only (%lld impacts in %.2f s), %.3g impacts/s heave+pitch\n",
              m.rate.impacts_per_second(), static_cast<long long>(m.rate.impacts), m.rate.seconds,
              m.rate_pitch.impacts_per_second());
  std::printf("friction              mu = %.3g: %.3g impacts/s without it (cost x%.2f); sticking crawler %.3g with, "
              "%.3g without (cost x%.2f)\n",
              friction_coefficient(heave), m.rate_frictionless.impacts_per_second(),
              m.rate_frictionless.impacts_per_second() / m.rate.impacts_per_second(), m.rate_sticking.impacts_per_second(),
              m.rate_sticking_frictionless.impacts_per_second(),
              m.rate_sticking_frictionless.impacts_per_second() / m.rate_sticking.impacts_per_second());
  std::printf("friction with pitch   %.3g impacts/s with, %.3g without (cost x%.2f: coupled stick-slip, Stronge impacts)\n",
              m.rate_pitch_friction.impacts_per_second(), m.rate_pitch_frictionless.impacts_per_second(),
              m.rate_pitch_frictionless.impacts_per_second() / m.rate_pitch_friction.impacts_per_second());
  std::printf("odeint integrator     %.3g impacts/s; engine/odeint = %.3g at matched accuracy "
              "(%lld events agree to %.2g periods, velocities to %.2g)\n",
              m.cmp.odeint.impacts_per_second(), m.cmp.ratio(), static_cast<long long>(m.cmp.compared_events),
              m.cmp.max_time_error_periods, m.cmp.max_velocity_error);
  std::printf("compliant engine      %.3g drive periods/s on %s (%.0f periods, %lld contact onsets in %.2f s)\n",
              m.compliant.periods_per_second(), design.floor.material.c_str(), m.compliant.periods,
              static_cast<long long>(m.compliant.onsets), m.compliant.seconds);
  std::printf("sweep                 %lld points: %.2f s on 1 thread, %.2f s on 2: speedup %.2f\n",
              static_cast<long long>(m.sweep.points), m.sweep.seconds_1, m.sweep.seconds_n, m.sweep.speedup);
  std::printf("regimes               impacts/s: engine, simulate, lab-frame Odeint peer (ratio; events compared, "
              "largest phase error)\n");
  for (const RegimeRate& r : m.regimes)
    std::printf("  %-22s %9.3g %9.3g %9.3g  (%8.3g; %lld, %.1e rad)\n", r.name.c_str(), r.engine_impacts_per_second,
                r.simulate_impacts_per_second, r.peer_impacts_per_second, r.peer_ratio,
                static_cast<long long>(r.compared_events), r.max_phase_error_rad);
  if (!m.compliant_regimes.empty())
    std::printf("compliant regimes     drive periods/s: engine (no tangents, no steady skip), simulate (tangents, "
                "Lyapunov, steady skip); contact onsets per period\n");
  for (const CompliantRegimeRate& r : m.compliant_regimes)
    std::printf("  %-36s %9.3g %9.3g  (%.3g onsets/period)\n", r.name.c_str(), r.engine_periods_per_second,
                r.simulate_periods_per_second, r.onsets_per_period);
  std::printf("basin census          %.3g release states/s on the table limit (%lld states, %d attractors), "
              "%.3g on the nominal crawler (%lld states), %d threads\n",
              m.basin_table.states_per_second(), static_cast<long long>(m.basin_table.states), m.basin_table.attractors,
              m.basin_crawler.states_per_second(), static_cast<long long>(m.basin_crawler.states), m.basin_table.threads);
  std::printf("continuation          %.3g branch points/s on the nominal crawler's 1/%lld orbit over drive.voltage "
              "(%lld points in %.2f s, ends: %s)\n",
              m.continuation.points_per_second(), static_cast<long long>(m.continuation.cycles),
              static_cast<long long>(m.continuation.points), m.continuation.seconds, m.continuation.end.c_str());
}

int run_bench(CLI::App* cmd, const BenchArgs& a) {
  if (!(a.seconds > 0 && a.seconds <= 3600)) throw InputError("--seconds", "must be in (0, 3600]");
  if (a.odeint_events < 2 || a.odeint_events > 1'000'000) throw InputError("--odeint-events", "must be in [2, 1e6]");
  if (!(a.regime_seconds > 0 && a.regime_seconds <= 600)) throw InputError("--regime-seconds", "must be in (0, 600]");
  const Design design = a.design.build(*cmd);
  const BenchRates m = measure(design, a);
  if (a.json) std::cout << bench_json(design, a, m).dump(2) << "\n";
  else print_bench(design, m);
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("bench", "benchmarks: engine impacts per second and speed ratios, measured in one run");
  static BenchArgs args;
  args.design.base = thesis_paper1_design;  // the regimes are the Paper I crawler's
  args.design.add_to(*cmd);
  cmd->add_option("--seconds", args.seconds, "minimum wall time of the engine measurement")->capture_default_str();
  cmd->add_option("--odeint-events", args.odeint_events, "events integrated by Odeint for the ratio")
      ->transform(integer_in(2, 1'000'000))
      ->capture_default_str();
  cmd->add_option("--regime-seconds", args.regime_seconds,
                  "wall time of each of a regime's measurements (engine, simulate, peer; compliant: engine, simulate)")
      ->capture_default_str();
  cmd->add_flag("!--no-compliant-regimes", args.compliant_regimes,
                "skip compliant_regimes (tools/bench_compliant_binaries.sh measures its keys on two binaries)");
  cmd->add_flag("--json", args.json, "one JSON object instead of the table");
  cmd->callback([&action, cmd] { action = [cmd] { return run_bench(cmd, args); }; });
}

}  // namespace gallop::cli
