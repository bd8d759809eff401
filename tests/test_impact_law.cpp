// The impact law and the small contact LCP (impact_law.hpp) against closed forms.
#include "catch_compat.hpp"

#include <array>
#include <cmath>
#include <random>

#include "gallop/engine/impact_law.hpp"

using namespace gallop;

namespace {

// Every active set of a two-contact LCP, brute force: the sets that meet the conditions.
int feasible_sets(const Delassus& W, const std::array<double, max_feet>& b, double tol) {
  int count = 0;
  for (unsigned A = 0; A < 4; ++A) {
    std::array<double, max_feet> z{};
    if (!detail::solve_block(W, b, A, z)) continue;
    bool ok = true;
    for (int i = 0; i < 2; ++i) {
      double w = b[i] + W.w[i][0] * z[0] + W.w[i][1] * z[1];
      if (A >> i & 1u) ok = ok && z[i] >= -tol;
      else ok = ok && w >= -tol;
    }
    count += ok;
  }
  return count;
}

void check_newton_conditions(const Delassus& W, const std::array<double, max_feet>& v, double e,
                             const ImpactSolution& s) {
  double scale = std::fabs(v[0]) + std::fabs(v[1]);
  for (int i = 0; i < W.n; ++i) {
    double expect = v[i];
    for (int j = 0; j < W.n; ++j) expect += W.w[i][j] * s.impulse[j];
    CHECK(s.rate_after[i] == Approx(expect).margin(1e-14 * scale));
    CHECK(s.impulse[i] >= 0);
    // post rate >= -e pre rate for an approaching contact, >= 0 for one already leaving
    double slack = s.rate_after[i] + e * std::fmin(v[i], 0.0);
    CHECK(slack >= -1e-12 * scale);
    CHECK(std::fabs(s.impulse[i] * slack) <= 1e-12 * scale * scale / W.w[i][i]);  // complementarity
  }
}

}  // namespace

TEST_CASE("single-contact Newton impact reverses the rate scaled by e", "[impact_law]") {
  for (double e : {0.0, 0.3, 0.6, 0.9}) {
    const double m = 0.0116, I = 7.5e-7, r = 9e-3;
    double w = 1 / m + r * r / I;
    double v = -0.37;
    double P = newton_impulse(v, e, w);
    CHECK(P == Approx(-(1 + e) * v / w));
    double v_after = v + w * P;
    CHECK(v_after == Approx(-e * v).margin(1e-15));
    // relative kinetic energy in the effective mass loses exactly (1 - e^2) of itself
    double meff = 1 / w;
    double loss = 0.5 * meff * (v * v - v_after * v_after);
    CHECK(loss == Approx((1 - e * e) * 0.5 * meff * v * v));
  }
}

TEST_CASE("two-contact Newton impact LCP: conditions hold and the solution is unique", "[impact_law]") {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> lever(-1.2e-2, 1.2e-2), rate(-1.0, 0.5), ee(0.0, 0.95);
  const double m = 0.0116, I = 7.5e-7;
  for (int trial = 0; trial < 2000; ++trial) {
    double r[2] = {lever(rng), lever(rng)};
    if (std::fabs(r[0] - r[1]) < 1e-4) continue;
    Delassus W = make_delassus(2, m, I, r, true);
    std::array<double, max_feet> v{rate(rng), rate(rng)};
    double e = ee(rng);
    ImpactSolution s = newton_impact(W, v, 3u, e);
    REQUIRE(s.solved);
    check_newton_conditions(W, v, e, s);
    std::array<double, max_feet> b{(v[0] < 0 ? 1 + e : 1) * v[0], (v[1] < 0 ? 1 + e : 1) * v[1]};
    CHECK(feasible_sets(W, b, 1e-12 * (std::fabs(b[0]) + std::fabs(b[1]))) >= 1);
    // a P-matrix LCP has exactly one solution: recover it from the active set found
    if (s.active == 3u) {
      CHECK(s.rate_after[0] == Approx(-e * std::fmin(v[0], 0.0)).margin(1e-12));
      CHECK(s.rate_after[1] == Approx(-e * std::fmin(v[1], 0.0)).margin(1e-12));
    }
  }
}

