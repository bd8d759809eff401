#pragma once
// The contact laws of the rigid engine (model.md s.3), separate from the smooth
// dynamics and the gap functions (the Siconos split): Newton's impact law for one
// contact, and the contact problem of up to two contacts as a small linear
// complementarity problem (LCP) solved by enumerating active sets.
//
// With W the Delassus matrix of the contacts (W_ij = 1/m + r_i r_j / I_G, heave-only
// W_ij = 1/m), the two-contact Newton impact is: find impulses P >= 0 with
//
//     w = (1 + e) v- + W P >= 0,   P_i w_i = 0   (w_i = v+_i + e v-_i),
//
// i.e. every post-impact rate is at least -e times its pre-impact rate and a contact
// carries an impulse only where that holds with equality. A sticking contact takes
// part with v- = 0. The same LCP, at acceleration level (b = free gap accelerations,
// z = normal forces), decides which contacts stay stuck.
//
// Everything here is header-only, allocation-free and exception-free.
#include <array>
#include <cmath>

#include "gallop/engine/event.hpp"

namespace gallop {

// Slack of the contact problems, relative to the largest right-hand side: well above
// the rounding of a 2x2 solve, far below any physical rate or force.
inline constexpr double lcp_relative_tolerance = 1e-12;

// Delassus (contact compliance) matrix of up to max_feet contacts.
struct Delassus {
  int n = 0;
  double w[max_feet][max_feet] = {};
};

// Delassus matrix of feet with levers r (ignored, like the inertia, when !pitch).
inline Delassus make_delassus(int n, double mass, double inertia, const double* lever, bool pitch) {
  Delassus d;
  d.n = n;
  double invI = pitch ? 1.0 / inertia : 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) d.w[i][j] = 1.0 / mass + (pitch ? lever[i] * lever[j] * invI : 0.0);
  return d;
}

// Single-contact Newton impact: the impulse that turns gap rate v- (< 0) into -e v-,
// for a contact of Delassus coefficient w = 1/m_eff.
inline double newton_impulse(double rate_before, double restitution, double w) {
  return -(1.0 + restitution) * rate_before / w;
}

struct LcpSolution {
  std::array<double, max_feet> z{};  // impulses (or forces), >= 0
  std::array<double, max_feet> w{};  // b + W z, >= 0
  unsigned active = 0;               // bit i: z_i may be > 0 (w_i = 0)
  bool solved = false;               // false: no active set met the conditions within tolerance
};

namespace detail {
// Solve W_AA z_A = -b_A for the contacts in `mask`. A rank-one 2x2 block (heave-only:
// every entry 1/m) is solved by its pseudo-inverse when consistent. Returns false when
// singular and inconsistent.
inline bool solve_block(const Delassus& W, const std::array<double, max_feet>& b, unsigned mask,
                        std::array<double, max_feet>& z) {
  z = {};
  if (mask == 0) return true;
  if (mask == 1u || mask == 2u) {
    int i = mask == 1u ? 0 : 1;
    z[i] = -b[i] / W.w[i][i];
    return true;
  }
  double a = W.w[0][0], c = W.w[0][1], d = W.w[1][1];
  double det = a * d - c * W.w[1][0];
  if (det > 1e-12 * a * d) {
    z[0] = -(d * b[0] - c * b[1]) / det;
    z[1] = -(a * b[1] - W.w[1][0] * b[0]) / det;
    return true;
  }
  // Rank one: W = (a + d) v v^T, v = (sqrt(a), sign(c) sqrt(d)) / sqrt(a + d).
  double lam = a + d;
  double v0 = std::sqrt(a / lam), v1 = (c >= 0 ? 1.0 : -1.0) * std::sqrt(d / lam);
  double proj = (v0 * b[0] + v1 * b[1]) / lam;
  z[0] = -v0 * proj;
  z[1] = -v1 * proj;
  double r0 = b[0] + a * z[0] + c * z[1], r1 = b[1] + W.w[1][0] * z[0] + d * z[1];
  double scale = std::fabs(b[0]) + std::fabs(b[1]);
  return std::fabs(r0) + std::fabs(r1) <= 1e-9 * scale;
}
}  // namespace detail

