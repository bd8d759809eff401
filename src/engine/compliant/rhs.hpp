#pragma once
// The compliant engine's dimensionless state and right-hand side (docs/compliant_engine.md):
// lengths in units of the largest foot amplitude, time in 1/omega, the Hertz forces of
// the indenting feet driving heave and pitch.
#include <array>
#include <cmath>
#include <numbers>

#include "gallop/engine/compliant_engine.hpp"

namespace gallop {

// The integration code reads the engine's private dimensionless constants through this.
struct CompliantKernel {
  using K = CompliantEngine::Constants;
};

namespace compliant {

using K = CompliantKernel::K;

inline constexpr double two_pi = 2.0 * std::numbers::pi;

// Dimensionless state: y, y', p, p' (p = theta lever_ref / length), then each foot's
// contact force integrated over local time (impulse / (m length omega)).
using Vec = std::array<double, 4 + max_feet>;
inline constexpr int iY = 0, iV = 1, iP = 2, iQ = 3;
constexpr int iJ(int i) { return 4 + i; }

// The feet's motion relative to a local time origin at phase phi0, and which feet
// indent the floor: u_i(tau) = S_i sin tau + C_i cos tau.
struct Segment {
  double S[max_feet] = {}, C[max_feet] = {};
  double TS[max_feet] = {}, TC[max_feet] = {};  // the tips' horizontal motion h_i = TS sin tau + TC cos tau
  bool on[max_feet] = {};
  double inv_w[max_feet] = {};  // 1 / (dimensionless approach speed)
};

inline Segment make_segment(const K& k, double phi0, const bool* on, const double* w) {
  Segment s;
  for (int i = 0; i < k.feet; ++i) {
    const double a = phi0 + k.phase[i];
    s.S[i] = k.amplitude[i] * std::cos(a);
    s.C[i] = k.amplitude[i] * std::sin(a);
    s.TS[i] = k.ts[i] * std::cos(phi0) - k.tc[i] * std::sin(phi0);
    s.TC[i] = k.ts[i] * std::sin(phi0) + k.tc[i] * std::cos(phi0);
    s.on[i] = on[i];
    s.inv_w[i] = on[i] ? 1.0 / w[i] : 0.0;
  }
  return s;
}

inline double gap_of(const K& k, const Segment& s, const Vec& x, int i, double sn, double cs) {
  return x[iY] + k.lever[i] * x[iP] + s.S[i] * sn + s.C[i] * cs;
}
inline double rate_of(const K& k, const Segment& s, const Vec& x, int i, double sn, double cs) {
  return x[iV] + k.lever[i] * x[iQ] + s.S[i] * cs - s.C[i] * sn;
}
// Dimensionless force of foot i (F / (m length omega^2)); 0 unless it is on and indenting.
inline double force_of(const K& k, const Segment& s, const Vec& x, int i, double sn, double cs) {
  if (!s.on[i]) return 0.0;
  const double d = -gap_of(k, s, x, i, sn, cs);
  if (!(d > 0)) return 0.0;
  const double f = k.kappa * d * std::sqrt(d) * (1.0 - k.chi * rate_of(k, s, x, i, sn, cs) * s.inv_w[i]);
  return f > 0 ? f : 0.0;
}

// dx/dt at local time t: heave and pitch under gravity and the Hertz forces, and the
// forces themselves (the impulse states).
struct Rhs {
  const K& k;
  const Segment& s;
  void operator()(const Vec& x, Vec& dx, double t) const {
    const double sn = std::sin(t), cs = std::cos(t);
    double fy = 0, fp = 0;
    for (int i = 0; i < max_feet; ++i) {
      double f = 0;
      if (i < k.feet) f = force_of(k, s, x, i, sn, cs);
      dx[iJ(i)] = f;
      fy += f;
      fp += k.lever[i] * f;
    }
    dx[iY] = x[iV];
    dx[iV] = -k.G + fy;
    dx[iP] = x[iQ];
    dx[iQ] = k.mu * fp;
  }
};

}  // namespace compliant
}  // namespace gallop
