// The compliant engine's carried tangent vectors (carried_tangent.hpp) and the Lyapunov
// exponents built on them (lyapunov.hpp, CarriedLyapunovObserver): the vectors against
// central finite differences of the engine's own trajectories over many contacts, the
// determinant of one isolated impact against e^2, and the exponents of the table's
// period-1 orbit converging to the rigid ones' as the stiffness grows.
#include "catch_compat.hpp"
#include <cmath>
#include <numbers>
#include <vector>

#include "gallop/analysis/lyapunov.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/engine/compliant_engine.hpp"
#include "gallop/engine/engine_factory.hpp"

using namespace gallop;

namespace {

struct Trajectory {
  State end;
  int events = 0, onsets = 0, releases = 0;
};

// Advance to `horizon` event by event, carrying `tangent` (may be null).
Trajectory advance_to(const CompliantEngine& eng, State s, const SimTime& horizon, CarriedTangent* tangent) {
  Trajectory t;
  for (;;) {
    const Event ev = eng.advance(s, horizon, tangent);
    if (ev.kind == EventKind::horizon) break;
    ++t.events;
    t.onsets += ev.kind == EventKind::impact;
    t.releases += ev.kind == EventKind::liftoff;
  }
  t.end = s;
  return t;
}

std::vector<double> body_of(const State& s, bool pitch) {
  if (pitch) return {s.body.height, s.body.velocity, s.body.pitch, s.body.pitch_rate};
  return {s.body.height, s.body.velocity};
}

void perturb(State& s, int component, double by) {
  double* x[4] = {&s.body.height, &s.body.velocity, &s.body.pitch, &s.body.pitch_rate};
  *x[component] += by;
}

}  // namespace

TEST_CASE("carried tangent vectors match central differences over many contacts", "[compliant][tangent]") {
  // The nominal crawler on Nylon released from 3 um, heave-only and heave + pitch: over
  // its first drive periods the feet land, indent and leave many times.
  // Each column of the carried tangent (identity at the start) must be the derivative of
  // the state at a fixed time with respect to that initial component, as the engine's
  // own perturbed runs give it: onsets that move, the approach speeds that move with
  // them (without their rows the error is 10 to 40 times larger here), releases.
  // With the Mindlin spring and pitch (friction.coefficient set) the tangential forces
  // turn the body: X' and the springs are carried too, with the spring's row set where a
  // sliding foot holds at the cone's edge (without that row the columns miss by 5e-4).
  struct Case { bool pitch, friction; };
  for (const Case c : {Case{false, false}, Case{true, false}, Case{true, true}}) {
    const bool pitch = c.pitch;
    Design d;
    d.contact.model = ContactModel::compliant;
    d.floor.material = "nylon";
    d.model.pitch = pitch;
    if (c.friction) d.friction.coefficient = 0.3;
    d.init.height = 3e-6;
    const BeamResponse beam = analyze(d);
    // At the production tolerances (1e-10) the numerical map's own derivative departs
    // from the exact flow's by up to 2e-4 here (its step sequence moves with the onsets);
    // at 1e-12 by under 1e-5. The carried vectors are the exact flow's.
    CompliantOptions options = compliant_options(d);
    options.abs_tolerance = options.rel_tolerance = 1e-12;
    const CompliantEngine eng(contact_system(d, beam), options);
    const State start = initial_state(d, eng.system());
    const int dim = pitch ? 4 : 2;
    // A horizon after a few dozen events, where no foot is near an event. With friction a
    // shorter one: later the run passes a spring whose oscillation peaks at the cone, where
    // the map is not differentiable (finite differences of 3e-6, 1e-5 and 1e-4 then each
    // disagree with the others in a different column).
    const SimTime horizon{start.time.cycle + (c.friction ? 16 : 40), 0.3};
    CarriedTangent tangent(dim, 2, dim);
    tangent.body = TangentMatrix::Identity(dim, dim);
    const Trajectory base = advance_to(eng, start, horizon, &tangent);
    REQUIRE(tangent.valid);
    CHECK(base.onsets >= 10);
    CHECK(base.releases >= 8);
    // Perturbation sizes: 1e-5 of each component's scale (the foot amplitude, its speed).
    const double L = eng.system().amplitude_max, V = L * eng.system().omega;
    const double lever = std::fabs(eng.system().lever[0]);
    const double scale[4] = {L, V, L / lever, V / lever};
    // Central differences of the engine's own runs, in scaled units (every component in
    // units of the foot amplitude or its speed).
    TangentMatrix fd(dim, dim), carried(dim, dim);
    for (int j = 0; j < dim; ++j) {
      const double h = 1e-5 * scale[j];
      State up = start, down = start;
      perturb(up, j, h);
      perturb(down, j, -h);
      const Trajectory a = advance_to(eng, up, horizon, nullptr), b = advance_to(eng, down, horizon, nullptr);
      REQUIRE(a.events == base.events);
      REQUIRE(b.events == base.events);
      const std::vector<double> xa = body_of(a.end, pitch), xb = body_of(b.end, pitch);
      for (int r = 0; r < dim; ++r) {
        fd(r, j) = (xa[static_cast<size_t>(r)] - xb[static_cast<size_t>(r)]) / (2 * h) * scale[j] / scale[r];
        carried(r, j) = tangent.body(r, j) * scale[j] / scale[r];
      }
    }
    // Relative to the map's size: with pitch the columns grow by up to 1e2 over these
    // contacts, and a column that stays small carries the others' share of the error.
    const double size = fd.cwiseAbs().maxCoeff(), worst = (fd - carried).cwiseAbs().maxCoeff() / size;
    INFO("pitch " << pitch << " friction " << c.friction << ": finite differences\n" << fd << "\ncarried\n" << carried);
    CHECK(size > 1);
    CHECK(worst < 3e-5);
  }
}

