// The stroboscopic section (sections.hpp) against closed forms: in free flight the
// points lie on the parabola Y0 + V0 t - g t^2 / 2; on a periodic orbit spanning K drive
// periods the strobe repeats every K points (and not sooner); through sticking phases
// (a chattering orbit) it still repeats, the stuck points riding the table.
#include "catch_compat.hpp"

#include <cmath>
#include <numbers>

#include "gallop/engine/rigid_engine.hpp"
#include "gallop/analysis/sections.hpp"
#include "gallop/analysis/simulate.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

constexpr double pi = std::numbers::pi;

struct Setup {
  Plant plant;
  RigidEngine engine;  // the production factory's
  explicit Setup(const Design& d) : plant(analyze(d).plant), engine(make_rigid_engine(d, analyze(d))) {}
};

// Run `events` events from s, feeding the section.
void feed(const RigidEngine& eng, State& s, int events, StroboscopicSection<RigidEngine>* section) {
  const SimTime far{s.time.cycle + 1'000'000'000LL, 0};
  for (int i = 0; i < events; ++i) {
    const Event ev = eng.advance(s, far);
    REQUIRE(ev.kind != EventKind::horizon);
    if (section) (*section)(ev);
  }
}

double distance(const BodyState& a, const BodyState& b, double length, double speed) {
  return std::max(std::fabs(a.height - b.height) / length, std::fabs(a.velocity - b.velocity) / speed);
}

}  // namespace

TEST_CASE("stroboscopic section of a free flight lies on the parabola", "[sections]") {
  Setup s(table_design(2.0, 0.5));
  const double omega = s.plant.omega_rad_s, g = s.plant.gravity;
  State start;
  start.time = SimTime{3, 2.0};
  start.body.height = 1e-7;
  start.body.velocity = 2e-3;  // a flight of ~ 2 V0 / g = 0.4 ms = 12 periods at 30 kHz
  const double strobe = 0.7;
  StroboscopicSection<RigidEngine> section(s.engine, start, strobe);
  State st = start;
  const SimTime far{1'000'000, 0};
  const Event ev = s.engine.advance(st, far);
  REQUIRE(ev.kind == EventKind::impact);
  section(ev);
  const auto& pts = section.points();
  // Every strobe time in [start, impact): cycles 4 .. impact cycle (phase 0.7 > 2.0? no: start's cycle is past).
  const std::int64_t first = start.time.phase <= strobe ? start.time.cycle : start.time.cycle + 1;
  const std::int64_t last = ev.time.phase > strobe ? ev.time.cycle : ev.time.cycle - 1;
  REQUIRE(pts.size() == static_cast<std::size_t>(last - first + 1));
  REQUIRE(pts.size() > 5);
  CHECK(section.crossings() == static_cast<std::int64_t>(pts.size()));
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const StrobePoint& p = pts[k];
    CHECK(p.cycle == first + static_cast<std::int64_t>(k));
    const double t = (2 * pi * static_cast<double>(p.cycle - start.time.cycle) + strobe - start.time.phase) / omega;
    CHECK(p.body.height == Approx(start.body.height + start.body.velocity * t - 0.5 * g * t * t).epsilon(1e-12));
    CHECK(p.body.velocity == Approx(start.body.velocity - g * t).margin(1e-12 * start.body.velocity));
    CHECK(p.contact[0] == FootContact::free);
  }
}

TEST_CASE("stroboscopic section of a periodic orbit repeats every K points", "[sections][table]") {
  struct Case {
    double e, gamma;
    int n;   // impact every n periods for period-1; the PD orbit of n = 1
    int K;   // drive periods of the orbit
  };
  const double e = 0.5;
  // Period-1 with n = 1 (K = 1), n = 2 (K = 2), and the period-2 orbit just above Gamma_1,PD (K = 2).
  for (Case c : {Case{e, 0.5 * (gamma_n(1, e) + gamma_pd(1, e)), 1, 1},
                 Case{e, 0.5 * (gamma_n(2, e) + gamma_pd(2, e)), 2, 2}, Case{e, 1.02 * gamma_pd(1, e), 1, 2}}) {
    CAPTURE(c.gamma, c.n, c.K);
    Setup s(table_design(c.gamma, c.e));
    const double omega = s.plant.omega_rad_s, g = s.plant.gravity, A = s.plant.feet[0].amplitude_m;
    State st;
    const double phi = std::acos(gamma_n(c.n, c.e) / c.gamma);
    st.time.phase = phi;
    st.body.height = A * std::sin(phi);
    st.body.velocity = 1.01 * c.n * pi * g / omega;
    feed(s.engine, st, 600, nullptr);  // settle
    StroboscopicSection<RigidEngine> section(s.engine, st, 1.0);
    feed(s.engine, st, 40, &section);
    const auto& pts = section.points();
    REQUIRE(pts.size() > static_cast<std::size_t>(4 * c.K));
    const double length = A, speed = g / omega;
    for (std::size_t k = 0; k + c.K < pts.size(); ++k) {
      CHECK(pts[k + c.K].cycle - pts[k].cycle == c.K);
      CHECK(distance(pts[k].body, pts[k + c.K].body, length, speed) < 1e-8);
    }
    // Not sooner: for K = 2 consecutive points differ.
    if (c.K == 2)
      for (std::size_t k = 0; k + 1 < pts.size(); ++k) CHECK(distance(pts[k].body, pts[k + 1].body, length, speed) > 1e-3);
  }
}

TEST_CASE("stroboscopic section through sticking phases repeats with the orbit", "[sections][table][stick]") {
  // e = 0.5, Gamma = 2 from the default drop: a chattering orbit (complete chatter,
  // sticking, lift-off where Gamma sin(phi) = 1) that simulate() classifies periodic.
  const Design d = table_design(2.0, 0.5);
  SimulateOptions o;
  o.transient = 200;
  o.impacts = 200;
  o.stability = false;
  const SimulationSummary sum = simulate(d, analyze(d), o);
  REQUIRE(sum.classification.motion == MotionClass::periodic);
  REQUIRE(sum.chatter_impacts > 0);
  const std::int64_t K = sum.classification.cycles;
  Setup s(d);
  State st = sum.final_state;
  // Strobe just before the lift-off phase asin(1 / Gamma): inside every sticking phase.
  const double strobe = std::asin(1 / 2.0) - 2e-3;
  StroboscopicSection<RigidEngine> section(s.engine, st, strobe);
  feed(s.engine, st, 300, &section);
  const auto& pts = section.points();
  REQUIRE(pts.size() > static_cast<std::size_t>(3 * K));
  const double A = s.plant.feet[0].amplitude_m, speed = s.plant.gravity / s.plant.omega_rad_s;
  int stuck = 0;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    if (pts[k].contact[0] == FootContact::stuck) {
      ++stuck;
      // Riding the table: Y = s(t) = A sin(phi), Y' = A omega cos(phi).
      CHECK(pts[k].body.height == Approx(A * std::sin(strobe)).epsilon(1e-9));
      CHECK(pts[k].body.velocity == Approx(A * s.plant.omega_rad_s * std::cos(strobe)).epsilon(1e-9));
    }
    if (k + K < pts.size()) CHECK(distance(pts[k].body, pts[k + K].body, A, speed) < 1e-6);
  }
  CHECK(stuck > 0);
}
