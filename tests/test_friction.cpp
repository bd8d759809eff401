// Coulomb friction and the surge (friction.hpp, model.md s.7), tested against physics:
// the vibratory conveyor's known mean speed (tests/conveyor_reference.hpp: closed form and
// exact stick-slip orbits, no gallop code), mu = 0, mirror symmetry, the impact law's
// energy and its impulse process integrated independently.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <variant>

#include "catch_compat.hpp"
#include "cli_runner.hpp"
#include "conveyor_reference.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/engine/friction.hpp"

using namespace gallop;
using gallop::test::run_cli;

namespace {

Design conveyor_design(double gamma_v, double gamma_h, double mu) {
  Design d;
  d.model.kind = ModelKind::table;
  d.table.gamma = gamma_v;
  d.table.tangential_gamma = gamma_h;
  d.friction.coefficient = mu;
  d.contact.restitution = 0.5;
  d.init.height = 1e-9;  // a short drop: a few bounces, a chatter tail, then contact for good
  return d;
}

// An engine's mean surge speed over `periods` drive periods after `transient` ones, in
// units of g / omega (the reference's).
template <class Engine>
double mean_surge_speed(const Engine& engine, State s, int transient, int periods) {
  const auto run_to = [&](std::int64_t cycle) {
    const SimTime horizon{cycle, 0.0};
    while (s.time < horizon) engine.advance(s, horizon);
  };
  run_to(transient);
  const double x0 = s.body.surge;
  run_to(transient + periods);
  const double omega = engine.system().omega, seconds = 2 * std::numbers::pi * periods / omega;
  return (s.body.surge - x0) / seconds / (standard_gravity / omega);
}

double engine_conveyor_speed(const Design& d, int transient, int periods) {
  const BeamResponse beam = analyze(d);
  const RigidEngine engine = make_rigid_engine(d, beam);
  return mean_surge_speed(engine, initial_state(d, engine.system()), transient, periods);
}

}  // namespace

TEST_CASE("friction: the table on an inclined stroke is the vibratory conveyor (closed-form sliding speed)",
          "[friction]") {
  // Permanent sliding (two reversals a period, no grip): V in closed form.
  struct Case {
    double gamma_v, gamma_h, mu;
  };
  for (const Case c : {Case{0.5, 5.0, 0.25}, Case{0.2, 2.4, 0.3}, Case{0.8, 6.0, 0.6}, Case{0.4, -3.0, 0.3}}) {
    INFO("gamma_v " << c.gamma_v << " gamma_h " << c.gamma_h << " mu " << c.mu);
    const auto ref = test::conveyor::conveyor_sliding_closed_form(c.gamma_v, c.gamma_h, c.mu);
    REQUIRE(ref.valid);
    const double v = engine_conveyor_speed(conveyor_design(c.gamma_v, c.gamma_h, c.mu), 400, 2000);
    CHECK(v == Approx(ref.mean_speed).epsilon(1e-9));
  }
}

TEST_CASE("friction: stick-slip conveyors match the exact orbit of closed-form slides and grips", "[friction]") {
  struct Case {
    double gamma_v, gamma_h, mu;
  };
  int checked = 0;
  for (const Case c : {Case{0.5, 1.0, 0.5}, Case{0.3, 0.6, 0.4}, Case{0.6, 0.9, 0.3}, Case{0.2, 0.5, 0.35}}) {
    INFO("gamma_v " << c.gamma_v << " gamma_h " << c.gamma_h << " mu " << c.mu);
    const auto ref = test::conveyor::conveyor_stick_slip_reference(c.gamma_v, c.gamma_h, c.mu);
    if (!ref.valid || ref.cycle_periods == 0) continue;
    const double v = engine_conveyor_speed(conveyor_design(c.gamma_v, c.gamma_h, c.mu), 50, 400);
    CHECK(v == Approx(ref.mean_speed).epsilon(1e-9).margin(1e-12));
    ++checked;
  }
  CHECK(checked >= 3);
}

