// Coulomb friction on a compliant floor (surge.hpp): the friction events' functions, and
// the grip decision by the Coulomb law (laws/coulomb.hpp).
#include "surge.hpp"

#include "gallop/engine/laws/coulomb.hpp"

namespace gallop::compliant {

SurgeTracker::Margin SurgeTracker::margin(const Vec& xt, double t, double sn, double cs) const {
  Margin m;
  // A fresh slip function starts at zero; it is excluded while within rounding of it,
  // so that a direction decided wrongly at a degenerate instant is still corrected.
  auto take = [&](double value, int foot, std::int8_t dir) {
    if (fresh[foot] && !(value > 0) && value > -1e-9 * (1 + std::fabs(v))) return;
    if (value < m.value) m = Margin{value, foot, dir};
  };
  const int g = grip();
  if (g >= 0) {
    const double F = grip_force(xt, g, sn, cs), cap = grip_cap(xt, sn, cs);
    take(cap - F, g, -1);
    take(cap + F, g, 1);
    for (int j = 0; j < kp->feet; ++j)
      if (j != g && on(j) && slip[j] != 0) take(slip[j] * (tip_rate(j, sn, cs) - tip_rate(g, sn, cs)), j, 0);
  } else {
    const double r = rate(xt, t, sn, cs);
    for (int i = 0; i < kp->feet; ++i)
      if (on(i)) take(slip[i] * (r + tip_rate(i, sn, cs)), i, 0);
  }
  return m;
}

void SurgeTracker::rebase(const Vec& xt, double t) {
  const double sn = std::sin(t), cs = std::cos(t);
  x = position(xt, t, sn, cs);
  v = rate(xt, t, sn, cs);
  t_ref = t;
  for (int i = 0; i < kp->feet; ++i) J_ref[i] = xt[iJ(i)], IJ[i] = 0;
}

void SurgeTracker::decide(const Vec& xt, double t) {
  const double sn = std::sin(t), cs = std::cos(t);
  const CoulombLaw law(1e-12 * (1 + std::fabs(v)));  // dimensionless slip, relative to the surge's
  ContactSlips at;
  at.feet = kp->feet;
  for (int i = 0; i < kp->feet; ++i) {
    if (!on(i)) {
      slip[i] = 0;
      continue;
    }
    at.stuck |= 1u << i;
    at.slip[i] = v + tip_rate(i, sn, cs);
  }
  if (kp->feet == 2) at.parting = tip_pos(0, sn, cs) - tip_pos(1, sn, cs);  // h_1'' - h_0'' (h'' = -h)
  at.same_tips = same_tips();
  // Foot g's cone, the others sliding as p says (or gripping with it on the joint cone).
  const auto cone = [&](int g, const SlipPattern& p) {
    double F = tip_pos(g, sn, cs) + kp->load;  // -h_g'' = h_g; the load
    double cap = kp->friction * force_of(*kp, *seg, xt, g, sn, cs);
    for (int j = 0; j < kp->feet; ++j) {
      if (j == g || !on(j)) continue;
      if (p[j] != 0) F += kp->friction * p[j] * force_of(*kp, *seg, xt, j, sn, cs);
      else if (at.same_tips) cap += kp->friction * force_of(*kp, *seg, xt, j, sn, cs);
    }
    return cone_verdict(F, cap);
  };
  const SlipPattern before = slip;
  const CoulombDecision d = law.decide(at, slip, cone);
  if (d.grip >= 0) v = -tip_rate(d.grip, sn, cs);
  // A direction given at zero slip: its slip function starts at zero (see margin()).
  for (int i = 0; i < kp->feet; ++i)
    if (on(i) && before[i] == 0 && slip[i] != 0 && law.zero_slip(at.slip[i])) fresh[i] = true;
}

void SurgeTracker::clear_fresh(const Vec& xt, double t) {
  const double sn = std::sin(t), cs = std::cos(t);
  for (int i = 0; i < kp->feet; ++i) {
    if (!fresh[i]) continue;
    fresh[i] = false;
    if (!(margin(xt, t, sn, cs).value > 0)) fresh[i] = true;
  }
}

}  // namespace gallop::compliant
