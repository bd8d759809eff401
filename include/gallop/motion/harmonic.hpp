#pragma once
// A quadratic in local time plus a sinusoid against the ABSOLUTE drive phase,
//     h(tau) = c0 + c1 tau + c2 tau^2 + s sin Phi + c cos Phi,   Phi = Phi0 + omega tau,
// the algebra of the rigid engine between events (forces, gap accelerations, the body's
// closed form: c1 = c2 = 0 for a constant plus a sinusoid). Evaluated at the exact phase of
// a SimTime (sin and cos given), never at omega tau of a long tau. Root finding takes the
// same function in its local form, Motion (motion.hpp: amplitude and phase in tau).
#include <algorithm>
#include <cmath>
#include <numbers>

namespace gallop {

struct Harmonic {
  double c0 = 0, s = 0, c = 0;  // constant and sinusoid (the order of Harmonic{c0, s, c})
  double c1 = 0, c2 = 0;        // linear and quadratic in tau
  // c0 + s sin Phi + c cos Phi (c1 = c2 = 0)
  double value(double sin_phase, double cos_phase) const { return c0 + s * sin_phase + c * cos_phase; }
  // h(tau) and h'(tau) at phase Phi (sp = sin Phi, cp = cos Phi), w = omega
  double at(double tau, double sp, double cp) const { return c0 + tau * (c1 + tau * c2) + s * sp + c * cp; }
  double rate(double tau, double sp, double cp, double w) const { return c1 + 2 * c2 * tau + w * (s * cp - c * sp); }
  // this += a x
  void axpy(double a, const Harmonic& x) {
    c0 += a * x.c0;
    c1 += a * x.c1;
    c2 += a * x.c2;
    s += a * x.s;
    c += a * x.c;
  }
  // Time integral from phase Phi_a (sin, cos: sa, ca) to Phi_b = Phi_a + span (sb, cb), c1 = c2 = 0.
  double integral(double omega, double span, double sa, double ca, double sb, double cb) const {
    return (c0 * span - s * (cb - ca) + c * (sb - sa)) / omega;
  }
  // Largest value over Phi in [Phi_a, Phi_a + span] (sin and cos at the ends as above), c1 = c2 = 0.
  double max_over(double phase_a, double span, double sa, double ca, double sb, double cb) const {
    constexpr double two_pi = 2 * std::numbers::pi;
    double top = std::max(value(sa, ca), value(sb, cb));
    // c0 + R sin(Phi + beta) peaks at Phi = pi/2 - beta (mod 2 pi).
    const double R = std::hypot(s, c), beta = std::atan2(c, s);
    double star = std::fmod(0.25 * two_pi - beta - phase_a, two_pi);
    if (star < 0) star += two_pi;
    if (span >= two_pi || star <= span) top = c0 + R;
    return top;
  }
};

// The motion x with x(0) = x0, x'(0) = v0 under x'' = acc (a constant plus a sinusoid), from
// phase Phi0 (sin, cos: sp0, cp0) at drive frequency w.
inline Harmonic integrated_twice(const Harmonic& acc, double x0, double v0, double sp0, double cp0, double w) {
  const double S0 = acc.s * sp0 + acc.c * cp0;   // sinusoid at tau = 0
  const double dS0 = acc.s * cp0 - acc.c * sp0;  // its d/dPhi
  const double iw2 = 1.0 / (w * w);
  Harmonic x;
  x.c0 = x0 + S0 * iw2;
  x.c1 = v0 + dS0 / w;
  x.c2 = 0.5 * acc.c0;
  x.s = -acc.s * iw2;
  x.c = -acc.c * iw2;
  return x;
}

}  // namespace gallop
