// Mindlin's tangential spring on a compliant floor (docs/compliant_engine.md, "Mindlin"):
// a block sliding to rest against Coulomb's closed form, mu = 0, the mirrored crawler,
// the rigid limit as k_t grows, the energy the law may only take away, the stick events
// between dense-output samples, and the keys.
#include "catch_compat.hpp"
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/engine/compliant_engine.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/engine/hertz_contact.hpp"
#include "table_limit.hpp"

using namespace gallop;
using gallop::test::text_of;

namespace {

constexpr double g0 = 9.80665;

// One foot (the table model) on a compliant floor, friction mu, the Mindlin spring k_t.
Design table_on_floor(double gamma, double tangential_gamma, double mu, double kt, double hz = 30e3) {
  Design d = gallop::test::table_design(gamma, 0.5, hz);
  set_key(d, "contact.model", "compliant");
  set_key(d, "table.tangential_gamma", text_of(tangential_gamma));
  set_key(d, "friction.coefficient", text_of(mu));
  if (kt > 0) set_key(d, "contact.tangential_stiffness", text_of(kt));
  validate(d);
  return d;
}

// The energy of the surge and the springs, J: (1/2) m X'^2 + (1/2) sum k_t delta^2.
double tangential_energy(const CompliantEngine& eng, const State& s) {
  double e = 0.5 * eng.system().mass * s.body.surge_velocity * s.body.surge_velocity;
  for (int i = 0; i < eng.system().feet; ++i)
    e += 0.5 * eng.tangential_stiffness(i) * s.tangential_displacement[i] * s.tangential_displacement[i];
  return e;
}

SimulationSummary run(const Design& d, int transient, int impacts) {
  SimulateOptions o;
  o.transient = transient;
  o.impacts = impacts;
  return simulate(d, analyze(d), o);
}

}  // namespace

TEST_CASE("a block sliding to rest on a compliant floor stops where Coulomb says", "[mindlin]") {
  // The table at rest (Gamma = 0), the block resting on its static Hertz sink and launched
  // along the floor at v0: it slides against mu m g, so it stops after v0 / (mu g) having
  // gone v0^2 / (2 mu g); then the spring holds it, ringing within one cap mu m g / k_t of
  // where it stopped, its force never above mu N.
  const double mu = 0.3, kt = 1e5, v0 = 0.01, hz = 100;
  const Design d = table_on_floor(0, 0, mu, kt, hz);
  const BeamResponse beam = analyze(d);
  const CompliantEngine eng(contact_system(d, beam), compliant_options(d));
  REQUIRE(eng.tangential_stiffness(0) == Approx(kt));
  const double m = eng.system().mass, W = m * g0, sink = static_indentation(W, eng.stiffness());
  State s;
  s.body.height = -sink;
  s.body.surge_velocity = v0;
  s.contact[0] = FootContact::stuck;
  s.approach_speed[0] = 1e-3;
  s.slip[0] = 1;
  const double t_stop = v0 / (mu * g0), x_stop = v0 * v0 / (2 * mu * g0), cap = mu * W / kt;
  REQUIRE(cap < 0.01 * x_stop);
  const SimTime horizon = SimTime::from_phase(2 * M_PI * hz * 3 * t_stop);
  const Event ev = eng.advance(s, horizon);
  REQUIRE(ev.kind == EventKind::horizon);
  CHECK(ev.slip_time[0] == Approx(t_stop).epsilon(1e-6));
  CHECK(s.body.surge <= x_stop * (1 + 1e-7));
  CHECK(s.body.surge >= x_stop - 2 * cap - 1e-7 * x_stop);
  CHECK(std::fabs(s.body.surge_velocity) <= std::sqrt(kt / m) * cap * (1 + 1e-6));
  CHECK(kt * std::fabs(s.tangential_displacement[0]) <= mu * eng.contact_force(s, 0) * (1 + 1e-9));
}

TEST_CASE("mu = 0 gives no surge at all, heave-only and with pitch", "[mindlin]") {
  for (bool pitch : {false, true}) {
    Design d;
    set_key(d, "contact.model", "compliant");
    set_key(d, "drive.amplitude_scale", "0.1745");
    set_key(d, "friction.coefficient", "0");
    set_key(d, "model.pitch", pitch ? "true" : "false");
    validate(d);
    const SimulationSummary r = run(d, 20, 40);
    CHECK(r.speed_m_s == 0.0);
  }
}

