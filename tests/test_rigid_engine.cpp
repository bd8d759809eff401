// The event-driven rigid engine against closed forms: the bouncing ball (table limit,
// model.md s.4), sticking and lift-off, chattering, energy, two-contact impacts,
// adversarial grazing, and long crawler runs.
#include "catch_compat.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <numbers>
#include <vector>

#include "gallop/design/errors.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "gallop/engine/run.hpp"
#include "plant_fixtures.hpp"

using namespace gallop;

namespace {

constexpr double pi = std::numbers::pi;
constexpr double g0 = 9.80665;

// The ball (1 kg) on a table s = A sin(omega t) at 50 Hz unless said, and the nominal
// crawler: the shared fixtures (plant_fixtures.hpp).
Plant table_plant(double gamma, double hz = 50.0) { return test::table_plant(gamma, hz, 1.0); }
using test::crawler_plant;

// The engine on plant p with restitution e (heave + pitch when `pitch`).
RigidEngine engine_on(const Plant& p, double e, bool pitch = false, const RigidOptions& o = {}) {
  return RigidEngine(ContactSystem(p, pitch, e), o);
}

double gamma_n(int n, double e) { return n * pi * (1 - e) / (1 + e); }
double gamma_pd(int n, double e) {
  double a = gamma_n(n, e), b = 2 * (1 + e * e) / ((1 + e) * (1 + e));
  return std::sqrt(a * a + b * b);
}

SimTime far() { return SimTime{1'000'000'000'000LL, 0.0}; }

// State just after an impact of the period-n orbit at table phase phi (perturbed).
State table_orbit_start(const Plant& p, int n, double phi, double dv) {
  State s;
  s.time.phase = phi;
  double A = p.feet[0].amplitude_m;
  s.body.height = A * std::sin(phi);
  s.body.velocity = n * pi * p.gravity / p.omega_rad_s * (1 + dv);
  return s;
}

// Test helper for "settled": the last `check` impacts repeat with period `period`
// (impact phases within tol, drive periods between repeats constant).
struct Settled {
  bool ok = false;
  std::int64_t cycles = 0;  // drive periods spanned by one repeat
};
Settled settled(const std::vector<Event>& impacts, int period, int check, double tol) {
  Settled out;
  int n = static_cast<int>(impacts.size());
  if (n < check + period) return out;
  std::int64_t span = impacts[n - 1].time.cycle - impacts[n - 1 - period].time.cycle;
  for (int i = n - check; i < n; ++i) {
    const Event& a = impacts[i];
    const Event& b = impacts[i - period];
    double dphi = std::remainder(a.time.phase - b.time.phase, 2 * pi);
    if (std::fabs(dphi) > tol) return out;
    if (std::fabs(a.velocity_before - b.velocity_before) > tol * std::fabs(a.velocity_before)) return out;
    if (a.time.cycle - b.time.cycle != span) return out;
  }
  out.ok = true;
  out.cycles = span;
  return out;
}

std::vector<Event> collect_impacts(const RigidEngine& eng, State& s, int events) {
  std::vector<Event> out;
  for (int i = 0; i < events; ++i) {
    Event ev = eng.advance(s, far());
    if (ev.kind == EventKind::horizon) break;
    if (ev.kind == EventKind::impact) out.push_back(ev);
  }
  return out;
}

// Body kinetic + potential energy.
double energy(const Plant& p, const BodyState& b, bool pitch) {
  double e = 0.5 * p.body.mass_kg * b.velocity * b.velocity + p.body.mass_kg * p.gravity * b.height;
  if (pitch) e += 0.5 * p.body.pitch_inertia_kgm2 * b.pitch_rate * b.pitch_rate;
  return e;
}

// The body velocity just before an impact event, from the state after it and the impulses.
BodyState before_impact(const Plant& p, const Event& ev, bool pitch) {
  BodyState b = ev.state.body;
  for (size_t i = 0; i < p.feet.size(); ++i) {
    b.velocity -= ev.impulse[i] / p.body.mass_kg;
    if (pitch) b.pitch_rate -= p.feet[i].lever_m * ev.impulse[i] / p.body.pitch_inertia_kgm2;
  }
  return b;
}

}  // namespace

TEST_CASE("table limit: period-1 orbits with one impact every n periods inside the window", "[engine][table]") {
  for (double e : {0.3, 0.5, 0.8}) {
    for (int n : {1, 2}) {
      double lo = gamma_n(n, e), hi = gamma_pd(n, e);
      for (double frac : {0.25, 0.75}) {
        double gamma = lo + frac * (hi - lo);
        CAPTURE(e, n, gamma);
        Plant p = table_plant(gamma);
        const RigidEngine eng = engine_on(p, e);
        double phi = std::acos(lo / gamma);  // the stable branch: table decelerating upward
        State s = table_orbit_start(p, n, phi + 0.02, 0.01);
        std::vector<Event> imp = collect_impacts(eng, s, 3000);
        REQUIRE(imp.size() > 100);
        Settled st = settled(imp, 1, 30, 1e-8);
        REQUIRE(st.ok);
        CHECK(st.cycles == n);
        const Event& last = imp.back();
        // post-impact ball velocity (lab frame) n pi g / omega; relative to the table
        // 2 pi n e g / (omega (1 + e)); impact at cos(phi) = Gamma_n / Gamma
        double w = p.omega_rad_s;
        CHECK(last.state.body.velocity == Approx(n * pi * g0 / w).epsilon(1e-8));
        CHECK(last.velocity_after == Approx(2 * pi * n * e * g0 / (w * (1 + e))).epsilon(1e-8));
        CHECK(last.velocity_before == Approx(-2 * pi * n * g0 / (w * (1 + e))).epsilon(1e-8));
        CHECK(std::cos(last.time.phase) == Approx(lo / gamma).epsilon(1e-8));
        CHECK(std::sin(last.time.phase) > 0);
      }
    }
  }
}

