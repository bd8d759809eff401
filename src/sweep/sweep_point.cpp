#include "gallop/sweep/sweep_point.hpp"

#include <algorithm>

#include "gallop/beam/beam.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/sweep/basins.hpp"

namespace gallop {

PointResult evaluate_point(const Design& design, const RunOptions& run) {
  const BeamResponse beam = analyze(design);
  const SimulationSummary s = simulate(design, beam, run.simulate);
  PointResult r;
  const Classification& c = s.classification;
  r.motion = c.motion;
  if (c.motion == MotionClass::periodic) {
    r.period = c.period;
    r.cycles = c.cycles;
    r.sticks = c.sticks;
  }
  r.max_height_m = s.max_height_m;
  r.max_pitch_rad = s.max_pitch_rad;
  r.max_pitch_run_rad = s.max_pitch_run_rad;
  r.feet = static_cast<int>(std::min<std::size_t>(beam.plant.feet.size(), max_feet));
  for (int i = 0; i < r.feet; ++i) {
    r.gamma[i] = beam.plant.feet[i].gamma;
    if (static_cast<std::size_t>(i) < s.contact_fraction.size()) r.contact_fraction[i] = s.contact_fraction[i];
    if (static_cast<std::size_t>(i) < s.contact_force_mean_n.size()) r.contact_force_mean[i] = s.contact_force_mean_n[i];
    if (static_cast<std::size_t>(i) < s.contact_force_peak_n.size()) r.contact_force_peak[i] = s.contact_force_peak_n[i];
  }
  r.impacts = s.impacts;
  r.unsettled_reason = unsettled_reason(s);
  for (int i = 0; i < r.feet && static_cast<std::size_t>(i) < s.mean_indentation_m.size(); ++i)
    r.mean_indentation[i] = s.mean_indentation_m[i];
  r.speed_m_s = s.speed_m_s;
  r.speed_stderr_m_s = s.speed_stderr_m_s;
  for (int i = 0; i < r.feet && static_cast<std::size_t>(i) < s.slip_fraction.size(); ++i)
    r.slip_fraction[i] = s.slip_fraction[i];
  r.gait_repeats = c.motion == MotionClass::periodic && c.gait_repeats;
  // Largest Lyapunov exponent per section point (-inf: superstable, a heave-only sticking
  // phase; NaN: not computed) and the largest Floquet multiplier modulus when periodic
  // (the CSV writes it only then). Out_of_model: the exponent is the small-angle
  // equations', kept as computed; the class says it is not a crawler's.
  if (s.lyapunov.computed) r.lyapunov = s.lyapunov.per_point;
  if (s.floquet.computed) r.floquet_modulus = s.floquet.max_modulus;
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
    if (top) {
      b.top_fraction = top->fraction;
      b.top_class = top->signature.motion;
      b.top_period = top->signature.period;
      b.top_cycles = top->signature.cycles;
    }
  }
  return r;
}

void check_point_starts(const Design& design, const RunOptions& run) {
  const BeamResponse beam = analyze(design);
  const Engine engine = make_engine(design, beam);
  (void)initial_state(design, contact_system(design, beam));
  if (run.has_basins()) validate_basin_spec(design, run.basins);
}

}  // namespace gallop