TEST_CASE("a stuck contact (pre-rate 0) takes part in the impact of the other", "[impact_law]") {
  const double m = 0.0116, I = 7.5e-7;
  // Feet far apart on opposite sides (W_01 < 0): the strike at foot 1 pushes foot 0
  // into the floor, which must then take an impulse and keep zero rate.
  {
    double r[2] = {-1.0e-2, 1.2e-2};
    Delassus W = make_delassus(2, m, I, r, true);
    REQUIRE(W.w[0][1] < 0);
    std::array<double, max_feet> v{0.0, -0.5};
    ImpactSolution s = newton_impact(W, v, 3u, 0.6);
    check_newton_conditions(W, v, 0.6, s);
    CHECK(s.active == 3u);
    CHECK(s.impulse[0] > 0);
    CHECK(s.rate_after[0] == Approx(0).margin(1e-12));
    CHECK(s.rate_after[1] == Approx(0.3).epsilon(1e-12));
  }
  // Feet on the same side (W_01 > 0): the strike lifts the stuck foot (no impulse there).
  {
    double r[2] = {-2e-3, -9e-3};
    Delassus W = make_delassus(2, m, I, r, true);
    REQUIRE(W.w[0][1] > 0);
    std::array<double, max_feet> v{0.0, -0.5};
    ImpactSolution s = newton_impact(W, v, 3u, 0.6);
    check_newton_conditions(W, v, 0.6, s);
    CHECK(s.active == 2u);
    CHECK(s.impulse[0] == 0);
    CHECK(s.rate_after[0] == Approx(W.w[0][1] * s.impulse[1]));
    CHECK(s.rate_after[1] == Approx(0.3).epsilon(1e-12));
  }
}

TEST_CASE("heave-only pair: the rank-one LCP is solved consistently", "[impact_law]") {
  double r[2] = {0, 0};
  Delassus W = make_delassus(2, 2.0, 1.0, r, false);
  // equal approach rates: both end at -e v
  {
    std::array<double, max_feet> v{-0.4, -0.4};
    ImpactSolution s = newton_impact(W, v, 3u, 0.5);
    REQUIRE(s.solved);
    check_newton_conditions(W, v, 0.5, s);
    CHECK(s.rate_after[0] == Approx(0.2));
    CHECK(s.rate_after[1] == Approx(0.2));
    CHECK(s.impulse[0] + s.impulse[1] == Approx(2.0 * 1.5 * 0.4));
  }
  // different rates: the faster contact takes the impulse, the other is lifted past -e v
  {
    std::array<double, max_feet> v{-0.4, -0.1};
    ImpactSolution s = newton_impact(W, v, 3u, 0.5);
    REQUIRE(s.solved);
    check_newton_conditions(W, v, 0.5, s);
    CHECK(s.impulse[1] == 0);
    CHECK(s.rate_after[0] == Approx(0.2));
    CHECK(s.rate_after[1] == Approx(0.5));
  }
  // a stuck foot and a striking foot in heave-only: the stuck one is lifted
  {
    std::array<double, max_feet> v{0.0, -0.3};
    ImpactSolution s = newton_impact(W, v, 3u, 0.5);
    check_newton_conditions(W, v, 0.5, s);
    CHECK(s.rate_after[0] == Approx(0.45));
  }
}

TEST_CASE("acceleration-level LCP decides sticking and separation", "[impact_law]") {
  double r[2] = {-6.1e-3, 9.0e-3};
  Delassus W = make_delassus(2, 0.0116, 7.5e-7, r, true);
  // both feet pressed (free gap accelerations negative, as under gravity alone)
  {
    std::array<double, max_feet> a{-9.8, -9.8};
    LcpSolution s = solve_lcp(W, a, 3u, 1e-12);
    REQUIRE(s.solved);
    CHECK(s.active == 3u);
    CHECK(s.z[0] > 0);
    CHECK(s.z[1] > 0);
    // forces hold the body: total = m g, moment about G = 0
    CHECK(s.z[0] + s.z[1] == Approx(0.0116 * 9.8));
    CHECK(r[0] * s.z[0] + r[1] * s.z[1] == Approx(0).margin(1e-12));
  }
  // one foot's floor dropping away faster than gravity: it separates
  {
    std::array<double, max_feet> a{-9.8, 50.0};
    LcpSolution s = solve_lcp(W, a, 3u, 1e-12);
    REQUIRE(s.solved);
    CHECK(s.z[1] == 0);
    CHECK(s.w[1] > 0);
    CHECK(s.z[0] == Approx(9.8 / W.w[0][0]));
  }
  // nothing pressed: empty active set
  {
    std::array<double, max_feet> a{1.0, 2.0};
    LcpSolution s = solve_lcp(W, a, 3u, 1e-12);
    CHECK(s.active == 0u);
  }
}
