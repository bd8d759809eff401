// The time-stepping rigid integrator (odeint_rigid.hpp) against closed forms: the
// bouncing-ball table limit (model.md s.4), the lift-off phase of a resting ball, the
// Newton impact law and its energy loss, the two-contact impact LCP, long flights.
// Nothing here uses RigidEngine (tests/test_engine_crosscheck.cpp compares the two).
#include "catch_compat.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "gallop/design/errors.hpp"
#include "gallop/engine/reference/odeint_rigid.hpp"
#include "plant_fixtures.hpp"

using namespace gallop;

namespace {

// The contact physics a test sets: ContactSystem's pitch flag and restitution (a design's defaults).
struct Physics {
  double restitution = 0.6;
  bool pitch = false;
};


constexpr double pi = std::numbers::pi;
constexpr double grav = 9.80665;
constexpr double table_omega = 2 * pi * 30e3;

// The ball (1 g) on a 30 kHz table unless said, and the nominal crawler: the shared
// fixtures (plant_fixtures.hpp).
Plant table_plant(double gamma, double hz = 30e3) { return test::table_plant(gamma, hz, 1e-3); }
using test::crawler_plant;
using test::crawler_plant_at_gamma;

OdeintOptions feet_mode(bool integrate) {
  OdeintOptions o;
  o.integrate_feet = integrate;
  return o;
}

const SimTime far_away{1'000'000'000, 0.0};

double periods_between(const SimTime& a, const SimTime& b) {
  return static_cast<double>(b.cycle - a.cycle) + (b.phase - a.phase) / (2 * pi);
}

// Long-double closed form of a ball's first landing on the table after t = 0 (phase
// phi0), launched from height y0 with velocity v0: returns omega t of the landing.
long double table_landing(long double y0, long double v0, long double amp, long double omega,
                          long double phi0) {
  const long double g = grav;
  auto gap = [&](long double s) {  // s = omega t
    const long double t = s / omega;
    return y0 + v0 * t - g * t * t / 2 - amp * std::sin(s + phi0);
  };
  // The parabola first comes within reach (height amp) here; nothing can land before.
  const long double t_reach = (v0 + std::sqrt(v0 * v0 + 2 * g * (y0 - amp))) / g;
  long double s = std::max<long double>(omega * t_reach - 2 * pi, 1e-9L);
  const long double h = 2 * pi / 4000;
  long double prev = gap(s);
  for (;;) {
    const long double next = gap(s + h);
    if (prev > 0 && next <= 0) break;
    prev = next;
    s += h;
  }
  long double lo = s, hi = s + h;
  for (int it = 0; it < 200; ++it) {
    const long double mid = (lo + hi) / 2;
    (gap(mid) > 0 ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace

TEST_CASE("odeint rigid: the table limit settles on the period-1 orbit, one impact per n periods",
          "[odeint_rigid]") {
  const double e = 0.5;
  const int n = GENERATE(1, 2);
  const bool integrate = GENERATE(false, true);
  CAPTURE(n, integrate);
  const double gn = n * pi * (1 - e) / (1 + e);
  const double gpd = std::hypot(gn, 2 * (1 + e * e) / ((1 + e) * (1 + e)));
  const double gamma = 0.5 * (gn + gpd);  // inside the stable window
  const Plant plant = table_plant(gamma);
  const double amp = plant.feet[0].amplitude_m;
  Physics phys;
  phys.restitution = e;
  const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(integrate));

  // The orbit (Holmes): take-off velocity n pi g / omega (the ball's, in the lab), the
  // table's velocity at impact (n pi g / omega)(1 - e)/(1 + e), so cos(phi*) = Gamma_n / Gamma;
  // the stable orbit strikes a decelerating table (sin(phi*) > 0). Relative to the table
  // the ball leaves at 2 e n pi g / (omega (1 + e)) and arrives at -2 n pi g / (omega (1 + e)).
  const double phi = std::acos(gn / gamma);
  const double v_takeoff = n * pi * grav / table_omega;
  const double v_after = 2 * e * v_takeoff / (1 + e);
  const double v_before = -2 * v_takeoff / (1 + e);

  // Start near the orbit: 0.02 rad late, 2 % too fast, on the table.
  State st;
  st.time = SimTime{0, phi + 0.02};
  st.body.height = amp * std::sin(phi + 0.02);
  st.body.velocity = 1.02 * v_takeoff;
  for (int k = 0; k < 200; ++k) REQUIRE(eng.advance(st, far_away).kind == EventKind::impact);
  SimTime last = st.time;
  for (int k = 0; k < 50; ++k) {
    const Event ev = eng.advance(st, far_away);
    REQUIRE(ev.kind == EventKind::impact);
    REQUIRE(ev.foot == 0);
    CHECK(ev.time.cycle - last.cycle == n);
    CHECK(std::remainder(ev.time.phase - phi, 2 * pi) == Approx(0).margin(1e-9));
    CHECK(ev.state.body.velocity == Approx(v_takeoff).epsilon(1e-9));
    CHECK(ev.velocity_after == Approx(v_after).epsilon(1e-9));
    CHECK(ev.velocity_before == Approx(v_before).epsilon(1e-9));
    // (With integrated feet the reported rates are the integrator's, the state's rate
    // is taken with the closed-form foot: they differ by the integration error.)
    CHECK(eng.system().gap_rate(ev.state, 0) == Approx(ev.velocity_after).epsilon(1e-9));
    CHECK(std::abs(eng.system().gap(ev.state, 0)) < 1e-15 * amp + 1e-24);
    last = ev.time;
  }
}

TEST_CASE("odeint rigid: a ball resting on the table lifts off where Gamma sin(phi) = 1",
          "[odeint_rigid]") {
  const double gamma = GENERATE(1.5, 4.0);
  const bool integrate = GENERATE(false, true);
  CAPTURE(gamma, integrate);
  const Plant plant = table_plant(gamma);
  const double amp = plant.feet[0].amplitude_m;
  Physics phys;
  phys.restitution = 0.5;
  const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(integrate));

  // On the table at phase pi (table at mid-height moving down; force 1 - Gamma sin > 0).
  State st;
  st.time = SimTime{5, pi};
  st.body.height = amp * std::sin(pi);
  st.body.velocity = amp * table_omega * std::cos(pi);
  st.contact[0] = FootContact::stuck;
  const Event ev = eng.advance(st, far_away);
  REQUIRE(ev.kind == EventKind::liftoff);
  CHECK(ev.foot == 0);
  CHECK(ev.time.cycle == 6);
  CHECK(ev.time.phase == Approx(std::asin(1 / gamma)).margin(1e-9));
  CHECK(st.contact[0] == FootContact::free);
  CHECK(std::abs(eng.system().gap(st, 0)) <= 1e-14 * amp);
  CHECK(std::abs(eng.system().gap_rate(st, 0)) <= 1e-12 * amp * table_omega);
  // It then flies and comes down again, later.
  const Event next = eng.advance(st, far_away);
  CHECK(next.kind != EventKind::liftoff);
  CHECK(periods_between(ev.time, next.time) > 0.01);
}

TEST_CASE("odeint rigid: below Gamma = 1 a resting ball never leaves", "[odeint_rigid]") {
  const Plant plant = table_plant(0.8);
  const double amp = plant.feet[0].amplitude_m;
  const OdeintRigid eng(ContactSystem(plant, false, 0.6), feet_mode(true));
  State st;
  st.time = SimTime{3, 1.0};
  st.body.height = amp * std::sin(1.0);
  st.body.velocity = amp * table_omega * std::cos(1.0);
  st.contact[0] = FootContact::stuck;
  const SimTime horizon{1003, 2.5};
  const Event ev = eng.advance(st, horizon);
  CHECK(ev.kind == EventKind::horizon);
  CHECK(ev.time.cycle == horizon.cycle);
  CHECK(ev.time.phase == horizon.phase);
  CHECK(st.contact[0] == FootContact::stuck);
  CHECK(st.body.height == Approx(amp * std::sin(2.5)).epsilon(1e-12));
  CHECK(st.body.velocity == Approx(amp * table_omega * std::cos(2.5)).epsilon(1e-12));
}

TEST_CASE("odeint rigid: an impact keeps e^2 of the relative kinetic energy", "[odeint_rigid]") {
  const double e = 0.6;
  Physics phys;
  phys.restitution = e;

  SECTION("table: rebound -e v-, impulse m (1 + e) |v-|") {
    const Plant plant = table_plant(1.3);
    const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(false));
    State st;
    st.time = SimTime{0, 0.3};
    st.body.height = 40 * plant.feet[0].amplitude_m;
    for (int k = 0; k < 40; ++k) {
      const Event ev = eng.advance(st, far_away);
      if (ev.kind != EventKind::impact) continue;
      const double v = ev.velocity_before, w = ev.velocity_after;
      CHECK(w == Approx(-e * v).epsilon(1e-12));
      CHECK(w * w - v * v == Approx(-(1 - e * e) * v * v).epsilon(1e-12));
      CHECK(ev.impulse[0] == Approx(plant.body.mass_kg * (1 + e) * -v).epsilon(1e-12));
    }
  }

  SECTION("crawler with pitch: loss (1 - e^2) m_eff v-^2 / 2, m_eff = 1 / (1/m + r^2/I)") {
    const Plant plant = crawler_plant();
    phys.pitch = true;
    const bool integrate = GENERATE(false, true);
    const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(integrate));
    State start;
    start.body.height = 13.75e-6;
    start.body.pitch_rate = 0.4;  // some spin, so that the body rotates at impact
    State s1 = start;
    const Event ev = eng.advance(s1, far_away);
    REQUIRE(ev.kind == EventKind::impact);
    REQUIRE_FALSE(ev.simultaneous);
    const int i = ev.foot;
    // The state a hair before the impact.
    State s0 = start;
    const SimTime just_before = ev.time.advanced(-1e-7 * 2 * pi / plant.omega_rad_s, plant.omega_rad_s);
    REQUIRE(eng.advance(s0, just_before).kind == EventKind::horizon);
    const FootMotion& f = plant.feet[i];
    const double du = f.amplitude_m * plant.omega_rad_s * std::cos(ev.time.phase + f.phase_rad);
    const double m = plant.body.mass_kg, I = plant.body.pitch_inertia_kgm2;
    // Kinetic energy in the frame moving with the striking foot's vibration.
    auto t_rel = [&](const BodyState& b) {
      return 0.5 * m * (b.velocity + du) * (b.velocity + du) + 0.5 * I * b.pitch_rate * b.pitch_rate;
    };
    const double m_eff = 1 / (1 / m + f.lever_m * f.lever_m / I);
    const double v = ev.velocity_before;
    CHECK(ev.velocity_after == Approx(-e * v).epsilon(1e-12));
    CHECK(t_rel(s1.body) - t_rel(s0.body) ==
          Approx(-(1 - e * e) * 0.5 * m_eff * v * v).epsilon(1e-6));
    CHECK(ev.impulse[i] == Approx(m_eff * (1 + e) * -v).epsilon(1e-12));
  }
}

TEST_CASE("odeint rigid: two feet striking together solve the two-contact impact LCP",
          "[odeint_rigid]") {
  const double e = 0.6;
  const Plant plant = crawler_plant();
  const double m = plant.body.mass_kg, I = plant.body.pitch_inertia_kgm2;
  const double r0 = plant.feet[0].lever_m, r1 = plant.feet[1].lever_m;
  const double phase = 1.0;
  double u[2], du[2];
  for (int i = 0; i < 2; ++i) {
    u[i] = plant.feet[i].amplitude_m * std::sin(phase + plant.feet[i].phase_rad);
    du[i] = plant.feet[i].amplitude_m * plant.omega_rad_s * std::cos(phase + plant.feet[i].phase_rad);
  }
  auto vm = GENERATE(std::array<double, 2>{-0.3, -0.2}, std::array<double, 2>{-0.5, -0.01},
                     std::array<double, 2>{-0.02, -0.6});
  CAPTURE(vm[0], vm[1]);
  Physics phys;
  phys.restitution = e;
  phys.pitch = true;
  const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(false));
  // Both gaps zero at `phase`, gap rates vm: Y + r_i theta = -u_i, Y' + r_i theta' = vm_i - u_i'.
  State st;
  st.time = SimTime{7, phase};
  st.body.pitch = (u[0] - u[1]) / (r1 - r0);
  st.body.height = -u[0] - r0 * st.body.pitch;
  st.body.pitch_rate = ((vm[1] - du[1]) - (vm[0] - du[0])) / (r1 - r0);
  st.body.velocity = (vm[0] - du[0]) - r0 * st.body.pitch_rate;
  const BodyState before = st.body;
  const Event ev = eng.advance(st, far_away);
  REQUIRE(ev.kind == EventKind::impact);
  CHECK(ev.simultaneous);
  CHECK(ev.time.cycle == 7);
  CHECK(ev.time.phase == phase);
  // The impulses from the body's velocity change: P0 + P1 = m dY', r0 P0 + r1 P1 = I dtheta'.
  const double a = m * (st.body.velocity - before.velocity);
  const double b = I * (st.body.pitch_rate - before.pitch_rate);
  const double p1 = (b - r0 * a) / (r1 - r0), p0 = a - p1;
  CHECK(p0 == Approx(ev.impulse[0]).margin(1e-12 * m));
  CHECK(p1 == Approx(ev.impulse[1]).margin(1e-12 * m));
  const double scale = m * 1.0;
  const double vp[2] = {eng.system().gap_rate(st, 0), eng.system().gap_rate(st, 1)};
  const double p[2] = {p0, p1};
  for (int i = 0; i < 2; ++i) {
    const double w = vp[i] + e * vm[i];  // >= 0, zero where the foot takes an impulse
    CHECK(p[i] >= -1e-12 * scale);
    CHECK(w >= -1e-12);
    CHECK(std::abs(p[i] * w) <= 1e-12 * scale);
  }
  // The unique solution for these three cases: both, foot 0 alone, foot 1 alone.
  if (vm[1] == -0.01) CHECK(p1 == Approx(0).margin(1e-15));
  if (vm[0] == -0.02) CHECK(p0 == Approx(0).margin(1e-15));
  if (vm[0] == -0.3) {
    CHECK(p0 > 0);
    CHECK(p1 > 0);
  }
}

