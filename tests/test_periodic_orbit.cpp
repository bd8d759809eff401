// Newton shooting on the impact map and its Floquet multipliers against the closed
// forms of the bouncing ball (model.md s.4): the period-1 orbit's post-impact velocity
// and phase, det DF = e^2, the whole DF and its eigenvalues, and the flip crossing -1
// at Gamma_n,PD located by a root solve on Gamma.
#include "catch_compat.hpp"

#include <cmath>
#include <numbers>

#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/engine/tangent_map.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

constexpr double pi = std::numbers::pi;

struct TableSetup {
  Design design;
  Plant plant;
  RigidEngine engine;  // the production factory's
  TangentModel model;
  explicit TableSetup(const Design& d)
      : design(d), plant(analyze(d).plant), engine(make_rigid_engine(d, analyze(d))), model(engine.linearisation()) {}
  double omega() const { return plant.omega_rad_s; }
  double g() const { return plant.gravity; }
};

// Newton from the closed form, deliberately perturbed (phase +0.01 rad, velocity +1 %).
PeriodicOrbit solve_period1(const TableSetup& t, int n, double gamma, double e, bool stable_branch = true) {
  const double phi = (stable_branch ? 1 : -1) * std::acos(gamma_n(n, e) / gamma);
  SectionState guess;
  guess.phase = phi + 0.01 + (phi < 0 ? 2 * pi : 0);
  guess.velocity = n * pi * t.g() / t.omega() * 1.01;
  return solve_periodic_orbit(t.engine, t.model, 0, guess, 1, n);
}

}  // namespace

TEST_CASE("Newton period-1 orbit of the table limit matches the closed form", "[periodic_orbit][table]") {
  for (double e : {0.3, 0.5, 0.8}) {
    for (int n : {1, 2}) {
      const double lo = gamma_n(n, e), pd = gamma_pd(n, e);
      for (double gamma : {lo + 0.25 * (pd - lo), lo + 0.75 * (pd - lo), 1.1 * pd}) {
        CAPTURE(e, n, gamma);
        TableSetup t(table_design(gamma, e));
        const PeriodicOrbit orbit = solve_period1(t, n, gamma, e);
        INFO(orbit.failure);
        REQUIRE(orbit.converged);
        CHECK(orbit.cycles == n);
        CHECK_FALSE(orbit.sticks);
        // Lab frame: the ball leaves at n pi g / omega and returns n periods later.
        CHECK(orbit.z.velocity == Approx(n * pi * t.g() / t.omega()).epsilon(1e-10));
        CHECK(std::cos(orbit.z.phase) == Approx(lo / gamma).epsilon(1e-10));
        CHECK(std::sin(orbit.z.phase) > 0);
        // det DF = e^2, the product of the multipliers.
        REQUIRE(orbit.multipliers.size() == 2);
        const std::complex<double> prod = orbit.multipliers[0] * orbit.multipliers[1];
        CHECK(std::abs(prod - e * e) < 1e-10);
        CHECK(std::fabs(orbit.jacobian.determinant() - e * e) < 1e-10);
        // The whole DF against the closed-form Jacobian (entries relative to their scale).
        const Map2 J = period1_jacobian(n, e, gamma, t.omega(), t.g());
        CHECK(orbit.jacobian(0, 0) == Approx(J.a).epsilon(1e-8));
        CHECK(orbit.jacobian(0, 1) == Approx(J.b).epsilon(1e-8));
        CHECK(orbit.jacobian(1, 0) == Approx(J.c).epsilon(1e-8));
        CHECK(orbit.jacobian(1, 1) == Approx(J.d).margin(1e-8 * (1 + std::fabs(J.d))));
        // The multipliers are its eigenvalues; stable inside the window, a flip beyond Gamma_PD.
        CHECK(pair_distance(orbit.multipliers[0], orbit.multipliers[1], J.eig_large(), J.eig_small()) < 1e-8);
        if (gamma < pd) CHECK(orbit.max_modulus < 1);
        else CHECK(orbit.multipliers[0].real() < -1);
      }
    }
  }
}