TEST_CASE("table limit: drops settle on the period-1 orbits", "[engine][table]") {
  // The bouncing ball is multistable (n = 1 and n = 2 windows overlap, chattering orbits
  // compete): these drops are regression cases that reach a period-1 orbit, with n as
  // listed, and must then sit exactly on its closed form.
  struct Case {
    double e, gamma, h;
    int n;
  };
  for (Case c : {Case{0.8, 1.05, 1e-3, 1}, Case{0.8, 1.05, 5e-3, 1}, Case{0.8, 1.05, 2e-3, 2},
                 Case{0.6, 1.2, 2e-3, 1}, Case{0.6, 1.2, 2e-2, 1}, Case{0.3, 2.1, 1e-4, 1}}) {
    CAPTURE(c.e, c.gamma, c.h);
    REQUIRE(c.gamma > gamma_n(c.n, c.e));
    REQUIRE(c.gamma < gamma_pd(c.n, c.e));
    Plant p = table_plant(c.gamma);
    const RigidEngine eng = engine_on(p, c.e);
    State s;
    s.body.height = c.h;
    std::vector<Event> imp = collect_impacts(eng, s, 3000);
    Settled st = settled(imp, 1, 30, 1e-8);
    REQUIRE(st.ok);
    CHECK(st.cycles == c.n);
    CHECK(std::cos(imp.back().time.phase) == Approx(gamma_n(c.n, c.e) / c.gamma).epsilon(1e-8));
    CHECK(imp.back().state.body.velocity == Approx(c.n * pi * g0 / p.omega_rad_s).epsilon(1e-8));
  }
}

TEST_CASE("table limit: period 2 just above the period-doubling", "[engine][table]") {
  for (double e : {0.5, 0.8}) {
    for (int n : {1, 2}) {
      double gamma = gamma_pd(n, e) * 1.02;
      CAPTURE(e, n, gamma);
      Plant p = table_plant(gamma);
      const RigidEngine eng = engine_on(p, e);
      State s = table_orbit_start(p, n, std::acos(gamma_n(n, e) / gamma), 0.01);
      std::vector<Event> imp = collect_impacts(eng, s, 4000);
      CHECK_FALSE(settled(imp, 1, 20, 1e-6).ok);
      Settled st = settled(imp, 2, 30, 1e-8);
      REQUIRE(st.ok);
      CHECK(st.cycles == 2 * n);
      // the two impacts of the orbit are distinct
      size_t k = imp.size();
      CHECK(std::fabs(imp[k - 1].time.phase - imp[k - 2].time.phase) > 1e-3);
    }
  }
}

TEST_CASE("a resting ball leaves the table where Gamma sin(phi) = 1", "[engine][table][stick]") {
  for (double gamma : {1.0 + 1e-6, 1.001, 1.5, 3.0, 10.0}) {
    CAPTURE(gamma);
    Plant p = table_plant(gamma);
    const RigidEngine eng = engine_on(p, 0.5);
    State s;
    s.time.phase = pi;  // table at its mean position, moving down: force m g
    s.body.height = -p.feet[0].amplitude_m * std::sin(pi + pi);
    s.body.velocity = p.feet[0].amplitude_m * p.omega_rad_s * std::cos(pi);  // with the table
    s.contact[0] = FootContact::stuck;
    Event ev = eng.advance(s, far());
    REQUIRE(ev.kind == EventKind::liftoff);
    CHECK(ev.time.cycle == 1);
    CHECK(ev.time.phase < pi / 2);
    CHECK(gamma * std::sin(ev.time.phase) == Approx(1.0).epsilon(1e-12));
    CHECK(std::fabs(ev.velocity_before) < 1e-12);
    CHECK(s.contact[0] == FootContact::free);
    CHECK(std::fabs(eng.system().gap(s, 0)) < 1e-15);
  }
}

TEST_CASE("a resting ball never leaves the table for Gamma < 1 (nor at the tangency Gamma = 1)",
          "[engine][table][stick]") {
  for (double gamma : {0.3, 0.999, 0.999999, 1.0}) {
    CAPTURE(gamma);
    Plant p = table_plant(gamma);
    const RigidEngine eng = engine_on(p, 0.5);
    // released at rest on the table but flagged free: the engine sticks it first
    State s;
    s.time.phase = 2.0;
    double A = p.feet[0].amplitude_m, w = p.omega_rad_s;
    s.body.height = A * std::sin(2.0);
    s.body.velocity = A * w * std::cos(2.0);
    SimTime horizon{1'000'000, 0.0};
    Event first = eng.advance(s, horizon);
    CHECK(first.kind == EventKind::stick);
    CHECK(first.time.cycle == 0);
    CHECK(first.time.phase == 2.0);
    CHECK(first.chatter_impacts == 0);
    Event next = eng.advance(s, horizon);
    CHECK(next.kind == EventKind::horizon);
    CHECK(next.time.cycle == horizon.cycle);
    CHECK(s.contact[0] == FootContact::stuck);
    CHECK(std::fabs(eng.system().gap(s, 0)) < 1e-15);
    CHECK(std::fabs(eng.system().gap_rate(s, 0)) < 1e-12);
  }
}

