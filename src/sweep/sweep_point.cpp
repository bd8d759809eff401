#include "gallop/sweep/sweep_point.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "gallop/beam/beam.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/sweep/basins.hpp"
#include "gallop/sweep/tolerance.hpp"

namespace gallop {

PointResult point_result(SimulationSummary summary, const Design& design, const BeamResponse& beam) {
  PointResult r;
  r.run = std::move(summary);
  std::vector<SectionPoint>().swap(r.run.section);  // the row needs none of it
  r.feet = static_cast<int>(std::min<std::size_t>(beam.plant.feet.size(), max_feet));
  for (int i = 0; i < r.feet; ++i) r.gamma[i] = beam.plant.feet[i].gamma;
  r.validity = model_validity(design, beam);
  return r;
}

PointResult evaluate_point(const Design& design, const RunOptions& run) {
  const BeamResponse beam = analyze(design);
  PointResult r = point_result(simulate(design, beam, run.simulate), design, beam);
  if (run.has_basins()) {
    // On this thread: the sweep's workers are the parallelism. A release state below
    // the floor at this point's amplitudes throws InputError (a failed row naming it).
    const BasinCensus census = run_basins(design, run, run.basins, 1);
    PointBasins& b = r.basins;
    b.attractors = static_cast<int>(census.attractors.size());
    const BasinAttractor* top = nullptr;
    std::int64_t periodic = 0, chaotic = 0;  // shares from counts: exact 0 and 1
    for (const BasinAttractor& a : census.attractors) {
      if (a.signature.motion == MotionClass::periodic) periodic += a.count;
      if (a.signature.motion == MotionClass::chaotic) chaotic += a.count;
      if (!top || a.count > top->count) top = &a;
    }
    b.periodic_fraction = static_cast<double>(periodic) / static_cast<double>(census.states);
    b.chaotic_fraction = static_cast<double>(chaotic) / static_cast<double>(census.states);
    b.speed_min_m_s = census.speed_min_m_s;
    b.speed_mean_m_s = census.speed_mean_m_s;
    b.speed_max_m_s = census.speed_max_m_s;
    if (top) {
      b.top_fraction = top->fraction;
      b.top_class = top->signature.motion;
      b.top_period = top->signature.period;
      b.top_cycles = top->signature.cycles;
    }
  }
  if (run.has_tolerance()) r.tolerance = evaluate_tolerance(design, r.run, run);
  return r;
}

void check_point_starts(const Design& design, const RunOptions& run) {
  const BeamResponse beam = analyze(design);
  const Engine engine = make_engine(design, beam);
  (void)initial_state(design, contact_system(design, beam));
  if (run.has_basins()) validate_basin_spec(design, run.basins, BasinNames::study());
}

}  // namespace gallop