TEST_CASE("Newton finds the unstable branch of the period-1 orbit with a multiplier above +1", "[periodic_orbit][table]") {
  // The second solution of cos(phi) = Gamma_n / Gamma, sin(phi) < 0 (the table
  // accelerating upward at the impact): a saddle, tr J > 1 + e^2.
  for (double e : {0.5, 0.8}) {
    const int n = 1;
    const double gamma = 1.2 * gamma_n(n, e);
    CAPTURE(e, gamma);
    TableSetup t(table_design(gamma, e));
    const PeriodicOrbit orbit = solve_period1(t, n, gamma, e, false);
    INFO(orbit.failure);
    REQUIRE(orbit.converged);
    CHECK(std::sin(orbit.z.phase) < 0);
    CHECK(std::cos(orbit.z.phase) == Approx(gamma_n(n, e) / gamma).epsilon(1e-10));
    CHECK(orbit.z.velocity == Approx(pi * t.g() / t.omega()).epsilon(1e-10));
    const Map2 J = period1_jacobian(n, e, gamma, t.omega(), t.g(), false);
    CHECK(orbit.multipliers[0].real() > 1);
    CHECK(std::abs(orbit.multipliers[0] - J.eig_large()) < 1e-8);
    CHECK(std::abs(orbit.multipliers[1] - J.eig_small()) < 1e-8);
    CHECK(std::abs(orbit.multipliers[0] * orbit.multipliers[1] - e * e) < 1e-10);
  }
}

TEST_CASE("the flip multiplier of the period-1 orbit crosses -1 at the closed-form Gamma_n_PD", "[periodic_orbit][table]") {
  struct Case {
    int n;
    double e;
  };
  for (Case c : {Case{1, 0.3}, Case{1, 0.5}, Case{1, 0.8}, Case{2, 0.5}}) {
    const double pd = gamma_pd(c.n, c.e);
    CAPTURE(c.n, c.e, pd);
    // f(Gamma) = min Re(multiplier) + 1 from the Newton orbit of the engine at Gamma.
    auto f = [&](double gamma) {
      TableSetup t(table_design(gamma, c.e));
      const PeriodicOrbit orbit = solve_period1(t, c.n, gamma, c.e);
      REQUIRE(orbit.converged);
      double m = orbit.multipliers[0].real();
      for (const auto& z : orbit.multipliers) m = std::min(m, z.real());
      return m + 1;
    };
    // Bracket well away from the closed form (multipliers real there for these e), then
    // bisect the sign change of f.
    double lo = pd * 0.995, hi = pd * 1.005;
    double flo = f(lo), fhi = f(hi);
    REQUIRE(flo > 0);
    REQUIRE(fhi < 0);
    for (int it = 0; it < 60 && hi - lo > 1e-13 * pd; ++it) {
      const double mid = 0.5 * (lo + hi), fm = f(mid);
      (fm > 0 ? lo : hi) = mid;
    }
    const double crossing = 0.5 * (lo + hi);
    CHECK(std::fabs(crossing - pd) / pd < 1e-6);
    // There the other multiplier is det / (-1) = -e^2.
    TableSetup t(table_design(crossing, c.e));
    const PeriodicOrbit orbit = solve_period1(t, c.n, crossing, c.e);
    REQUIRE(orbit.converged);
    CHECK(std::abs(orbit.multipliers[0] + 1.0) < 1e-6);
    CHECK(std::abs(orbit.multipliers[1] + c.e * c.e) < 1e-6);
  }
}

