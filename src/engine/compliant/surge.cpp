// Coulomb friction on a compliant floor (surge.hpp): the friction events' functions and
// the grip decisions.
#include "surge.hpp"

namespace gallop::compliant {

SurgeTracker::Margin SurgeTracker::margin(const Vec& xt, double sn, double cs) const {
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
    const double r = rate(xt, sn, cs);
    for (int i = 0; i < kp->feet; ++i)
      if (on(i)) take(slip[i] * (r + tip_rate(i, sn, cs)), i, 0);
  }
  return m;
}

void SurgeTracker::rebase(const Vec& xt, double t) {
  const double sn = std::sin(t), cs = std::cos(t);
  x = position(xt, t, sn, cs);
  v = rate(xt, sn, cs);
  t_ref = t;
  for (int i = 0; i < kp->feet; ++i) J_ref[i] = xt[iJ(i)], IJ[i] = 0;
}

void SurgeTracker::decide(const Vec& xt, double t) {
  const double sn = std::sin(t), cs = std::cos(t), tol = 1e-12 * (1 + std::fabs(v));
  bool gripping = false;
  for (int i = 0; i < kp->feet; ++i) {
    if (!on(i)) {
      slip[i] = 0;
      continue;
    }
    const double s = v + tip_rate(i, sn, cs);
    if (std::fabs(s) > tol) slip[i] = s > 0 ? 1 : -1;
  }
  for (int i = 0; i < kp->feet; ++i) {
    if (!on(i) || slip[i] != 0) continue;
    if (std::fabs(v + tip_rate(i, sn, cs)) > tol) continue;
    if (gripping && same_tips()) continue;  // grips with the first, on the joint cone
    const double F = grip_force(xt, i, sn, cs);
    double cap = kp->friction * force_of(*kp, *seg, xt, i, sn, cs);
    if (same_tips())
      for (int j = i + 1; j < kp->feet; ++j)
        if (on(j) && slip[j] == 0) cap += kp->friction * force_of(*kp, *seg, xt, j, sn, cs);
    if (!gripping && std::fabs(F) <= cap) {  // (F = cap = 0: a contact just begun, at rest)
      gripping = true;
      v = -tip_rate(i, sn, cs);
    } else {
      slip[i] = F > 0 ? -1 : 1;
      fresh[i] = true;
      if (same_tips())
        for (int j = i + 1; j < kp->feet; ++j)
          if (on(j) && slip[j] == 0) slip[j] = slip[i], fresh[j] = true;
    }
  }
}

void SurgeTracker::clear_fresh(const Vec& xt, double t) {
  const double sn = std::sin(t), cs = std::cos(t);
  for (int i = 0; i < kp->feet; ++i) {
    if (!fresh[i]) continue;
    fresh[i] = false;
    if (!(margin(xt, sn, cs).value > 0)) fresh[i] = true;
  }
}

}  // namespace gallop::compliant
