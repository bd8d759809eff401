// Friction with pitch (friction_impact.hpp, the rigid engine's coupled stick-slip modes;
// model.md s.7), tested against physics: the impact's work on the contacts over random
// states, a sliding impact in closed form, Stronge's impact process integrated here in
// small steps of impulse, the uncoupled limit against the heave-only law, the engine with
// zero tip depth against the heave-only friction law event by event, and mirror symmetry.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <boost/numeric/odeint.hpp>

#include "catch_compat.hpp"
#include "cli_runner.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/engine/friction.hpp"
#include "gallop/engine/friction_impact.hpp"
#include "gallop/engine/impact_law.hpp"

using namespace gallop;
using gallop::test::run_cli;

namespace {

// The nominal crawler at the thesis' LDV-calibrated amplitude (studies/thesis_calibrated).
Design pitch_design(double mu, double voltage) {
  Design d;
  d.model.pitch = true;
  d.friction.coefficient = mu;
  d.drive.amplitude_scale = 0.17454867847972394;
  d.drive.voltage = voltage;
  return d;
}
ContactSystem pitch_system(const Design& d) { return contact_system(d, analyze(d)); }

// The body's kinetic energy and the contact velocities, written out here from the
// geometry (not from ContactSystem's Delassus blocks).
double kinetic(const ContactSystem& s, const BodyState& b) {
  return 0.5 * s.mass * (b.velocity * b.velocity + b.surge_velocity * b.surge_velocity) +
         0.5 * s.inertia * b.pitch_rate * b.pitch_rate;
}
double normal_rate(const ContactSystem& s, const BodyState& b, int i, double sp, double cp) {
  return b.velocity + s.lever[i] * b.pitch_rate + s.foot_velocity(i, sp, cp);
}
double slip(const ContactSystem& s, const BodyState& b, int i, double sp, double cp) {
  return b.surge_velocity + s.depth[i] * b.pitch_rate + s.tip_velocity(i, sp, cp);
}

// Body rates (Y', theta') that give the two feet the normal rates v0, v1.
void set_normal_rates(const ContactSystem& s, BodyState& b, double v0, double v1, double sp, double cp) {
  const double a0 = v0 - s.foot_velocity(0, sp, cp), a1 = v1 - s.foot_velocity(1, sp, cp);
  b.pitch_rate = (a1 - a0) / (s.lever[1] - s.lever[0]);
  b.velocity = a0 - s.lever[0] * b.pitch_rate;
}

}  // namespace

TEST_CASE("friction with pitch: an impact never does positive work on the contacts, stays in its cones, "
          "and leaves no foot approaching",
          "[friction][pitch]") {
  ContactSystem sys = pitch_system(pitch_design(0.3, 10));
  REQUIRE(sys.coupled);
  REQUIRE(sys.depth[0] > 0);
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> u(-1, 1), phase(0, 2 * std::numbers::pi), unit(0, 1);
  const double V = sys.speed_scale(), energy = sys.mass * V * V;
  int held = 0, stopped = 0, slid = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    sys.restitution = unit(rng) * 0.99;
    sys.friction = 0.02 + 0.6 * unit(rng);
    const double Phi = phase(rng), sp = std::sin(Phi), cp = std::cos(Phi);
    const int p = trial % 2, h = 1 - p;
    const bool with_held = trial % 3 != 0;
    BodyState b;
    const double vp = -V * (0.01 + unit(rng));
    const double vh = with_held ? (trial % 5 == 0 ? 0.0 : V * unit(rng) * 0.1) : V * unit(rng);
    if (p == 0) set_normal_rates(sys, b, vp, vh, sp, cp);
    else set_normal_rates(sys, b, vh, vp, sp, cp);
    b.surge_velocity = V * u(rng) * (trial % 4 == 0 ? 1e-3 : 1.0);
    const unsigned contacts = (1u << p) | (with_held ? 1u << h : 0u);
    const BodyState before = b;
    const std::array<double, 2> s_before{slip(sys, b, 0, sp, cp), slip(sys, b, 1, sp, cp)};
    const FrictionImpact imp = friction_impact(sys, contacts, sp, cp, 1e-12 * V, 1e-12 * V, b);
    // The impulses' work on the contact velocities: the body's energy change plus what
    // the moving feet did, sum_i (u_i' P_n,i + h_i' P_t,i).
    double feet_work = 0;
    for (int i = 0; i < 2; ++i)
      feet_work += sys.foot_velocity(i, sp, cp) * imp.normal[i] + sys.tip_velocity(i, sp, cp) * imp.tangential[i];
    INFO("trial " << trial << " e " << sys.restitution << " mu " << sys.friction);
    CHECK(kinetic(sys, b) - kinetic(sys, before) + feet_work <= 1e-12 * energy);
    for (int i = 0; i < 2; ++i) {
      CHECK(imp.normal[i] >= 0);
      CHECK(std::fabs(imp.tangential[i]) <= sys.friction * imp.normal[i] * (1 + 1e-9) + 1e-18);
      if (contacts >> i & 1u) CHECK(normal_rate(sys, b, i, sp, cp) >= -1e-10 * V);
    }
    if (with_held && imp.normal[h] > 0) ++held;
    const double s_after = slip(sys, b, p, sp, cp);
    if (std::fabs(s_after) <= 1e-9 * V && std::fabs(s_before[p]) > 1e-6 * V) ++stopped;
    if (s_after * s_before[p] > 0) ++slid;
  }
  CHECK(held > 200);      // the stuck foot takes impulse
  CHECK(stopped > 1000);  // friction stops the slip within the impact
  CHECK(slid > 1000);     // or the foot slides through it
}