TEST_CASE("odeint rigid: heave-only, two feet on the floor together, the deeper approach takes it",
          "[odeint_rigid]") {
  const double e = 0.6;
  const Plant plant = crawler_plant();
  Physics phys;
  phys.restitution = e;
  const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(false));
  // The feet are level (u_0 = u_1) where Im((A_0 e^(i psi_0) - A_1 e^(i psi_1)) e^(i phi)) = 0,
  // twice a period: there Y = -u_0 puts both on the floor. At the one where foot 1 falls,
  // it approaches faster (antiphase feet: about -0.8 -+ A omega, -0.28 and -1.27 m/s).
  const FootMotion &f0 = plant.feet[0], &f1 = plant.feet[1];
  const double w = plant.omega_rad_s;
  double phase = std::fmod(5 * pi - std::arg(std::polar(f0.amplitude_m, f0.phase_rad) -
                                             std::polar(f1.amplitude_m, f1.phase_rad)), 2 * pi);
  if (std::cos(phase + f1.phase_rad) > 0) phase = std::fmod(phase + pi, 2 * pi);
  State st;
  st.time = SimTime{2, phase};
  st.body.height = -f0.amplitude_m * std::sin(phase + f0.phase_rad);
  st.body.velocity = -0.8;
  const double v0 = -0.8 + f0.amplitude_m * w * std::cos(phase + f0.phase_rad);
  const double v1 = -0.8 + f1.amplitude_m * w * std::cos(phase + f1.phase_rad);
  REQUIRE(v1 < v0);
  const Event ev = eng.advance(st, far_away);
  REQUIRE(ev.kind == EventKind::impact);
  CHECK(ev.simultaneous);
  CHECK(ev.rate_before[0] == Approx(v0).epsilon(1e-12));
  CHECK(ev.rate_before[1] == Approx(v1).epsilon(1e-12));
  CHECK(st.body.velocity == Approx(-0.8 - (1 + e) * v1).epsilon(1e-12));
  CHECK(eng.system().gap_rate(st, 1) == Approx(-e * v1).epsilon(1e-12));
  CHECK(eng.system().gap_rate(st, 0) > -e * v0);
  CHECK(ev.impulse[0] == 0);
}

