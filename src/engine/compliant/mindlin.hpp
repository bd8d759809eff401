#pragma once
// Mindlin's tangential spring on a compliant floor (docs/compliant_engine.md, "Mindlin"):
// each indenting foot's tip is tied to its contact patch by a spring k_t (the
// simplified Hertz-Mindlin law of the DEM codes), its force capped by Coulomb's cone
// mu N. While the spring holds, delta' = s (the slip velocity of the tip; the state
// integrates D = delta - h, rhs.hpp); on the cap the
// patch slides with delta = sigma mu N / k_t. The functions whose first zero is a foot's
// next event, and the decisions at those events.
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "gallop/engine/laws/coulomb.hpp"
#include "rhs.hpp"

namespace gallop::compliant {

// Foot i's Coulomb cap as a spring displacement: mu N_i / k_t (dimensionless length).
inline double tangential_cap(const K& k, double normal_force, int i) { return k.friction * normal_force / k.kt[i]; }

// The gap's acceleration of foot j from the state's derivative: y'' + r_j p'' - u_j.
inline double gap_acceleration(const K& k, const Segment& s, const Vec& dx, int j, double sn, double cs) {
  return dx[iV] + k.lever[j] * dx[iQ] - (s.S[j] * sn + s.C[j] * cs);
}

// Foot i's margin in its mode (> 0 until its next event), given the state x and its
// derivative dx at local time t:
//   holding: cap - |delta|, the room left in the cone;
//   sliding: sigma s - cap', the patch's own slip rate sigma (s - delta') with
//            delta = sigma cap, which falls to zero when it sticks.
inline double tangential_margin(const K& k, const Segment& s, const Vec& x, const Vec& dx, int i, double sn,
                                double cs) {
  if (!s.on[i]) return std::numeric_limits<double>::infinity();
  if (s.slide[i] == 0) return tangential_cap(k, dx[iJ(i)], i) - std::fabs(spring_of(s, x, i, sn, cs));
  const double cap_rate = tangential_cap(k, force_rate_of(k, s, x, i, sn, cs, gap_acceleration(k, s, dx, i, sn, cs)), i);
  return s.slide[i] * slip_of(k, s, x, i, sn, cs) - cap_rate;
}

// Foot i's elastic displacement: the state's while it holds, the cone's edge while it slides.
inline double tangential_displacement(const K& k, const Segment& s, const Vec& x, int i, double sn, double cs) {
  if (!s.on[i]) return 0.0;
  if (s.slide[i] == 0) return spring_of(s, x, i, sn, cs);
  return s.slide[i] * tangential_cap(k, force_of(k, s, x, i, sn, cs), i);
}

// d/dt of tangential_margin, in closed form from the state, its derivative and the
// Hertz force's first and second derivatives (the sliding margin needs N'').
inline double tangential_margin_rate(const K& k, const Segment& s, const Vec& x, const Vec& dx, int i, double sn,
                                     double cs) {
  if (!s.on[i]) return 0.0;
  const auto gap_accel = [&](int j) { return gap_acceleration(k, s, dx, j, sn, cs); };
  const double n_rate = force_rate_of(k, s, x, i, sn, cs, gap_accel(i));
  if (s.slide[i] == 0) {
    const double slip = slip_of(k, s, x, i, sn, cs);
    return k.friction * n_rate / k.kt[i] - (spring_of(s, x, i, sn, cs) >= 0 ? slip : -slip);
  }
  // slip' = X'' + h_i'' + d_i p''
  const double slip_rate = dx[iU] - (s.TS[i] * sn + s.TC[i] * cs) + k.depth[i] * dx[iQ];
  // N'': the jerk of the gap from the forces' rates
  double fy_rate = 0, fp_rate = 0;
  for (int j = 0; j < k.feet; ++j) {
    if (!s.on[j]) continue;
    const double nj = j == i ? n_rate : force_rate_of(k, s, x, j, sn, cs, gap_accel(j));
    const double tj = s.slide[j] == 0 ? -k.kt[j] * slip_of(k, s, x, j, sn, cs) : -s.slide[j] * k.friction * nj;
    fy_rate += nj;
    fp_rate += k.lever[j] * nj + k.depth[j] * tj;
  }
  const double d = -gap_of(k, s, x, i, sn, cs);
  double n_accel = 0;
  if (d > 0 && dx[iJ(i)] > 0) {
    const double d1 = -rate_of(k, s, x, i, sn, cs), d2 = -gap_accel(i);
    const double d3 = -(fy_rate + k.lever[i] * k.mu * fp_rate - (s.S[i] * cs - s.C[i] * sn));
    const double sq = std::sqrt(d), cw = k.chi * s.inv_w[i], damp = 1.0 + cw * d1;
    n_accel = k.kappa * (0.75 / sq * d1 * d1 * damp + 1.5 * sq * d2 * damp + 3.0 * sq * d1 * cw * d2 + d * sq * cw * d3);
  }
  return s.slide[i] * slip_rate - k.friction * n_accel / k.kt[i];
}

// The mode of foot i's spring just after an event, and its displacement; `fresh`: its new
// margin starts at zero (not an event until it has risen).
struct TangentialMode {
  std::int8_t slide = 0;
  double delta = 0;
  bool fresh = false;
};

// At an onset: no load, no displacement; the patch slides the way the tip slips unless
// the slip is zero (Coulomb's tolerance), when it holds.
inline TangentialMode onset_mode(const K& k, const Segment& s, const Vec& x, int i, double sn, double cs) {
  const double slip = slip_of(k, s, x, i, sn, cs);
  const CoulombLaw law(1e-12 * (1 + std::fabs(x[iU])));
  if (law.zero_slip(slip)) return TangentialMode{0, 0.0, true};
  return TangentialMode{slip > 0 ? std::int8_t{1} : std::int8_t{-1}, 0.0, false};
}

// At the zero of foot i's margin (normal force n there): a holding spring that reached
// the cone slides the way it is stretched; a sliding patch whose slip rate vanished holds
// at the cone's edge, or, with no load to hold it (n = 0), slides back. sn, cs: sine
// and cosine of the event's local time; the mode's delta is delta's, not the state's D.
inline TangentialMode switched_mode(const K& k, const Segment& s, const Vec& x, int i, double n, double sn, double cs) {
  const double cap = tangential_cap(k, n, i);
  if (s.slide[i] == 0) {
    const std::int8_t sigma = spring_of(s, x, i, sn, cs) >= 0 ? std::int8_t{1} : std::int8_t{-1};
    // The cone the law checks: the spring's force against mu N, exactly at its edge here.
    return TangentialMode{sigma, sigma * cap, true};
  }
  if (cone_verdict(k.kt[i] * s.slide[i] * cap, k.friction * n).holds() && n > 0)
    return TangentialMode{0, s.slide[i] * cap, true};
  return TangentialMode{static_cast<std::int8_t>(-s.slide[i]), 0.0, true};
}

}  // namespace gallop::compliant
