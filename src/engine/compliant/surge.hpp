#pragma once
// Coulomb friction on a compliant floor, heave-only (docs/compliant_engine.md,
// "Friction"): the surge rides the integration as a passenger of the normal forces, its
// friction events located on the dense output, so the integration itself (steps,
// events) is the same with or without friction.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "gallop/design/errors.hpp"
#include "rhs.hpp"

namespace gallop::compliant {

// While the feet of the contact slide (directions sigma_i), X'' = -mu sum sigma_i F_i - P
// (P the load, dimensionless):
//     X'(t) = X'_ref - mu sum sigma_i (J_i(t) - J_i,ref) - P (t - t_ref),
//     X(t)  = X_ref + X'_ref (t - t_ref) - mu sum sigma_i (int_ref^t J_i - J_i,ref (t - t_ref))
//             - P (t - t_ref)^2 / 2,
// J the impulse states; while foot g grips, X' = -h_g'.
struct SurgeTracker {
  const K* kp;
  const Segment* seg = nullptr;
  double x = 0, v = 0;                   // X / length, X' / (length omega)
  std::array<std::int8_t, max_feet> slip{};
  double t_ref = 0, t_last = 0;          // the reference time of the formulas, the last time checked
  double J_ref[max_feet] = {};
  double IJ[max_feet] = {};              // int of J_i from t_ref to t_last
  double slid[max_feet] = {};            // dimensionless time each foot slid since the advance began
  bool fresh[max_feet] = {};             // its function starts at zero here: not an event until it rises

  bool on(int i) const { return seg->on[i]; }
  double tip_rate(int i, double sn, double cs) const { return seg->TS[i] * cs - seg->TC[i] * sn; }
  double tip_pos(int i, double sn, double cs) const { return seg->TS[i] * sn + seg->TC[i] * cs; }
  int grip() const {
    if (!(kp->friction > 0)) return -1;
    for (int i = 0; i < kp->feet; ++i)
      if (on(i) && slip[i] == 0) return i;
    return -1;
  }
  double rate(const Vec& xt, double t, double sn, double cs) const {
    const int g = grip();
    if (g >= 0) return -tip_rate(g, sn, cs);
    double r = v - kp->load * (t - t_ref);
    for (int i = 0; i < kp->feet; ++i)
      if (on(i)) r -= kp->friction * slip[i] * (xt[iJ(i)] - J_ref[i]);
    return r;
  }
  double position(const Vec& xt, double t, double sn, double cs) const {
    const int g = grip();
    if (g >= 0) return x - (tip_pos(g, sn, cs) - tip_pos(g, std::sin(t_ref), std::cos(t_ref)));
    double p = x + (t - t_ref) * (v - 0.5 * kp->load * (t - t_ref));
    for (int i = 0; i < kp->feet; ++i)
      if (on(i)) p -= kp->friction * slip[i] * (IJ[i] - J_ref[i] * (t - t_ref));
    (void)xt;
    return p;
  }
  // The force foot g needs to grip (dimensionless, per unit mass), the others sliding,
  // against the load.
  double grip_force(const Vec& xt, int g, double sn, double cs) const {
    double F = tip_pos(g, sn, cs) + kp->load;  // -h_g'' = h_g
    for (int j = 0; j < kp->feet; ++j)
      if (j != g && on(j) && slip[j] != 0) F += kp->friction * slip[j] * force_of(*kp, *seg, xt, j, sn, cs);
    return F;
  }
  // The cone of the gripping feet: foot g's, and a second foot's whose tip moves as g's
  // does (the same_tips case: both grip together, the load shared).
  double grip_cap(const Vec& xt, double sn, double cs) const {
    double cap = 0;
    for (int j = 0; j < kp->feet; ++j)
      if (on(j) && slip[j] == 0) cap += kp->friction * force_of(*kp, *seg, xt, j, sn, cs);
    return cap;
  }
  bool same_tips() const {
    return kp->feet == 2 && seg->TS[0] == seg->TS[1] && seg->TC[0] == seg->TC[1];
  }
  // The smallest of the functions whose first zero is the next friction event (> 0: none
  // yet), the foot it belongs to and, for a cone exit, the way the foot then slides.
  struct Margin {
    double value = std::numeric_limits<double>::infinity();
    int foot = -1;
    std::int8_t breakaway = 0;
  };
  Margin margin(const Vec& xt, double t, double sn, double cs) const;
  // New reference at t: the formulas restart from the surge there.
  void rebase(const Vec& xt, double t);
  // The feet in contact at t: their slip directions and which grips, by the Coulomb law
  // (laws/coulomb.hpp); a gripping foot sets the surge velocity to its tip's.
  void decide(const Vec& xt, double t);
  // Sliding time and int J from t_last to t (the position() of t needs it).
  template <class Dense>
  void accrue(double t, const Dense& dense) {
    if (!(t > t_last)) return;
    const double half = 0.5 * (t - t_last), mid = 0.5 * (t + t_last), off = half * std::sqrt(0.6);
    const double node[3] = {mid - off, mid, mid + off}, weight[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
    Vec xg;
    for (int q = 0; q < 3; ++q) {
      dense(node[q], xg);
      for (int i = 0; i < kp->feet; ++i) IJ[i] += half * weight[q] * xg[iJ(i)];
    }
    for (int i = 0; i < kp->feet; ++i)
      if (on(i) && slip[i] != 0) slid[i] += t - t_last;
    t_last = t;
  }
  // Carry the surge to local time t (state xt there), locating every friction event in
  // (t_last, t] on the dense output `dense(t, out)`.
  template <class Dense>
  void track_to(double t, const Vec& xt, const Dense& dense) {
    if (!(t > t_last)) return;
    Vec xm;
    for (int events = 0; events < 64; ++events) {
      const Margin m = margin(xt, t, std::sin(t), std::cos(t));
      if (m.value > 0) {
        clear_fresh(xt, t);
        accrue(t, dense);
        return;
      }
      double lo = t_last, hi = t;
      for (int it = 0; it < 100 && hi - lo > 1e-15 * (1 + hi); ++it) {
        const double mid = 0.5 * (lo + hi);
        dense(mid, xm);
        (margin(xm, mid, std::sin(mid), std::cos(mid)).value > 0 ? lo : hi) = mid;
      }
      dense(hi, xm);
      const Margin at = margin(xm, hi, std::sin(hi), std::cos(hi));
      const int foot = at.foot >= 0 ? at.foot : m.foot;
      const std::int8_t dir = at.foot >= 0 ? at.breakaway : m.breakaway;
      accrue(hi, dense);
      rebase(xm, hi);
      for (int i = 0; i < kp->feet; ++i) fresh[i] = false;
      if (dir != 0) {
        // a cone exit: the gripping feet slide the way the missing force says
        for (int i = 0; i < kp->feet; ++i)
          if (on(i) && slip[i] == 0) slip[i] = dir, fresh[i] = true;
      } else {
        slip[foot] = 0;  // a slip zero: grips or reverses
        decide(xm, hi);
      }
    }
    throw NumericalError("compliant engine: more than 64 friction events within one sample interval");
  }
  // A fresh function that has risen above zero at t is live again (the others are > 0
  // there, so a non-positive margin without it excluded is its own).
  void clear_fresh(const Vec& xt, double t);
};

}  // namespace gallop::compliant