TEST_CASE("friction: no friction, no thrust, a mirrored stroke reverses the speed exactly", "[friction]") {
  // mu = 0: the surge velocity never leaves 0 (from rest), for the crawler and the conveyor.
  for (Design d : {Design{}, conveyor_design(0.5, 5.0, 0.0)}) {
    d.friction.coefficient = 0.0;
    SimulateOptions o;
    o.transient = 20;
    o.impacts = 40;
    o.max_periods = 20000;
    const SimulationSummary s = simulate(d, analyze(d), o);
    CHECK(s.speed_m_s == 0.0);
    CHECK(s.final_state.body.surge_velocity == 0.0);
  }
  // Mirror: the tips' horizontal motion negated (the same crawler facing the other way)
  // gives the negated surge at every event, bit for bit.
  const Design d;
  const BeamResponse beam = analyze(d);
  const RigidEngine engine = make_rigid_engine(d, beam);
  ContactSystem mirrored = engine.system();
  for (int i = 0; i < mirrored.feet; ++i) mirrored.ts[i] = -mirrored.ts[i], mirrored.tc[i] = -mirrored.tc[i];
  const RigidEngine mirror(mirrored, engine.options());
  State a = initial_state(d, engine.system()), b = a;
  const SimTime horizon{1'000'000'000, 0};
  int events = 0;
  bool moved = false;
  for (; events < 3000; ++events) {
    const Event ea = engine.advance(a, horizon), eb = mirror.advance(b, horizon);
    REQUIRE(ea.kind == eb.kind);
    REQUIRE(a.body.surge_velocity == -b.body.surge_velocity);
    REQUIRE(a.body.surge == -b.body.surge);
    moved = moved || a.body.surge != 0;
  }
  CHECK(moved);
  // And the conveyor's stroke mirrored: the speed negated (to the rounding of sin(pi) in
  // the table's stroke phase).
  CHECK(engine_conveyor_speed(conveyor_design(0.5, 1.0, 0.5), 20, 100) ==
        Approx(-engine_conveyor_speed(conveyor_design(0.5, -1.0, 0.5), 20, 100)).epsilon(1e-13));
}

TEST_CASE("friction: an impact never gains energy in the foot's frame, two feet follow the impulse process",
          "[friction]") {
  const Design d;
  const BeamResponse beam = analyze(d);
  const ContactSystem sys = contact_system(d, beam);
  REQUIRE(sys.friction == 0.25);
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> u(-1, 1), phase(0, 2 * std::numbers::pi), e01(0, 0.99);
  const double m = sys.mass, speed = sys.speed_scale();
  int sticks = 0, slides = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double Phi = phase(rng), sp = std::sin(Phi), cp = std::cos(Phi);
    const int foot = trial % 2;
    BodyState b;
    b.surge_velocity = speed * u(rng);
    const double approach = -speed * std::fabs(u(rng));  // g'- < 0
    const double e = e01(rng);
    // Newton's normal impulse (heave-only: W = 1/m), then friction.
    std::array<double, max_feet> P{};
    P[foot] = -(1 + e) * approach * m;
    const double s_before = sys.slip_velocity(b, foot, sp, cp);
    apply_friction_impulse(sys, P, sp, cp, 1e-12 * speed, b);
    const double s_after = sys.slip_velocity(b, foot, sp, cp);
    // Kinetic energy of the body relative to the foot's tip (the contact's frame).
    const double before = 0.5 * m * (approach * approach + s_before * s_before);
    const double after = 0.5 * m * (e * e * approach * approach + s_after * s_after);
    CHECK(after <= before * (1 + 1e-15));
    CHECK(std::fabs(s_after) <= std::fabs(s_before));
    // Coulomb's cone: it grips iff the impulse to stop the slip is within mu P.
    if (std::fabs(s_before) * m <= sys.friction * P[foot]) {
      CHECK(s_after == Approx(0).margin(1e-12 * speed));
      ++sticks;
    } else {
      CHECK(s_after * s_before > 0);
      CHECK(std::fabs(s_before) - std::fabs(s_after) == Approx(sys.friction * P[foot] / m).epsilon(1e-12));
      ++slides;
    }
  }
  CHECK(sticks > 100);
  CHECK(slides > 100);

  // Two feet at once: the impulse process dX'/dp = -(mu/m) sum P_i sign(s_i), a foot at
  // zero slip held there while its cone allows, integrated here in small steps of p.
  for (int trial = 0; trial < 300; ++trial) {
    const double Phi = phase(rng), sp = std::sin(Phi), cp = std::cos(Phi);
    BodyState b;
    b.surge_velocity = speed * u(rng);
    const std::array<double, max_feet> P{m * speed * std::fabs(u(rng)), m * speed * std::fabs(u(rng))};
    BodyState exact = b;
    apply_friction_impulse(sys, P, sp, cp, 1e-12 * speed, exact);
    double v = b.surge_velocity, work = 0;
    constexpr int steps = 200000;
    for (int k = 0; k < steps; ++k) {
      double force = 0;
      for (int i = 0; i < 2; ++i) {
        const double s = v + sys.tip_velocity(i, sp, cp);
        const double stop = std::fabs(s) * m * steps;  // impulse that zeroes the slip this step
        const double f = std::min(sys.friction * P[i], stop);
        force -= std::copysign(f, s);
        work -= f * std::fabs(s) / steps;  // friction's power on the slip, always <= 0
      }
      v += force / (m * steps);
    }
    CHECK(exact.surge_velocity == Approx(v).margin(2e-5 * speed));
    CHECK(work <= 0);
  }
}

