// The Hertz law with matched dissipation: stiffness from the materials, the
// identification chi(e) on the one-impact problem, and what the published closed forms
// of chi get wrong.
#include "catch_compat.hpp"
#include <cmath>
#include <numbers>
#include <random>

#include "gallop/design/design_keys.hpp"
#include "gallop/design/floor_presets.hpp"
#include "gallop/engine/hertz_contact.hpp"

using namespace gallop;

TEST_CASE("K = (4/3) E* sqrt(R) from the steel foot and the floor preset, or contact.stiffness", "[hertz]") {
  Design d;
  d.floor.material = "delrin";
  const double inv = (1 - 0.3 * 0.3) / 170e9 + (1 - 0.35 * 0.35) / 3.1e9;
  const double k = 4.0 / 3.0 / inv * std::sqrt(0.5e-3);
  CHECK(contact_stiffness(d) == Approx(k).epsilon(1e-12));
  CHECK(contact_stiffness(d) == Approx(1.0337e8).epsilon(1e-3));
  d.floor.youngs_modulus = 2.0e9;  // an override beats the preset
  CHECK(contact_stiffness(d) < k);
  d.contact.stiffness = 5e9;
  CHECK(contact_stiffness(d) == 5e9);
  // A rigid floor leaves the foot's own compliance.
  CHECK(effective_modulus(170e9, 0.3, INFINITY, 0.3) == Approx(170e9 / 0.91));
}

TEST_CASE("every floor preset is a key value with sourced constants, and the thesis' copper and graphite exist",
          "[hertz][design]") {
  for (const FloorPreset& p : floor_presets) {
    INFO(p.name);
    Design d;
    set_key(d, "floor.material", std::string(p.name));
    CHECK(floor_youngs_modulus(d) == p.youngs_modulus);
    CHECK(floor_poisson(d) == p.poisson);
    CHECK(p.poisson > 0);
    CHECK(p.poisson < 0.5);
    CHECK(p.friction > 0);
    CHECK(!p.source.empty());
    CHECK(!p.friction_source.empty());
    // K from the same formula as the Delrin check above.
    const double inv = (1 - 0.3 * 0.3) / 170e9 + (1 - p.poisson * p.poisson) / p.youngs_modulus;
    CHECK(contact_stiffness(d) == Approx(4.0 / 3.0 / inv * std::sqrt(0.5e-3)).epsilon(1e-12));
  }
  REQUIRE(find_floor_preset("copper"));
  REQUIRE(find_floor_preset("graphite"));
  // Stiffer than the polymers, softer than steel; graphite between.
  Design copper, graphite, steel, delrin;
  copper.floor.material = "copper", graphite.floor.material = "graphite", steel.floor.material = "steel";
  CHECK(contact_stiffness(delrin) < contact_stiffness(graphite));
  CHECK(contact_stiffness(graphite) < contact_stiffness(copper));
  CHECK(contact_stiffness(copper) < contact_stiffness(steel));
  Design wood;
  CHECK_THROWS_WITH(set_key(wood, "floor.material", "wood"), Catch::Matchers::Contains("copper|graphite"));
}

TEST_CASE("the elastic one-impact problem matches Hertz' closed form", "[hertz]") {
  const UnitImpact u = unit_impact(0.0);
  CHECK(u.restitution == Approx(1.0).margin(1e-12));
  // t_c / t* = 2 (5/4)^(2/5) sqrt(pi) Gamma(7/5) / Gamma(9/10).
  const double exact = 2 * std::pow(1.25, 0.4) * std::sqrt(std::numbers::pi) * std::tgamma(1.4) / std::tgamma(0.9);
  CHECK(u.contact_time == Approx(exact).epsilon(1e-10));
  CHECK(hertz_elastic_time_factor == Approx(exact).epsilon(1e-7));
  CHECK(u.max_indentation == Approx(std::pow(1.25, 0.4)).epsilon(1e-10));
  CHECK(u.time_of_max == Approx(0.5 * exact).epsilon(1e-9));
  CHECK(u.damping_work == Approx(0.0).margin(1e-15));

  // In SI: the classic t_c = 2.87 (m^2 / (R E*^2 v0))^(1/5) (Johnson s. 11.4; the exact
  // constant is 3.2181 (9/16)^(1/5) = 2.8683), i.e. 3.218 (m^2 / (K^2 v0))^(1/5) with
  // K = (4/3) E* sqrt(R). (2.87 goes with R E*^2, not with K^2.)
  const double m = 2e-3, R = 1e-3, Es = 3.5e9, v0 = 0.3;
  const HertzLaw law{hertz_constant(Es, R), 0.0};
  const Impact imp = single_impact(m, law, v0);
  CHECK(imp.contact_time == Approx(exact * std::pow(9.0 / 16.0, 0.2) * std::pow(m * m / (R * Es * Es * v0), 0.2)).epsilon(1e-9));
  CHECK(imp.contact_time == Approx(2.87 * std::pow(m * m / (R * Es * Es * v0), 0.2)).epsilon(1e-3));
  CHECK(imp.contact_time == Approx(elastic_contact_time(m, law.stiffness, v0)).epsilon(1e-7));
  CHECK(imp.max_indentation == Approx(std::pow(5 * m * v0 * v0 / (4 * law.stiffness), 0.4)).epsilon(1e-9));
  CHECK(imp.rebound_speed == Approx(v0).epsilon(1e-10));
}