TEST_CASE("odeint rigid: with e = 0 a landing comes to rest, sticks, lifts off at Gamma sin(phi) = 1",
          "[odeint_rigid]") {
  const double gamma = 2.0;
  const Plant plant = table_plant(gamma);
  Physics phys;
  phys.restitution = 0.0;
  const bool integrate = GENERATE(false, true);
  const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(integrate));
  State st;
  st.time = SimTime{0, 0.0};
  st.body.height = 10 * plant.feet[0].amplitude_m;
  int liftoffs = 0, sticks = 0;
  Event prev;
  for (int k = 0; k < 30; ++k) {
    const Event ev = eng.advance(st, far_away);
    REQUIRE(ev.kind != EventKind::horizon);
    if (ev.kind == EventKind::liftoff) {
      ++liftoffs;
      CHECK(prev.kind == EventKind::stick);
      CHECK(ev.time.phase == Approx(std::asin(1 / gamma)).margin(1e-9));
    } else if (ev.kind == EventKind::stick) {
      // A plastic landing with a positive contact force: impact (to zero rate), then the
      // stick at the same time.
      ++sticks;
      CHECK(prev.kind == EventKind::impact);
      CHECK(ev.time.cycle == prev.time.cycle);
      CHECK(ev.time.phase == prev.time.phase);
      CHECK(1 - gamma * std::sin(ev.time.phase) > 0);
    } else {
      CHECK(ev.velocity_after == Approx(0).margin(1e-12 * std::abs(ev.velocity_before)));
    }
    prev = ev;
  }
  CHECK(liftoffs >= 9);
  CHECK(sticks >= 9);
}

