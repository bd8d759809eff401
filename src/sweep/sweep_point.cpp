#include "gallop/sweep/sweep_point.hpp"

#include <algorithm>

#include "gallop/beam/beam.hpp"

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
  // Largest Lyapunov exponent per section point (-inf: superstable, a heave-only sticking
  // phase; NaN: not computed) and the largest Floquet multiplier modulus when periodic
  // (the CSV writes it only then). Out_of_model: the exponent is the small-angle
  // equations', kept as computed; the class says it is not a crawler's.
  if (s.lyapunov.computed) r.lyapunov = s.lyapunov.per_point;
  if (s.floquet.computed) r.floquet_modulus = s.floquet.max_modulus;
  return r;
}

}  // namespace gallop
