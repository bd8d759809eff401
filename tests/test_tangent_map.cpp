// The tangent model (saltation matrices at impacts, flights, sticking projections)
// against central finite differences of the engine itself: perturb the initial state,
// rerun the engine to the same fixed time through the same events, compare with the
// product of flights and jumps (monodromy()). Table limit through several impacts;
// the crawler with heave + pitch, two feet; a chatter-to-stick run.
#include "catch_compat.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "gallop/engine/tangent_map.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

struct Setup {
  Plant plant;
  RigidEngine engine;  // the production factory's
  TangentModel model;
  explicit Setup(const Design& d)
      : plant(analyze(d).plant), engine(make_rigid_engine(d, analyze(d))), model(engine.linearisation()) {}
};

// Every event from `start` until (and including) the horizon event at `end`.
std::vector<Event> run_to(const RigidEngine& eng, State s, const SimTime& end, int max_events = 10000) {
  std::vector<Event> out;
  for (int i = 0; i < max_events; ++i) {
    out.push_back(eng.advance(s, end));
    if (out.back().kind == EventKind::horizon) break;
  }
  return out;
}

// A fixed end time halfway between event k-1 and event k of the run from `start`
// (no event near it, so small perturbations see the same event sequence).
SimTime midway_after(const RigidEngine& eng, const State& start, int k) {
  State s = start;
  const SimTime far{start.time.cycle + 1'000'000'000LL, start.time.phase};
  SimTime before = s.time;
  for (int i = 0; i < k; ++i) {
    before = s.time;
    const Event ev = eng.advance(s, far);
    REQUIRE(ev.kind != EventKind::horizon);
  }
  const double dt = s.time.seconds_since(before, eng.system().omega);
  return before.advanced(0.5 * dt, eng.system().omega);
}

void set_component(const TangentModel& m, BodyState& b, int i, double v) {
  if (i == 0) b.height = v;
  if (i == 1) b.velocity = v;
  if (i == 2) b.pitch = v;
  if (i == 3) b.pitch_rate = v;
  (void)m;
}
double component(const BodyState& b, int i) {
  return i == 0 ? b.height : i == 1 ? b.velocity : i == 2 ? b.pitch : b.pitch_rate;
}

struct Comparison {
  TangentMatrix analytic, numeric;
  double error = 0;  // largest entry difference, in the model's speed-weighted norm, over the largest entry
  std::vector<Event> events;
};

// Central differences of the engine's state at `end` with respect to the state at
// `start`, step h_i = rel * scale_i (scale in the model's weights: every component a speed).
Comparison compare(const Setup& s, const State& start, const SimTime& end, double rel, double speed) {
  Comparison c;
  const int d = s.model.dim();
  c.events = run_to(s.engine, start, end);
  REQUIRE(c.events.back().kind == EventKind::horizon);
  c.analytic = monodromy(s.model, start, c.events);
  c.numeric = TangentMatrix::Zero(d, d);
  const TangentVector& w = s.model.weights();
  for (int j = 0; j < d; ++j) {
    const double h = rel * speed / w(j);
    State sp = start, sm = start;
    set_component(s.model, sp.body, j, component(start.body, j) + h);
    set_component(s.model, sm.body, j, component(start.body, j) - h);
    const std::vector<Event> ep = run_to(s.engine, sp, end), em = run_to(s.engine, sm, end);
    // The same events in the same order, else the map is not smooth here.
    REQUIRE(ep.size() == c.events.size());
    REQUIRE(em.size() == c.events.size());
    for (std::size_t k = 0; k < ep.size(); ++k) {
      REQUIRE(ep[k].kind == c.events[k].kind);
      REQUIRE(em[k].kind == c.events[k].kind);
      REQUIRE(ep[k].foot == c.events[k].foot);
      REQUIRE(em[k].foot == c.events[k].foot);
    }
    for (int i = 0; i < d; ++i)
      c.numeric(i, j) = (component(ep.back().state.body, i) - component(em.back().state.body, i)) / (2 * h);
  }
  // Compare in the weighted coordinates (dimensionless entries).
  const TangentMatrix A = w.asDiagonal() * c.analytic * w.cwiseInverse().asDiagonal();
  const TangentMatrix N = w.asDiagonal() * c.numeric * w.cwiseInverse().asDiagonal();
  c.error = (A - N).cwiseAbs().maxCoeff() / std::max(1.0, A.cwiseAbs().maxCoeff());
  return c;
}

int count(const std::vector<Event>& evs, EventKind k) {
  int n = 0;
  for (const Event& e : evs) n += e.kind == k;
  return n;
}

}  // namespace

TEST_CASE("tangent map of a free flight is the closed-form flow", "[tangent_map]") {
  Setup s(table_design(2.5, 0.7));
  const double omega = s.plant.omega_rad_s, g = s.plant.gravity;
  State start;
  start.time.phase = 0.3;
  start.body.height = 1e-6;  // far above the table's reach (A = 7e-10 m)
  start.body.velocity = 1e-4;
  const SimTime end{3, 1.0};  // a flight of about 3 periods, no contact
  const Comparison c = compare(s, start, end, 1e-6, g / omega);
  REQUIRE(c.events.size() == 1);
  const double dt = end.seconds_since(start.time, omega);
  CHECK(c.analytic(0, 0) == 1);
  CHECK(c.analytic(0, 1) == Approx(dt).epsilon(1e-14));
  CHECK(c.analytic(1, 0) == 0);
  CHECK(c.analytic(1, 1) == 1);
  CHECK(c.error < 1e-7);
}