TEST_CASE("odeint rigid: both feet held (pitch) release where the 2x2 contact forces say",
          "[odeint_rigid]") {
  // Held at both feet the body is slaved to them and the normal forces solve
  // W N = g - u'' (W_ij = 1/m + r_i r_j / I): each is a constant plus a sinusoid.
  const double gamma0 = GENERATE(1.5, 3.0);
  const bool integrate = GENERATE(false, true);
  CAPTURE(gamma0, integrate);
  const Plant plant = crawler_plant_at_gamma(gamma0);
  const double m = plant.body.mass_kg, I = plant.body.pitch_inertia_kgm2;
  const double r0 = plant.feet[0].lever_m, r1 = plant.feet[1].lever_m;
  const double w00 = 1 / m + r0 * r0 / I, w01 = 1 / m + r0 * r1 / I, w11 = 1 / m + r1 * r1 / I;
  auto force = [&](double phi, int i) {
    double b[2];
    for (int k = 0; k < 2; ++k) {
      const FootMotion& f = plant.feet[k];
      b[k] = grav + plant.omega_rad_s * plant.omega_rad_s * f.amplitude_m * std::sin(phi + f.phase_rad);
    }
    const double det = w00 * w11 - w01 * w01;
    return i == 0 ? (w11 * b[0] - w01 * b[1]) / det : (w00 * b[1] - w01 * b[0]) / det;
  };
  // Start where the smaller force is largest; find the first zero after it by scanning.
  double phi0 = 0, best = -1e300;
  for (int k = 0; k < 3600; ++k) {
    const double phi = 2 * pi * k / 3600;
    const double low = std::min(force(phi, 0), force(phi, 1));
    if (low > best) { best = low; phi0 = phi; }
  }
  REQUIRE(best > 0);
  double lo = phi0, root = -1;
  int foot = -1;
  for (double phi = phi0 + 1e-4; root < 0; phi += 1e-4) {
    for (int i = 0; i < 2; ++i) {
      if (force(phi, i) <= 0 && root < 0) {
        double a = lo, b = phi;
        for (int it = 0; it < 100; ++it) ((force(0.5 * (a + b), i) > 0) ? a : b) = 0.5 * (a + b);
        root = b;
        foot = i;
      }
    }
    lo = phi;
  }
  // The slaved state at phi0: Y + r_i theta = -u_i, Y' + r_i theta' = -u_i'.
  double u[2], du[2];
  for (int i = 0; i < 2; ++i) {
    u[i] = plant.feet[i].amplitude_m * std::sin(phi0 + plant.feet[i].phase_rad);
    du[i] = plant.feet[i].amplitude_m * plant.omega_rad_s * std::cos(phi0 + plant.feet[i].phase_rad);
  }
  State st;
  st.time = SimTime{4, phi0};
  st.body.pitch = (u[0] - u[1]) / (r1 - r0);
  st.body.height = -u[0] - r0 * st.body.pitch;
  st.body.pitch_rate = (du[0] - du[1]) / (r1 - r0);
  st.body.velocity = -du[0] - r0 * st.body.pitch_rate;
  st.contact = {FootContact::stuck, FootContact::stuck};
  Physics phys;
  phys.pitch = true;
  const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(integrate));
  const Event ev = eng.advance(st, far_away);
  REQUIRE(ev.kind == EventKind::liftoff);
  CHECK(ev.foot == foot);
  CHECK(periods_between(SimTime{4, phi0}, ev.time) == Approx((root - phi0) / (2 * pi)).margin(1e-10));
  CHECK(st.contact[foot] == FootContact::free);
  CHECK(st.contact[1 - foot] == FootContact::stuck);  // the other still carries load
  for (int i = 0; i < 2; ++i) CHECK(std::abs(eng.system().gap(st, i)) < 1e-12 * plant.feet[0].amplitude_m);
}