namespace {

// The bouncing-ball table at 50 Hz released at 0.0981 m/s (the period-1 flight's
// take-off speed, g pi / omega), rigid or on a Hertz floor of stiffness K.
SimulationSummary table_run(double gamma, double e, double stiffness, std::int64_t transient, std::int64_t impacts) {
  Design d;
  d.model.kind = ModelKind::table;
  d.table.frequency = 50;
  d.table.gamma = gamma;
  d.contact.restitution = e;
  if (stiffness > 0) {
    d.contact.model = ContactModel::compliant;
    d.contact.stiffness = stiffness;
  }
  d.init.height = 1e-6;
  d.init.velocity = 0.0981;
  SimulateOptions so;
  so.transient = transient;
  so.impacts = impacts;
  return simulate(d, analyze(d), so);
}

double sum_of(const std::vector<double>& spectrum) {
  double s = 0;
  for (double x : spectrum) s += x;
  return s;
}

}  // namespace

TEST_CASE("compliant exponents of the table's period-1 orbit converge to the rigid ones as K grows", "[compliant][tangent]") {
  // Gamma = 1.3, e = 0.5: a stable period-1 orbit whose rigid multipliers are a complex
  // pair of modulus e (model.md s.4), so both exponents are ln e per impact and they sum
  // to 2 ln e, the determinant of one Newton impact. On a Hertz floor the sum is the
  // contact's phase-space contraction, which tends to that as the contact shortens,
  // like the events, as K^(-2/5).
  const double e = 0.5, target = 2 * std::log(e);
  std::vector<double> K, deviation;
  for (double k : {1e7, 1e8, 1e9, 1e10, 1e11}) {
    const SimulationSummary r = table_run(1.3, e, k, 200, 200);
    REQUIRE(r.classification.motion == MotionClass::periodic);
    CHECK(r.classification.period == 1);
    REQUIRE(r.lyapunov.computed);
    REQUIRE(r.lyapunov.spectrum.size() == 2);
    K.push_back(k);
    deviation.push_back(std::fabs(sum_of(r.lyapunov.spectrum) - target));
    // The largest of a complex pair wanders about ln e over a finite window.
    CHECK(r.lyapunov.per_point == Approx(std::log(e)).margin(0.02));
  }
  for (size_t i = 1; i < K.size(); ++i) CHECK(deviation[i] < deviation[i - 1]);
  CHECK(deviation.back() < 3e-4);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < K.size(); ++i) {
    const double x = std::log(K[i]), y = std::log(deviation[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double n = static_cast<double>(K.size()), slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  INFO("|sum - 2 ln e| falls as K^" << slope);
  CHECK(slope < -0.3);
  CHECK(slope > -0.6);
}

TEST_CASE("a chaotic compliant table run is chaotic, with the rigid exponent", "[compliant][tangent]") {
  // Gamma = 4, e = 0.9: the rigid table is chaotic (no sticking). On a floor stiff
  // enough that a contact lasts 1e-4 of the time the compliant run is chaotic too (it
  // was `aperiodic` before the engine carried tangent vectors), its largest exponent
  // the rigid one's within their errors, and its spectrum sums to 2 ln e per impact.
  const SimulationSummary rigid = table_run(4, 0.9, 0, 500, 2000);
  const SimulationSummary soft = table_run(4, 0.9, 1e12, 500, 2000);
  REQUIRE(rigid.classification.motion == MotionClass::chaotic);
  CHECK(soft.classification.motion == MotionClass::chaotic);
  REQUIRE(soft.lyapunov.computed);
  const double sigma = std::hypot(rigid.lyapunov.error, soft.lyapunov.error);
  INFO("rigid " << rigid.lyapunov.per_point << " +- " << rigid.lyapunov.error << ", compliant "
                << soft.lyapunov.per_point << " +- " << soft.lyapunov.error);
  CHECK(std::fabs(soft.lyapunov.per_point - rigid.lyapunov.per_point) < 3 * sigma);
  CHECK(soft.lyapunov.per_point > 1.5);
  CHECK(sum_of(soft.lyapunov.spectrum) == Approx(2 * std::log(0.9)).margin(1e-4));
}