TEST_CASE("friction: simulate reports speed, its error and sliding shares only where friction is modelled",
          "[friction]") {
  SimulateOptions o;
  o.transient = 50;
  o.impacts = 100;
  Design d;
  d.drive.amplitude_scale = 0.17454867847972394;  // studies/thesis_calibrated.toml
  const SimulationSummary s = simulate(d, analyze(d), o);
  CHECK(std::isfinite(s.speed_m_s));
  CHECK(std::isfinite(s.speed_stderr_m_s));
  CHECK(s.speed_stderr_m_s >= 0);
  REQUIRE(s.slip_fraction.size() == 2);
  Design pitched = d;
  pitched.model.pitch = true;
  o.impacts = 20;
  const SimulationSummary p = simulate(pitched, analyze(pitched), o);
  CHECK(std::isnan(p.speed_m_s));
  CHECK(p.slip_fraction.empty());
  Design compliant = d;
  compliant.contact.model = ContactModel::compliant;
  CHECK(friction_modelled(compliant));
}

namespace {

// The conveyor on a compliant floor: a slow table (50 Hz) on a stiff floor, whose contact
// resonance is far above the drive, so that the normal force follows the table's
// acceleration as on a rigid floor. Mean speed over `periods` after `transient`, g / omega.
double compliant_conveyor_speed(double gamma_v, double gamma_h, double mu, double stiffness, int transient,
                                int periods) {
  Design d = conveyor_design(gamma_v, gamma_h, mu);
  d.table.frequency = 50;
  d.init.height = 1e-7;
  d.contact.model = ContactModel::compliant;
  d.contact.tangential = TangentialModel::rigid;  // the closed forms' Coulomb contact, no spring
  d.contact.stiffness = stiffness;
  const BeamResponse beam = analyze(d);
  const CompliantEngine engine(contact_system(d, beam), compliant_options(d));
  return mean_surge_speed(engine, initial_state(d, engine.system()), transient, periods);
}

}  // namespace

TEST_CASE("friction on a compliant floor: the conveyor's speed converges to the rigid one as the floor stiffens",
          "[friction][compliant]") {
  // Permanent sliding: the closed form; stick-slip: the exact orbit.
  const double sliding = test::conveyor::conveyor_sliding_closed_form(0.5, 5.0, 0.25).mean_speed;
  const double soft = compliant_conveyor_speed(0.5, 5.0, 0.25, 1e8, 100, 200);
  const double stiff = compliant_conveyor_speed(0.5, 5.0, 0.25, 1e10, 100, 200);
  CHECK(std::fabs(stiff - sliding) < 5e-4 * sliding);
  CHECK(std::fabs(stiff - sliding) < std::fabs(soft - sliding));
  const auto ref = test::conveyor::conveyor_stick_slip_reference(0.5, 1.0, 0.5);
  REQUIRE(ref.valid);
  const double gripping = compliant_conveyor_speed(0.5, 1.0, 0.5, 1e10, 50, 200);
  CHECK(gripping == Approx(ref.mean_speed).epsilon(5e-4));
  // Mirrored stroke, mirrored speed; no friction, no speed.
  CHECK(compliant_conveyor_speed(0.5, -1.0, 0.5, 1e9, 20, 40) ==
        Approx(-compliant_conveyor_speed(0.5, 1.0, 0.5, 1e9, 20, 40)).epsilon(1e-9));
  CHECK(compliant_conveyor_speed(0.5, 1.0, 0.0, 1e9, 20, 40) == 0.0);
}