TEST_CASE("odeint rigid: both feet held below Gamma = 1 stay held to the horizon", "[odeint_rigid]") {
  const Plant plant = crawler_plant_at_gamma(0.5);
  const double r0 = plant.feet[0].lever_m, r1 = plant.feet[1].lever_m;
  Physics phys;
  phys.pitch = true;
  const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution));
  // Slaved to both feet at phase 0: Y + r_i theta = -u_i, Y' + r_i theta' = -u_i'.
  State st;
  st.time = SimTime{0, 0.0};
  double u[2], du[2];
  for (int i = 0; i < 2; ++i) {
    u[i] = plant.feet[i].amplitude_m * std::sin(plant.feet[i].phase_rad);
    du[i] = plant.feet[i].amplitude_m * plant.omega_rad_s * std::cos(plant.feet[i].phase_rad);
  }
  const double du0 = plant.feet[0].amplitude_m * plant.omega_rad_s;  // the rate scale
  st.body.pitch = (u[0] - u[1]) / (r1 - r0);
  st.body.height = -u[0] - r0 * st.body.pitch;
  st.body.pitch_rate = (du[0] - du[1]) / (r1 - r0);
  st.body.velocity = -du[0] - r0 * st.body.pitch_rate;
  st.contact = {FootContact::stuck, FootContact::stuck};
  const SimTime horizon{50'000'000, 1.0};
  const Event ev = eng.advance(st, horizon);
  CHECK(ev.kind == EventKind::horizon);
  CHECK(st.time.cycle == horizon.cycle);
  CHECK(st.contact[0] == FootContact::stuck);
  CHECK(st.contact[1] == FootContact::stuck);
  for (int i = 0; i < 2; ++i) {
    CHECK(std::abs(eng.system().gap(st, i)) < 1e-12 * plant.feet[0].amplitude_m);
    CHECK(std::abs(eng.system().gap_rate(st, i)) < 1e-12 * du0);
  }
}