TEST_CASE("matched chi returns the declared restitution on one impact", "[hertz]") {
  for (int k = 0; k <= 17; ++k) {
    const double e = 0.1 + 0.05 * k;  // 0.1 ... 0.95
    const double chi = matched_chi(e);
    CHECK(restitution_of_chi(chi) == Approx(e).margin(1e-10));
  }
  // Also outside the tested band, and the ends.
  for (double e : {0.001, 0.01, 0.05, 0.99, 0.999}) CHECK(restitution_of_chi(matched_chi(e)) == Approx(e).margin(1e-10));
  CHECK(matched_chi(1.0) == 0.0);
  CHECK_THROWS(matched_chi(0.0));
  CHECK_THROWS(matched_chi(1.5));
  CHECK_THROWS(unit_impact(-1.0));
}

TEST_CASE("chi(e) -> 1/e at low e and -> 3(1 - e)/2 as e -> 1, the clamp never acts", "[hertz]") {
  // The force vanishes as xi' -> -1/chi, so the exit speed stays below 1/chi.
  for (double chi : {0.5, 2.0, 10.0, 40.0}) {
    const UnitImpact u = unit_impact(chi);
    CHECK(u.restitution < 1.0 / chi);
    CHECK_FALSE(u.clamped);
  }
  CHECK(matched_chi(0.1) * 0.1 == Approx(1.0).margin(2e-4));
  CHECK(matched_chi(0.02) * 0.02 == Approx(1.0).margin(1e-9));
  // Near e = 1: chi = (3/2)(1 - e)/e (1 - O((1 - e)^2)), Hunt & Crossley's form to first order.
  CHECK(matched_chi(0.999) / hunt_crossley_chi(0.999) == Approx(1.0).margin(2e-3));
  CHECK(matched_chi(0.999) * 0.999 / (1.5 * 0.001) == Approx(1.0).margin(1e-6));
  // Monotone: more damping, less rebound.
  double prev = 2;
  for (double chi = 0; chi < 20; chi += 0.5) {
    const double e = restitution_of_chi(chi);
    CHECK(e < prev);
    prev = e;
  }
}

TEST_CASE("the published closed forms of chi miss the declared e badly at low e", "[hertz]") {
  // Hunt & Crossley, chi = 3(1 - e)/2: derived for e near 1.
  CHECK(restitution_of_chi(hunt_crossley_chi(0.1)) == Approx(0.5158).margin(1e-3));  // declared 0.1
  CHECK(restitution_of_chi(hunt_crossley_chi(0.3)) == Approx(0.5813).margin(1e-3));  // declared 0.3
  CHECK(restitution_of_chi(hunt_crossley_chi(0.5)) == Approx(0.6630).margin(1e-3));  // declared 0.5
  CHECK(std::fabs(restitution_of_chi(hunt_crossley_chi(0.95)) - 0.95) < 0.01);     // fine near 1
  // Lankarani & Nikravesh, 3(1 - e^2)/4: worse still.
  CHECK(restitution_of_chi(lankarani_nikravesh_chi(0.1)) == Approx(0.6653).margin(1e-3));
  // Flores et al., 8(1 - e)/(5 e): 1.6/e at low e, 60 % too much damping.
  CHECK(restitution_of_chi(flores_chi(0.1)) == Approx(0.0694).margin(1e-3));
  CHECK(restitution_of_chi(flores_chi(0.3)) == Approx(0.2562).margin(1e-3));
  CHECK(flores_chi(0.01) / matched_chi(0.01) == Approx(1.584).margin(1e-3));
}

TEST_CASE("energy: the damping term's work is the energy the impact loses", "[hertz]") {
  for (double e : {0.1, 0.3, 0.6, 0.9}) {
    const UnitImpact u = unit_impact(matched_chi(e));
    // In units of m v0^2: 1/2 (1 - e^2) lost, integrated independently of the rebound.
    CHECK(u.damping_work == Approx(0.5 * (1 - e * e)).epsilon(1e-9));
    const double m = 1e-2, v0 = 0.4;
    const Impact imp = single_impact(m, HertzLaw{1e8, matched_chi(e)}, v0);
    CHECK(imp.damping_work == Approx(0.5 * m * (v0 * v0 - imp.rebound_speed * imp.rebound_speed)).epsilon(1e-9));
    CHECK(imp.rebound_speed == Approx(e * v0).epsilon(1e-10));
  }
}

TEST_CASE("the contact force never pulls", "[hertz]") {
  const HertzLaw law{1e8, matched_chi(0.2)};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  for (int i = 0; i < 10000; ++i) {
    const double d = 1e-6 * dist(rng), rate = 5 * dist(rng), v0 = 1e-3 + std::fabs(dist(rng));
    CHECK(law.force(d, rate, v0) >= 0.0);
    if (d <= 0) CHECK(law.force(d, rate, v0) == 0.0);
  }
  // Withdrawing faster than v0 / chi: the damping would pull, the law gives 0.
  CHECK(law.force(1e-6, -2.0 / law.chi, 1.0) == 0.0);
  CHECK(law.force(1e-6, 0.0, 1.0) == Approx(1e8 * 1e-9));
}

TEST_CASE("static indentation under a load", "[hertz]") {
  CHECK(static_indentation(8.0, 1e9) == Approx(std::pow(8e-9, 2.0 / 3.0)));
  CHECK(1e9 * std::pow(static_indentation(8.0, 1e9), 1.5) == Approx(8.0));
}