TEST_CASE("friction with pitch: an impact sliding throughout has Newton's normal answer and the cone's tangential "
          "one, in closed form",
          "[friction][pitch]") {
  ContactSystem sys = pitch_system(pitch_design(0.3, 10));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0, 1), phase(0, 2 * std::numbers::pi);
  const double V = sys.speed_scale();
  for (int trial = 0; trial < 200; ++trial) {
    sys.restitution = unit(rng) * 0.95;
    const int p = trial % 2;
    const double Phi = phase(rng), sp = std::sin(Phi), cp = std::cos(Phi);
    BodyState b;
    const double v = -V * (0.1 + unit(rng));
    b.velocity = v - sys.lever[p] * b.pitch_rate - sys.foot_velocity(p, sp, cp);
    const double sigma = trial % 4 < 2 ? 1.0 : -1.0;
    b.surge_velocity = sigma * 1e3 * V;  // far too fast for the impact to stop it
    const double s0 = slip(sys, b, p, sp, cp);
    // Delassus entries from the geometry: 1/m + r^2/I, r d/I, d r/I, 1/m + d^2/I.
    const double r = sys.lever[p], d = sys.depth[p], m = sys.mass, I = sys.inertia, mu = sys.friction;
    const double Wnn = 1 / m + r * r / I, Wnt = r * d / I, Wtn = d * r / I, Wtt = 1 / m + d * d / I;
    const double P = -(1 + sys.restitution) * v / (Wnn - mu * sigma * Wnt);
    const FrictionImpact imp = friction_impact(sys, 1u << p, sp, cp, 1e-12 * V, 1e-12 * V, b);
    CHECK(imp.normal[p] == Approx(P).epsilon(1e-12));
    CHECK(imp.tangential[p] == Approx(-mu * sigma * P).epsilon(1e-12));
    CHECK(normal_rate(sys, b, p, sp, cp) == Approx(-sys.restitution * v).epsilon(1e-10).margin(1e-14 * V));
    CHECK(slip(sys, b, p, sp, cp) - s0 == Approx((Wtn - mu * sigma * Wtt) * P).epsilon(1e-9));
  }
}

TEST_CASE("friction with pitch: one foot's impact is Stronge's impact process, integrated here in small steps",
          "[friction][pitch]") {
  ContactSystem sys = pitch_system(pitch_design(0.3, 10));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0, 1), u(-1, 1);
  const double V = sys.speed_scale();
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    sys.restitution = 0.1 + 0.8 * unit(rng);
    sys.friction = 0.1 + 0.5 * unit(rng);
    const int p = trial % 2;
    const double sp = 0, cp = 1;  // phase 0: the feet's velocities enter as constants
    BodyState b;
    const double v = -V * (0.2 + unit(rng));
    b.velocity = v - sys.foot_velocity(p, sp, cp);
    // slips from well inside to well outside what the impact can stop
    b.surge_velocity = V * u(rng) * 0.5 - sys.tip_velocity(p, sp, cp);
    const double r = sys.lever[p], d = sys.depth[p], m = sys.mass, I = sys.inertia, mu = sys.friction;
    const double Wnn = 1 / m + r * r / I, Wnt = r * d / I, Wtn = d * r / I, Wtt = 1 / m + d * d / I;
    // The process in steps dP of the normal impulse: friction opposes the slip, or
    // holds it at zero while the cone allows; compression ends at v_n = 0, restitution
    // when its normal work is e^2 that of compression.
    double vn = normal_rate(sys, b, p, sp, cp), s = slip(sys, b, p, sp, cp);
    const double dP = -v / Wnn * 1e-6;
    double Wc = 0, Wr = 0;
    bool compressing = true;
    for (long k = 0; k < 100'000'000; ++k) {
      double dPt = -mu * (s > 0 ? 1 : -1) * dP;
      const double s_next = s + Wtn * dP + Wtt * dPt;
      if (s_next * s < 0 || s == 0) {  // would cross zero: stick if the cone holds the slip at zero
        const double hold = -(s + Wtn * dP) / Wtt;
        if (std::fabs(hold) <= mu * dP) dPt = hold;
        else dPt = std::copysign(mu * dP, hold);  // at the cone's edge, towards zero slip
      }
      const double vn_next = vn + Wnn * dP + Wnt * dPt;
      (compressing ? Wc : Wr) += 0.5 * (vn + vn_next) * dP;
      vn = vn_next;
      s = s + Wtn * dP + Wtt * dPt;
      if (compressing && vn >= 0) compressing = false;
      if (!compressing && Wr >= -sys.restitution * sys.restitution * Wc) break;
    }
    const FrictionImpact imp = friction_impact(sys, 1u << p, sp, cp, 1e-12 * V, 1e-12 * V, b);
    INFO("trial " << trial);
    CHECK(normal_rate(sys, b, p, sp, cp) == Approx(vn).margin(1e-4 * V));
    CHECK(slip(sys, b, p, sp, cp) == Approx(s).margin(1e-4 * V));
    CHECK(imp.normal[p] > 0);
    ++checked;
  }
  CHECK(checked == 40);
}