TEST_CASE("odeint rigid: below Gamma = 1 a dropped ball chatters down and sticks for good",
          "[odeint_rigid]") {
  const Plant plant = table_plant(0.5);
  Physics phys;
  phys.restitution = 0.5;
  const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(true));
  State st;
  st.body.height = 20 * plant.feet[0].amplitude_m;
  int impacts = 0;
  double last_speed = 1e300;
  Event ev;
  for (int k = 0; k < 200; ++k) {
    ev = eng.advance(st, SimTime{100000, 0.0});
    if (ev.kind != EventKind::impact) break;
    ++impacts;
    CHECK(std::abs(ev.velocity_before) < last_speed * 1.01);
    last_speed = std::abs(ev.velocity_before);
  }
  CHECK(impacts > 5);
  REQUIRE(ev.kind == EventKind::stick);
  CHECK(st.contact[0] == FootContact::stuck);
  const Event end = eng.advance(st, SimTime{100000, 0.0});
  CHECK(end.kind == EventKind::horizon);
  CHECK(end.time.cycle == 100000);
  CHECK(st.contact[0] == FootContact::stuck);
}

TEST_CASE("odeint rigid: a flight stopped at the horizon is the parabola", "[odeint_rigid]") {
  const bool integrate = GENERATE(false, true);
  const Plant plant = table_plant(1.3);
  const OdeintRigid eng(ContactSystem(plant, false, 0.6), feet_mode(integrate));
  State st;
  st.time = SimTime{11, 0.7};
  st.body.height = plant.feet[0].amplitude_m * std::sin(0.7);
  st.body.velocity = 2e-3;  // ~ 0.2 ms of flight: about 6 periods
  const SimTime horizon{14, 0.25};
  const Event ev = eng.advance(st, horizon);
  REQUIRE(ev.kind == EventKind::horizon);
  CHECK(ev.foot == -1);
  CHECK(st.time.cycle == 14);
  CHECK(st.time.phase == 0.25);
  const double t = horizon.seconds_since(SimTime{11, 0.7}, table_omega);
  CHECK(st.body.height == Approx(plant.feet[0].amplitude_m * std::sin(0.7) + 2e-3 * t -
                                 0.5 * grav * t * t).epsilon(1e-12));
  CHECK(st.body.velocity == Approx(2e-3 - grav * t).epsilon(1e-12));
}