TEST_CASE("friction: bad friction input exits 2 naming the key", "[friction][cli][input]") {
  for (const char* bad : {"friction.coefficient=-0.1", "friction.coefficient=nan", "friction.coefficient=11",
                          "feet.height=-1e-3", "table.tangential_gamma=inf"}) {
    INFO(bad);
    const auto r = run_cli(std::string("simulate --set ") + bad);
    CHECK(r.exit_code == 2);
    const std::string key(bad, std::string(bad).find('='));
    CHECK(r.err.find(key) != std::string::npos);
  }
}

TEST_CASE("friction never changes a heave-only body's vertical motion, rigid or compliant", "[friction]") {
  // W_nt = 0: the normal forces drive the surge, never the reverse; every event's time and
  // vertical state are the same bits with and without friction. With the Mindlin spring
  // the springs' states share the step control and its restarts, so the same events come
  // to the integration's tolerance instead of to the bit.
  struct Case { ContactModel model; TangentialModel tangential; };
  for (const Case c : {Case{ContactModel::rigid, TangentialModel::unset},
                       Case{ContactModel::compliant, TangentialModel::rigid},
                       Case{ContactModel::compliant, TangentialModel::mindlin}}) {
    INFO("compliant " << (c.model == ContactModel::compliant) << ", Mindlin " << (c.tangential == TangentialModel::mindlin));
    Design with;
    with.contact.model = c.model;
    with.contact.tangential = c.tangential;
    with.friction.coefficient = 0.5;
    Design without = with;
    without.friction.coefficient = 0.0;
    const bool bits = c.tangential != TangentialModel::mindlin;
    const double tol = bits ? 0.0 : 1e-7;
    const BeamResponse beam = analyze(with);
    const Engine a = make_engine(with, beam), b = make_engine(without, beam);
    std::visit(
        [&](const auto& ea) {
          const auto& eb = std::get<std::decay_t<decltype(ea)>>(b);
          State sa = initial_state(with, ea.system()), sb = initial_state(without, eb.system());
          const SimTime horizon{1'000'000'000, 0};
          bool moved = false;
          for (int n = 0; n < (c.model == ContactModel::rigid ? 2000 : bits ? 300 : 25); ++n) {
            const Event xa = ea.advance(sa, horizon), xb = eb.advance(sb, horizon);
            REQUIRE(xa.kind == xb.kind);
            REQUIRE(xa.foot == xb.foot);
            REQUIRE(xa.time.cycle == xb.time.cycle);
            REQUIRE(std::fabs(xa.time.phase - xb.time.phase) <= tol);
            REQUIRE(std::fabs(sa.body.height - sb.body.height) <= tol * ea.system().length_scale());
            REQUIRE(std::fabs(sa.body.velocity - sb.body.velocity) <= tol * ea.system().speed_scale());
            REQUIRE(sb.body.surge_velocity == 0.0);
            moved = moved || sa.body.surge_velocity != 0;
          }
          CHECK(moved);
        },
        a);
  }
}

TEST_CASE("simulate's speed is the surge travelled per time over its window, with a small error on a periodic gait",
          "[friction]") {
  // A bouncing table on an inclined stroke with a periodic gait (P = 7 over K = 1: chatter,
  // sticking and sliding each period): the speed is the surge advanced per drive period,
  // measured here on the engine alone over whole periods.
  Design d = conveyor_design(1.2, 1.0, 0.3);
  d.contact.restitution = 0.3;
  d.table.frequency = 50;
  d.init.height = 0.0;
  d.init.velocity = 0.1;
  SimulateOptions o;
  o.transient = 200;
  o.impacts = 400;
  const SimulationSummary s = simulate(d, analyze(d), o);
  REQUIRE(s.classification.motion == MotionClass::periodic);
  CHECK(s.classification.gait_repeats);
  const BeamResponse beam = analyze(d);
  const RigidEngine engine = make_rigid_engine(d, beam);
  const double direct = mean_surge_speed(engine, initial_state(d, engine.system()), 200, 1000) *
                        (standard_gravity / engine.system().omega);
  CHECK(s.speed_m_s == Approx(direct).epsilon(1e-3));
  CHECK(s.speed_stderr_m_s < 1e-2 * std::fabs(s.speed_m_s));
  REQUIRE(s.slip_fraction.size() == 1);
  CHECK(s.slip_fraction[0] > 0);
  CHECK(s.slip_fraction[0] <= 1);
}