TEST_CASE("tangent map through table impacts matches finite differences of the engine", "[tangent_map][table]") {
  // Chaotic bouncing (e = 0.7, Gamma = 2.5, no sticking): perturbations grow, the
  // saltation terms (moving table, event-time shift) dominate the result.
  for (int impacts : {1, 2, 5}) {
    CAPTURE(impacts);
    Setup s(table_design(2.5, 0.7));
    const double omega = s.plant.omega_rad_s, g = s.plant.gravity;
    State start;
    start.time.phase = 0.4;
    start.body.height = 3 * s.plant.feet[0].amplitude_m;
    start.body.velocity = 1.3 * std::numbers::pi * g / omega;
    const SimTime end = midway_after(s.engine, start, impacts + 1);
    const Comparison c = compare(s, start, end, 1e-6, g / omega);
    CHECK(count(c.events, EventKind::impact) == impacts);
    CHECK(count(c.events, EventKind::stick) == 0);
    CAPTURE(c.analytic, c.numeric);
    CHECK(c.error < 1e-5);
    // Each one-foot Newton impact has det = e^2, each flight det 1.
    CHECK(c.analytic.determinant() == Approx(std::pow(0.7 * 0.7, impacts)).epsilon(1e-9));
  }
}

TEST_CASE("tangent map of the crawler with pitch matches finite differences through two-foot impacts", "[tangent_map][pitch]") {
  // Nominal crawler geometry with heave + pitch, the drive scaled to Gamma ~ 10 so a few
  // impacts of both feet happen in a short, mildly expanding stretch.
  Design d;
  set_key(d, "model.pitch", "true");
  set_key(d, "drive.amplitude_scale", "1e-3");
  set_key(d, "init.height", "2e-8");
  set_key(d, "init.pitch", "1e-7");
  set_key(d, "init.pitch_rate", "0.5");
  set_key(d, "init.velocity", "-1e-4");
  validate(d);
  Setup s(d);
  REQUIRE(s.model.dim() == 4);
  const double omega = s.plant.omega_rad_s, g = s.plant.gravity;
  State start;
  start.body.height = d.init.height;
  start.body.velocity = d.init.velocity;
  start.body.pitch = d.init.pitch;
  start.body.pitch_rate = d.init.pitch_rate;
  for (int impacts : {1, 3, 6}) {
    CAPTURE(impacts);
    const SimTime end = midway_after(s.engine, start, impacts + 1);
    const Comparison c = compare(s, start, end, 1e-7, g / omega);
    CHECK(count(c.events, EventKind::impact) == impacts);
    CHECK(count(c.events, EventKind::stick) == 0);
    int feet_hit[2] = {0, 0};
    for (const Event& ev : c.events)
      if (ev.kind == EventKind::impact) ++feet_hit[ev.foot];
    if (impacts == 6) CHECK((feet_hit[0] > 0 && feet_hit[1] > 0));
    CAPTURE(feet_hit[0], feet_hit[1], c.analytic, c.numeric);
    CHECK(c.error < 1e-5);
    // With pitch a one-foot impact is a reflection scaled by -e along M^-1 J^T: det e^2
    // (checked per jump: the product is too ill-conditioned for a determinant).
    State prev = start;
    for (const Event& ev : c.events) {
      if (ev.kind == EventKind::impact) CHECK(s.model.jump(prev, ev).determinant() == Approx(0.36).epsilon(1e-10));
      prev = ev.state;
    }
  }
}

TEST_CASE("tangent map of the jump at a single impact has determinant e^2", "[tangent_map]") {
  for (double e : {0.0, 0.3, 0.9}) {
    CAPTURE(e);
    Setup s(table_design(2.5, std::max(e, 0.0)));
    State st;
    st.time.phase = 0.4;
    st.body.height = 3 * s.plant.feet[0].amplitude_m;
    st.body.velocity = 2e-4;
    const SimTime far{1'000'000, 0};
    const State before = st;
    const Event ev = s.engine.advance(st, far);
    REQUIRE(ev.kind == EventKind::impact);
    if (e == 0.0) {
      // e = 0: the foot is left at zero rate and sticks (or the map is singular).
      CHECK(std::fabs(s.model.jump(before, ev).determinant()) < 1e-12);
    } else {
      CHECK(s.model.jump(before, ev).determinant() == Approx(e * e).epsilon(1e-12));
    }
  }
}

TEST_CASE("tangent map after a chatter tail summed to stick is zero like the engine state", "[tangent_map][stick]") {
  // Heave-only: a stuck foot fixes (Y, Y') by the table; every nearby start ends in the
  // same state while it stays stuck (a superstable step).
  Setup s(table_design(0.5, 0.5));  // Gamma < 1: the ball never leaves once stuck
  State start;
  start.time.phase = 1.0;
  start.body.height = 2 * s.plant.feet[0].amplitude_m;
  start.body.velocity = 0;
  const SimTime end{2000, 0.5};
  const Comparison c = compare(s, start, end, 1e-6, s.plant.gravity / s.plant.omega_rad_s);
  CHECK(count(c.events, EventKind::stick) == 1);
  CHECK(c.analytic.cwiseAbs().maxCoeff() == 0);
  CHECK(c.numeric.cwiseAbs().maxCoeff() * s.model.weights()(0) < 1e-6);
}
