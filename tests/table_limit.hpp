#pragma once
// The bouncing ball (model.md s.4) for the analysis tests: table-limit designs, and the
// closed forms the tests check against (Holmes 1982; Luck & Mehta 1993).
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/engine/engine_factory.hpp"

namespace gallop::test {

inline std::string text_of(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A table design: one foot on a floor s = A sin(omega t), Gamma = A omega^2 / g.
inline Design table_design(double gamma, double e, double hz = 30e3) {
  Design d;
  set_key(d, "model.kind", "table");
  set_key(d, "table.gamma", text_of(gamma));
  set_key(d, "table.frequency", text_of(hz));
  set_key(d, "contact.restitution", text_of(e));
  validate(d);
  return d;
}

// The contact system simulate() runs on, from the production factory.
inline ContactSystem system_of(const Design& d) { return contact_system(d, analyze(d)); }

// Gamma_n = n pi (1 - e) / (1 + e): the period-1 orbit of one impact every n periods exists above it.
inline double gamma_n(int n, double e) { return n * std::numbers::pi * (1 - e) / (1 + e); }
// Gamma_n,PD = sqrt(Gamma_n^2 + (2 (1 + e^2) / (1 + e)^2)^2): its period doubling.
inline double gamma_pd(int n, double e) {
  const double b = 2 * (1 + e * e) / ((1 + e) * (1 + e));
  return std::sqrt(gamma_n(n, e) * gamma_n(n, e) + b * b);
}

// The closed-form linearised impact map of the period-1 orbit, in the section
// coordinates of periodic_orbit.hpp: z = (phase phi, lab velocity V just after the
// impact). Derivation (dimensionless time tau = omega t, velocity u = V omega / g,
// height x = Y omega^2 / g, table Gamma sin(phi)): after an impact at (phi0, u0) the
// ball flies x = Gamma sin(phi0) + u0 D - D^2 / 2, D = phi - phi0, and next strikes at
// phi1 where G = Gamma sin(phi0) + u0 D - D^2/2 - Gamma sin(phi1) = 0; it leaves with
// u1 = (1 + e) Gamma cos(phi1) - e (u0 - D) (Newton's law on the relative rate).
// The orbit: D = 2 pi n, u0 = pi n, cos(phi*) = Gamma_n / Gamma. Implicit
// differentiation: dG/dphi0 = Gamma c + pi n, dG/du0 = 2 pi n, dG/dphi1 = -(Gamma c + pi n),
// with Gamma c = Gamma_n so Gamma c + pi n = 2 pi n / (1 + e); hence
//     dphi1 = dphi0 + (1 + e) du0,
//     du1   = -(1 + e) Gs dphi1 + e (dphi1 - dphi0) - e du0
//           = -(1 + e) Gs dphi0 + (e^2 - (1 + e)^2 Gs) du0,     Gs = Gamma sin(phi*),
// i.e. J = [[1, 1 + e], [-(1 + e) Gs, e^2 - (1 + e)^2 Gs]]: det J = e^2, and the
// eigenvalue -1 (1 + tr + det = 0) at Gs = 2 (1 + e^2) / (1 + e)^2, which is Gamma_n,PD.
// Returned in (phi, V) with V = u g / omega: J(0,1) *= omega / g, J(1,0) *= g / omega.
struct Map2 {
  double a, b, c, d;  // [[a, b], [c, d]]
  std::complex<double> eig_large() const { return eig(+1); }
  std::complex<double> eig_small() const { return eig(-1); }
  std::complex<double> eig(int sign) const {
    const std::complex<double> tr = a + d, det = a * d - b * c;
    const std::complex<double> root = std::sqrt(tr * tr - 4.0 * det);
    // largest modulus first
    std::complex<double> l1 = 0.5 * (tr + root), l2 = 0.5 * (tr - root);
    if (std::abs(l2) > std::abs(l1)) std::swap(l1, l2);
    return sign > 0 ? l1 : l2;
  }
};
// Distance between two pairs of eigenvalues as unordered sets (a complex pair has equal
// moduli, so "largest first" orders it by rounding).
inline double pair_distance(std::complex<double> a0, std::complex<double> a1, std::complex<double> b0,
                            std::complex<double> b1) {
  return std::min(std::max(std::abs(a0 - b0), std::abs(a1 - b1)), std::max(std::abs(a0 - b1), std::abs(a1 - b0)));
}

inline Map2 period1_jacobian(int n, double e, double gamma, double omega, double g, bool stable_branch = true) {
  (void)n;  // n enters only through Gamma_n in Gs
  const double gn = gamma_n(n, e);
  const double gs = (stable_branch ? 1 : -1) * std::sqrt(gamma * gamma - gn * gn);
  return Map2{1.0, (1 + e) * omega / g, -(1 + e) * gs * g / omega, e * e - (1 + e) * (1 + e) * gs};
}

}  // namespace gallop::test