TEST_CASE("friction with pitch: the impact's Jacobian is the derivative of its velocities, by central differences",
          "[friction][pitch]") {
  ContactSystem sys = pitch_system(pitch_design(0.3, 10));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0, 1), u(-1, 1), phase(0, 2 * std::numbers::pi);
  const double V = sys.speed_scale(), rho = std::sqrt(sys.inertia / sys.mass);
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    sys.restitution = unit(rng) * 0.9;
    const int p = trial % 2, h = 1 - p;
    const bool held = trial % 3 == 0;
    const double Phi = phase(rng), sp = std::sin(Phi), cp = std::cos(Phi);
    BodyState b;
    if (p == 0) set_normal_rates(sys, b, -V * (0.05 + unit(rng)), held ? 0.0 : V, sp, cp);
    else set_normal_rates(sys, b, held ? 0.0 : V, -V * (0.05 + unit(rng)), sp, cp);
    b.surge_velocity = V * u(rng);
    const unsigned C = (1u << p) | (held ? 1u << h : 0u);
    const double tol = 1e-12 * V;
    const FrictionImpactJacobian J = friction_impact_jacobian(sys, C, Phi, tol, tol, b);
    BodyState direct = b;
    friction_impact(sys, C, sp, cp, tol, tol, direct);
    CHECK(J.velocity[0] == direct.velocity);
    CHECK(J.velocity[1] == direct.pitch_rate);
    CHECK(J.velocity[2] == direct.surge_velocity);
    const double steps[4] = {1e-6 * V, 1e-6 * V / rho, 1e-6 * V, 1e-6};
    bool smooth = true;
    double fd[3][4];
    for (int c = 0; c < 4 && smooth; ++c) {
      double out[2][3];
      for (int side = 0; side < 2; ++side) {
        BodyState x = b;
        const double dx = side ? -steps[c] : steps[c];
        double ph = Phi;
        if (c == 0) x.velocity += dx;
        if (c == 1) x.pitch_rate += dx;
        if (c == 2) x.surge_velocity += dx;
        if (c == 3) ph += dx;
        friction_impact(sys, C, std::sin(ph), std::cos(ph), tol, tol, x);
        out[side][0] = x.velocity, out[side][1] = x.pitch_rate, out[side][2] = x.surge_velocity;
      }
      for (int r = 0; r < 3; ++r) fd[r][c] = (out[0][r] - out[1][r]) / (2 * steps[c]);
    }
    // the process is piecewise smooth: where a piece boundary lies within the steps the
    // two sides' derivatives differ, so compare with one-sided agreement only
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) {
        const double scale = (c == 3 ? V : 1.0) * (r == 1 ? 1 / rho : 1.0) + std::fabs(fd[r][c]);
        if (std::fabs(J.derivative[r][c] - fd[r][c]) > 1e-4 * scale) smooth = false;
      }
    compared += smooth;
  }
  // nearly every random impact is away from a piece boundary
  CHECK(compared >= 390);
}

TEST_CASE("friction with pitch: without the pitch's compliance the impact is the heave-only law's", "[friction][pitch]") {
  ContactSystem sys = pitch_system(pitch_design(0.3, 10));
  sys.inv_inertia = 0;  // W_nt = 0, W = 1/m: the uncoupled body
  for (auto& row : sys.delassus.w)
    for (double& w : row) w = sys.inv_mass;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0, 1), u(-1, 1), phase(0, 2 * std::numbers::pi);
  const double V = sys.speed_scale();
  for (int trial = 0; trial < 2000; ++trial) {
    sys.restitution = unit(rng) * 0.95;
    const int p = trial % 2;
    const double Phi = phase(rng), sp = std::sin(Phi), cp = std::cos(Phi);
    BodyState b;
    b.velocity = -V * (0.01 + unit(rng)) - sys.foot_velocity(p, sp, cp);
    b.surge_velocity = V * u(rng);
    BodyState heave = b;
    const FrictionImpact imp = friction_impact(sys, 1u << p, sp, cp, 1e-12 * V, 1e-12 * V, b);
    std::array<double, max_feet> P{};
    P[p] = newton_impulse(sys.gap_rate(heave, p, sp, cp), sys.restitution, sys.inv_mass);
    heave.velocity += P[p] * sys.inv_mass;
    apply_friction_impulse(sys, P, sp, cp, 1e-12 * V, heave);
    CHECK(imp.normal[p] == Approx(P[p]).epsilon(1e-12));
    CHECK(b.velocity == Approx(heave.velocity).margin(1e-12 * V));
    CHECK(b.surge_velocity == Approx(heave.surge_velocity).margin(1e-12 * V));
  }
}

