// Cross-check of the two independent rigid-contact implementations: the event-driven
// RigidEngine (closed-form motion, guaranteed first roots) and the time-stepping
// OdeintRigid (Dormand-Prince with dense output, sampled sign checks). On regular
// orbits, where errors do not grow, both must produce the same event sequence with the
// same times and velocities, over hundreds of impacts.
//
// Measured agreement (g++ 12, -O2), for the record: table period-1 orbit 3e-15 periods
// (closed-form feet) / 5e-13 (integrated feet, tolerances 1e-12); heave-only two-foot
// orbit 4e-14 / 3e-12; pitch two-foot orbit 8e-14 / 2e-12; single flights of the
// nominal crawler (thousands of periods) 1e-11 / 1e-9.
#include "catch_compat.hpp"

#include <cmath>
#include <numbers>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design.hpp"
#include "gallop/engine/reference/odeint_rigid.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "plant_fixtures.hpp"

using namespace gallop;
using gallop::test::crawler_plant;
using gallop::test::crawler_plant_at_gamma;
using gallop::test::table_plant;

namespace {

constexpr double pi = std::numbers::pi;
constexpr double grav = 9.80665;
const SimTime far_away{1'000'000'000, 0.0};

double periods_between(const SimTime& a, const SimTime& b) {
  return static_cast<double>(b.cycle - a.cycle) + (b.phase - a.phase) / (2 * pi);
}

// Runs both engines from the same state for n events and compares them event by event.
void compare_runs(const RigidEngine& engine, const OdeintRigid& stepper, State start, int n,
                  double time_tol_periods, double rel_velocity_tol) {
  State a = start, b = start;
  for (int k = 0; k < n; ++k) {
    const Event ea = engine.advance(a, far_away);
    const Event eb = stepper.advance(b, far_away);
    CAPTURE(k, to_string(ea.kind), ea.foot, ea.time.cycle, ea.time.phase);
    REQUIRE(ea.kind == eb.kind);
    REQUIRE(ea.foot == eb.foot);
    REQUIRE(ea.simultaneous == eb.simultaneous);
    REQUIRE(std::abs(periods_between(ea.time, eb.time)) < time_tol_periods);
    // Velocity scale: the impact speed, at least the feet's A omega (sticks and lift-offs
    // have zero rates).
    const double vscale = std::max(std::abs(ea.velocity_before),
                                   stepper.scales().length * stepper.system().omega);
    CHECK(eb.velocity_before == Approx(ea.velocity_before).margin(rel_velocity_tol * vscale));
    CHECK(eb.velocity_after == Approx(ea.velocity_after).margin(rel_velocity_tol * vscale));
    CHECK(eb.state.body.velocity ==
          Approx(ea.state.body.velocity).margin(rel_velocity_tol * vscale));
    CHECK(eb.state.body.height ==
          Approx(ea.state.body.height).margin(1e-9 * stepper.scales().length));
    for (int i = 0; i < static_cast<int>(max_feet); ++i) {
      CHECK(eb.impulse[i] ==
            Approx(ea.impulse[i]).margin(rel_velocity_tol * stepper.system().mass * vscale));
      CHECK(eb.state.contact[i] == ea.state.contact[i]);
    }
  }
}

OdeintOptions feet_mode(bool integrate) {
  OdeintOptions o;
  o.integrate_feet = integrate;
  return o;
}

}  // namespace

TEST_CASE("crosscheck: table-limit period-1 orbit, 300 impacts", "[crosscheck][odeint_rigid]") {
  const bool integrate = GENERATE(false, true);
  CAPTURE(integrate);
  const double e = 0.5, omega = 2 * pi * 30e3;
  const double gn = pi * (1 - e) / (1 + e);
  const double gpd = std::hypot(gn, 2 * (1 + e * e) / ((1 + e) * (1 + e)));
  const Plant plant = table_plant(0.5 * (gn + gpd), 30e3, 1e-3);
  const ContactSystem system(plant, false, e);
  const RigidEngine engine(system);
  const OdeintRigid stepper(system, feet_mode(integrate));
  // Near the orbit: on the table 0.02 rad after the orbit's impact phase, 2 % fast.
  const double phi = std::acos(gn / (0.5 * (gn + gpd))) + 0.02;
  State st;
  st.time = SimTime{0, phi};
  st.body.height = plant.feet[0].amplitude_m * std::sin(phi);
  st.body.velocity = 1.02 * pi * grav / omega;
  compare_runs(engine, stepper, st, 300, integrate ? 1e-10 : 1e-12, integrate ? 1e-9 : 1e-11);
}

TEST_CASE("crosscheck: heave-only two-foot orbit (feet alternating), 300 impacts",
          "[crosscheck][odeint_rigid]") {
  // Gamma ~ 1.5 at the feet, e = 0.5: a stable orbit striking foot 1 then foot 0 every
  // drive period, reached from the release after a short transient.
  const bool integrate = GENERATE(false, true);
  CAPTURE(integrate);
  const Plant plant = crawler_plant_at_gamma(1.5);
  const ContactSystem system(plant, false, 0.5);
  const RigidEngine engine(system);
  const OdeintRigid stepper(system, feet_mode(integrate));
  State st;
  st.body.height = 5 * plant.feet[0].amplitude_m;
  compare_runs(engine, stepper, st, 300, integrate ? 1e-10 : 1e-12, integrate ? 1e-9 : 1e-11);
  // And it is the two-foot orbit: the last events alternate feet once per period.
  State a = st;
  for (int k = 0; k < 300; ++k) engine.advance(a, far_away);
  const Event e1 = engine.advance(a, far_away), e2 = engine.advance(a, far_away);
  const Event e3 = engine.advance(a, far_away);
  CHECK(e1.foot != e2.foot);
  CHECK(e3.foot == e1.foot);
  CHECK(periods_between(e1.time, e3.time) == Approx(1.0).margin(1e-9));
}

TEST_CASE("crosscheck: heave + pitch two-foot orbit, 300 impacts", "[crosscheck][odeint_rigid]") {
  // Gamma ~ 1.2, e = 0.8: a period-8 orbit over 4 drive periods, after a long irregular
  // transient; both start on it from RigidEngine's state after 5000 events.
  const bool integrate = GENERATE(false, true);
  CAPTURE(integrate);
  const Plant plant = crawler_plant_at_gamma(1.2);
  const ContactSystem system(plant, true, 0.8);
  const RigidEngine engine(system);
  const OdeintRigid stepper(system, feet_mode(integrate));
  State st;
  st.body.height = 5 * plant.feet[0].amplitude_m;
  for (int k = 0; k < 5000; ++k) engine.advance(st, far_away);
  compare_runs(engine, stepper, st, 300, integrate ? 1e-10 : 1e-12, integrate ? 1e-9 : 1e-11);
}

TEST_CASE("crosscheck: nominal crawler flights of thousands of periods, event by event",
          "[crosscheck][odeint_rigid]") {
  // Gamma ~ 1e4: the motion is irregular and a difference of 1e-15 period at one impact
  // grows ~1e4-fold by the next, so the engines are compared flight by flight, each
  // started from RigidEngine's state.
  const Plant plant = crawler_plant();
  const ContactSystem system(plant, false, 0.6);
  const RigidEngine engine(system);
  const OdeintRigid stepper(system, feet_mode(false));
  State st;
  st.body.height = 13.75e-6;
  double longest = 0;
  for (int k = 0; k < 8; ++k) {
    State b = st;
    const SimTime t0 = st.time;
    const Event ea = engine.advance(st, far_away);
    const Event eb = stepper.advance(b, far_away);
    CAPTURE(k, ea.time.cycle);
    REQUIRE(ea.kind == EventKind::impact);
    REQUIRE(eb.kind == ea.kind);
    REQUIRE(eb.foot == ea.foot);
    CHECK(std::abs(periods_between(ea.time, eb.time)) < 1e-10);
    CHECK(eb.velocity_before == Approx(ea.velocity_before).epsilon(1e-9));
    longest = std::max(longest, periods_between(t0, ea.time));
  }
  CHECK(longest > 2000);
}

TEST_CASE("crosscheck: the inelastic ball (e = 0): landings, sticks and lift-offs",
          "[crosscheck][odeint_rigid]") {
  const bool integrate = GENERATE(false, true);
  CAPTURE(integrate);
  const Plant plant = table_plant(2.0, 30e3, 1e-3);
  const ContactSystem system(plant, false, 0.0);
  const RigidEngine engine(system);
  const OdeintRigid stepper(system, feet_mode(integrate));
  State st;
  st.body.height = 10 * plant.feet[0].amplitude_m;
  compare_runs(engine, stepper, st, 90, integrate ? 1e-10 : 1e-12, integrate ? 1e-9 : 1e-11);
}

TEST_CASE("crosscheck: inelastic two-foot runs, sticks and lift-offs, 400 events",
          "[crosscheck][odeint_rigid]") {
  const bool pitch = GENERATE(false, true);
  const bool integrate = GENERATE(false, true);
  CAPTURE(pitch, integrate);
  const Plant plant = crawler_plant_at_gamma(1.5);
  const ContactSystem system(plant, pitch, 0.0);
  const RigidEngine engine(system);
  const OdeintRigid stepper(system, feet_mode(integrate));
  State st;
  st.body.height = 5 * plant.feet[0].amplitude_m;
  compare_runs(engine, stepper, st, 400, integrate ? 1e-10 : 1e-12, integrate ? 1e-9 : 1e-11);
  // The run exercised what it should. (Both feet held together does not occur here: at
  // lower Gamma the body rocks from foot to foot in a Zeno sequence, which RigidEngine
  // sums and the time stepper cuts at its stick threshold, so the sequences differ; the
  // two-foot hold is tested against its closed form in test_odeint_rigid.cpp.)
  int sticks = 0, liftoffs = 0;
  State a = st;
  for (int k = 0; k < 400; ++k) {
    const Event ev = stepper.advance(a, far_away);
    sticks += ev.kind == EventKind::stick;
    liftoffs += ev.kind == EventKind::liftoff;
  }
  CHECK(sticks > 50);
  CHECK(liftoffs > 50);
}

// The nominal design itself (analytic beam, 30 V, Gamma ~ 1e4 at the feet; model.md s.1),
// released from 13.75 um: its first 20 impacts, heave-only and heave + pitch. The motion
// is chaotic (Lyapunov exponent ~8.7 per impact, so a 1e-12 difference is O(1) after
// four impacts): the odeint stepper is restarted from RigidEngine's state before every
// flight and must land on the same foot at the same time, with the same impact speed.
// Together with tools/plot lyapunov-check (the exponent from the section data alone), this
// is the evidence that the nominal crawler's chaos is the rigid model's, not the engine's.
TEST_CASE("crosscheck: the nominal design's first 20 impacts flight by flight",
          "[crosscheck][odeint_rigid][nominal]") {
  const auto [pitch, e] = GENERATE(table<bool, double>({{false, 0.3}, {false, 0.9}, {true, 0.6}}));
  CAPTURE(pitch, e);
  Design d;
  d.model.pitch = pitch;
  d.contact.restitution = e;
  d.init.height = 13.75e-6;
  // One fixture, built by the production factory, under both engines.
  const BeamResponse beam = analyze(d);
  const RigidEngine engine = make_rigid_engine(d, beam);
  const ContactSystem& system = engine.system();
  const OdeintRigid stepper(system, feet_mode(false));
  State st = initial_state(d, system);
  for (int k = 0; k < 20; ++k) {
    State b = st;
    const Event ea = engine.advance(st, far_away);
    const Event eb = stepper.advance(b, far_away);
    CAPTURE(k, ea.time.cycle);
    REQUIRE(ea.kind == EventKind::impact);
    REQUIRE(eb.kind == ea.kind);
    REQUIRE(eb.foot == ea.foot);
    CHECK(std::abs(periods_between(ea.time, eb.time)) < 1e-9);
    CHECK(eb.velocity_before == Approx(ea.velocity_before).epsilon(1e-8));
    CHECK(eb.state.body.velocity == Approx(ea.state.body.velocity).epsilon(1e-8).margin(1e-10));
    if (pitch) CHECK(eb.state.body.pitch_rate == Approx(ea.state.body.pitch_rate).epsilon(1e-8).margin(1e-8));
  }
}
