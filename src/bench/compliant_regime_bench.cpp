#include "gallop/bench/compliant_regime_bench.hpp"

#include <algorithm>
#include <chrono>

#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/bench/engine_bench.hpp"
#include "gallop/design/design_keys.hpp"

namespace gallop {
namespace {

using Clock = std::chrono::steady_clock;

CompliantRegime regime(std::string name, std::vector<std::string> assignments) {
  CompliantRegime r{std::move(name), std::move(assignments), Design{}};
  for (const std::string& a : r.assignments) set_assignment(r.design, a);
  validate(r.design);
  return r;
}

}  // namespace

std::vector<CompliantRegime> compliant_regimes() {
  // 30 V x drive.amplitude_scale 0.17454867847972394 (gallop calibrate), and 1 V x it.
  const std::vector<std::string> delrin{"contact.model=compliant", "floor.material=delrin",
                                        "drive.voltage=5.236460354391718"};
  auto with = [](std::vector<std::string> keys, std::initializer_list<const char*> more) {
    keys.insert(keys.end(), more.begin(), more.end());
    return keys;
  };
  std::vector<CompliantRegime> out;
  out.push_back(regime("delrin heave-only", delrin));
  out.push_back(regime("delrin heave-only rigid tangential", with(delrin, {"contact.tangential=rigid"})));
  out.push_back(regime("delrin pitch+friction+mindlin",
                       with(delrin, {"model.pitch=true", "friction.coefficient=0.25", "contact.tangential=mindlin"})));
  out.push_back(regime("steel permanent contact heave-only", {"contact.model=compliant", "floor.material=steel",
                                                   "drive.voltage=0.17454867847972394", "init.height=3e-8"}));
  out.push_back(regime("reverse drive heave-only", with(delrin, {"model.beam=fe", "drive.mode=3", "damping.zeta=0.000466",
                                                      "contact.restitution=0.6", "init.height=1e-8"})));
  return out;
}

CompliantRegimeRate measure_compliant_regime(const CompliantRegime& regime, double seconds,
                                             std::int64_t periods_per_run) {
  CompliantRegimeRate out;
  out.name = regime.name;
  const CompliantRate engine = measure_compliant_rate(regime.design, seconds, periods_per_run);
  out.engine_periods_per_second = engine.periods_per_second();
  out.engine_periods = engine.periods;
  out.onsets_per_period = engine.periods > 0 ? static_cast<double>(engine.onsets) / engine.periods : 0;

  // simulate(): 200 + 1000 section points, at most periods_per_run periods a run (a
  // permanent contact has no section points: it ends on that bound).
  const BeamResponse beam = analyze(regime.design);
  SimulateOptions so;
  so.transient = 200;
  so.impacts = 1000;
  so.max_periods = std::max<std::int64_t>(periods_per_run, 1);
  double wall = 0;
  const auto t0 = Clock::now();
  do {
    const auto t1 = Clock::now();
    const SimulationSummary s = simulate(regime.design, beam, so);
    wall += std::chrono::duration<double>(Clock::now() - t1).count();
    out.simulate_periods += s.simulated_s * beam.drive_frequency_hz;
  } while (std::chrono::duration<double>(Clock::now() - t0).count() < seconds);
  out.simulate_periods_per_second = wall > 0 ? out.simulate_periods / wall : 0;
  return out;
}

}  // namespace gallop