TEST_CASE("friction with pitch: with the tips on the centre of mass' level the engine is the heave-only friction "
          "law's, event by event",
          "[friction][pitch]") {
  // Tip depth 0: friction exerts no moment, so the vertical motion ignores it and the
  // surge follows friction.hpp's law (which the engine uses when not coupled). The
  // coupled engine (stick-slip modes, Stronge impacts) must agree event by event.
  for (const double voltage : {0.003, 1.0, 10.0}) {
    const Design d = pitch_design(0.3, voltage);
    ContactSystem coupled = pitch_system(d);
    coupled.depth = {0, 0};
    ContactSystem reference = coupled;
    reference.coupled = false;
    const RigidEngine a_engine(coupled), b_engine(reference);
    State a = initial_state(d, coupled);
    const SimTime horizon{100'000'000, 0};
    const double V = coupled.speed_scale();
    int sticks = 0, sliding = 0;
    for (int n = 0; n < 3000; ++n) {
      State b = a;
      const Event ea = a_engine.advance(a, horizon), eb = b_engine.advance(b, horizon);
      INFO("voltage " << voltage << " event " << n << " " << to_string(ea.kind));
      REQUIRE(ea.kind == eb.kind);
      REQUIRE(ea.foot == eb.foot);
      REQUIRE(a.time.cycle == b.time.cycle);
      CHECK(a.time.phase == Approx(b.time.phase).margin(1e-9));
      CHECK(a.body.velocity == Approx(b.body.velocity).margin(1e-9 * V));
      CHECK(a.body.pitch_rate * coupled.lever[1] == Approx(b.body.pitch_rate * coupled.lever[1]).margin(1e-9 * V));
      // (the run's last event, at the horizon after ~1e8 periods of persistent contact with
      // the feet sliding against each other, where X' creeps below rounding per period:
      // the two skip those periods from different instants)
      const double X_tol = ea.kind == EventKind::horizon ? 1e-7 * V : 1e-9 * V;
      CHECK(a.body.surge_velocity == Approx(b.body.surge_velocity).margin(X_tol));
      for (int i = 0; i < 2; ++i) CHECK(ea.slip_time[i] == Approx(eb.slip_time[i]).epsilon(1e-9).margin(1e-9 / coupled.omega));
      sticks += ea.kind == EventKind::stick;
      sliding += ea.slip_time[0] > 0 || ea.slip_time[1] > 0;
      if (a.time.cycle > 50'000'000) break;
    }
    CHECK(sticks > 0);
    CHECK(sliding > 0);
  }
}

TEST_CASE("friction with pitch: the mirrored crawler travels the other way, event by event", "[friction][pitch]") {
  // x -> -x: levers and the tips' horizontal motion negated; then theta -> -theta and
  // X -> -X, with the same normal motion (the gaps' r_i theta unchanged).
  const Design d = pitch_design(0.3, 3.0);
  const ContactSystem sys = pitch_system(d);
  ContactSystem mirrored = sys;
  for (int i = 0; i < 2; ++i) {
    mirrored.lever[i] = -sys.lever[i];
    mirrored.ts[i] = -sys.ts[i];
    mirrored.tc[i] = -sys.tc[i];
  }
  const RigidEngine engine(sys), mirror(mirrored);
  const auto reflect = [](State s) {
    s.body.pitch = -s.body.pitch, s.body.pitch_rate = -s.body.pitch_rate;
    s.body.surge = -s.body.surge, s.body.surge_velocity = -s.body.surge_velocity;
    for (auto& v : s.slip) v = static_cast<std::int8_t>(-v);
    return s;
  };
  State a = initial_state(d, sys);
  const SimTime horizon{100'000'000, 0};
  const double V = sys.speed_scale();
  double travelled = 0;
  for (int n = 0; n < 3000; ++n) {
    State b = reflect(a);
    const double x0 = a.body.surge;
    const Event ea = engine.advance(a, horizon), eb = mirror.advance(b, horizon);
    INFO("event " << n);
    REQUIRE(ea.kind == eb.kind);
    REQUIRE(a.time.cycle == b.time.cycle);
    CHECK(a.time.phase == Approx(b.time.phase).margin(1e-9));
    CHECK(a.body.surge_velocity == Approx(-b.body.surge_velocity).margin(1e-9 * V));
    CHECK(a.body.surge - x0 == Approx(-(b.body.surge + x0)).margin(1e-9 * V / sys.omega));
    travelled += a.body.surge - x0;
  }
  CHECK(std::fabs(travelled) > 0);
}

