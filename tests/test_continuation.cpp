// Pseudo-arclength continuation of periodic orbits (continuation.hpp) against the closed
// forms of the bouncing ball (model.md s.4, s.9): the period-1 orbit of one impact every
// n periods is born in a fold at Gamma_n = n pi (1 - e) / (1 + e), where a saddle
// (a real multiplier above +1) and a node emerge; the node flips at Gamma_n,PD; the
// product of the multipliers is e^2 all along.
#include "catch_compat.hpp"

#include <cmath>
#include <numbers>

#include "gallop/analysis/continuation.hpp"
#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

constexpr double pi = std::numbers::pi;

// The table limit's engine at Gamma = lambda, restitution e: the production factory's.
EngineFamily<RigidEngine> table_family(double e) {
  return [e](double gamma) {
    const Design d = table_design(gamma, e);
    return make_rigid_engine(d, analyze(d));
  };
}

// The stable period-1 orbit of one impact every n periods at gamma, by Newton from the
// closed form perturbed (phase +0.01 rad, velocity +1 %).
PeriodicOrbit period1(double gamma, double e, int n) {
  const RigidEngine engine = table_family(e)(gamma);
  const TangentModel model = engine.linearisation();
  SectionState guess;
  guess.phase = std::acos(gamma_n(n, e) / gamma) + 0.01;
  guess.velocity = n * pi * model.gravity() / model.omega() * 1.01;
  return solve_periodic_orbit(engine, model, 0, guess, 1, n);
}

const Bifurcation* first_of(const ContinuationResult& r, SpecialPoint type, int branch = 0) {
  for (const Bifurcation& b : r.bifurcations)
    if (b.type == type && b.branch == branch) return &b;
  return nullptr;
}

}  // namespace

TEST_CASE("continuation finds the fold of the period-1 orbit at Gamma_n and the saddle beyond it",
          "[continuation][table]") {
  for (double e : {0.3, 0.5, 0.8}) {
    for (int n = 1; n <= 4; ++n) {
      const double gn = gamma_n(n, e), pd = gamma_pd(n, e);
      const double start = gn + 0.3 * (pd - gn);
      CAPTURE(e, n, gn, start);
      const PeriodicOrbit orbit = period1(start, e, n);
      INFO(orbit.failure);
      REQUIRE(orbit.converged);
      REQUIRE(orbit.max_modulus < 1);
      ContinuationOptions o;
      o.from = start;
      o.to = 0.5 * gn;
      o.max_step = 0.01;  // a dozen points or more on the saddle's short arc
      const ContinuationResult r = continue_orbit(table_family(e), orbit, start, o);
      REQUIRE(r.branches.size() == 1);
      INFO(r.branches[0].end);
      const Bifurcation* fold = first_of(r, SpecialPoint::fold);
      REQUIRE(fold != nullptr);
      CHECK(std::fabs(fold->value - gn) / gn < 1e-8);
      // The branch turns there and comes back up to `start` as the saddle.
      CHECK(r.branches[0].end == "interval");
      CHECK(r.points.back().value == Approx(start).epsilon(1e-12));
      bool past = false;
      int saddles = 0;
      for (const BranchPoint& p : r.points) {
        CAPTURE(p.value, p.z.phase);
        REQUIRE(p.multipliers.size() == 2);
        // det DF = e^2 at every point of the branch.
        CHECK(std::abs(p.multipliers[0] * p.multipliers[1] - e * e) < 1e-10);
        // The orbit on both parts: cos(phi) = Gamma_n / Gamma, V = n pi g / omega.
        CHECK(std::cos(p.z.phase) == Approx(gn / p.value).epsilon(1e-9));
        if (p.special == SpecialPoint::fold) {
          past = true;
          continue;
        }
        if (!past) {
          CHECK(std::sin(p.z.phase) > 0);
          CHECK(p.stable);
        } else {
          // The saddle: sin(phi) < 0 and a real multiplier above +1.
          CHECK(std::sin(p.z.phase) < 0);
          CHECK(p.multipliers[0].imag() == 0);
          CHECK(p.multipliers[0].real() > 1);
          CHECK_FALSE(p.stable);
          ++saddles;
        }
      }
      CHECK(saddles >= 5);
    }
  }
}