TEST_CASE("simulate reports the Newton Floquet multipliers of a settled period-1 orbit", "[periodic_orbit][table]") {
  const double e = 0.5, gamma = 1.3;  // inside (Gamma_1, Gamma_1,PD) = (1.047, 1.527)
  const Design d = table_design(gamma, e);
  const Plant p = analyze(d).plant;
  SimulateOptions o;
  o.transient = 200;
  o.impacts = 50;
  State s;  // near the orbit: just after an impact at the closed-form phase, 5 % too fast
  const double phi = std::acos(gamma_n(1, e) / gamma);
  s.time.phase = phi;
  s.body.height = p.feet[0].amplitude_m * std::sin(phi);
  s.body.velocity = 1.05 * pi * p.gravity / p.omega_rad_s;
  o.initial = s;
  const SimulationSummary sum = simulate(d, analyze(d), o);
  REQUIRE(sum.classification.motion == MotionClass::periodic);
  CHECK(sum.classification.period == 1);
  CHECK(sum.classification.cycles == 1);
  REQUIRE(sum.floquet.computed);
  CHECK(sum.floquet.method == "newton");
  const Map2 J = period1_jacobian(1, e, gamma, p.omega_rad_s, p.gravity);
  REQUIRE(sum.floquet.multipliers.size() == 2);
  // Complex pair of modulus e here: tr^2 < 4 det.
  CHECK(std::abs(J.eig_large().imag()) > 0.1);
  CHECK(pair_distance(sum.floquet.multipliers[0], sum.floquet.multipliers[1], J.eig_large(), J.eig_small()) < 1e-8);
  CHECK(sum.floquet.max_modulus == Approx(e).epsilon(1e-8));
}

TEST_CASE("the return map fails where a section point puts another foot through the floor, and Newton does not "
          "converge onto such an orbit",
          "[periodic_orbit][crawler]") {
  // Issue 30, item 25: the nominal crawler at e = 0.3 just below the lower edge of foot 1's
  // 1/5425 window. Foot 1's bouncing-ball orbit there (struck at phi, rebound v = g pi K / omega)
  // has foot 0's gap at the strike, u_0(phi) - u_1(phi), negative: no state of the model.
  Design d;
  d.contact.restitution = 0.3;
  d.drive.voltage = 30.072074754269973;
  const RigidEngine engine = make_rigid_engine(d, analyze(d));
  const TangentModel model = engine.linearisation();
  const ContactSystem& sys = engine.system();
  SectionState z;
  z.phase = 4.712291961816026;  // the orbit the old map converged on
  z.velocity = sys.gravity * pi * 5425 / sys.omega;
  const double gap0 = sys.foot_position(0, std::sin(z.phase), std::cos(z.phase)) -
                      sys.foot_position(1, std::sin(z.phase), std::cos(z.phase));
  CAPTURE(gap0);
  REQUIRE(gap0 < -2e-11);
  const FloorClearance c = floor_clearance(sys, section_to_state(model, 1, z));
  CHECK(c.through);
  CHECK(c.foot == 0);
  CHECK(c.gap == Approx(gap0).margin(1e-20));
  const ReturnMap r = return_map(engine, model, 1, z, 1);
  CHECK_FALSE(r.ok);
  CHECK(r.failure.find("foot 0 is below the floor") != std::string::npos);
  const PeriodicOrbit o = solve_periodic_orbit(engine, model, 1, z, 1, 5425);
  CHECK_FALSE(o.converged);
  // Newton from a section point just inside (foot 0 clear): its fixed point lies beyond the
  // edge, so every step is blocked, and the stalled point is no orbit.
  SectionState inside = z;
  inside.phase = 4.7122967174;
  REQUIRE(sys.foot_position(0, std::sin(inside.phase), std::cos(inside.phase)) >
          sys.foot_position(1, std::sin(inside.phase), std::cos(inside.phase)));
  const PeriodicOrbit b = solve_periodic_orbit(engine, model, 1, inside, 1, 5425);
  CHECK_FALSE(b.converged);
  // The scan finds no stable orbit of foot 1 there.
  const PeriodicOrbit s = scan_periodic_orbit(engine, model, 1, 5425);
  CHECK_FALSE((s.converged && s.foot == 1 && s.max_modulus < 1));
}
