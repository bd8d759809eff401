#pragma once
// The compliant (Hertz) contact law with dissipation matched to a coefficient of
// restitution: the force law, its stiffness from the materials, and the
// identification of the damping factor chi from the declared restitution e.
//
// Law. For an indentation d > 0 (d = -gap) and indentation rate d',
//
//     F = max(0, K d^(3/2) (1 + chi d' / v0)),      F = 0 for d <= 0,
//
// with v0 the approach speed (d' at onset) of the current contact. K = (4/3) E* sqrt(R)
// (a sphere of radius R on a flat), 1/E* = (1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2.
//
// Identification of chi. For one impact of a mass m against the law (no other force),
// scale d by d* = (m v0^2 / K)^(2/5) and time by t* = d* / v0; the impact becomes
//
//     xi'' = -max(0, xi^(3/2) (1 + chi xi')),  xi(0) = 0, xi'(0) = 1,
//
// with no parameter left but chi: the rebound ratio e = -xi'(exit) is one function
// e(chi), decreasing from 1 (chi = 0) to 0 (chi -> inf). chi(e) is its inverse, found by
// a root solve on that one-impact problem (integrated to 1e-14 by Dormand-Prince with
// dense output, exit located by bisection); a table of the inverse shipped in the source
// gives the start, a safeguarded secant polishes it to |e(chi) - e| < 1e-12.
//
// Two facts the solve shows (tests/test_hertz_contact.cpp):
//  - the clamp max(0, .) never acts in an isolated impact: as xi' -> -1/chi the
//    force itself vanishes, so the exit speed approaches 1/chi from below and never
//    reaches it. Hence e(chi) < 1/chi, and chi(e) -> 1/e at low e (chi e = 0.99982 at
//    e = 0.1, 1 - 2e-8 at e = 0.05).
//  - the published closed forms miss badly away from e = 1. Hunt & Crossley's
//    chi = 3(1 - e)/2 (exact only as e -> 1, where chi = 1.5 (1 - e) + O((1 - e)^2)) at
//    a declared e = 0.1 gives chi = 1.35 and an actual rebound of 0.516; at e = 0.3,
//    0.581; at e = 0.5, 0.663; at e = 0.7, 0.768; at e = 0.9, 0.909. Lankarani &
//    Nikravesh's 3(1 - e^2)/4 is worse (0.1 -> 0.665). Flores et al.'s 8(1 - e)/(5 e)
//    overshoots chi by 60 % at low e (it tends to 1.6/e): declared 0.1 rebounds 0.069,
//    0.3 rebounds 0.256, 0.5 rebounds 0.470.
//
// Elastic contact time (chi = 0): t_c = 3.2181 (m^2 / (K^2 v0))^(1/5), which is the
// classic 2.868 (m^2 / (R E*^2 v0))^(1/5) (Johnson, Contact Mechanics, s. 11.4) written
// with K; the constant 2.87 belongs with R E*^2, not with K^2.
//
// Everything here is allocation-free; the one-impact solves are thread-safe.
#include <cmath>

#include "gallop/design/design.hpp"