TEST_CASE("continuation finds the flip of the period-1 orbit at Gamma_n_PD", "[continuation][table]") {
  for (double e : {0.3, 0.5, 0.8}) {
    for (int n = 1; n <= 4; ++n) {
      const double gn = gamma_n(n, e), pd = gamma_pd(n, e);
      const double start = gn + 0.3 * (pd - gn);
      CAPTURE(e, n, pd);
      const PeriodicOrbit orbit = period1(start, e, n);
      REQUIRE(orbit.converged);
      ContinuationOptions o;
      o.from = start;
      o.to = pd + 0.5 * (pd - gn);
      const ContinuationResult r = continue_orbit(table_family(e), orbit, start, o);
      INFO(r.branches[0].end);
      const Bifurcation* flip = first_of(r, SpecialPoint::flip);
      REQUIRE(flip != nullptr);
      CHECK(std::fabs(flip->value - pd) / pd < 1e-8);
      CHECK(first_of(r, SpecialPoint::fold) == nullptr);
      const BranchPoint& at = r.points[flip->point];
      // There the multipliers are -1 and det / (-1) = -e^2.
      CHECK(std::abs(at.multipliers[0] + 1.0) < 1e-7);
      CHECK(std::abs(at.multipliers[1] + e * e) < 1e-7);
      for (const BranchPoint& p : r.points) {
        CHECK(std::abs(p.multipliers[0] * p.multipliers[1] - e * e) < 1e-10);
        // Stable before the flip, unstable (a multiplier below -1) after it.
        if (p.value < pd * (1 - 1e-6)) CHECK(p.stable);
        if (p.value > pd * (1 + 1e-6)) CHECK(p.multipliers[0].real() < -1);
      }
    }
  }
}

TEST_CASE("branch switching at the flips follows the period-doubling cascade to Feigenbaum's ratio",
          "[continuation][table][cascade]") {
  // n = 1, e = 0.5: the period-1 orbit flips at Gamma_1,PD; there the 2/2 orbit is born,
  // which flips in turn, and so on; the distances between successive flips shrink by
  // Feigenbaum's delta = 4.669... (universal for a one-hump dissipative map).
  const double e = 0.5, start = 1.3;
  const PeriodicOrbit orbit = period1(start, e, 1);
  REQUIRE(orbit.converged);
  ContinuationOptions o;
  o.from = start;
  o.to = 2.0;
  o.switch_depth = 3;
  const ContinuationResult r = continue_orbit(table_family(e), orbit, start, o);
  REQUIRE(r.branches.size() == 4);
  for (std::size_t b = 0; b < 4; ++b) {
    CAPTURE(b, r.branches[b].end);
    CHECK(r.branches[b].impacts == (1 << b));
    CHECK(r.branches[b].cycles == (1 << b));
    CHECK(r.branches[b].parent == static_cast<int>(b) - 1);
  }
  REQUIRE(r.cascade.size() == 4);
  CHECK(std::fabs(r.cascade[0] - gamma_pd(1, e)) / gamma_pd(1, e) < 1e-8);
  for (std::size_t k = 1; k < 4; ++k) CHECK(r.cascade[k] > r.cascade[k - 1]);
  const double delta = (r.cascade[2] - r.cascade[1]) / (r.cascade[3] - r.cascade[2]);
  CHECK(r.feigenbaum_ratio == delta);
  CHECK(std::fabs(delta - 4.6692016) / 4.6692016 < 0.05);
  for (const BranchPoint& p : r.points) {
    CAPTURE(p.branch, p.value);
    // The orbit's P impacts, the first its section point; a doubled orbit's impacts apart
    // (it is not the P/2 orbit twice) once past its birth.
    REQUIRE(p.orbit.size() == static_cast<std::size_t>(p.impacts));
    CHECK(p.orbit[0].z.phase == Approx(p.z.phase).margin(1e-12));
    if (p.branch > 0 && p.value > r.cascade[p.branch - 1] * (1 + 1e-3))
      CHECK(std::fabs(p.orbit[0].z.velocity - p.orbit[p.impacts / 2].z.velocity) > 1e-9 * std::fabs(p.z.velocity));
    // det DF^P = e^(2P) on every branch (the product of the eigenvalues rounds like the
    // largest one squared: far up the unstable 8/8 branch it is 1e2).
    std::complex<double> prod = 1;
    for (const auto& m : p.multipliers) prod *= m;
    CHECK(std::abs(prod - std::pow(e, 2 * p.impacts)) < 1e-10 * std::max(1.0, std::norm(p.multipliers[0])));
    // Supercritical: each doubled orbit is stable from its birth to its own flip.
    if (p.branch > 0 && p.value > r.cascade[p.branch - 1] * (1 + 1e-6) && p.value < r.cascade[p.branch] * (1 - 1e-6))
      CHECK(p.stable);
  }
}

