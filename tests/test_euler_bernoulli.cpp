// Analytic free-free Euler-Bernoulli beam (euler_bernoulli.hpp): roots, shapes, nodes,
// the nominal frequencies of model.md section 2, and the modal drive.
#include "catch_compat.hpp"

#include <cmath>

#include "gallop/beam/euler_bernoulli.hpp"

using namespace gallop;

namespace {
// Composite 16-point Gauss-Legendre quadrature on [a, b] in `cells` cells.
template <class F>
double integrate(F f, double a, double b, int cells = 64) {
  static const double x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274, 0.6178762444026438,
                              0.7554044083550030, 0.8656312023878318, 0.9445750230732326, 0.9894009349916499};
  static const double w[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025, 0.1495959888165767,
                              0.1246289712555339, 0.0951585116824928, 0.0622535239386479, 0.0271524594117541};
  double sum = 0, h = (b - a) / cells;
  for (int c = 0; c < cells; ++c) {
    const double mid = a + (c + 0.5) * h;
    for (int i = 0; i < 8; ++i) sum += w[i] * (f(mid - 0.5 * h * x[i]) + f(mid + 0.5 * h * x[i]));
  }
  return sum * 0.5 * h;
}
}  // namespace

TEST_CASE("free-free roots solve cosh(x) cos(x) = 1 to full precision", "[euler_bernoulli]") {
  const double expected[4] = {4.73004074, 7.85320462, 10.99560784, 14.13716549};
  for (int n = 1; n <= 4; ++n) CHECK(std::abs(free_free_root(n) - expected[n - 1]) < 1e-6);
  for (int n = 1; n <= 20; ++n) {
    const double x = free_free_root(n);
    CHECK(std::abs(std::cos(x) - 1.0 / std::cosh(x)) < 1e-15 * x);  // to the rounding of x itself
    CHECK(std::abs(x - (n + 0.5) * M_PI) < 0.02);                          // asymptotics
  }
  CHECK_THROWS(free_free_root(0));
}

TEST_CASE("mode shapes: thesis form, free ends, norm and orthogonality", "[euler_bernoulli]") {
  const double L = 28e-3;
  for (int n = 1; n <= 3; ++n) {
    const FreeFreeMode mode(n, L);
    const double b = mode.beta(), bl = b * L;
    // C_n and U_n as printed in the thesis (Eqs. 2-3), evaluated directly (fine for low n).
    const double c = -(std::sinh(bl) - std::sin(bl)) / (std::cosh(bl) - std::cos(bl));
    CHECK(mode.shape_constant() == Approx(c).epsilon(1e-12));
    for (double x : {0.0, 0.1 * L, 0.37 * L, 0.8 * L, L}) {
      const double u = std::sinh(b * x) + std::sin(b * x) + c * (std::cosh(b * x) + std::cos(b * x));
      CHECK(mode.shape(x) == Approx(u).margin(1e-10));
    }
    // Free ends: no moment (U'' = 0); the curvature is the second derivative of the shape.
    CHECK(std::abs(mode.curvature(0)) < 1e-9 * b * b);
    CHECK(std::abs(mode.curvature(L)) < 1e-9 * b * b);
    const double dx = 1e-7 * L, x0 = 0.3 * L;
    CHECK(mode.slope(x0) == Approx((mode.shape(x0 + dx) - mode.shape(x0 - dx)) / (2 * dx)).epsilon(1e-6));
  }
  for (int n = 1; n <= 8; ++n) {
    const FreeFreeMode mode(n, L);
    const double quad = integrate([&](double x) { return mode.shape(x) * mode.shape(x); }, 0, L);
    CHECK(mode.norm() == Approx(quad).epsilon(1e-10));  // closed form N_n = L U_n(L)^2 / 4
    for (int m = 1; m < n; ++m) {
      const FreeFreeMode other(m, L);
      const double cross = integrate([&](double x) { return mode.shape(x) * other.shape(x); }, 0, L);
      CHECK(std::abs(cross) < 1e-10 * L);
    }
  }
  // High modes keep their digits (the naive form loses ~bL/ln10 of them to cancellation).
  const FreeFreeMode high(30, L);
  CHECK(std::abs(std::abs(high.shape(0)) - 2.0) < 1e-9);
  CHECK(std::abs(std::abs(high.shape(L)) - 2.0) < 1e-9);
}