// Find z >= 0 with w = b + W z >= 0 and z_i w_i = 0, enumerating the active sets in the
// order {}, {0}, {1}, {0,1} ({}, {0,1}, {0}, {1} for a singular W; restricted to the contacts in `contacts`; the others get
// z = 0 and are left out of the conditions). `tol` is the absolute slack on z and w.
// W positive definite: the solution is unique (W is a P-matrix).
inline LcpSolution solve_lcp(const Delassus& W, const std::array<double, max_feet>& b, unsigned contacts,
                             double tol) {
  LcpSolution best;
  double best_violation = INFINITY;
  // A singular W (heave-only: both feet act on the same coordinate) leaves the split of
  // the impulse between the feet undetermined (the body's motion is not): try the
  // two-contact set first, whose pseudo-inverse solution is the minimum-norm, even split.
  const bool singular = W.n == 2 && W.w[0][0] * W.w[1][1] - W.w[0][1] * W.w[1][0] <= 1e-12 * W.w[0][0] * W.w[1][1];
  unsigned order[4] = {0u, 1u, 2u, 3u};
  if (singular) {
    order[1] = 3u;
    order[2] = 1u;
    order[3] = 2u;
  }
  for (unsigned A : order) {
    if ((A & ~contacts) != 0) continue;
    std::array<double, max_feet> z{};
    if (!detail::solve_block(W, b, A, z)) continue;
    double violation = 0;
    std::array<double, max_feet> w{};
    for (int i = 0; i < W.n; ++i) {
      if (!(contacts >> i & 1u)) continue;
      w[i] = b[i];
      for (int j = 0; j < W.n; ++j) w[i] += W.w[i][j] * z[j];
      if (A >> i & 1u) {
        violation = std::fmax(violation, -z[i]);
        w[i] = 0;
      } else {
        violation = std::fmax(violation, -w[i]);
      }
    }
    if (violation <= tol) {
      LcpSolution s;
      for (int i = 0; i < W.n; ++i) s.z[i] = std::fmax(z[i], 0.0);
      s.w = w;
      s.active = A;
      s.solved = true;
      return s;
    }
    if (violation < best_violation) {
      best_violation = violation;
      for (int i = 0; i < W.n; ++i) best.z[i] = std::fmax(z[i], 0.0);
      best.w = w;
      best.active = A;
    }
  }
  return best;
}

struct ImpactSolution {
  std::array<double, max_feet> impulse{};     // P_i >= 0, N s
  std::array<double, max_feet> rate_after{};  // v+_i
  unsigned active = 0;                        // contacts that took an impulse
  bool solved = false;
};

// Newton impact of the contacts in `contacts` with pre-impact gap rates v- (a
// sticking contact enters with v- = 0): the LCP above with b = (1 + e) v-. A contact
// that is on the floor but not approaching it (v- >= 0: sticking, or just bounced) is
// held to v+ >= 0 instead (b = v-): restitution acts on approach velocities only.
inline ImpactSolution newton_impact(const Delassus& W, const std::array<double, max_feet>& rate_before,
                                    unsigned contacts, double restitution) {
  std::array<double, max_feet> b{};
  double scale = 0;
  for (int i = 0; i < W.n; ++i)
    if (contacts >> i & 1u) {
      b[i] = (rate_before[i] < 0 ? 1.0 + restitution : 1.0) * rate_before[i];
      scale = std::fmax(scale, std::fabs(b[i]));
    }
  LcpSolution s = solve_lcp(W, b, contacts, lcp_relative_tolerance * scale);
  ImpactSolution out;
  out.impulse = s.z;
  out.active = s.active;
  out.solved = s.solved;
  for (int i = 0; i < W.n; ++i) {
    double v = rate_before[i];
    for (int j = 0; j < W.n; ++j) v += W.w[i][j] * s.z[j];
    out.rate_after[i] = v;
  }
  return out;
}

}  // namespace gallop