TEST_CASE("the mirrored crawler slides the other way, exactly", "[mindlin]") {
  // x -> -x: the levers and the tips' horizontal motion change sign, the depths do not;
  // then X -> -X and theta -> -theta while the heights stay, event by event.
  for (bool pitch : {false, true}) {
    Design d;
    set_key(d, "contact.model", "compliant");
    set_key(d, "drive.amplitude_scale", "0.1745");
    set_key(d, "friction.coefficient", "0.3");
    set_key(d, "model.pitch", pitch ? "true" : "false");
    validate(d);
    const BeamResponse beam = analyze(d);
    const ContactSystem sys = contact_system(d, beam);
    ContactSystem mirror = sys;
    for (int i = 0; i < sys.feet; ++i) mirror.lever[i] = -sys.lever[i], mirror.ts[i] = -sys.ts[i], mirror.tc[i] = -sys.tc[i];
    const CompliantEngine eng(sys, compliant_options(d)), eng_m(mirror, compliant_options(d));
    State s = initial_state(d, sys), sm = s;
    const SimTime horizon{1'000'000, 0.0};
    double moved = 0;
    for (int n = 0; n < 300; ++n) {
      const Event a = eng.advance(s, horizon), b = eng_m.advance(sm, horizon);
      REQUIRE(a.kind == b.kind);
      REQUIRE(a.foot == b.foot);
      CHECK(sm.body.height == Approx(s.body.height).epsilon(1e-12));
      CHECK(sm.body.surge == Approx(-s.body.surge).epsilon(1e-12));
      CHECK(sm.body.pitch == Approx(-s.body.pitch).margin(1e-15));
      moved = std::fabs(s.body.surge);
    }
    CHECK(moved > 1e-7);  // it did move
  }
}

TEST_CASE("as k_t grows the Mindlin floor tends to the rigid-tangential one", "[mindlin]") {
  // The conveyor (one foot on a table vibrating along an inclined line) on a compliant
  // floor: the mean speed with a stiffer and stiffer spring approaches the speed of the
  // model without one, the gap shrinking about as k_t^-1/2 (the spring's stroke while
  // holding, relative to the tip's), and within 1 % at 1e11 N/m.
  const double v_rigid = [] {
    Design d = table_on_floor(4, 2, 0.3, 0);
    set_key(d, "contact.tangential", "rigid");
    return run(d, 300, 300).speed_m_s;
  }();
  REQUIRE(std::fabs(v_rigid) > 1e-6);
  double last_gap = INFINITY;
  for (double kt : {1e9, 1e11}) {
    INFO("k_t = " << kt);
    const double v = run(table_on_floor(4, 2, 0.3, kt), 300, 300).speed_m_s;
    const double gap = std::fabs(v - v_rigid) / std::fabs(v_rigid);
    CHECK(gap < last_gap / 3);
    last_gap = gap;
  }
  CHECK(last_gap < 0.01);
}

TEST_CASE("the tangential law never creates energy: random contacts with still tips", "[mindlin]") {
  // With the tips not moving horizontally nothing drives the surge: the energy of the
  // surge and the springs can only fall (slip dissipates mu N |slip rate|, a holding
  // spring trades with the surge, a release resets an unloaded spring), whatever the
  // normal contacts do. Random tables, frictions, stiffnesses and launches.
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 12; ++trial) {
    const double gamma = 0.5 + 4 * u(rng), mu = 0.05 + 0.9 * u(rng), kt = std::pow(10.0, 2 + 4 * u(rng));
    INFO("trial " << trial << ": Gamma " << gamma << " mu " << mu << " k_t " << kt);
    const Design d = table_on_floor(gamma, 0, mu, kt);
    const BeamResponse beam = analyze(d);
    ContactSystem sys = contact_system(d, beam);
    const CompliantEngine eng(sys, compliant_options(d));
    State s = initial_state(d, sys);
    s.body.surge_velocity = (u(rng) - 0.5) * 1e-3;
    const SimTime horizon{200, 0.0};
    double e_last = tangential_energy(eng, s);
    for (int n = 0; n < 400; ++n) {
      const Event ev = eng.advance(s, horizon);
      const double e = tangential_energy(eng, s);
      CHECK(e <= e_last * (1 + 1e-9) + 1e-30);
      e_last = e;
      if (ev.kind == EventKind::horizon) break;
    }
  }
}

TEST_CASE("a slip shorter than the samples' spacing is found between them", "[mindlin]") {
  // A block held by its spring on a table at rest (N = m g), launched so that the spring's
  // free oscillation, amplitude A = sqrt(delta^2 + (X' / w_t)^2), peaks 0.05 % past the
  // cone's cap mu m g / k_t: the cone's margin dips below zero for 0.06 rad of the
  // spring's phase and returns, inside one sample interval (one sample per step, steps of
  // about half a radian). Found between the samples (the margin's rate rises through zero
  // there, bracketing its minimum), the block slips at the peak and holds again with
  // A = cap; missed, it would go on with A = 1.0005 cap, pulling harder than Coulomb
  // allows. Eight launch phases, each stopped just after its first peak.
  const double mu = 0.3, kt = 1.1e5, hz = 100;
  const Design d = table_on_floor(0, 0, mu, kt, hz);
  const BeamResponse beam = analyze(d);
  CompliantOptions coarse = compliant_options(d);
  coarse.samples_per_step = 1;
  coarse.abs_tolerance = coarse.rel_tolerance = 1e-5;
  const CompliantEngine eng(contact_system(d, beam), coarse);
  const double m = eng.system().mass, W = m * g0, cap = mu * W / kt, wt = std::sqrt(kt / m);
  const double omega = 2 * M_PI * hz, A = 1.0005 * cap;
  for (int j = 0; j < 8; ++j) {
    const double phi = -1.2 + 0.3 * j;  // the spring's phase at launch: delta = A sin(phi)
    INFO("launch phase " << phi);
    State s;
    s.body.height = -static_indentation(W, eng.stiffness());
    s.contact[0] = FootContact::stuck;
    s.approach_speed[0] = 1e-3;
    s.tangential_displacement[0] = A * std::sin(phi);
    s.body.surge_velocity = A * wt * std::cos(phi);
    const SimTime stop = SimTime::from_phase(omega * (M_PI / 2 - phi + 0.5) / wt);
    while (eng.advance(s, stop).kind != EventKind::horizon) {}
    const double delta = s.tangential_displacement[0], v = s.body.surge_velocity;
    CHECK(std::sqrt(delta * delta + v * v / (wt * wt)) <= cap * (1 + 1e-4));
  }
}

