#pragma once
// Internal to the Odeint cross-check (odeint_rigid.cpp): its contact laws in the
// integrator's dimensionless units (odeint_rigid.hpp's Scales). W = 1 + kappa r r^T maps
// impulses (or contact forces) at the feet to changes of the feet's gap rates (or gap
// accelerations); both laws are linear complementarity problems, solved by enumerating
// the active sets.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "gallop/engine/reference/odeint_rigid.hpp"

namespace gallop::odeint_detail {

using Pair = std::array<double, max_feet>;
using Scales = OdeintRigid::Scales;

inline double wmat(const Scales& sc, int i, int j) { return 1.0 + sc.kappa * sc.lever[i] * sc.lever[j]; }

// Solve W_SS x_S = b_S on the active set `mask` (bit i = foot i); x is 0 off the set.
inline bool solve_active(const Scales& sc, unsigned mask, const Pair& b, Pair& x) {
  x = {0.0, 0.0};
  if (mask == 1u || mask == 2u) {
    const int i = mask == 1u ? 0 : 1;
    x[i] = b[i] / wmat(sc, i, i);
    return true;
  }
  if (mask == 3u) {
    const double a = wmat(sc, 0, 0), c = wmat(sc, 0, 1), d = wmat(sc, 1, 1);
    const double det = a * d - c * c;
    if (!(det > 1e-12 * a * d)) return false;  // heave-only: both feet move the body alike
    x[0] = (d * b[0] - c * b[1]) / det;
    x[1] = (a * b[1] - c * b[0]) / det;
  }
  return true;
}

inline constexpr unsigned mask_order[] = {3u, 1u, 2u, 0u};

// Newton impact of the feet in `cand`: impulses pi >= 0 with v+ = v- + W pi,
// v+_j + e_j v-_j >= 0 and pi_j (v+_j + e_j v-_j) = 0, by enumerating active sets (the
// first feasible one; W is a P-matrix with pitch, and in heave-only runs every feasible
// set gives the same motion). Falls back to the least-violating set.
struct ImpactSolution {
  Pair impulse{};
  Pair vplus{};
};

inline ImpactSolution impact_lcp(const Scales& sc, unsigned cand, const Pair& vm, const Pair& e) {
  double scale = 0;
  for (int i = 0; i < max_feet; ++i)
    if (cand & (1u << i)) scale = std::max(scale, std::abs(vm[i]));
  const double tol = 1e-12 * scale + 1e-300;
  ImpactSolution best;
  double best_violation = std::numeric_limits<double>::infinity();
  for (unsigned mask : mask_order) {
    if (mask & ~cand) continue;
    Pair b{};
    for (int i = 0; i < max_feet; ++i)
      if (mask & (1u << i)) b[i] = -(1.0 + e[i]) * vm[i];
    Pair pi;
    if (!solve_active(sc, mask, b, pi)) continue;
    double violation = 0;
    Pair vp{};
    for (int j = 0; j < max_feet; ++j) {
      if (!(cand & (1u << j))) continue;
      vp[j] = vm[j];
      for (int k = 0; k < max_feet; ++k) vp[j] += wmat(sc, j, k) * pi[k];
      if (mask & (1u << j))
        violation = std::max(violation, -pi[j]);
      else
        violation = std::max(violation, -(vp[j] + e[j] * vm[j]));
    }
    if (violation < best_violation) {
      best_violation = violation;
      best.impulse = pi;
      best.vplus = vp;
    }
    if (violation <= tol) break;
  }
  return best;
}

// Contact forces (as accelerations) of the feet in `cand`, all held at g = g' = 0:
// f >= 0 and gap acceleration a = -b + W f >= 0, complementary, b_i = G - u_i''.
// `margin` is the force a foot must carry to count as held. Returns the active set.
inline unsigned force_lcp(const Scales& sc, unsigned cand, const Pair& b, double margin, Pair& f) {
  for (unsigned mask : mask_order) {
    if (mask & ~cand) continue;
    Pair x;
    if (!solve_active(sc, mask, b, x)) continue;
    bool ok = true;
    for (int j = 0; j < max_feet && ok; ++j) {
      if (!(cand & (1u << j))) continue;
      if (mask & (1u << j)) {
        ok = x[j] > margin;
      } else {
        double a = -b[j];
        for (int k = 0; k < max_feet; ++k) a += wmat(sc, j, k) * x[k];
        ok = a >= -margin;
      }
    }
    if (ok) {
      f = x;
      return mask;
    }
  }
  f = {0.0, 0.0};
  return 0u;
}

}  // namespace gallop::odeint_detail