TEST_CASE("friction with pitch: the engine's sustained forces and impulses balance the body's momentum, and its "
          "largest pitch bounds the pitch between events",
          "[friction][pitch]") {
  // Vertical momentum: between chatter tails (whose rate-zeroing impulse the engine does
  // not report), the Newton impulses plus the persistent-contact force integrals equal
  // m (Y'(t1) - Y'(t0)) + m g (t1 - t0).
  const Design d = pitch_design(0.3, 0.02);
  const ContactSystem sys = pitch_system(d);
  const RigidEngine engine(sys);
  State st = initial_state(d, sys);
  const SimTime horizon{100'000'000, 0};
  State start = st;
  double impulse = 0;
  int segments = 0, sustained_events = 0;
  for (int n = 0; n < 4000; ++n) {
    const Event ev = engine.advance(st, horizon);
    if (ev.kind == EventKind::stick && ev.chatter_impacts > 0) {
      start = st, impulse = 0;
      continue;
    }
    for (int i = 0; i < 2; ++i) impulse += ev.impulse[i] + ev.sustained_impulse[i];
    sustained_events += ev.sustained_impulse[0] > 0 || ev.sustained_impulse[1] > 0;
    if (n % 50 == 49) {
      const double dt = st.time.seconds_since(start.time, sys.omega);
      const double expected = sys.mass * (st.body.velocity - start.body.velocity) + sys.mass * sys.gravity * dt;
      CHECK(impulse == Approx(expected).epsilon(1e-9).margin(1e-9 * sys.mass * sys.speed_scale()));
      ++segments;
      start = st, impulse = 0;
    }
  }
  CHECK(segments > 20);
  CHECK(sustained_events > 100);

  // The largest |theta| of each interval against theta sampled 64 times a period by the
  // same engine from the same state, stopped at horizons (the same motion, cut more often).
  State a = initial_state(d, sys);
  int compared = 0;
  for (int n = 0; n < 300; ++n) {
    State b = a;
    const Event ev = engine.advance(a, horizon);
    if (std::isnan(ev.max_pitch) || ev.kind == EventKind::horizon) continue;
    double sampled = std::fabs(b.body.pitch);
    while (b.time < a.time) {
      SimTime next = b.time.shifted(2 * std::numbers::pi / 64);
      if (a.time < next) next = a.time;
      engine.advance(b, next);
      sampled = std::max(sampled, std::fabs(b.body.pitch));
    }
    INFO("event " << n << " " << to_string(ev.kind));
    CHECK(sampled <= ev.max_pitch * (1 + 1e-9) + 1e-15);
    CHECK(ev.max_pitch <= sampled * (1 + 1e-3) + 1e-15);
    ++compared;
  }
  CHECK(compared > 200);
}

