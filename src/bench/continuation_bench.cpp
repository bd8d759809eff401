#include "gallop/bench/continuation_bench.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

#include "gallop/analysis/continuation.hpp"
#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/engine/engine_factory.hpp"

namespace gallop {

ContinuationRate measure_continuation_rate(const Design& crawler, std::int64_t points) {
  Design d = crawler;
  d.model.pitch = false;
  d.contact.model = ContactModel::rigid;
  const double v0 = d.drive.voltage;
  const EngineFamily<RigidEngine> family = [d](double voltage) {
    Design at = d;
    at.drive.voltage = voltage;
    return make_rigid_engine(at, analyze(at));
  };
  const RigidEngine engine = family(v0);
  const TangentModel model = engine.linearisation();
  const ContactSystem& sys = engine.system();
  const double gamma0 = sys.amplitude[0] * sys.omega * sys.omega / sys.gravity;
  const double e = sys.restitution;
  const auto k = static_cast<std::int64_t>(std::floor(gamma0 * (1 + e) / (std::numbers::pi * (1 - e)))) - 10;
  if (k < 1) throw NumericalError("continuation bench: foot 0's Gamma is too small for a 1/K orbit");
  const PeriodicOrbit orbit = scan_periodic_orbit(engine, model, 1, k);
  if (!orbit.converged) throw NumericalError("continuation bench: " + orbit.failure);
  ContinuationOptions o;
  o.from = v0;
  o.to = v0 + 1.0;
  o.max_step = 1e-3;
  o.max_steps = points;
  const auto t0 = std::chrono::steady_clock::now();
  const ContinuationResult r = continue_orbit(family, orbit, v0, o);
  ContinuationRate out;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.points = static_cast<std::int64_t>(r.points.size());
  out.cycles = k;
  out.end = r.branches.empty() ? "" : r.branches[0].end;
  return out;
}

}  // namespace gallop