TEST_CASE("the tangential keys: values, ranges and the floors they apply to", "[mindlin][design]") {
  Design d;
  CHECK_THROWS_AS(set_key(d, "contact.tangential", "elastic"), InputError);
  set_key(d, "contact.model", "compliant");
  set_key(d, "contact.tangential_stiffness", "-1");
  try {
    validate(d);
    FAIL("a negative tangential stiffness passed");
  } catch (const InputError& e) {
    CHECK(e.culprit() == "contact.tangential_stiffness");
  }
  Design rigid;
  set_key(rigid, "contact.tangential", "mindlin");
  try {
    validate(rigid);
    FAIL("a tangential model on a rigid floor passed");
  } catch (const InputError& e) {
    CHECK(e.culprit() == "contact.tangential");
  }
  Design pitch;
  set_key(pitch, "contact.model", "compliant");
  set_key(pitch, "model.pitch", "true");
  set_key(pitch, "friction.coefficient", "0.25");
  set_key(pitch, "contact.tangential", "rigid");
  try {
    validate(pitch);
    FAIL("pitch with friction and a rigid-tangential compliant floor passed");
  } catch (const InputError& e) {
    CHECK(e.culprit() == "contact.tangential");
  }
  set_key(pitch, "contact.tangential", "mindlin");
  CHECK_NOTHROW(validate(pitch));
  Design spring_without_spring;
  set_key(spring_without_spring, "contact.model", "compliant");
  set_key(spring_without_spring, "contact.tangential", "rigid");
  set_key(spring_without_spring, "contact.tangential_stiffness", "1e6");
  try {
    validate(spring_without_spring);
    FAIL("a tangential stiffness with contact.tangential=rigid passed");
  } catch (const InputError& e) {
    CHECK(e.culprit() == "contact.tangential_stiffness");
  }
  CHECK(friction_modelled(pitch));
  // Mindlin's stiffness at the static load: 8 G* sqrt(R d), G* from both shear moduli.
  Design table = table_on_floor(0, 0, 0.3, 0);
  const CompliantEngine eng(contact_system(table, analyze(table)), compliant_options(table));
  const double W = eng.system().mass * g0, dstat = static_indentation(W, eng.stiffness());
  const double G1 = table.stator.youngs_modulus / (2 * (1 + table.stator.poisson));
  const double G2 = floor_youngs_modulus(table) / (2 * (1 + floor_poisson(table)));
  const double G = 1 / ((2 - table.stator.poisson) / G1 + (2 - floor_poisson(table)) / G2);
  CHECK(eng.tangential_stiffness(0) == Approx(8 * G * std::sqrt(table.feet.radius * dstat)).epsilon(1e-12));
}

TEST_CASE("heave-only, the springs do not change the Lyapunov exponents, however long the run", "[mindlin][tangent]") {
  // The springs' rows are carried with the tangent columns outside the norm, so the
  // renormalisation must recombine them with the columns (else they grow unchecked and
  // overflow: the exponent was lost after a few thousand contacts). Heave-only the
  // vertical motion does not see the springs: the exponent is the rigid-tangential run's,
  // to the windows' errors.
  double exponent[2] = {}, error[2] = {};
  for (int j = 0; j < 2; ++j) {
    Design d;
    set_key(d, "contact.model", "compliant");
    set_key(d, "init.height", "13.75e-6");
    set_key(d, "contact.tangential", j == 0 ? "mindlin" : "rigid");
    validate(d);
    const SimulationSummary r = run(d, 3000, 3000);
    REQUIRE(r.lyapunov.computed);
    exponent[j] = r.lyapunov.per_period;
    error[j] = r.lyapunov.error * r.lyapunov.per_period / r.lyapunov.per_point;
  }
  CHECK(std::fabs(exponent[0] - exponent[1]) < 4 * std::hypot(error[0], error[1]) + 0.1 * std::fabs(exponent[1]));
}