TEST_CASE("friction with pitch: sliding persistent contact follows Newton-Euler's equations, integrated here by "
          "Odeint",
          "[friction][pitch]") {
  // From states of a run where a foot is stuck and sliding, a short stretch (0.05 rad of
  // drive phase, no event in it) of the engine against Y'' = -g + sum N / m,
  // theta'' = sum (r N + d F) / I, X'' = sum F / m with F = -mu sigma N, the normal forces
  // solved here at every step from the stuck feet's constraints Y'' + r theta'' + u'' = 0.
  namespace odeint = boost::numeric::odeint;
  const Design d = pitch_design(0.5, 0.02);
  const ContactSystem sys = pitch_system(d);
  const RigidEngine engine(sys);
  const double w = sys.omega, m = sys.mass, I = sys.inertia, g = sys.gravity, mu = sys.friction;
  const double V = sys.speed_scale(), L = sys.length_scale();
  State st = initial_state(d, sys);
  const SimTime far{100'000'000, 0};
  int compared = 0;
  for (int n = 0; n < 6000 && compared < 200; ++n) {
    engine.advance(st, far);
    const double Phi0 = st.time.phase;
    std::array<double, 2> sigma{};
    bool sliding = false, clear = true;
    for (int i = 0; i < 2; ++i) {
      if (st.contact[static_cast<size_t>(i)] != FootContact::stuck) continue;
      const double s = slip(sys, st.body, i, std::sin(Phi0), std::cos(Phi0));
      if (std::fabs(s) < 1e-6 * V) clear = false;
      sigma[static_cast<size_t>(i)] = s > 0 ? 1 : -1;
      sliding = true;
    }
    if (!sliding || !clear) continue;
    const unsigned stuck = sys.stuck_set(st);
    // y = (Y, Y', theta, theta', X, X'), t in seconds from the stretch's start
    using Y6 = std::array<double, 6>;
    const auto rhs = [&](const Y6& y, Y6& dy, double t) {
      const double ph = Phi0 + w * t, sn = std::sin(ph), cs = std::cos(ph);
      double u2[2], N[2] = {0, 0};
      for (int i = 0; i < 2; ++i) u2[i] = -w * w * (sys.us[i] * sn + sys.uc[i] * cs);
      // the normal forces: a linear system in N (one or two stuck feet)
      const auto accel = [&](const double* Nv, double& yy, double& tt) {
        yy = -g, tt = 0;
        for (int i = 0; i < 2; ++i) {
          const double F = -mu * sigma[static_cast<size_t>(i)] * Nv[i];
          yy += Nv[i] / m;
          tt += (sys.lever[i] * Nv[i] + sys.depth[i] * F) / I;
        }
      };
      double A[2][2] = {}, b[2] = {};
      const int feet_in[2] = {stuck & 1u ? 0 : 1, 1};
      const int k = stuck == 3u ? 2 : 1;
      for (int r = 0; r < k; ++r) {
        const int i = feet_in[r];
        double zero[2] = {0, 0}, yy0, tt0;
        accel(zero, yy0, tt0);
        b[r] = -(yy0 + sys.lever[i] * tt0 + u2[i]);
        for (int c = 0; c < k; ++c) {
          double unit[2] = {0, 0}, yy, tt;
          unit[feet_in[c]] = 1;
          accel(unit, yy, tt);
          A[r][c] = (yy - yy0) + sys.lever[i] * (tt - tt0);
        }
      }
      if (k == 1) N[feet_in[0]] = b[0] / A[0][0];
      else {
        const double det = A[0][0] * A[1][1] - A[0][1] * A[1][0];
        N[0] = (b[0] * A[1][1] - A[0][1] * b[1]) / det;
        N[1] = (A[0][0] * b[1] - A[1][0] * b[0]) / det;
      }
      double yy, tt, xx = 0;
      accel(N, yy, tt);
      for (int i = 0; i < 2; ++i) xx += -mu * sigma[static_cast<size_t>(i)] * N[i] / m;
      dy = {y[1], yy, y[3], tt, y[5], xx};
    };
    const BodyState b0 = st.body;
    Y6 y{b0.height, b0.velocity, b0.pitch, b0.pitch_rate, b0.surge, b0.surge_velocity};
    const double dt = 0.05 / w;
    odeint::integrate_adaptive(odeint::make_controlled<odeint::runge_kutta_dopri5<Y6>>(1e-14, 1e-14), rhs, y, 0.0, dt,
                               dt / 50);
    State a = st;
    const Event ev = engine.advance(a, st.time.shifted(0.05));
    if (ev.kind != EventKind::horizon) continue;
    bool same = true;  // no slip reversed within the stretch
    for (int i = 0; i < 2; ++i)
      if (stuck >> i & 1u)
        same = same && slip(sys, a.body, i, std::sin(a.time.phase), std::cos(a.time.phase)) * sigma[static_cast<size_t>(i)] > 0;
    if (!same) continue;
    INFO("event " << n << " stuck " << stuck);
    CHECK(a.body.height == Approx(y[0]).margin(1e-9 * L));
    CHECK(a.body.velocity == Approx(y[1]).margin(1e-9 * V));
    CHECK(a.body.pitch * sys.lever[1] == Approx(y[2] * sys.lever[1]).margin(1e-9 * L));
    CHECK(a.body.pitch_rate * sys.lever[1] == Approx(y[3] * sys.lever[1]).margin(1e-9 * V));
    CHECK(a.body.surge == Approx(y[4]).margin(1e-9 * L));
    CHECK(a.body.surge_velocity == Approx(y[5]).margin(1e-9 * V));
    // and the change it made is not negligible at that resolution
    CHECK(std::fabs(y[5] - b0.surge_velocity) > 1e-6 * V);
    ++compared;
  }
  CHECK(compared >= 50);
}

