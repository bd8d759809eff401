#include "gallop/beam/euler_bernoulli.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace gallop {

double free_free_root(int n) {
  if (n < 1) throw std::invalid_argument("free_free_root: n must be >= 1");
  // cosh(x) cos(x) = 1  <=>  f(x) = cos(x) - 1/cosh(x) = 0. In this form f is O(1) and
  // f' ~ -sin(x) ~ +/-1 near the roots, so Newton from (n + 1/2) pi gains full precision
  // without the cancellation of the product form.
  double x = (n + 0.5) * std::numbers::pi;
  for (int it = 0; it < 50; ++it) {
    const double f = std::cos(x) - 1.0 / std::cosh(x);
    const double df = -std::sin(x) + std::tanh(x) / std::cosh(x);
    const double step = f / df;
    x -= step;
    if (std::abs(step) <= 1e-17 * x) break;
  }
  return x;
}

FreeFreeMode::FreeFreeMode(int n, double length) : n_(n), length_(length) {
  const double bl = free_free_root(n);
  beta_ = bl / length;
  // s = (cosh bL - cos bL)/(sinh bL - sin bL) and (1 - s) e^{bL}, both with e^{bL} divided out.
  const double em = std::exp(-bl);
  const double den = 1.0 - em * em - 2.0 * std::sin(bl) * em;
  s_ = (1.0 + em * em - 2.0 * std::cos(bl) * em) / den;
  one_minus_s_ = 2.0 * (std::cos(bl) - std::sin(bl) - em) / den;  // (1 - s) e^{bL}
  c_ = -1.0 / s_;
}

double FreeFreeMode::standard(double x, int k) const {
  // V = cos(bx) - s sin(bx) + [(1 - s) e^{bx} + (1 + s) e^{-bx}] / 2 and its k-th derivative.
  const double bx = beta_ * x;
  const double c = std::cos(bx), s = std::sin(bx);
  double trig = 0;
  switch (k % 4) {
    case 0: trig = c - s_ * s; break;
    case 1: trig = -s - s_ * c; break;
    case 2: trig = -c + s_ * s; break;
    default: trig = s + s_ * c; break;
  }
  const double grow = one_minus_s_ * std::exp(beta_ * (x - length_));  // (1 - s) e^{bx}
  const double decay = (1.0 + s_) * std::exp(-bx);
  const double hyp = 0.5 * (grow + (k % 2 == 0 ? decay : -decay));
  return std::pow(beta_, k) * (trig + hyp);
}

double FreeFreeMode::shape(double x) const { return c_ * standard(x, 0); }
double FreeFreeMode::slope(double x) const { return c_ * standard(x, 1); }
double FreeFreeMode::curvature(double x) const { return c_ * standard(x, 2); }

double FreeFreeMode::norm() const {
  const double end = shape(length_);
  return 0.25 * length_ * end * end;
}

std::vector<double> FreeFreeMode::nodes() const {
  // Mode n has n + 1 zeros; a grid of 64 (n + 1) cells separates them, bisection polishes.
  std::vector<double> zeros;
  const int cells = 64 * (n_ + 1);
  const double dx = length_ / cells;
  double xa = 0, fa = standard(0, 0);
  for (int i = 1; i <= cells; ++i) {
    const double xb = i * dx, fb = standard(xb, 0);
    if ((fa < 0) != (fb < 0)) {
      double lo = xa, hi = xb, flo = fa;
      for (int it = 0; it < 200 && hi - lo > 1e-16 * length_; ++it) {
        const double mid = 0.5 * (lo + hi), fm = standard(mid, 0);
        if ((fm < 0) == (flo < 0)) { lo = mid; flo = fm; } else { hi = mid; }
      }
      zeros.push_back(0.5 * (lo + hi));
    }
    xa = xb;
    fa = fb;
  }
  return zeros;
}

FreeFreeBeam::FreeFreeBeam(const Stator& stator, int modes)
    : length_(stator.length),
      thickness_(stator.thickness),
      flexural_rigidity_(stator.youngs_modulus * stator.width * std::pow(stator.thickness, 3) / 12.0),
      mass_per_length_(stator.density * stator.width * stator.thickness) {
  for (int n = 1; n <= modes; ++n) modes_.emplace_back(n, length_);
}

double FreeFreeBeam::angular_frequency(int n) const {
  const double beta = modes_.at(n - 1).beta();
  return beta * beta * std::sqrt(flexural_rigidity_ / mass_per_length_);
}

std::vector<std::complex<double>> FreeFreeBeam::modal_amplitudes(double x1, double x2, double moment_amplitude,
                                                                 double omega, double zeta) const {
  std::vector<std::complex<double>> eta;
  for (const auto& mode : modes_) {
    const double wn = angular_frequency(mode.number());
    const double force = -moment_amplitude * (mode.slope(x2) - mode.slope(x1)) / (mass_per_length_ * mode.norm());
    eta.push_back(force / std::complex<double>(wn * wn - omega * omega, 2.0 * zeta * wn * omega));
  }
  return eta;
}

std::complex<double> FreeFreeBeam::deflection(const std::vector<std::complex<double>>& eta, double x) const {
  std::complex<double> z = 0;
  for (std::size_t i = 0; i < eta.size(); ++i) z += eta[i] * modes_.at(i).shape(x);
  return z;
}

std::complex<double> FreeFreeBeam::bottom_fibre_axial(const std::vector<std::complex<double>>& eta, double x) const {
  return axial_at_depth(eta, x, 0.5 * thickness_);
}
std::complex<double> FreeFreeBeam::axial_at_depth(const std::vector<std::complex<double>>& eta, double x,
                                                  double depth) const {
  std::complex<double> z = 0;
  for (std::size_t i = 0; i < eta.size(); ++i) z += eta[i] * modes_.at(i).slope(x);
  return depth * z;
}

double patch_moment_amplitude(const Design& d) {
  const double lever = 0.5 * (d.stator.thickness + d.pzt.thickness);  // r_p
  return d.stator.width * lever * d.pzt.d31 * d.pzt.youngs_modulus * d.drive.voltage;
}

}  // namespace gallop