TEST_CASE("odeint rigid: a flight of thousands of periods lands on time", "[odeint_rigid]") {
  // The crawler's foot amplitude and frequency (Gamma ~ 1e4) as a table: 0.5 m/s launch,
  // about 3100 drive periods of flight.
  const Plant crawler = crawler_plant();
  const Plant plant = table_plant(crawler.feet[0].gamma, crawler.omega_rad_s / (2 * pi));
  const double omega = plant.omega_rad_s;
  const double amp = plant.feet[0].amplitude_m;
  const double phi0 = 0.4;
  auto integrate = GENERATE(false, true);
  OdeintOptions oo = feet_mode(integrate);
  const OdeintRigid eng(ContactSystem(plant, false, 0.6), oo);
  State st;
  st.time = SimTime{0, phi0};
  st.body.height = amp * std::sin(phi0);
  st.body.velocity = 0.5;
  const Event ev = eng.advance(st, far_away);
  REQUIRE(ev.kind == EventKind::impact);
  const long double s = table_landing(amp * std::sin(phi0), 0.5, amp, omega, phi0);
  const double landing_periods = static_cast<double>(s / (2 * std::numbers::pi_v<long double>));
  CHECK(landing_periods > 3000);
  const double err = periods_between(SimTime{0, phi0}, ev.time) - landing_periods;
  CAPTURE(integrate, err);
  CHECK(std::abs(err) < (integrate ? 1e-9 : 1e-11));
}

TEST_CASE("odeint rigid: integrated and closed-form feet give the same events", "[odeint_rigid]") {
  const bool pitch = GENERATE(false, true);
  const Plant plant = crawler_plant(0.1);  // Gamma ~ 1e3: flights of hundreds of periods
  Physics phys;
  phys.restitution = 0.6;
  phys.pitch = pitch;
  const OdeintRigid closed(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(false));
  const OdeintRigid stepped(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(true));
  State st;
  st.body.height = 1.4e-6;
  for (int k = 0; k < 12; ++k) {
    State a = st, b = st;
    const Event ea = closed.advance(a, far_away);
    const Event eb = stepped.advance(b, far_away);
    CAPTURE(pitch, k);
    REQUIRE(ea.kind == eb.kind);
    REQUIRE(ea.foot == eb.foot);
    CHECK(std::abs(periods_between(ea.time, eb.time)) < 1e-8);
    CHECK(eb.velocity_before == Approx(ea.velocity_before).margin(1e-6 * 0.05));
    st = a;
  }
}