TEST_CASE("friction with pitch: the tangents the engine carries are the derivatives of its flow, by central "
          "differences over stretches with impacts, persistent sliding and slip zeros",
          "[friction][pitch]") {
  // Central differences (steps of 1e-9 of each coordinate's scale: chattering stretches
  // are strongly curved) of the engine's state at a fixed time against the columns it
  // carries, over runs that meet the same events and stay linear at that step (growth
  // below 1e5). (a) From halfway through a flight (every
  // perturbation admissible) up to just after each of the next impacts; (b) from states in
  // persistent contact on one foot, along the directions that keep the foot on the floor
  // (theta with Y = -r theta, theta' with Y' = -r theta', and X'), over 3 rad of drive
  // phase with slip zeros and lift-offs. A summed chatter tail is not compared: sticking
  // projects the tangents onto the constraint (tangent_map.hpp's rule), which leaves out
  // how the tail's length depends on the state.
  const Design d = pitch_design(0.3, 0.05);
  const ContactSystem sys = pitch_system(d);
  const RigidEngine engine(sys);
  const double V = sys.speed_scale(), L = sys.length_scale(), rho = std::sqrt(sys.inertia / sys.mass);
  const double scale[5] = {L, V, L / rho, V / rho, V};
  const SimTime far{100'000'000, 0};
  using Vec5 = std::array<double, 5>;
  const auto coords = [](State& x) {
    return std::array<double*, 5>{&x.body.height, &x.body.velocity, &x.body.pitch, &x.body.pitch_rate,
                                  &x.body.surge_velocity};
  };
  // The worst disagreement, relative to each column's largest scaled entry; -1 when the
  // perturbed runs meet other events.
  const auto compare = [&](const State& x0, const SimTime& end, const std::vector<Vec5>& dirs, double& slid) {
    const auto run = [&](State x, CarriedTangent* t, std::vector<int>& kinds) {
      kinds.clear();
      slid = 0;
      while (x.time < end) {
        const Event ev = t ? engine.advance(x, end, t) : engine.advance(x, end);
        slid += ev.slip_time[0] + ev.slip_time[1];
        if (ev.kind != EventKind::horizon) kinds.push_back(static_cast<int>(ev.kind) * 4 + ev.foot);
        if (ev.kind == EventKind::stick && ev.chatter_impacts > 0) kinds.push_back(-1);
      }
      return x;
    };
    REQUIRE(dirs.size() <= 4);
    CarriedTangent t(4, 2, 4);
    for (size_t c = 0; c < dirs.size(); ++c) {
      for (int r = 0; r < 4; ++r) t.body(r, static_cast<Eigen::Index>(c)) = dirs[c][static_cast<size_t>(r)];
      t.surge(0, static_cast<Eigen::Index>(c)) = dirs[c][4];
    }
    std::vector<int> kinds, ku, kd;
    run(x0, &t, kinds);
    const double slid_nominal = slid;
    if (!t.valid || std::count(kinds.begin(), kinds.end(), -1) > 0) return -1.0;
    double worst = 0;
    for (size_t c = 0; c < dirs.size(); ++c) {
      double step = 0;  // 1e-9 of the direction's scale
      for (int r = 0; r < 5; ++r)
        if (dirs[c][static_cast<size_t>(r)] != 0) step = std::max(step, 1e-9 * scale[r] / std::fabs(dirs[c][static_cast<size_t>(r)]));
      State up = x0, dn = x0;
      const auto pu = coords(up), pd = coords(dn);
      for (int r = 0; r < 5; ++r) *pu[static_cast<size_t>(r)] += step * dirs[c][static_cast<size_t>(r)], *pd[static_cast<size_t>(r)] -= step * dirs[c][static_cast<size_t>(r)];
      State a = run(up, nullptr, ku), b = run(dn, nullptr, kd);
      if (ku != kinds || kd != kinds || a.contact != b.contact) return -1.0;
      const auto va = coords(a), vb = coords(b);
      Vec5 fd{};
      double size = 0;
      for (int r = 0; r < 5; ++r) {
        // per unit of the direction in scaled coordinates (its step is 1e-9 of that)
        fd[static_cast<size_t>(r)] = (*va[static_cast<size_t>(r)] - *vb[static_cast<size_t>(r)]) / (2 * step) / scale[r] * step / 1e-9;
        size = std::max(size, std::fabs(fd[static_cast<size_t>(r)]));
      }
      if (size > 1e5) return -1.0;  // so sensitive that a step of 1e-9 is no longer linear
      for (int r = 0; r < 5; ++r) {
        const double carried =
            (r < 4 ? t.body(r, static_cast<Eigen::Index>(c)) : t.surge(0, static_cast<Eigen::Index>(c))) / scale[r] * step / 1e-9;
        worst = std::max(worst, std::fabs(carried - fd[static_cast<size_t>(r)]) / size);
      }
    }
    slid = slid_nominal;
    return worst;
  };

  State s = initial_state(d, sys);
  int flights = 0, contacts = 0, with_slip_events = 0;
  for (int n = 0; n < 4000 && (flights < 20 || contacts < 20); ++n) {
    engine.advance(s, far);
    const unsigned S = sys.stuck_set(s);
    double slid = 0;
    if (S == 0 && n % 5 == 0 && n >= 20 && flights < 20) {  // past the release's first bounces
      State x0 = s, next = s;
      engine.advance(next, far);
      engine.advance(x0, s.time.shifted(0.5 * next.time.phase_since(s.time)));
      State walk = x0;
      // the body's four coordinates, then X' alone (a carried tangent has four columns)
      const std::vector<Vec5> body{{1, 0, 0, 0, 0}, {0, 1, 0, 0, 0}, {0, 0, 1, 0, 0}, {0, 0, 0, 1, 0}}, surge{{0, 0, 0, 0, 1}};
      for (int k = 0; k < 4; ++k) {
        const Event ev = engine.advance(walk, far);
        if (ev.kind != EventKind::impact) break;
        const double w1 = compare(x0, walk.time.shifted(1e-4), body, slid), w2 = compare(x0, walk.time.shifted(1e-4), surge, slid);
        if (w1 < 0 || w2 < 0) break;
        const double worst = std::max(w1, w2);
        INFO("flight from event " << n << ", " << k + 1 << " impacts");
        CHECK(worst < 1e-3);
        ++flights;
      }
    } else if ((S == 1u || S == 2u) && contacts < 20) {
      const double r = sys.lever[S == 1u ? 0 : 1];
      const std::vector<Vec5> dirs{{-r, 0, 1, 0, 0}, {0, -r, 0, 1, 0}, {0, 0, 0, 0, 1}};
      const double worst = compare(s, s.time.shifted(3.0), dirs, slid);
      if (worst < 0) continue;
      INFO("contact from event " << n);
      CHECK(worst < 1e-3);
      ++contacts;
      with_slip_events += slid > 0 && slid < 2 * 3.0 / sys.omega;  // some sliding, not all of it
    }
  }
  CHECK(flights >= 20);
  CHECK(contacts >= 20);
  CHECK(with_slip_events >= 5);
}