namespace gallop {

// 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2.
inline double effective_modulus(double e1, double nu1, double e2, double nu2) {
  return 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
}
// K = (4/3) E* sqrt(R), N/m^1.5.
inline double hertz_constant(double effective_modulus, double radius) {
  return 4.0 / 3.0 * effective_modulus * std::sqrt(radius);
}
// Mindlin's tangential stiffness of the same contact (model.md s.7): k_t = 8 G* a, with
// a = sqrt(R d) the contact radius at indentation d and 1/G* = (2 - nu1)/G1 + (2 - nu2)/G2,
// G = E / (2 (1 + nu)) each body's shear modulus.
inline double effective_shear_modulus(double e1, double nu1, double e2, double nu2) {
  const double g1 = e1 / (2 * (1 + nu1)), g2 = e2 / (2 * (1 + nu2));
  return 1.0 / ((2.0 - nu1) / g1 + (2.0 - nu2) / g2);
}
inline double mindlin_stiffness(double effective_shear_modulus, double radius, double indentation) {
  return 8.0 * effective_shear_modulus * std::sqrt(radius * indentation);
}
// The design's G*: the steel foot (stator E, nu) on the floor (floor.* keys, presets resolved).
double contact_shear_modulus(const Design& design);
// The design's K: contact.stiffness when set, else from the steel foot (stator E, nu),
// the floor (floor.* keys, presets resolved) and feet.radius.
double contact_stiffness(const Design& design);

// Static indentation of a Hertz contact under a load W: d = (W / K)^(2/3).
inline double static_indentation(double load, double stiffness) { return std::cbrt(load * load / (stiffness * stiffness)); }

// Foot i's share of the body's weight at rest on `feet` feet with levers r = x - x_G: the
// lever rule r_j / (r_j - r_i) for two feet with the centre of mass between them, else an
// even share (one foot, equal levers, or a centre of mass outside the feet).
inline double static_weight_share(const double* lever, int feet, int i) {
  if (feet == 2 && lever[0] != lever[1]) {
    const double share = -lever[1 - i] / (lever[i] - lever[1 - i]);
    if (share > 0 && share < 1) return share;
  }
  return 1.0 / feet;
}

// Scales of one impact of a mass m at approach speed v0: d* = (m v0^2 / K)^(2/5), t* = d* / v0.
inline double impact_length(double mass, double stiffness, double v0) { return std::pow(mass * v0 * v0 / stiffness, 0.4); }
inline double impact_time(double mass, double stiffness, double v0) { return impact_length(mass, stiffness, v0) / v0; }

// The elastic (chi = 0) one-impact problem in closed form: peak indentation
// (5/4)^(2/5) d* and contact time 2 I (5/4)^(2/5) t*, I = int_0^1 (1 - x^(5/2))^(-1/2) dx
// = sqrt(pi) Gamma(7/5) / Gamma(9/10).
inline constexpr double hertz_elastic_time_factor = 3.2180654;  // t_c / t*
inline double elastic_contact_time(double mass, double stiffness, double v0) {
  return hertz_elastic_time_factor * impact_time(mass, stiffness, v0);
}

// The force of the law (N). d, rate: indentation (m) and its rate (m/s, > 0 going in);
// v0 > 0: the contact's approach speed.
struct HertzLaw {
  double stiffness = 0;  // K, N/m^1.5
  double chi = 0;        // dimensionless damping factor
  double force(double d, double rate, double v0) const {
    if (!(d > 0)) return 0.0;
    const double f = stiffness * d * std::sqrt(d) * (1.0 + chi * rate / v0);
    return f > 0 ? f : 0.0;
  }
};

// The dimensionless one-impact problem above, solved for one chi.
struct UnitImpact {
  double restitution = 0;       // e = -xi'(exit)
  double contact_time = 0;      // exit time, units of t*
  double max_indentation = 0;   // units of d*
  double time_of_max = 0;       // units of t*
  double damping_work = 0;      // energy removed by the damping term (and the clamp), units of m v0^2
  bool clamped = false;         // the max(0, .) acted somewhere (never, in practice)
};
// Throws std::invalid_argument for chi < 0 or not finite.
UnitImpact unit_impact(double chi);
inline double restitution_of_chi(double chi) { return unit_impact(chi).restitution; }

// chi with restitution_of_chi(chi) = e to 1e-12, for 0 < e < 1 (e = 1 gives 0).
// Throws std::invalid_argument for e outside (0, 1].
double matched_chi(double restitution);

// Published closed forms, for comparison only (see the header comment).
inline double hunt_crossley_chi(double e) { return 1.5 * (1.0 - e); }
inline double flores_chi(double e) { return 8.0 * (1.0 - e) / (5.0 * e); }
inline double lankarani_nikravesh_chi(double e) { return 0.75 * (1.0 - e * e); }

// One impact of mass m at speed v0 on the law, in SI (scaled from unit_impact).
struct Impact {
  double rebound_speed = 0;     // m/s
  double contact_time = 0;      // s
  double max_indentation = 0;   // m
  double damping_work = 0;      // J
};
Impact single_impact(double mass, const HertzLaw& law, double v0);

}  // namespace gallop