namespace {

// The saddle of n = 1 (phi0 = -acos(Gamma_1 / Gamma)) grazes the table mid-flight where
// the relative flight gap(tau) = Gamma sin phi0 + pi tau - tau^2/2 - Gamma sin(phi0 + tau)
// (dimensionless: tau = omega t, heights over g / omega^2) first touches zero at an
// interior minimum: gap = gap' = 0. Solved here by bisection in Gamma on the value at the
// interior minimum (Newton on gap' = 0 from a scan).
double saddle_grazing_gamma(double e) {
  const double g1 = gamma_n(1, e);
  auto interior_min = [&](double gamma) {
    const double p0 = -std::acos(g1 / gamma);
    auto gap = [&](double t) { return gamma * std::sin(p0) + pi * t - t * t / 2 - gamma * std::sin(p0 + t); };
    auto d1 = [&](double t) { return pi - t - gamma * std::cos(p0 + t); };
    auto d2 = [&](double t) { return -1 + gamma * std::sin(p0 + t); };
    double best = 0.5, v = gap(0.5);
    for (int i = 1; i < 4000; ++i) {
      const double t = 2 * pi * i / 4000;
      if (t > 0.2 && t < 2 * pi - 0.2 && gap(t) < v) v = gap(t), best = t;
    }
    for (int it = 0; it < 50; ++it) best -= d1(best) / d2(best);
    return gap(best);
  };
  double lo = 2.0, hi = 3.0;  // the interior minimum is positive at 2 and negative at 3 for e = 0.5
  REQUIRE(interior_min(lo) > 0);
  REQUIRE(interior_min(hi) < 0);
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (interior_min(mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TEST_CASE("continuation ends the saddle branch where it grazes the table", "[continuation][table][grazing]") {
  const double e = 0.5, start = 1.3;
  const double graze = saddle_grazing_gamma(e);
  CAPTURE(graze);
  // The saddle at `start`, by Newton from its closed form (sin(phi) < 0).
  const RigidEngine engine = table_family(e)(start);
  const TangentModel model = engine.linearisation();
  SectionState guess;
  guess.phase = 2 * pi - std::acos(gamma_n(1, e) / start) + 0.01;
  guess.velocity = pi * model.gravity() / model.omega();
  const PeriodicOrbit orbit = solve_periodic_orbit(engine, model, 0, guess, 1, 1);
  REQUIRE(orbit.converged);
  REQUIRE(std::sin(orbit.z.phase) < 0);
  ContinuationOptions o;
  o.from = start;
  o.to = 4.0;
  const ContinuationResult r = continue_orbit(table_family(e), orbit, start, o);
  REQUIRE(r.branches.size() == 1);
  CHECK(r.branches[0].end == "grazing");
  REQUIRE(r.bifurcations.size() == 1);
  CHECK(r.bifurcations[0].type == SpecialPoint::grazing);
  CHECK(r.points.back().special == SpecialPoint::grazing);
  CHECK(std::fabs(r.bifurcations[0].value - graze) / graze < 1e-8);
  for (const BranchPoint& p : r.points) CHECK_FALSE(p.stable);
}

TEST_CASE("continuation resolves the period-1 window of a flight of 12940 periods (the crawler's Gamma ~ 1e4)",
          "[continuation][table][operating_drive]") {
  // At the crawler's drive (30.507 kHz, e = 0.6, Gamma ~ 1e4) the window of the orbit of
  // one impact every n periods is Gamma_n,PD - Gamma_n = 5.6e-5 wide at n = 12940: both
  // edges are found to 1e-3 of that width (1e-13 of Gamma).
  const double e = 0.6;
  for (int n : {1000, 12940}) {
    const double gn = gamma_n(n, e), pd = gamma_pd(n, e), width = pd - gn, mid = 0.5 * (gn + pd);
    CAPTURE(n, width);
    const EngineFamily<RigidEngine> family = [e](double gamma) {
      const Design d = table_design(gamma, e, 30507);
      return make_rigid_engine(d, analyze(d));
    };
    const RigidEngine engine = family(mid);
    const TangentModel model = engine.linearisation();
    SectionState guess;
    guess.phase = std::acos(gn / mid);
    guess.velocity = n * pi * model.gravity() / model.omega();
    const PeriodicOrbit orbit = solve_periodic_orbit(engine, model, 0, guess, 1, n);
    REQUIRE(orbit.converged);
    for (bool down : {true, false}) {
      ContinuationOptions o;
      o.from = mid;
      o.to = down ? gn - 2 * width : pd + 2 * width;
      const ContinuationResult r = continue_orbit(family, orbit, mid, o);
      INFO(r.branches[0].end);
      const Bifurcation* b = first_of(r, down ? SpecialPoint::fold : SpecialPoint::flip);
      REQUIRE(b != nullptr);
      CHECK(std::fabs(b->value - (down ? gn : pd)) < 1e-3 * width);
    }
  }
}

TEST_CASE("a stable single-foot window of the nominal crawler near 30 V is the table limit's and simulate confirms it",
          "[continuation][crawler]") {
  // Heave-only, foot 0 alone striking: the bouncing ball on foot 0's motion, so the 1/K
  // gait is stable for Gamma_K <= Gamma_0 <= Gamma_K,PD, Gamma_0 proportional to the
  // drive voltage. K = 12940 at e = 0.6 puts that window 0.73 mV below 30 V, 1.6e-7 V wide.
  const Design nominal;
  const double e = nominal.contact.restitution;
  const Plant plant = analyze(nominal).plant;
  const double gamma_per_volt =
      plant.feet[0].amplitude_m * plant.omega_rad_s * plant.omega_rad_s / plant.gravity / nominal.drive.voltage;
  const int k = 12940;
  const double v_fold = gamma_n(k, e) / gamma_per_volt, v_flip = gamma_pd(k, e) / gamma_per_volt;
  const double width = v_flip - v_fold, mid = 0.5 * (v_fold + v_flip);
  CAPTURE(v_fold, v_flip, width);
  REQUIRE(std::fabs(mid - 30) < 0.01);
  const EngineFamily<RigidEngine> family = [&nominal](double volts) {
    Design d = nominal;
    d.drive.voltage = volts;
    return make_rigid_engine(d, analyze(d));
  };
  const RigidEngine engine = family(mid);
  const TangentModel model = engine.linearisation();
  const PeriodicOrbit orbit = scan_periodic_orbit(engine, model, 1, k);
  REQUIRE(orbit.converged);
  CHECK(orbit.foot == 0);
  CHECK(orbit.max_modulus < 1);
  double lower = 0, upper = 0;
  for (bool down : {true, false}) {
    ContinuationOptions o;
    o.from = mid;
    o.to = down ? v_fold - 2 * width : v_flip + 2 * width;
    const ContinuationResult r = continue_orbit(family, orbit, mid, o);
    REQUIRE_FALSE(r.bifurcations.empty());
    const Bifurcation& b = r.bifurcations.front();
    INFO(to_string(b.type));
    (down ? lower : upper) = b.value;
    if (down) CHECK((b.type == SpecialPoint::fold || b.type == SpecialPoint::grazing));
    else CHECK(b.type == SpecialPoint::flip);
    for (std::size_t i = 0; i < b.point; ++i) CHECK(r.points[i].stable);  // the stretch up to the edge
  }
  CHECK(std::fabs(lower - v_fold) < 2e-3 * width);
  CHECK(std::fabs(upper - v_flip) < 1e-4 * width);
  // simulate released on the orbit just after its impact: the 1/K gait inside the
  // window, something else three widths past the flip.
  auto simulated = [&](double volts) {
    Design d = nominal;
    d.drive.voltage = volts;
    const BeamResponse beam = analyze(d);
    const TangentModel m = make_rigid_engine(d, beam).linearisation();
    State s = section_to_state(m, 0, orbit.z);
    const double dt = 1e-3 / m.omega();
    s.body.height += s.body.velocity * dt - 0.5 * m.gravity() * dt * dt;
    s.body.velocity -= m.gravity() * dt;
    s.time = s.time.advanced(dt, m.omega());
    SimulateOptions opt;
    opt.initial = s;
    return simulate(d, beam, opt).classification;
  };
  const Classification inside = simulated(mid), outside = simulated(v_flip + 3 * width);
  CHECK(inside.motion == MotionClass::periodic);
  CHECK(inside.period == 1);
  CHECK(inside.cycles == k);
  CHECK_FALSE((outside.motion == MotionClass::periodic && outside.period == 1 && outside.cycles == k));
}

TEST_CASE("with pitch the crawler's 2/1 gait is continued in the 4-D section with det DF = e^4 all along",
          "[continuation][crawler][pitch]") {
  // Heave + pitch at a few millivolts: the alternating gait of one impact of each foot per
  // drive period. Each Newton impact's saltation has det e^2 with pitch too
  // (tangent_map.hpp), so the product of the four multipliers is e^(2P) = e^4.
  Design d;
  d.model.pitch = true;
  d.drive.voltage = 0.0035;
  const double e = d.contact.restitution;
  const EngineFamily<RigidEngine> family = [d](double volts) {
    Design at = d;
    at.drive.voltage = volts;
    return make_rigid_engine(at, analyze(at));
  };
  const RigidEngine engine = family(d.drive.voltage);
  const TangentModel model = engine.linearisation();
  const PeriodicOrbit orbit = scan_periodic_orbit(engine, model, 2, 1);
  REQUIRE(orbit.converged);
  ContinuationOptions o;
  o.from = 0.0035;
  o.to = 0.006;
  const ContinuationResult r = continue_orbit(family, orbit, o.from, o);
  REQUIRE(r.points.size() >= 10);
  int flips = 0;
  for (const BranchPoint& p : r.points) {
    CAPTURE(p.value);
    REQUIRE(p.multipliers.size() == 4);
    std::complex<double> prod = 1;
    for (const auto& m : p.multipliers) prod *= m;
    CHECK(std::abs(prod - std::pow(e, 4)) < 1e-10);
    if (p.special == SpecialPoint::flip) {
      ++flips;
      double nearest = 1e9;
      for (const auto& m : p.multipliers) nearest = std::min(nearest, std::abs(m + 1.0));
      CHECK(nearest < 1e-7);
    }
  }
  CHECK(flips >= 1);
}