TEST_CASE("nodes: n + 1 zeros, mode 1 at 0.2242 L and 0.7758 L", "[euler_bernoulli]") {
  const double L = 28e-3;
  for (int n = 1; n <= 6; ++n) {
    const FreeFreeMode mode(n, L);
    const auto nodes = mode.nodes();
    REQUIRE(nodes.size() == static_cast<std::size_t>(n + 1));
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      CHECK(std::abs(mode.shape(nodes[i])) < 1e-12);
      CHECK(nodes[i] + nodes[nodes.size() - 1 - i] == Approx(L).epsilon(1e-12));  // symmetric set
    }
  }
  const auto nodes = FreeFreeMode(1, L).nodes();
  CHECK(nodes[0] == Approx(6.276e-3).margin(1e-6));
  CHECK(nodes[1] == Approx(21.724e-3).margin(1e-6));
  CHECK(nodes[0] / L == Approx(0.2242).margin(1e-4));  // free-free closed-form value, any L
  CHECK(FreeFreeMode(1, 1.0).nodes()[0] == Approx(nodes[0] / L).epsilon(1e-12));
}

TEST_CASE("nominal stator frequencies (steel section only)", "[euler_bernoulli]") {
  const Design d;
  const FreeFreeBeam beam(d.stator, 5);
  const double to_khz = 1.0 / (2e3 * M_PI);
  CHECK(beam.angular_frequency(1) * to_khz == Approx(30.507).margin(5e-4));
  CHECK(beam.angular_frequency(2) * to_khz == Approx(84.09).margin(5e-3));
  CHECK(beam.angular_frequency(3) * to_khz == Approx(164.86).margin(5e-3));
  // omega_n = beta_n^2 sqrt(EI / rhoA): the ratios are the roots' squares, whatever the section.
  const double r = free_free_root(2) / free_free_root(1);
  CHECK(beam.angular_frequency(2) / beam.angular_frequency(1) == Approx(r * r).epsilon(1e-14));
}

TEST_CASE("modal drive: self-equilibrated couples, symmetric patch cannot drive antisymmetric modes",
          "[euler_bernoulli]") {
  const Design d;
  const FreeFreeBeam beam(d.stator, 5);
  const double x1 = d.patch_start(), x2 = x1 + d.pzt.length;
  const double m0 = patch_moment_amplitude(d);
  CHECK(m0 == Approx(10e-3 * 2.75e-3 * -171e-12 * 61e9 * 30.0).epsilon(1e-14));
  const auto eta = beam.modal_amplitudes(x1, x2, m0, 0.5 * beam.angular_frequency(1), 0.001);
  REQUIRE(eta.size() == 5);
  // Modes 2 and 4 are antisymmetric about the centre: U'(x2) = U'(x1) for a centred patch.
  CHECK(std::abs(eta[1]) < 1e-12 * std::abs(eta[0]));
  CHECK(std::abs(eta[3]) < 1e-12 * std::abs(eta[0]));
  // Quasi-static sign: a contracting patch on top (d31 V < 0) bends the beam concave up,
  // so well below resonance the ends rise and the middle sinks, in phase with the drive.
  const auto slow = beam.modal_amplitudes(x1, x2, m0, 1e-3 * beam.angular_frequency(1), 0.001);
  CHECK(beam.deflection(slow, 0).real() > 0);
  CHECK(beam.deflection(slow, 0.5 * d.stator.length).real() < 0);
  // Tangential motion of the bottom fibre is (h/2) u'.
  const double x = 5e-3;
  const auto w = beam.bottom_fibre_axial(slow, x);
  double slope = 0;
  for (std::size_t i = 0; i < slow.size(); ++i) slope += slow[i].real() * beam.modes()[i].slope(x);
  CHECK(w.real() == Approx(0.5 * d.stator.thickness * slope).epsilon(1e-12));
}