TEST_CASE("odeint rigid: a run keeps every foot above the floor and time moving forward",
          "[odeint_rigid]") {
  const bool pitch = GENERATE(false, true);
  const Plant plant = crawler_plant(0.1);
  Physics phys;
  phys.restitution = 0.6;
  phys.pitch = pitch;
  const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution), feet_mode(false));
  State st;
  st.body.height = 1.4e-6;
  SimTime last = st.time;
  int impacts = 0;
  for (int k = 0; k < 80; ++k) {
    const Event ev = eng.advance(st, far_away);
    REQUIRE(ev.kind != EventKind::horizon);
    CHECK_FALSE(ev.time < last);
    last = ev.time;
    for (int i = 0; i < 2; ++i) CHECK(eng.system().gap(st, i) >= -1e-12 * plant.feet[0].amplitude_m);
    if (ev.kind == EventKind::impact && !ev.simultaneous) {
      ++impacts;
      const int other = 1 - ev.foot;
      if (ev.state.contact[other] == FootContact::free && ev.impulse[other] == 0)
        CHECK(ev.velocity_after == Approx(-phys.restitution * ev.velocity_before).epsilon(1e-9));
    }
  }
  CHECK(impacts > 20);
}

TEST_CASE("odeint rigid: results do not depend on how many periods have passed", "[odeint_rigid]") {
  const double e = 0.5;
  const Plant plant = table_plant(1.3);
  Physics phys;
  phys.restitution = e;
  const OdeintRigid eng(ContactSystem(plant, phys.pitch, phys.restitution));
  State a, b;
  a.time = SimTime{0, 0.9};
  b.time = SimTime{1'000'000'000'000, 0.9};
  a.body.height = b.body.height = 3 * plant.feet[0].amplitude_m;
  for (int k = 0; k < 30; ++k) {
    const Event ea = eng.advance(a, SimTime{a.time.cycle + 1000000, 0.0});
    const Event eb = eng.advance(b, SimTime{b.time.cycle + 1000000, 0.0});
    REQUIRE(ea.kind == eb.kind);
    CHECK(eb.time.cycle - ea.time.cycle == 1'000'000'000'000);
    CHECK(eb.time.phase == ea.time.phase);
    CHECK(eb.state.body.velocity == ea.state.body.velocity);
  }
}

TEST_CASE("odeint rigid: broken plants and options are programming errors", "[odeint_rigid]") {
  CHECK_THROWS_AS(ContactSystem(Plant{}, false, 0.6), std::invalid_argument);
  CHECK_THROWS_AS(ContactSystem(table_plant(1.3), false, 1.0), std::invalid_argument);
  OdeintOptions oo;
  oo.max_step_periods = 0;
  CHECK_THROWS_AS(OdeintRigid(ContactSystem(table_plant(1.3), false, 0.5), oo), std::invalid_argument);
  Plant three = crawler_plant();
  three.feet.push_back(three.feet[0]);
  CHECK_THROWS_AS(ContactSystem(three, false, 0.5), std::invalid_argument);
  Plant no_inertia = crawler_plant();
  no_inertia.body.pitch_inertia_kgm2 = 0;
  CHECK_THROWS_AS(ContactSystem(no_inertia, true, 0.5), std::invalid_argument);
  Plant still = table_plant(0.0);  // no gravity and no moving foot: no length unit
  still.gravity = 0;
  CHECK_THROWS_AS(OdeintRigid(ContactSystem(still, false, 0.5)), std::invalid_argument);
}

TEST_CASE("odeint rigid: a foot starting below the floor is an error", "[odeint_rigid]") {
  const Plant plant = table_plant(1.3);
  const OdeintRigid eng(ContactSystem(plant, false, 0.6));
  State st;
  st.time = SimTime{0, pi / 2};  // table at its top, A above rest
  st.body.height = 0.5 * plant.feet[0].amplitude_m;
  CHECK_THROWS_AS(eng.advance(st, far_away), NumericalError);
}