TEST_CASE("friction with pitch: as mu goes to 0 the carried tangents' exponent is the frictionless model's",
          "[friction][pitch]") {
  // The same chaotic crawler (3 V): frictionless, its exponent from the closed-form
  // linearisation (TangentModel); with mu = 1e-9 and 1e-12 (coupled), from the tangents
  // the engine carries (X' in their norm). The trajectories part (chaos), the exponents,
  // statistics of the attractor, agree within their errors.
  SimulateOptions o;
  o.transient = 2000;
  o.impacts = 1000;
  const auto exponent = [&](double mu) {
    const Design d = pitch_design(mu, 3.0);
    return simulate(d, analyze(d), o).lyapunov;
  };
  const LyapunovEstimate reference = exponent(0.0);
  REQUIRE(reference.computed);
  REQUIRE(reference.per_point > 1);  // chaotic: a non-trivial exponent to compare
  for (const double mu : {1e-9, 1e-12}) {
    const LyapunovEstimate l = exponent(mu);
    INFO("mu " << mu);
    REQUIRE(l.computed);
    CHECK(std::fabs(l.per_point - reference.per_point) <= 4 * std::hypot(l.error, reference.error));
  }
}

TEST_CASE("friction with pitch: simulate reports the speed, commands that need a linearisation and paradoxical "
          "friction exit 2 naming friction.coefficient",
          "[friction][pitch][cli]") {
  SimulateOptions o;
  o.transient = 200;
  o.impacts = 200;
  const Design d = pitch_design(0.3, 3.0);
  const SimulationSummary s = simulate(d, analyze(d), o);
  CHECK(std::isfinite(s.speed_m_s));
  CHECK(std::isfinite(s.speed_stderr_m_s));
  CHECK(s.speed_m_s != 0);
  CHECK(s.slip_fraction.size() == 2);
  // no linearisation of the coupled model yet: Lyapunov exponents from carried tangents,
  // no Floquet multipliers
  CHECK(s.lyapunov.computed);
  CHECK_FALSE(s.floquet.computed);
  // Explicit mu = 0 with pitch: no thrust from rest.
  const Design frictionless = pitch_design(0.0, 3.0);
  CHECK(simulate(frictionless, analyze(frictionless), o).speed_m_s == 0.0);
  // The floor preset's mu is not applied to a pitching body unasked.
  Design preset = pitch_design(0.3, 3.0);
  preset.friction.coefficient = std::nan("");
  CHECK(std::isnan(simulate(preset, analyze(preset), o).speed_m_s));

  const std::string pitch = " --set model.pitch=true --set drive.amplitude_scale=0.17 --set drive.voltage=3";
  const auto j = run_cli("simulate --json" + pitch + " --set friction.coefficient=0.3 --transient 100 --impacts 100");
  REQUIRE(j.exit_code == 0);
  CHECK(j.out.find("\"speed_m_s\": null") == std::string::npos);
  CHECK(j.out.find("\"stability_note\"") != std::string::npos);
  CHECK_FALSE(s.stability_note.empty());
  const auto none = run_cli("simulate --json" + pitch + " --transient 100 --impacts 100");
  REQUIRE(none.exit_code == 0);
  CHECK(none.out.find("\"speed_m_s\": null") != std::string::npos);
  CHECK(none.out.find("friction.coefficient is set") != std::string::npos);
  for (const std::string& cmd : {"continue" + pitch + " --set friction.coefficient=0.3 --vary drive.voltage=3:4 --out " +
                                    (std::filesystem::temp_directory_path() / "gallop_pitch_friction_continue.csv").string(),
                                "simulate" + pitch + " --set feet.height=0.05 --set friction.coefficient=1"}) {
    INFO(cmd);
    const auto r = run_cli(cmd);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("friction.coefficient") != std::string::npos);
  }
}