TEST_CASE("no bouncing orbit (e = 0.5, Gamma = 0.8): a dropped ball comes to rest in finite time",
          "[engine][table][chatter]") {
  Plant p = table_plant(0.8);
  const RigidEngine eng = engine_on(p, 0.5);
  for (double h : {1e-4, 1e-3, 1e-2}) {
    CAPTURE(h);
    State s;
    s.body.height = h;
    SimTime horizon{100'000, 0.0};
    int events = 0, sticks = 0;
    Event ev;
    for (;;) {
      ev = eng.advance(s, horizon);
      if (ev.kind == EventKind::horizon) break;
      ++events;
      if (ev.kind == EventKind::stick) ++sticks;
      REQUIRE(events < 2000);
    }
    CHECK(sticks == 1);
    CHECK(s.contact[0] == FootContact::stuck);
    CHECK(ev.time.cycle == horizon.cycle);
  }
}

TEST_CASE("chattering sums to its accumulation point", "[engine][chatter]") {
  SECTION("still floor: the closed-form accumulation time") {
    Plant p = table_plant(0.0);
    for (double e : {0.3, 0.5, 0.9}) {
      CAPTURE(e);
      const RigidEngine eng = engine_on(p, e);
      const double h = 1e-3;
      State s;
      s.body.height = h;
      Event a = eng.advance(s, far());
      REQUIRE(a.kind == EventKind::impact);
      double t1 = std::sqrt(2 * h / g0), v0 = std::sqrt(2 * g0 * h);
      CHECK(a.time.seconds(p.omega_rad_s) == Approx(t1).epsilon(1e-12));
      CHECK(a.velocity_before == Approx(-v0).epsilon(1e-12));
      CHECK(a.velocity_after == Approx(e * v0).epsilon(1e-12));
      Event b = eng.advance(s, far());
      REQUIRE(b.kind == EventKind::stick);
      CHECK(b.time.seconds(p.omega_rad_s) == Approx(t1 + 2 * e * v0 / (g0 * (1 - e))).epsilon(1e-12));
      CHECK(b.chatter_impacts > 10);
      CHECK(s.body.height == Approx(0).margin(1e-15));
      CHECK(s.body.velocity == Approx(0).margin(1e-12));
      SimTime horizon = s.time;
      horizon.cycle += 1000;
      CHECK(eng.advance(s, horizon).kind == EventKind::horizon);
    }
  }
  SECTION("slow table: a low drop ends in sticking within a bounded number of events") {
    for (double gamma : {0.1, 0.5, 0.9}) {
      CAPTURE(gamma);
      Plant p = table_plant(gamma);
      const RigidEngine eng = engine_on(p, 0.5);
      State s;
      s.body.height = 1.5 * p.feet[0].amplitude_m + 1e-6;
      int events = 0;
      Event ev;
      do {
        ev = eng.advance(s, far());
        ++events;
        REQUIRE(events < 200);
      } while (ev.kind != EventKind::stick);
      CHECK(ev.chatter_impacts >= 1);
      CHECK(std::fabs(eng.system().gap(s, 0)) < 1e-15);
      SimTime horizon = s.time;
      horizon.cycle += 10000;
      CHECK(eng.advance(s, horizon).kind == EventKind::horizon);
    }
  }
}

TEST_CASE("the summed chatter tail agrees with simulating every bounce", "[engine][chatter]") {
  // With chattering summation switched off, the bounces are simulated one by one until
  // their rate is below rounding (a few dozen, never millions); the accumulation point
  // must agree with the summed tail.
  struct Case {
    double e, gamma, h;
  };
  for (Case c : {Case{0.5, 0.5, 1e-4}, Case{0.8, 0.9, 1e-4}, Case{0.5, 3.0, 1e-4}, Case{0.3, 0.2, 3e-4}}) {
    CAPTURE(c.e, c.gamma, c.h);
    Plant p = table_plant(c.gamma);
    double t_stick[2] = {0, 0}, t_last_impact = 0;
    int events[2] = {0, 0};
    for (int mode = 0; mode < 2; ++mode) {
      RigidOptions o;
      if (mode == 1) o.chatter_tolerance = 0, o.chatter_velocity = 0;
      const RigidEngine eng = engine_on(p, c.e, false, o);
      State s;
      s.body.height = c.h;
      Event ev;
      do {
        ev = eng.advance(s, far());
        ++events[mode];
        REQUIRE(events[mode] < 1000);
        if (mode == 0 && ev.kind == EventKind::impact) t_last_impact = ev.time.seconds(p.omega_rad_s);
      } while (ev.kind != EventKind::stick);
      t_stick[mode] = ev.time.seconds(p.omega_rad_s);
      if (mode == 0) CHECK(ev.chatter_impacts > 0);
      if (mode == 1) CHECK(ev.chatter_impacts == 0);
    }
    CHECK(events[0] < events[1]);
    // the summed tail assumes a constant gap acceleration over it, exact to
    // chatter_tolerance (1e-3) of its length
    double tail = t_stick[0] - t_last_impact;
    CHECK(tail > 0);
    CHECK(std::fabs(t_stick[0] - t_stick[1]) <= 2e-3 * tail);
  }
}

TEST_CASE("heave-only feet moving alike: both land together and rest together", "[engine][lcp][stick]") {
  Plant p = crawler_plant();
  p.feet[1].amplitude_m = p.feet[0].amplitude_m = 2.71e-11;  // Gamma ~ 1e-1
  p.feet[1].phase_rad = p.feet[0].phase_rad;
  const RigidEngine eng = engine_on(p, 0.5, false);
  State s;
  s.body.height = 1e-9;
  int events = 0, simultaneous = 0;
  for (;;) {
    Event ev = eng.advance(s, SimTime{s.time.cycle + 100'000, s.time.phase});
    if (ev.kind == EventKind::horizon) break;
    REQUIRE(++events < 200);
    if (ev.kind == EventKind::impact) {
      CHECK(ev.simultaneous);
      ++simultaneous;
    }
  }
  CHECK(simultaneous >= 1);
  CHECK(s.contact[0] == FootContact::stuck);
  CHECK(s.contact[1] == FootContact::stuck);
  CHECK(std::fabs(eng.system().gap(s, 0)) < 1e-18);
  CHECK(std::fabs(eng.system().gap(s, 1)) < 1e-18);
}

TEST_CASE("random plants: no zero-time event loops, no foot below the floor", "[engine][robust]") {
  // One or two feet anywhere along the body (even both on one side of the centre of
  // mass, where the small-angle pitch model spins up), Gamma from 0.1 to 1e4 and near 1,
  // e from 0 to 0.99, drops and starts resting on a foot.
  std::uint64_t seed = 88172645463325252ull;
  auto U = [&seed] {
    seed ^= seed << 13;
    seed ^= seed >> 7;
    seed ^= seed << 17;
    return static_cast<double>(seed >> 11) * 0x1.0p-53;
  };
  for (int trial = 0; trial < 80; ++trial) {
    Plant p;
    p.omega_rad_s = 2 * pi * (U() < 0.5 ? 50 : 30507);
    p.body.mass_kg = 0.011;
    p.body.pitch_inertia_kgm2 = 0.011 * 0.028 * 0.028 / 12;
    int nf = U() < 0.3 ? 1 : 2;
    double gamma = U() < 0.5 ? 0.9 + 0.2 * U() : std::pow(10.0, -1 + 5 * U());
    bool pitch = U() < 0.5;
    double e = U() < 0.1 ? 0.0 : (U() < 0.2 ? 0.99 : 0.95 * U());
    double a = gamma * g0 / (p.omega_rad_s * p.omega_rad_s);
    for (int i = 0; i < nf; ++i) {
      FootMotion f;
      f.lever_m = (U() - 0.5) * 0.028;
      f.amplitude_m = a * (0.5 + U());
      f.phase_rad = U() < 0.3 ? (i ? pi : 0) : 2 * pi * U();
      p.feet.push_back(f);
    }
    CAPTURE(trial, nf, pitch, e, gamma);
    const RigidEngine eng = engine_on(p, e, pitch);
    State s;
    s.time.phase = 2 * pi * U();
    s.body.height = 2 * a * (1 + 10 * U());
    if (U() < 0.3) {  // resting on the lower foot
      int k = 0;
      auto u = [&](int i) { return p.feet[i].amplitude_m * std::sin(s.time.phase + p.feet[i].phase_rad); };
      if (nf == 2 && u(1) < u(0)) k = 1;
      s.contact[k] = FootContact::stuck;
      s.body.height = -u(k);
      s.body.velocity = -p.feet[k].amplitude_m * p.omega_rad_s * std::cos(s.time.phase + p.feet[k].phase_rad);
    }
    SimTime horizon{s.time.cycle + 100'000'000, s.time.phase};
    SimTime last = s.time;
    int same = 0, worst_same = 0;
    double worst = 0;
    for (int n = 0; n < 5000; ++n) {
      Event ev = eng.advance(s, horizon);
      for (int i = 0; i < nf; ++i) {
        double tol = 1e-12 * 2 * a + 1e-14 * (std::fabs(s.body.height) + std::fabs(p.feet[i].lever_m * s.body.pitch));
        worst = std::min(worst, eng.system().gap(s, i) / tol);
      }
      same = (ev.time.cycle == last.cycle && ev.time.phase == last.phase) ? same + 1 : 0;
      worst_same = std::max(worst_same, same);
      last = ev.time;
      if (ev.kind == EventKind::horizon) break;
    }
    CHECK(worst > -1);
    CHECK(worst_same <= 3);
    CHECK(std::isfinite(s.body.velocity));
  }
}

TEST_CASE("e = 0: the first impact sticks at once", "[engine][stick]") {
  Plant p = table_plant(0.5);
  const RigidEngine eng = engine_on(p, 0.0);
  State s;
  s.body.height = 1e-3;
  Event a = eng.advance(s, far());
  REQUIRE(a.kind == EventKind::impact);
  CHECK(a.velocity_after == Approx(0).margin(1e-14));
  Event b = eng.advance(s, far());
  REQUIRE(b.kind == EventKind::stick);
  CHECK(b.time.cycle == a.time.cycle);
  CHECK(b.time.phase == a.time.phase);
  CHECK(b.chatter_impacts == 0);
  SimTime horizon = s.time;
  horizon.cycle += 1000;
  CHECK(eng.advance(s, horizon).kind == EventKind::horizon);
}

TEST_CASE("energy: impacts remove (1 - e^2) of the relative kinetic energy, flight conserves it",
          "[engine][energy]") {
  for (bool pitch : {false, true}) {
    CAPTURE(pitch);
    Plant p = crawler_plant();
    const double e = 0.6;
    const RigidEngine eng = engine_on(p, e, pitch);
    State s;
    s.body.height = 13.75e-6;
    const double m = p.body.mass_kg, I = p.body.pitch_inertia_kgm2;
    Event prev;
    bool have_prev = false;
    int checked = 0, flights = 0;
    for (int k = 0; k < 3000; ++k) {
      Event ev = eng.advance(s, far());
      if (ev.kind != EventKind::impact || ev.simultaneous) {
        have_prev = false;
        continue;
      }
      bool free_before = ev.state.contact[0] == FootContact::free && ev.state.contact[1] == FootContact::free;
      int i = ev.foot;
      double r = pitch ? p.feet[i].lever_m : 0.0;
      double w = 1 / m + (pitch ? r * r / I : 0.0);
      double meff = 1 / w;
      int other = 1 - i;
      if (ev.impulse[other] == 0 && free_before) {
        double vm = ev.velocity_before, vp = ev.velocity_after;
        CHECK(vp == Approx(-e * vm).epsilon(1e-9));
        CHECK(ev.impulse[i] == Approx(-(1 + e) * vm / w).epsilon(1e-9));
        // kinetic energy relative to a reference motion at which the contact point is at rest
        BodyState bm = before_impact(p, ev, pitch), bp = ev.state.body;
        double ry = bm.velocity - vm / w / m, rt = bm.pitch_rate - (pitch ? vm / w * r / I : 0.0);
        auto ke = [&](const BodyState& b) {
          double dy = b.velocity - ry, dt = b.pitch_rate - rt;
          return 0.5 * m * dy * dy + (pitch ? 0.5 * I * dt * dt : 0.0);
        };
        double loss = ke(bm) - ke(bp);
        CHECK(loss == Approx((1 - e * e) * 0.5 * meff * vm * vm).epsilon(1e-9));
        CHECK(0.5 * meff * (vm * vm - vp * vp) == Approx(loss).epsilon(1e-9));
        ++checked;
      }
      if (have_prev && free_before && prev.state.contact[0] == FootContact::free &&
          prev.state.contact[1] == FootContact::free) {
        double e0 = energy(p, prev.state.body, pitch), e1 = energy(p, before_impact(p, ev, pitch), pitch);
        CHECK(e1 == Approx(e0).epsilon(1e-9));
        ++flights;
      }
      prev = ev;
      have_prev = true;
    }
    CHECK(checked > 1000);
    CHECK(flights > 1000);
  }
}

TEST_CASE("two feet striking together: the two-contact LCP, not an order", "[engine][lcp]") {
  Plant p = crawler_plant();
  const double m = p.body.mass_kg, I = p.body.pitch_inertia_kgm2;
  const double r0 = p.feet[0].lever_m, r1 = p.feet[1].lever_m;
  const double w00 = 1 / m + r0 * r0 / I, w01 = 1 / m + r0 * r1 / I, w11 = 1 / m + r1 * r1 / I;
  auto check_lcp = [&](const Event& ev, const State& after, const RigidEngine& eng, double e) {
    double w[2][2] = {{w00, w01}, {w01, w11}};
    for (int i = 0; i < 2; ++i) {
      double vm = ev.rate_before[i];
      double vp = eng.system().gap_rate(after, i);
      CHECK(vp == Approx(vm + w[i][0] * ev.impulse[0] + w[i][1] * ev.impulse[1]).margin(1e-12));
      CHECK(ev.impulse[i] >= 0);
      CHECK(vp + e * vm >= -1e-12);
      CHECK(std::fabs(ev.impulse[i] * (vp + e * vm)) <= 1e-14);
    }
  };
  SECTION("in flight: feet moving together, body level, both land at once") {
    Plant q = p;
    q.feet[1].amplitude_m = q.feet[0].amplitude_m;
    q.feet[1].phase_rad = q.feet[0].phase_rad;
    for (double e : {0.3, 0.6, 0.9}) {
      const RigidEngine eng = engine_on(q, e, true);
      State s;
      s.body.height = 20e-6;
      Event ev = eng.advance(s, far());
      REQUIRE(ev.kind == EventKind::impact);
      CHECK(ev.simultaneous);
      CHECK(ev.rate_before[0] == Approx(ev.rate_before[1]).epsilon(1e-12));
      check_lcp(ev, s, eng, e);
      // both contacts active with equal approach rates: both leave at -e v-
      CHECK(eng.system().gap_rate(s, 0) == Approx(-e * ev.rate_before[0]).epsilon(1e-9));
      CHECK(eng.system().gap_rate(s, 1) == Approx(-e * ev.rate_before[1]).epsilon(1e-9));
      CHECK(std::fabs(s.body.pitch_rate) < 1e-9);
    }
  }
  SECTION("both feet on the floor and approaching at different rates") {
    for (double e : {0.0, 0.5, 0.9}) {
      const RigidEngine eng = engine_on(p, e, true);
      for (double spin : {-200.0, -40.0, -5.0, 0.0, 5.0, 40.0, 200.0}) {
        CAPTURE(e, spin);
        State s;
        s.time.phase = 1.0;
        // both gaps zero: Y + r_i theta = -u_i
        double u0 = p.feet[0].amplitude_m * std::sin(1.0 + p.feet[0].phase_rad);
        double u1 = p.feet[1].amplitude_m * std::sin(1.0 + p.feet[1].phase_rad);
        s.body.pitch = -(u0 - u1) / (r0 - r1);
        s.body.height = -u0 - r0 * s.body.pitch;
        // rates: approaching at both feet
        double w = p.omega_rad_s;
        double du0 = p.feet[0].amplitude_m * w * std::cos(1.0 + p.feet[0].phase_rad);
        double du1 = p.feet[1].amplitude_m * w * std::cos(1.0 + p.feet[1].phase_rad);
        s.body.pitch_rate = spin;
        s.body.velocity = -std::max(du0 + r0 * spin, du1 + r1 * spin) - 0.1;
        REQUIRE(eng.system().gap_rate(s, 0) < 0);
        REQUIRE(eng.system().gap_rate(s, 1) < 0);
        Event ev = eng.advance(s, far());
        REQUIRE(ev.kind == EventKind::impact);
        CHECK(ev.time.phase == 1.0);
        CHECK(ev.simultaneous);
        check_lcp(ev, s, eng, e);
        CHECK(std::fabs(eng.system().gap(s, 0)) < 1e-15);
        CHECK(std::fabs(eng.system().gap(s, 1)) < 1e-15);
      }
    }
  }
}

TEST_CASE("a foot striking while the other is stuck", "[engine][lcp][stick]") {
  // A slow crawler (Gamma ~ 0.1) resting on foot 0, tipping onto foot 1.
  Plant p = crawler_plant();
  p.feet[0].amplitude_m *= 1e-5;
  p.feet[1].amplitude_m *= 1e-5;
  const double m = p.body.mass_kg, I = p.body.pitch_inertia_kgm2;
  const double r0 = p.feet[0].lever_m, r1 = p.feet[1].lever_m;
  for (double e : {0.0, 0.5}) {
    CAPTURE(e);
    const RigidEngine eng = engine_on(p, e, true);
    State s;
    s.body.pitch = 1e-4;  // foot 1 (r1 > 0) up by 0.9 um, foot 0 down
    double u0 = p.feet[0].amplitude_m * std::sin(p.feet[0].phase_rad);
    s.body.height = -u0 - r0 * s.body.pitch;
    s.body.velocity = -p.feet[0].amplitude_m * p.omega_rad_s * std::cos(p.feet[0].phase_rad);
    s.contact[0] = FootContact::stuck;
    REQUIRE(eng.system().gap(s, 1) > 0);
    Event ev = eng.advance(s, far());
    REQUIRE(ev.kind == EventKind::impact);
    CHECK(ev.foot == 1);
    CHECK(ev.rate_before[0] == 0);
    CHECK(ev.rate_before[1] < 0);
    double w[2][2] = {{1 / m + r0 * r0 / I, 1 / m + r0 * r1 / I}, {1 / m + r0 * r1 / I, 1 / m + r1 * r1 / I}};
    for (int i = 0; i < 2; ++i) {
      double vm = ev.rate_before[i], vp = eng.system().gap_rate(s, i);
      CHECK(vp == Approx(vm + w[i][0] * ev.impulse[0] + w[i][1] * ev.impulse[1]).margin(1e-12));
      CHECK(ev.impulse[i] >= 0);
      CHECK(vp + e * vm >= -1e-12);
      CHECK(std::fabs(ev.impulse[i] * (vp + e * vm)) <= 1e-14);
    }
    // with W_01 > 0 the impulse at foot 1 lifts foot 0 off the floor
    REQUIRE(w[0][1] > 0);
    CHECK(ev.impulse[0] == 0);
    CHECK(s.contact[0] == FootContact::free);
    // the run goes on and settles on both feet (static-like floor, dissipative impacts)
    int events = 0;
    for (;;) {
      Event x = eng.advance(s, SimTime{s.time.cycle + 1'000'000, s.time.phase});
      if (x.kind == EventKind::horizon) break;
      REQUIRE(++events < 5000);
      CHECK(eng.system().gap(s, 0) > -1e-15);
      CHECK(eng.system().gap(s, 1) > -1e-15);
    }
    CHECK(s.contact[0] == FootContact::stuck);
    CHECK(s.contact[1] == FootContact::stuck);
  }
}

TEST_CASE("both feet stuck (pitch): 2x2 constraint forces, release where one reaches zero", "[engine][stick]") {
  Plant p = crawler_plant();
  const double m = p.body.mass_kg, I = p.body.pitch_inertia_kgm2;
  const double r0 = p.feet[0].lever_m, r1 = p.feet[1].lever_m, w = p.omega_rad_s;
  for (double scale : {1e-4, 2e-4, 1e-3}) {  // Gamma ~ 1, 2, 10
    CAPTURE(scale);
    Plant q = p;
    q.feet[0].amplitude_m *= scale;
    q.feet[1].amplitude_m *= scale;
    const RigidEngine eng = engine_on(q, 0.5, true);
    const double A0 = q.feet[0].amplitude_m, A1 = q.feet[1].amplitude_m;
    const double ps0 = q.feet[0].phase_rad, ps1 = q.feet[1].phase_rad;
    // forces of the two constraints (thesis Eqs. 18-21), independently: with both held
    // Y = -(r1 u0 - r0 u1)/(r1 - r0), theta = -(u1 - u0)/(r1 - r0), and
    // N0 + N1 = m (Y'' + g), r0 N0 + r1 N1 = I theta''
    auto forces = [&](double phi, double& n0, double& n1) {
      double a0 = A0 * w * w * std::sin(phi + ps0), a1 = A1 * w * w * std::sin(phi + ps1);  // -u''
      double ydd = (r1 * a0 - r0 * a1) / (r1 - r0), tdd = (a1 - a0) / (r1 - r0);
      double F = m * (ydd + g0), M = I * tdd;
      n0 = (r1 * F - M) / (r1 - r0);
      n1 = (M - r0 * F) / (r1 - r0);
    };
    // start where both forces are positive (largest smaller force)
    double phi0 = 0, best = -1e300, n0, n1;
    for (int k = 0; k < 3600; ++k) {
      double phi = 2 * pi * k / 3600;
      forces(phi, n0, n1);
      if (std::min(n0, n1) > best) best = std::min(n0, n1), phi0 = phi;
    }
    forces(phi0, n0, n1);
    REQUIRE(n0 > 0);
    REQUIRE(n1 > 0);
    State s;
    s.time.phase = phi0;
    double u0 = A0 * std::sin(phi0 + ps0), u1 = A1 * std::sin(phi0 + ps1);
    double du0 = A0 * w * std::cos(phi0 + ps0), du1 = A1 * w * std::cos(phi0 + ps1);
    s.body.pitch = -(u1 - u0) / (r1 - r0);
    s.body.height = -u0 - r0 * s.body.pitch;
    s.body.pitch_rate = -(du1 - du0) / (r1 - r0);
    s.body.velocity = -du0 - r0 * s.body.pitch_rate;
    s.contact = {FootContact::stuck, FootContact::stuck};
    // first zero of either force after phi0, by dense sampling and bisection
    double expect = -1;
    int expect_foot = -1;
    const int steps = 200000;
    double prev0 = n0, prev1 = n1;
    for (int k = 1; k <= steps && expect < 0; ++k) {
      double phi = phi0 + 2 * pi * k / steps;
      double a, b;
      forces(phi, a, b);
      for (int f = 0; f < 2 && expect < 0; ++f) {
        double pv = f == 0 ? prev0 : prev1, cv = f == 0 ? a : b;
        if (pv > 0 && cv <= 0) {
          double lo = phi - 2 * pi / steps, hi = phi;
          for (int it = 0; it < 100; ++it) {
            double mid = 0.5 * (lo + hi), x, y;
            forces(mid, x, y);
            ((f == 0 ? x : y) > 0 ? lo : hi) = mid;
          }
          expect = hi;
          expect_foot = f;
        }
      }
      prev0 = a;
      prev1 = b;
    }
    REQUIRE(expect > 0);
    Event ev = eng.advance(s, far());
    REQUIRE(ev.kind == EventKind::liftoff);
    CHECK(ev.foot == expect_foot);
    double got = ev.time.total_phase();
    CHECK(got == Approx(expect).epsilon(1e-10));
    CHECK(s.contact[expect_foot] == FootContact::free);
    CHECK(s.contact[1 - expect_foot] == FootContact::stuck);
    CHECK(std::fabs(eng.system().gap(s, 0)) < 1e-15);
    CHECK(std::fabs(eng.system().gap(s, 1)) < 1e-15);
  }
  SECTION("a static-like floor holds the body on both feet forever") {
    Plant q = p;
    q.feet[0].amplitude_m *= 1e-5;
    q.feet[1].amplitude_m *= 1e-5;
    const RigidEngine eng = engine_on(q, 0.5, true);
    State s;
    s.contact = {FootContact::free, FootContact::free};
    // on the floor at rest relative to the feet at phase 0 (both gaps and rates zero)
    const double u0 = q.feet[0].amplitude_m * std::sin(q.feet[0].phase_rad);
    const double u1 = q.feet[1].amplitude_m * std::sin(q.feet[1].phase_rad);
    const double du0 = q.feet[0].amplitude_m * w * std::cos(q.feet[0].phase_rad);
    const double du1 = q.feet[1].amplitude_m * w * std::cos(q.feet[1].phase_rad);
    s.body.pitch = -(u1 - u0) / (r1 - r0);
    s.body.height = -u0 - r0 * s.body.pitch;
    s.body.pitch_rate = -(du1 - du0) / (r1 - r0);
    s.body.velocity = -du0 - r0 * s.body.pitch_rate;
    Event a = eng.advance(s, SimTime{1000, 0});
    CHECK(a.kind == EventKind::stick);
    Event b = eng.advance(s, SimTime{1000, 0});
    if (b.kind == EventKind::stick) b = eng.advance(s, SimTime{1000, 0});
    CHECK(b.kind == EventKind::horizon);
    CHECK(s.contact[0] == FootContact::stuck);
    CHECK(s.contact[1] == FootContact::stuck);
  }
}

TEST_CASE("adversarial grazing: a tangency or a 1e-12 m dip between samples is caught", "[engine][grazing]") {
  // The ball at the apex of its flight exactly at (or 1e-12 m below) the table's top:
  // near there the gap is A (1 - cos x) - (g / omega^2) x^2 / 2 - depth, x the phase
  // from the top, so it touches zero (depth 0) or dips below over a sliver only.
  for (double hz : {50.0, 30507.0}) {
    for (double gamma : {3.0, 1e4}) {
      for (double depth : {0.0, 1e-12}) {
        CAPTURE(hz, gamma, depth);
        Plant p = table_plant(gamma, hz);
        const RigidEngine eng = engine_on(p, 0.5);
        const double A = p.feet[0].amplitude_m, w = p.omega_rad_s;
        double x0 = -pi / 2;  // start a quarter period before the touch
        State s;
        s.time.phase = pi / 2 + x0;
        s.body.height = A - depth - 0.5 * g0 * (x0 / w) * (x0 / w);
        s.body.velocity = -g0 * (x0 / w);
        REQUIRE(eng.system().gap(s, 0) > 0);
        Event ev = eng.advance(s, far());
        REQUIRE(ev.kind == EventKind::impact);
        CHECK(ev.time.cycle == 0);
        double x = ev.time.phase - pi / 2;  // where the gap first reaches zero
        double sliver = depth > 0 ? std::sqrt(2 * depth / (A * (1 - 1 / gamma))) : 0.0;
        CHECK(x == Approx(-sliver).margin(1e-6 + 0.02 * sliver));
        CHECK(ev.velocity_before <= 1e-12);  // approaching, or a tangency (zero up to rounding)
        CHECK(std::fabs(eng.system().gap(s, 0)) < 1e-15);
        // and the run goes on (the real impact after the graze comes later)
        Event next = eng.advance(s, far());
        CHECK(next.time.seconds_since(ev.time, w) > 0);
      }
    }
  }
}

TEST_CASE("crawler runs: 1e5 events, bounded, no foot below the floor at any event", "[engine][crawler]") {
  Plant p = crawler_plant();
  for (bool pitch : {false, true}) {
    for (double e : {0.3, 0.6, 0.9}) {
      CAPTURE(pitch, e);
      const RigidEngine eng = engine_on(p, e, pitch);
      State s;
      s.body.height = 13.75e-6;
      RunLimits lim;
      lim.max_events = 100'000;
      lim.max_periods = 1'000'000'000'000LL;
      double min_gap = 1, max_abs = 0;
      std::int64_t chatter = 0;
      RunResult rr = run(eng, s, lim, [&](const Event& ev) {
        for (int i = 0; i < 2; ++i) min_gap = std::min(min_gap, eng.system().gap(ev.state, i));
        max_abs = std::max({max_abs, std::fabs(ev.state.body.height), std::fabs(ev.state.body.pitch)});
        chatter += ev.chatter_impacts;
        return std::isfinite(ev.state.body.velocity) && std::isfinite(ev.state.body.pitch_rate);
      });
      CHECK(rr.end == RunEnd::max_events);
      CHECK(rr.events == 100'000);
      CHECK(rr.impacts > 50'000);
      CHECK(min_gap > -1e-15);
      CHECK(std::isfinite(max_abs));
      CHECK(s.time.cycle > 0);
    }
  }
}

TEST_CASE("time stays exact: the same orbit at cycle 1e11 as at cycle 0", "[engine][time]") {
  const double e = 0.5;
  double gamma = 0.5 * (gamma_n(1, e) + gamma_pd(1, e));
  Plant p = table_plant(gamma);
  const RigidEngine eng = engine_on(p, e);
  State a = table_orbit_start(p, 1, std::acos(gamma_n(1, e) / gamma) + 0.01, 0.01);
  State b = a;
  b.time.cycle = 100'000'000'000LL;
  for (int k = 0; k < 500; ++k) {
    Event x = eng.advance(a, far());
    Event y = eng.advance(b, SimTime{b.time.cycle + 1'000'000'000, 0.0});
    REQUIRE(x.kind == y.kind);
    CHECK(y.time.cycle - x.time.cycle == 100'000'000'000LL);
    CHECK(y.time.phase == x.time.phase);
    CHECK(y.state.body.velocity == x.state.body.velocity);
  }
}

TEST_CASE("one engine, many states: advancing interleaved equals advancing alone", "[engine]") {
  Plant p = crawler_plant();
  const RigidEngine eng = engine_on(p, 0.6, true);
  State a, b, c;
  a.body.height = 13.75e-6;
  b.body.height = 20e-6;
  c = a;
  for (int k = 0; k < 200; ++k) {
    eng.advance(a, far());
    eng.advance(b, far());
  }
  for (int k = 0; k < 200; ++k) eng.advance(c, far());
  CHECK(c.time.cycle == a.time.cycle);
  CHECK(c.time.phase == a.time.phase);
  CHECK(c.body.height == a.body.height);
}

// Design validation guarantees these preconditions (user input never reaches here
// broken); a plant or options that break them are programming errors.
TEST_CASE("the contact system and the engine refuse plants and options that break their preconditions", "[engine]") {
  Plant p = table_plant(2.0);
  CHECK_THROWS_AS(engine_on(p, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(engine_on(p, -0.1), std::invalid_argument);
  Plant none = p;
  none.feet.clear();
  CHECK_THROWS_AS(engine_on(none, 0.5), std::invalid_argument);
  Plant three = p;
  three.feet.resize(3);
  CHECK_THROWS_AS(engine_on(three, 0.5), std::invalid_argument);
  Plant massless = p;
  massless.body.mass_kg = 0;
  CHECK_THROWS_AS(engine_on(massless, 0.5), std::invalid_argument);
  Plant c = crawler_plant();
  c.body.pitch_inertia_kgm2 = 0;
  CHECK_THROWS_AS(engine_on(c, 0.5, true), std::invalid_argument);
  CHECK_NOTHROW(engine_on(c, 0.5, false));
  RigidOptions negative;
  negative.simultaneous_phase = -1e-9;
  CHECK_THROWS_AS(engine_on(p, 0.5, false, negative), std::invalid_argument);
}

TEST_CASE("a micro-bounce just before lift-off is simulated, not summed across it", "[engine][chatter]") {
  // A bounce of 5e-10 m/s (below chatter_velocity) where the gap's acceleration
  // g (Gamma sin(phi) - 1) is nearly zero, just before the lift-off phase: its
  // geometric tail would last several drive periods, across the arc where the floor
  // pulls away, so it must not be summed into a stick; the engine must give the same
  // next event as with summation switched off.
  const double gamma = 1.5, hz = 30000.0;
  const Plant p = table_plant(gamma, hz);
  const double phi_lift = std::asin(1.0 / gamma), e = 0.5, rate = 5e-10;
  // |a| chosen so that the summed tail 2 rate / (|a| (1 - e)) spans 3 rad of phase: it
  // would end at phi0 + 3, past the arc (phi_lift, pi - phi_lift) where the floor pulls
  // away, with the contact force positive again there.
  const double span = 3.0, a = 2 * rate * p.omega_rad_s / ((1 - e) * span);
  const double phi0 = std::asin((1.0 - a / p.gravity) / gamma);
  REQUIRE(phi0 < phi_lift);
  REQUIRE(gamma * std::sin(phi0 + span) < 1.0);
  Event first[2];
  for (int mode = 0; mode < 2; ++mode) {
    RigidOptions o;
    if (mode == 1) o.chatter_tolerance = 0, o.chatter_velocity = 0;
    const RigidEngine eng = engine_on(p, e, false, o);
    State s;
    s.time = SimTime{0, phi0};
    s.body.height -= eng.system().gap(s, 0);                    // on the floor
    s.body.velocity += rate - eng.system().gap_rate(s, 0);      // leaving it at 5e-10 m/s
    REQUIRE(std::fabs(eng.system().gap(s, 0)) < 1e-15);
    first[mode] = eng.advance(s, far());
  }
  CAPTURE(phi_lift, to_string(first[0].kind), to_string(first[1].kind));
  CHECK(first[0].kind == first[1].kind);
  CHECK(first[0].time.cycle == first[1].time.cycle);
  CHECK(first[0].time.phase == Approx(first[1].time.phase).margin(1e-9));
}
