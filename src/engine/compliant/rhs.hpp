#pragma once
// The compliant engine's dimensionless state and right-hand side (docs/compliant_engine.md):
// lengths in units of the largest foot amplitude, time in 1/omega, the Hertz forces of
// the indenting feet driving heave and pitch.
#include <array>
#include <cstdint>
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
// contact force integrated over local time (impulse / (m length omega)); with the Mindlin
// spring (K::mindlin) also the surge X, X', each foot's elastic tangential displacement
// less its tip's horizontal displacement, D_i = delta_i - h_i(t) (lengths: delta' = s
// carries the tip's fast harmonic h_i', D' = X' + d_i theta' does not), and the local time
// it has slid. Without it those stay 0 (their errors are 0, so the step control is as before).
using Vec = std::array<double, 6 + 3 * max_feet>;
inline constexpr int iY = 0, iV = 1, iP = 2, iQ = 3;
constexpr int iJ(int i) { return 4 + i; }
inline constexpr int iX = 4 + max_feet, iU = 5 + max_feet;
constexpr int iD(int i) { return 6 + max_feet + i; }
constexpr int iS(int i) { return 6 + 2 * max_feet + i; }

// The feet's motion relative to a local time origin at phase phi0, and which feet
// indent the floor: u_i(tau) = S_i sin tau + C_i cos tau.
struct Segment {
  double S[max_feet] = {}, C[max_feet] = {};
  double TS[max_feet] = {}, TC[max_feet] = {};  // the tips' horizontal motion h_i = TS sin tau + TC cos tau
  bool on[max_feet] = {};
  double inv_w[max_feet] = {};  // 1 / (dimensionless approach speed)
  // Mindlin: each indenting foot holds elastically (0) or slides forward / backward (+1 / -1).
  std::int8_t slide[max_feet] = {};
};

inline Segment make_segment(const K& k, double phi0, const bool* on, const double* w,
                            const std::int8_t* slide = nullptr) {
  Segment s;
  for (int i = 0; i < k.feet; ++i) {
    const double a = phi0 + k.phase[i];
    s.S[i] = k.amplitude[i] * std::cos(a);
    s.C[i] = k.amplitude[i] * std::sin(a);
    s.TS[i] = k.ts[i] * std::cos(phi0) - k.tc[i] * std::sin(phi0);
    s.TC[i] = k.ts[i] * std::sin(phi0) + k.tc[i] * std::cos(phi0);
    s.on[i] = on[i];
    s.inv_w[i] = on[i] ? 1.0 / w[i] : 0.0;
    s.slide[i] = slide && on[i] ? slide[i] : 0;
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

// Tip i's horizontal displacement h_i (dimensionless) at the local time whose sine and cosine are sn, cs.
inline double tip_of(const Segment& s, int i, double sn, double cs) { return s.TS[i] * sn + s.TC[i] * cs; }
// Mindlin: foot i's spring displacement delta_i from the state's D_i, and back.
inline double spring_of(const Segment& s, const Vec& x, int i, double sn, double cs) {
  return x[iD(i)] + tip_of(s, i, sn, cs);
}
inline double spring_state(const Segment& s, double delta, int i, double sn, double cs) {
  return delta - tip_of(s, i, sn, cs);
}
// Foot i's slip velocity (dimensionless): X' + the tip's horizontal rate + d_i theta'.
inline double slip_of(const K& k, const Segment& s, const Vec& x, int i, double sn, double cs) {
  return x[iU] + s.TS[i] * cs - s.TC[i] * sn + k.depth[i] * x[iQ];
}
// d/dt of foot i's Hertz force, given the gap's acceleration a = y'' + r p'' - u_i.
inline double force_rate_of(const K& k, const Segment& s, const Vec& x, int i, double sn, double cs, double a) {
  if (!s.on[i]) return 0.0;
  const double d = -gap_of(k, s, x, i, sn, cs);
  if (!(d > 0)) return 0.0;
  const double dd = -rate_of(k, s, x, i, sn, cs), sq = std::sqrt(d), damp = 1.0 + k.chi * dd * s.inv_w[i];
  if (!(damp > 0)) return 0.0;
  return k.kappa * (1.5 * sq * dd * damp - d * sq * k.chi * a * s.inv_w[i]);
}
// Mindlin: the tangential force of foot i on the body (per unit mass), given its normal
// force n, at the local time whose sine and cosine are sn, cs: the spring's while it
// holds, Coulomb's at the cone while it slides.
inline double tangential_force_of(const K& k, const Segment& s, const Vec& x, int i, double n, double sn,
                                  double cs) {
  if (!s.on[i]) return 0.0;
  return s.slide[i] == 0 ? -k.kt[i] * spring_of(s, x, i, sn, cs) : -s.slide[i] * k.friction * n;
}

// dx/dt at local time t: heave and pitch under gravity and the Hertz forces, and the
// forces themselves (the impulse states); with the Mindlin spring also the surge under
// the tangential forces and the load, their moment, and the springs: D_i' = s_i - h_i' = X' + d_i theta'
// while holding; while sliding delta_i = sigma_i mu N_i / k_t, not integrated
// (tangential_displacement).
struct Rhs {
  const K& k;
  const Segment& s;
  void operator()(const Vec& x, Vec& dx, double t) const { eval(x, dx, std::sin(t), std::cos(t)); }
  // The same at the local time whose sine and cosine are sn, cs.
  void eval(const Vec& x, Vec& dx, double sn, double cs) const {
    double fy = 0, fp = 0;
    double n[max_feet] = {};
    for (int i = 0; i < max_feet; ++i) {
      double f = 0;
      if (i < k.feet) f = force_of(k, s, x, i, sn, cs);
      n[i] = f;
      dx[iJ(i)] = f;
      fy += f;
      fp += k.lever[i] * f;
    }
    dx[iY] = x[iV];
    dx[iV] = -k.G + fy;
    dx[iP] = x[iQ];
    if (!k.mindlin) {
      dx[iQ] = k.mu * fp;
      for (int c = iX; c < static_cast<int>(dx.size()); ++c) dx[c] = 0;
      return;
    }
    double fx = 0;
    for (int i = 0; i < k.feet; ++i) {
      const double ft = tangential_force_of(k, s, x, i, n[i], sn, cs);
      fx += ft;
      fp += k.depth[i] * ft;
    }
    dx[iQ] = k.mu * fp;
    dx[iX] = x[iU];
    dx[iU] = fx - k.load;
    for (int i = 0; i < max_feet; ++i) {
      dx[iD(i)] = dx[iS(i)] = 0;
      if (i >= k.feet || !s.on[i]) continue;
      if (s.slide[i] == 0) {
        dx[iD(i)] = x[iU] + k.depth[i] * x[iQ];  // slip_of less the tip's rate
      } else {
        // delta = sigma mu N / k_t, set when the foot sticks (integrating it would carry
        // N's d^(-1/2) second derivative into the step control)
        dx[iS(i)] = 1;
      }
    }
  }
};

}  // namespace compliant
}  // namespace gallop
