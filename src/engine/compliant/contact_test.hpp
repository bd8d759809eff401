#pragma once
// The contact search's certified test (docs/compliant_engine.md, "Event location"): on
// each Dormand-Prince step the body part of a foot's gap is the dense output's quintic,
// whose fourth derivative bounds the gap's between samples, whatever the Hertz forces did.
#include <algorithm>
#include <cmath>

#include "rhs.hpp"
#include "hermite.hpp"

namespace gallop::compliant {

// The quintics of one step [t0, t0 + dt], per foot.
struct StepPoly {
  double t0 = 0, dt = 1;
  double c[max_feet][6] = {};    // q_i(s) = sum_n c[i][n] s^n
  double m2[max_feet] = {};      // bound on |q_i''| over the step (per unit time^2)
  double round[max_feet] = {};   // rounding allowance of fitting and evaluating q_i
  double offset[max_feet] = {};  // added to the certified value (a divided foot's start)
};

// Fit the step's quintics from the states at its ends (x0, x1) and at the nodes
// s = K::fit_at / K::fit_of (xa, xb): six conditions per foot.
void fit_step(const K& k, StepPoly& sp, double t0, double t1, const Vec& x0, const Vec& xa, const Vec& xb,
              const Vec& x1);

// The certified value of foot i (as searched: the gap free, the indentation indenting).
inline Point cert_point(const StepPoly& sp, const Segment& seg, int i, double t, double sn, double cs) {
  const double s = (t - sp.t0) / sp.dt;
  const double* c = sp.c[i];
  const double q = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
  const double dq = (c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))) / sp.dt;
  const double g = q + seg.S[i] * sn + seg.C[i] * cs, r = dq + seg.S[i] * cs - seg.C[i] * sn;
  return seg.on[i] ? Point{t, sp.offset[i] - g, -r} : Point{t, sp.offset[i] + g, r};
}

// A search node during contact: the sampled Point the search brackets and locates on
// (calc_state with the state's own rate, a divided value for a foot whose event is at
// 0, as before) and the certified one from the step's quintic.
struct ContactNode {
  Point s, c;
};
inline const Point& sampled(const ContactNode& n) { return n.s; }

struct ContactTest {
  const StepPoly& sp;
  const Segment& seg;
  int i;
  double A;           // the foot's amplitude: |u_i''''|, |u_i''| <= A
  double sampled_B4;  // the feet-only bound of the sampled test
  double slack, h_min, graze;
  int max_depth;

  // B4 w^4 / 384 on [ta, tb], B4 from the bound above.
  double bound(double ta, double tb) const {
    const double* c = sp.c[i];
    const double fa = 24 * c[4] + 120 * c[5] * ((ta - sp.t0) / sp.dt);
    const double fb = 24 * c[4] + 120 * c[5] * ((tb - sp.t0) / sp.dt);
    const double dt2 = sp.dt * sp.dt, w = tb - ta;
    return (std::max(std::fabs(fa), std::fabs(fb)) / (dt2 * dt2) + A) * (w * w * w * w / 384.0);
  }
  double beta(double ta, double tb) const { return bound(ta, tb) + slack + sp.round[i]; }
  // No zero of the certified value on (a, b]: with M2 >= |v''| on the step, v is within
  // M2 w^2 / 8 of its chord (the common case, cheap); or its Hermite interpolant clears
  // the bound; or it rises from a >= 0, v(t) >= v(a) + v'(a) (t - a) - M2 (t - a)^2 / 2 > 0
  // up to a + v'(a) / M2, and the interpolant clears the rest.
  bool certified(const Point& a, const Point& b) const {
    const double w = b.t - a.t, M2 = sp.m2[i] + A, allowance = slack + sp.round[i];
    if (std::min(a.v, b.v) - M2 * w * w / 8 - allowance > 0) return true;
    double where;
    if (hermite_min(a, b, where) - beta(a.t, b.t) > 0) return true;
    if (!(a.v >= 0 && a.d > 0)) return false;
    const double tc = a.t + a.d / M2;
    if (!(tc < b.t)) return true;
    if (!(tc > a.t)) return false;
    const Point m = cert_point(sp, seg, i, tc, std::sin(tc), std::cos(tc));
    return hermite_min(m, b, where) - beta(tc, b.t) > 0;
  }
  // The sampled test first: where the certified one has nothing to add, the search path,
  // and so every event it locates, stays where it was.
  bool clears(const ContactNode& a, const ContactNode& b, double hmin) const {
    const double w = b.s.t - a.s.t;
    return hmin - (sampled_B4 * w * w * w * w / 384.0 + slack) > 0 && certified(a.c, b.c);
  }
  // Finest once finest_search_periods wide with the bound below graze_tolerance.
  Stop stop(const ContactNode& a, const ContactNode& b, int depth) const {
    const double ta = a.s.t, tb = b.s.t, tm = 0.5 * (ta + tb);
    if (depth >= max_depth || !(tm > ta && tm < tb)) return Stop::must;
    return (tb - ta <= h_min && bound(ta, tb) <= graze) ? Stop::finest : Stop::refine;
  }
  double lowest(const ContactNode& a, const ContactNode& b) const {
    double where;
    hermite_min(a.c, b.c, where);
    return where;
  }
  bool one_crossing(const ContactNode& a, const ContactNode& b) const {
    return !dips_and_returns(a.c, b.c, beta(a.c.t, b.c.t));
  }
};

}  // namespace gallop::compliant
