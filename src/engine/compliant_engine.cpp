// The compliant-contact engine (compliant_engine.hpp): closed-form flight with a
// guaranteed onset search, Boost.Odeint Dormand-Prince 5(4) with dense output while a
// foot indents the floor, onsets and releases located by bisection on calc_state.
#include "gallop/engine/compliant_engine.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include <boost/numeric/odeint.hpp>

#include "gallop/design/design.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/engine/run.hpp"

namespace gallop {

// The integration code below reads the engine's private dimensionless constants.
struct CompliantKernel {
  using K = CompliantEngine::Constants;
};

namespace {

namespace odeint = boost::numeric::odeint;
using K = CompliantKernel::K;

constexpr double two_pi = 2.0 * std::numbers::pi;

// Dimensionless state: y, y', p, p' (p = theta lever_ref / length), then each foot's
// contact force integrated over local time (impulse / (m length omega)).
using Vec = std::array<double, 4 + max_feet>;
constexpr int iY = 0, iV = 1, iP = 2, iQ = 3;
constexpr int iJ(int i) { return 4 + i; }



// The feet's motion relative to a local time origin at phase phi0, and which feet
// indent the floor: u_i(tau) = S_i sin tau + C_i cos tau.
struct Segment {
  double S[max_feet] = {}, C[max_feet] = {};
  double TS[max_feet] = {}, TC[max_feet] = {};  // the tips' horizontal motion h_i = TS sin tau + TC cos tau
  bool on[max_feet] = {};
  double inv_w[max_feet] = {};  // 1 / (dimensionless approach speed)
};

Segment make_segment(const K& k, double phi0, const bool* on, const double* w) {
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

// ---------------------------------------------------------------------------------
// Coulomb friction on a compliant floor, heave-only (friction.hpp's model): the normal
// forces do not depend on the surge, so the surge rides along the integration. While the
// feet of the contact slide (directions sigma_i), X'' = -mu sum sigma_i F_i and so
//     X'(t) = X'_ref - mu sum sigma_i (J_i(t) - J_i,ref),
//     X(t)  = X_ref + X'_ref (t - t_ref) - mu sum sigma_i (int_ref^t J_i - J_i,ref (t - t_ref)),
// with J the impulse states, integrated by 3-point Gauss-Legendre per sample interval on
// the dense output (exact for its polynomial of degree <= 5): exact to the integration's
// tolerance, and the integration itself (steps, events) is the same with or without
// friction. While foot g grips, X' = -h_g'. A slip zero or a cone exit (the force
// foot g needs, -m h_g'' + mu sum_(j sliding) sigma_j F_j, leaving |.| <= mu F_g) is
// looked for at the samples and located by bisection on the dense output: located to
// the dense output's precision, seen at the samples' resolution (a slip that touches
// zero and returns between two samples is not).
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
  double rate(const Vec& xt, double sn, double cs) const {
    const int g = grip();
    if (g >= 0) return -tip_rate(g, sn, cs);
    double r = v;
    for (int i = 0; i < kp->feet; ++i)
      if (on(i)) r -= kp->friction * slip[i] * (xt[iJ(i)] - J_ref[i]);
    return r;
  }
  double position(const Vec& xt, double t, double sn, double cs) const {
    const int g = grip();
    if (g >= 0) return x - (tip_pos(g, sn, cs) - tip_pos(g, std::sin(t_ref), std::cos(t_ref)));
    double p = x + v * (t - t_ref);
    for (int i = 0; i < kp->feet; ++i)
      if (on(i)) p -= kp->friction * slip[i] * (IJ[i] - J_ref[i] * (t - t_ref));
    (void)xt;
    return p;
  }
  // The force foot g needs to grip (dimensionless, per unit mass), the others sliding.
  double grip_force(const Vec& xt, int g, double sn, double cs) const {
    double F = tip_pos(g, sn, cs);  // -h_g'' = h_g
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
  Margin margin(const Vec& xt, double sn, double cs) const {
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
  // New reference at t: the formulas restart from the surge there.
  void rebase(const Vec& xt, double t) {
    const double sn = std::sin(t), cs = std::cos(t);
    x = position(xt, t, sn, cs);
    v = rate(xt, sn, cs);
    t_ref = t;
    for (int i = 0; i < kp->feet; ++i) J_ref[i] = xt[iJ(i)], IJ[i] = 0;
  }
  // The feet in contact at t whose direction is open: a clear slip slides its way; zero
  // slip grips if the cone holds (one foot at most), else slides as the missing force says.
  void decide(const Vec& xt, double t) {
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
      const Margin m = margin(xt, std::sin(t), std::cos(t));
      if (m.value > 0) {
        clear_fresh(xt, t);
        accrue(t, dense);
        return;
      }
      double lo = t_last, hi = t;
      for (int it = 0; it < 100 && hi - lo > 1e-15 * (1 + hi); ++it) {
        const double mid = 0.5 * (lo + hi);
        dense(mid, xm);
        (margin(xm, std::sin(mid), std::cos(mid)).value > 0 ? lo : hi) = mid;
      }
      dense(hi, xm);
      const Margin at = margin(xm, std::sin(hi), std::cos(hi));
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
  void clear_fresh(const Vec& xt, double t) {
    const double sn = std::sin(t), cs = std::cos(t);
    for (int i = 0; i < kp->feet; ++i) {
      if (!fresh[i]) continue;
      fresh[i] = false;
      if (!(margin(xt, sn, cs).value > 0)) fresh[i] = true;
    }
  }
};

// ---------------------------------------------------------------------------------
// Tangent vectors (compliant_engine.hpp, "Tangent vectors"), dimensionless like the
// state: rows y, y', p, p', then each foot's approach speed w; a column per vector.
using Tangent = Eigen::Matrix<double, 4 + max_feet, 4>;
constexpr int iW(int i) { return 4 + i; }

// The Hertz forces' derivatives at (x, t): df_i = -a_i (dy + l_i dp) - b_i (dy' + l_i dp') + c_i dw_i.
struct ForceGradient {
  double a[max_feet] = {}, b[max_feet] = {}, c[max_feet] = {};
};

ForceGradient force_gradient(const K& k, const Segment& s, const Vec& x, double sn, double cs) {
  ForceGradient g;
  for (int i = 0; i < k.feet; ++i) {
    if (!s.on[i]) continue;
    const double d = -gap_of(k, s, x, i, sn, cs);
    if (!(d > 0)) continue;
    const double r = rate_of(k, s, x, i, sn, cs), damping = 1.0 - k.chi * r * s.inv_w[i];
    if (!(damping > 0)) continue;  // force_of clamps the force at 0 here: no gradient
    const double root = std::sqrt(d), d15 = d * root;
    g.a[i] = 1.5 * k.kappa * root * damping;
    g.b[i] = k.kappa * d15 * k.chi * s.inv_w[i];
    g.c[i] = k.kappa * d15 * k.chi * r * s.inv_w[i] * s.inv_w[i];
  }
  return g;
}

// X' = A(t) X, the variational equations of Rhs (the approach speeds are constant).
Tangent tangent_rate(const K& k, const ForceGradient& g, const Tangent& X, int columns) {
  Tangent dX = Tangent::Zero();
  for (int c = 0; c < columns; ++c) {
    double fy = 0, fp = 0;
    for (int i = 0; i < k.feet; ++i) {
      const double l = k.lever[i];
      const double df = -g.a[i] * (X(iY, c) + l * X(iP, c)) - g.b[i] * (X(iV, c) + l * X(iQ, c)) + g.c[i] * X(iW(i), c);
      fy += df;
      fp += l * df;
    }
    dX(iY, c) = X(iV, c);
    dX(iV, c) = fy;
    dX(iP, c) = X(iQ, c);
    dX(iQ, c) = k.mu * fp;
  }
  return dX;
}

// One classical Runge-Kutta step of h, A(t) given at the start, the midpoint and the end.
void tangent_rk4(const K& k, Tangent& X, int columns, double h, const ForceGradient& ga, const ForceGradient& gm,
                 const ForceGradient& gb) {
  const Tangent k1 = tangent_rate(k, ga, X, columns);
  const Tangent k2 = tangent_rate(k, gm, X + (0.5 * h) * k1, columns);
  const Tangent k3 = tangent_rate(k, gm, X + (0.5 * h) * k2, columns);
  const Tangent k4 = tangent_rate(k, gb, X + h * k3, columns);
  X += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// ---------------------------------------------------------------------------------
// First root of a smooth function sampled as Points (value and derivative), with a test
// that can exclude a root between two of them: between two points a function with
// |f''''| <= B4 is within B4 w^4 / 384 of its cubic Hermite interpolant.

struct Point {
  double t, v, d;  // time, value, derivative
};
inline const Point& sampled(const Point& p) { return p; }

// The cubic Hermite interpolant on [a, b] as H(s) = ((A s + B) s + C) s + D, s in [0, 1],
// and its critical points in (0, 1) (roots of H'(s) = 3A s^2 + 2B s + C).
struct Hermite {
  double A, B, C, D;
  double s[2] = {};
  int n = 0;
  Hermite(const Point& a, const Point& b) {
    const double w = b.t - a.t;
    D = a.v, C = w * a.d;
    B = 3 * (b.v - a.v) - w * (2 * a.d + b.d);
    A = 2 * (a.v - b.v) + w * (a.d + b.d);
    const double qa = 3 * A, qb = 2 * B, qc = C;
    double roots[2];
    int m = 0;
    if (std::fabs(qa) < 1e-300) {
      if (std::fabs(qb) > 0) roots[m++] = -qc / qb;
    } else {
      const double disc = qb * qb - 4 * qa * qc;
      if (disc >= 0) {
        const double sq = std::sqrt(disc);
        const double q = -0.5 * (qb + (qb >= 0 ? sq : -sq));
        roots[m++] = q / qa;
        if (q != 0) roots[m++] = qc / q;
      }
    }
    for (int j = 0; j < m; ++j)
      if (roots[j] > 0 && roots[j] < 1) s[n++] = roots[j];
  }
  double at(double x) const { return ((A * x + B) * x + C) * x + D; }
  bool minimum(double x) const { return 6 * A * x + 2 * B > 0; }
};

// Minimum of the cubic Hermite interpolant on [a, b] and where it is (interior or end).
double hermite_min(const Point& a, const Point& b, double& where) {
  const Hermite h(a, b);
  double best = a.v;
  where = a.t;
  if (b.v < best) { best = b.v; where = b.t; }
  for (int j = 0; j < h.n; ++j) {
    const double v = h.at(h.s[j]);
    if (v < best) { best = v; where = a.t + h.s[j] * (b.t - a.t); }
  }
  return best;
}

// Whether the Hermite interpolant on [a, b] (a.v > 0) reaches a local minimum below
// -beta and then comes back to -beta or above by b: the function it stands for (within
// beta) may dip below 0 and come back before b, so a root bracketed on [a, b] need not
// be the first.
bool dips_and_returns(const Point& a, const Point& b, double beta) {
  const Hermite h(a, b);
  for (int j = 0; j < h.n; ++j) {
    if (!h.minimum(h.s[j]) || !(h.at(h.s[j]) < -beta)) continue;
    double peak = b.v;  // after its local minimum H rises to b or to its local maximum
    for (int l = 0; l < h.n; ++l)
      if (h.s[l] > h.s[j]) peak = std::max(peak, h.at(h.s[l]));
    if (peak >= -beta) return true;
  }
  return false;
}

// Locate a root in (a, b] with f(a) > 0 >= f(b), returning the side where f <= 0.
template <class Eval>
double locate(const Eval& f, double a, double fa, double b, double fb) {
  // Illinois (regula falsi with halving), safeguarded by bisection.
  int side = 0;
  for (int it = 0; it < 200; ++it) {
    const double width = b - a;
    if (width <= 4 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::fabs(b))) break;
    double m = (fa * b - fb * a) / (fa - fb);
    if (!(m > a && m < b) || it % 8 == 7) m = 0.5 * (a + b);
    const double fm = f(m);
    if (fm > 0) {
      a = m;
      fa = fm;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = m;
      fb = fm;
      if (fm == 0) break;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
  }
  return b;
}

// How far first_root refines an interval it cannot clear: further; no further if the
// test allows (finest: a root is then taken only where a look finds f <= 0 and the test
// vouches that the bracket holds the first one); or no further at all (the depth or the
// resolution of a double is exhausted).
enum class Stop { refine, finest, must };

// First t in (a.t, b.t] with f(t) <= 0, given f > 0 at a (or `a` cleared). Nodes carry
// the Point the search brackets and locates on (sampled()) and whatever else the test
// reads; `node(t)` returns the Node at t, `value(t)` just f(t). The test gives
// clears(a, b, hmin) (hmin: the minimum of the sampled Points' Hermite interpolant),
// stop(a, b, depth), lowest(a, b) (a second time to look at on the finest level, NaN
// for none) and one_crossing(a, b) (see Stop).
template <class Node, class NodeFn, class ValueFn, class Test>
std::optional<double> first_root(const NodeFn& node, const ValueFn& value, const Node& a, const Node& b,
                                 const Test& test, int depth = 0) {
  const Point& pa = sampled(a);
  const Point& pb = sampled(b);
  if (!(pb.t > pa.t)) return std::nullopt;
  const Stop stop = test.stop(a, b, depth);
  if (pb.v > 0) {
    double where;
    const double hmin = hermite_min(pa, pb, where);
    if (test.clears(a, b, hmin)) return std::nullopt;
    if (stop != Stop::refine) {
      bool refine = false;
      for (const double tl : {where, test.lowest(a, b)}) {
        if (!(tl > pa.t && tl < pb.t)) continue;
        const Node nl = node(tl);
        if (sampled(nl).v > 0) continue;
        if (stop == Stop::must || test.one_crossing(a, nl))
          return locate(value, pa.t, std::max(pa.v, 1e-300), tl, sampled(nl).v);
        refine = true;
        break;
      }
      if (!refine) return std::nullopt;  // a graze within the bound: no contact worth the name
    }
  } else if (stop == Stop::must || (stop == Stop::finest && test.one_crossing(a, b))) {
    return locate(value, pa.t, std::max(pa.v, 1e-300), pb.t, pb.v);
  }
  const Node m = node(0.5 * (pa.t + pb.t));
  if (auto r = first_root(node, value, a, m, test, depth + 1)) return r;
  return first_root(node, value, m, b, test, depth + 1);
}

// The flight search's test: |gap''''| <= A_i exactly (the quadratic has none), intervals
// bisected down to h_min (or 40 levels).
struct FlightTest {
  double B4, slack, h_min;
  bool clears(const Point& a, const Point& b, double hmin) const {
    const double w = b.t - a.t;
    return hmin - (B4 * w * w * w * w / 384.0 + slack) > 0;
  }
  Stop stop(const Point& a, const Point& b, int depth) const {
    return (b.t - a.t <= h_min || depth > 40) ? Stop::must : Stop::refine;
  }
  double lowest(const Point&, const Point&) const { return std::numeric_limits<double>::quiet_NaN(); }
  bool one_crossing(const Point&, const Point&) const { return true; }
};

// ---------------------------------------------------------------------------------
// The contact search's certified test (compliant_engine.hpp, "Method").
//
// What is searched is the engine's own solution: on a step [t0, t1], odeint's
// Dormand-Prince continuous extension x(t0 + s dt) = x0 + dt sum_j b_j(s) k_j with
// quintic weights b_j (runge_kutta_dopri5::calc_state), so the body part of foot i's
// gap, q_i = Y + r_i P, is a quintic in s. Its fourth derivative is linear in s, and
// with |u_i''''| = |u_i| <= A_i
//
//     |gap_i''''| <= max(|q_i''''(s_a)|, |q_i''''(s_b)|) / dt^4 + A_i   on [t_a, t_b]:
//
// finite and exact whatever the Hertz forces did inside the step (they enter through
// the stage derivatives k_j), where the exact solution's gap'''' has d^(-1/2) terms as
// an indentation vanishes and no finite bound. q_i is fitted from its values and rates
// at both ends (there the extension meets the stage derivatives k_1 and k_7, whose
// height components are the state's velocities) and its values at s = a and 1 - a
// (K::fit_at; two of the samples when there are three or more per step): six
// conditions, exact for a quintic up to rounding.

struct StepPoly {
  double t0 = 0, dt = 1;
  double c[max_feet][6] = {};    // q_i(s) = sum_n c[i][n] s^n
  double m2[max_feet] = {};      // bound on |q_i''| over the step (per unit time^2)
  double round[max_feet] = {};   // rounding allowance of fitting and evaluating q_i
  double offset[max_feet] = {};  // added to the certified value (a divided foot's start)
};

void fit_step(const K& k, StepPoly& sp, double t0, double t1, const Vec& x0, const Vec& xa, const Vec& xb,
              const Vec& x1) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const double dt = t1 - t0;
  sp.t0 = t0;
  sp.dt = dt;
  for (int i = 0; i < k.feet; ++i) {
    const double l = k.lever[i];
    const double y0 = x0[iY] + l * x0[iP];
    const double d0 = dt * (x0[iV] + l * x0[iQ]), d1 = dt * (x1[iV] + l * x1[iQ]);
    const double y1 = x1[iY] + l * x1[iP] - y0, ya = xa[iY] + l * xa[iP] - y0, yb = xb[iY] + l * xb[iP] - y0;
    double* c = sp.c[i];
    c[0] = y0;
    c[1] = d0;
    for (int n = 2; n < 6; ++n) {
      const double* fw = k.fit_weight[n - 2];
      c[n] = fw[0] * d0 + fw[1] * d1 + fw[2] * y1 + fw[3] * ya + fw[4] * yb;
    }
    sp.m2[i] = (2 * std::fabs(c[2]) + 6 * std::fabs(c[3]) + 12 * std::fabs(c[4]) + 20 * std::fabs(c[5])) / (dt * dt);
    // Rounding: the fit and Horner's evaluation (the weights sum to under 500 in
    // magnitude, which |c| carries), and the nodes' times rounded to eps (|t0| + dt)
    // (t0 up to reanchor_periods from the local origin): the rate times that in the
    // fitted values, amplified by the weights.
    double sum = 0, rate = 0;
    for (int n = 0; n < 6; ++n) sum += std::fabs(c[n]), rate += n * std::fabs(c[n]);
    sp.round[i] = eps * (64 * (sum + k.amplitude[i]) + 1024 * (std::fabs(t0) / dt + 1) * rate);
  }
}

// The certified value of foot i (as searched: the gap free, the indentation indenting).
Point cert_point(const StepPoly& sp, const Segment& seg, int i, double t, double sn, double cs) {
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

// ---------------------------------------------------------------------------------
// Flight: y = y0 + v0 t - G t^2/2, p = p0 + q0 t; gap_i = c0 + c1 t - G t^2 / 2 + u_i(t).

struct FlightGap {
  double c0, c1, G, S, C;
  double value(double t) const { return c0 + t * (c1 - 0.5 * G * t) + S * std::sin(t) + C * std::cos(t); }
  Point point(double t) const {
    const double sn = std::sin(t), cs = std::cos(t);
    return {t, c0 + t * (c1 - 0.5 * G * t) + S * sn + C * cs, c1 - G * t + S * cs - C * sn};
  }
  double quadratic(double t) const { return c0 + t * (c1 - 0.5 * G * t); }
};

Vec flight_state(const K& k, const Vec& x0, double t) {
  Vec x = x0;
  x[iY] = x0[iY] + t * (x0[iV] - 0.5 * k.G * t);
  x[iV] = x0[iV] - k.G * t;
  x[iP] = x0[iP] + t * x0[iQ];
  return x;
}

// First onset of foot i in (0, t_end] during flight from x0, or nullopt.
std::optional<double> flight_onset(const K& k, const Segment& seg, const Vec& x0, int i, double t_end) {
  const FlightGap g{x0[iY] + k.lever[i] * x0[iP], x0[iV] + k.lever[i] * x0[iQ], k.G, seg.S[i], seg.C[i]};
  const double a = k.amplitude[i];
  const double M2 = k.G + a;  // bound on |gap''|
  const double slack = 1e-15 * (std::fabs(g.c0) + a + 1.0);
  // Start: just after a release the gap is 0 with a positive rate; the bound
  // g(t) >= g(0) + g'(0) t - M2 t^2 / 2 clears (0, g'(0)/M2].
  Point p0 = g.point(0.0);
  double t0 = 0;
  if (p0.v <= k.gap_tol) {
    if (p0.d > 0) t0 = std::min(p0.d / M2, t_end);
    else t0 = std::min(1e-9, t_end);
    p0 = g.point(t0);
    if (p0.v <= 0) return t0;  // touching and not leaving: contact resumes at once
  }
  // Skip analytically while the quadratic part alone keeps the foot above the floor.
  if (g.quadratic(t0) > a) {
    double t_skip;
    if (k.G > 0) {
      const double disc = g.c1 * g.c1 + 2 * k.G * (g.c0 - a);
      t_skip = (g.c1 + std::sqrt(std::max(disc, 0.0))) / k.G;
    } else if (g.c1 < 0) {
      t_skip = (g.c0 - a) / (-g.c1);
    } else {
      return std::nullopt;  // no gravity, not approaching: never
    }
    t_skip = t_skip * (1 - 1e-12) - 1e-12;
    if (t_skip > t0) {
      if (t_skip >= t_end) return std::nullopt;
      t0 = t_skip;
      p0 = g.point(t0);
    }
  }
  const double h = k.scan_step;
  auto point = [&g](double t) { return g.point(t); };
  auto value = [&g](double t) { return g.value(t); };
  Point pa = p0;
  while (pa.t < t_end) {
    const double tb = std::min(pa.t + h, t_end);
    const Point pb = g.point(tb);
    if (auto r = first_root(point, value, pa, pb, FlightTest{a, slack, k.finest_step})) return r;
    if (k.G == 0 && g.c1 >= 0 && g.quadratic(tb) > a) return std::nullopt;
    pa = pb;
  }
  return std::nullopt;
}

}  // namespace

// ---------------------------------------------------------------------------------

CompliantEngine::CompliantEngine(const ContactSystem& system, const CompliantOptions& options)
    : system_(system), options_(options) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("compliant engine: ") + what);
  };
  require(options.stiffness > 0 && std::isfinite(options.stiffness), "the Hertz constant must be positive and finite");
  require(options.abs_tolerance > 0 && options.rel_tolerance >= 0 && options.max_step_periods > 0 &&
              options.contact_steps >= 1 && options.samples_per_step >= 1 && options.reanchor_periods >= 1 &&
              options.steady_tolerance >= 0 && options.steady_periods >= 1 && options.max_steps >= 1 &&
              options.gap_tolerance >= 0 && options.flight_scan_intervals >= 1 && options.finest_search_periods > 0 &&
              options.graze_tolerance >= 0 && options.max_bisections >= 1,
          "tolerances, steps and sample counts must be positive");
  require(std::isnan(options.chi) || (options.chi >= 0 && std::isfinite(options.chi)), "chi must be finite and >= 0");
  require(!system.pitch || system.friction == 0, "friction needs heave-only");
  require(system.restitution > 0 || !std::isnan(options.chi),
          "e = 0 needs an infinite damping factor in the compliant law (validate() refuses it)");

  K& k = k_;
  k.feet = system.feet;
  k.friction = system.friction;
  k.pitch = system.pitch;
  k.omega = system.omega;
  k.gravity = system.gravity;
  k.mass = system.mass;
  k.inertia = system.inertia;
  const double omega = k.omega, m = k.mass, Kh = options.stiffness;
  const double a_max = system.amplitude_max;
  double r_max = 0;
  for (int i = 0; i < k.feet; ++i) r_max = std::max(r_max, std::fabs(system.lever[i]));
  if (a_max > 0) k.length = a_max;
  else if (k.gravity > 0) k.length = static_indentation(m * k.gravity, Kh);
  else k.length = 1e-6;
  const double L = k.length;
  k.lever_ref = (k.pitch && r_max > 0) ? r_max : 1.0;
  k.G = k.gravity / (L * omega * omega);
  k.kappa = Kh * std::sqrt(L) / (m * omega * omega);
  k.mu = k.pitch ? m * k.lever_ref * k.lever_ref / k.inertia : 0.0;
  k.chi = std::isnan(options.chi) ? matched_chi(system.restitution) : options.chi;
  for (int i = 0; i < k.feet; ++i) {
    k.lever[i] = k.pitch ? system.lever[i] / k.lever_ref : 0.0;
    k.amplitude[i] = system.amplitude[i] / L;
    k.ts[i] = system.ts[i] / L;
    k.tc[i] = system.tc[i] / L;
    k.phase[i] = system.phase[i];
    k.m_eff_ratio[i] = 1.0 / (1.0 + k.mu * k.lever[i] * k.lever[i]);
  }
  const double v_ref = a_max > 0 ? a_max * omega : k.gravity / omega;
  const double v_min = options.min_approach_speed > 0 ? options.min_approach_speed : 1e-3 * v_ref;
  k.min_w = std::max(v_min / (L * omega), 1e-12);
  k.max_dt = two_pi * options.max_step_periods;
  // Elastic contact time in rad: 3.218 omega (m_eff^2 / (K^2 v0))^(1/5), v0 = w L omega.
  k.tc_factor = hertz_elastic_time_factor * omega * std::pow(m * m / (Kh * Kh * L * omega), 0.2);
  k.gap_tol = options.gap_tolerance;
  k.scan_step = two_pi / options.flight_scan_intervals;
  k.finest_step = two_pi * options.finest_search_periods;
  // The contact search's sampled test (see ContactTest): the feet-only bound it has always
  // used, kept in front of the certified test so that the search path is unchanged where
  // that one has nothing to add; the slack covers the dense output's own error.
  for (int i = 0; i < k.feet; ++i) k.sampled_B4[i] = 2.0 * k.amplitude[i] + 1e-12;
  k.search_slack = options.abs_tolerance + 1e-15;
  // The certified test's quintic fit (fit_step): interior nodes a and 1 - a, the samples
  // j / ns nearest 0.3 and 0.7 when there are three or more per step (a well-conditioned
  // fit), else a = 1/3. Weights of c_2..c_5 on (d0, d1, y1, ya, yb) from solving the six
  // conditions in closed form (D = a (a - 1), E = 2a - 1).
  const int ns = options.samples_per_step;
  k.fit_of = ns >= 3 ? ns : 3;
  k.fit_at[0] = ns >= 3 ? std::max(1, static_cast<int>(std::lround(0.3 * ns))) : 1;
  k.fit_at[1] = k.fit_of - k.fit_at[0];
  {
    const double a = static_cast<double>(k.fit_at[0]) / k.fit_of, D = a * (a - 1), E = 2 * a - 1, D2 = D * D;
    const double fw[4][5] = {
        {-(2 * a * a - 2 * a - 1) / D, -1, (3 * a * a - 3 * a - 1) / D, 1 / (a * D * E), 1 / ((a - 1) * D * E)},
        {(a * a - a - 3) / D, (a * a - a - 1) / D, -(2 * a * a * a * a - 4 * a * a * a - 2 * a * a + 4 * a + 1) / D2,
         -(2 * a - 3) / (D2 * E), -(2 * a + 1) / (D2 * E)},
        {3 / D, 2 / D, -(5 * a * a - 5 * a - 2) / D2, (a - 3) / (D2 * E), (a + 2) / (D2 * E)},
        {-1 / D, -1 / D, (2 * a * a - 2 * a - 1) / D2, 1 / (D2 * E), -1 / (D2 * E)},
    };
    for (int n = 0; n < 4; ++n)
      for (int j = 0; j < 5; ++j) k.fit_weight[n][j] = fw[n][j];
  }
}

double CompliantEngine::contact_force(const State& s, int foot) const {
  if (s.contact[foot] != FootContact::stuck) return 0.0;
  HertzLaw law{options_.stiffness, k_.chi};
  const double v0 = std::max(s.approach_speed[foot], k_.min_w * k_.length * k_.omega);
  return law.force(-system_.gap(s, foot), -system_.gap_rate(s, foot), v0);
}

Event CompliantEngine::advance(State& state, const SimTime& horizon, CarriedTangent* tangent) const {
  const K& k = k_;
  const CompliantOptions& o = options_;
  const double L = k.length, w_unit = L * k.omega;
  const double force_unit = k.mass * L * k.omega * k.omega;  // N
  const double impulse_unit = k.mass * L * k.omega;          // N s

  // Dimensionless state and contact set.
  Vec x{};
  x[iY] = state.body.height / L;
  x[iV] = state.body.velocity / w_unit;
  if (k.pitch) {
    x[iP] = state.body.pitch * k.lever_ref / L;
    x[iQ] = state.body.pitch_rate * k.lever_ref / w_unit;
  }
  bool on[max_feet] = {};
  double w[max_feet] = {};
  for (int i = 0; i < k.feet; ++i) {
    on[i] = state.contact[i] == FootContact::stuck;
    w[i] = on[i] ? std::max(state.approach_speed[i] / w_unit, k.min_w) : 0.0;
  }
  SimTime anchor = state.time;
  Segment seg = make_segment(k, anchor.phase, on, w);
  double t_h = horizon.phase_since(anchor);
  // The surge (SurgeTracker): X' constant without friction or in flight.
  const bool friction = k.friction > 0;
  SurgeTracker surge{&k, &seg};
  surge.x = state.body.surge / L;
  surge.v = state.body.surge_velocity / w_unit;
  surge.slip = state.slip;
  if (friction) surge.decide(x, 0.0);
  bool on_at_start[max_feet] = {};
  std::copy(on, on + max_feet, on_at_start);
  double peak[max_feet] = {};

  // Reported, not integrated: the body's highest point and each foot's indentation
  // integrated over local time since the previous event, by the trapezoid rule over the
  // dense-output samples (and the period boundaries, where a steady skip extrapolates
  // them as it does the impulses).
  double top = x[iY], top_period = x[iY], top_window = x[iY];
  double sunk[max_feet] = {}, sunk_at_period[max_feet] = {}, sunk_prev_period[max_feet] = {},
         sunk_window[max_feet] = {};
  double sample_t = 0, sample_d[max_feet] = {};
  auto indentation = [&](const Vec& xt, int i, double sn, double cs) {
    return on[i] ? std::max(0.0, -gap_of(k, seg, xt, i, sn, cs)) : 0.0;
  };
  auto sample_to = [&](double t, const Vec& xt, double sn, double cs) {
    top = std::max(top, xt[iY]);
    top_period = std::max(top_period, xt[iY]);
    for (int i = 0; i < k.feet; ++i) {
      const double d = indentation(xt, i, sn, cs);
      if (t > sample_t) sunk[i] += 0.5 * (sample_d[i] + d) * (t - sample_t);
      sample_d[i] = d;
    }
    sample_t = std::max(sample_t, t);
  };
  for (int i = 0; i < k.feet; ++i) sample_d[i] = indentation(x, i, 0.0, 1.0);

  // Tangent vectors, dimensionless while they are carried (SI units per unit of the
  // state's components: body_unit).
  bool carry = tangent && tangent->valid;
  const int columns = carry ? static_cast<int>(tangent->body.cols()) : 0;
  const int body_rows = k.pitch ? 4 : 2;
  const double body_unit[4] = {L, w_unit, L / k.lever_ref, w_unit / k.lever_ref};
  Tangent X = Tangent::Zero();
  for (int c = 0; c < columns; ++c) {
    for (int r = 0; r < body_rows; ++r) X(r, c) = tangent->body(r, c) / body_unit[r];
    for (int i = 0; i < k.feet; ++i) X(iW(i), c) = tangent->approach(i, c) / w_unit;
  }

  // The event at local time t with dimensionless state xe; updates `state`.
  auto emit = [&](EventKind kind, int foot, double t, const Vec& xe) {
    Event ev;
    ev.kind = kind;
    ev.foot = foot;
    const double sn = std::sin(t), cs = std::cos(t);
    sample_to(t, xe, sn, cs);
    ev.max_height = top * L;
    for (int i = 0; i < k.feet; ++i) {
      ev.indentation_time[i] = sunk[i] * L / k.omega;
      ev.rate_before[i] = rate_of(k, seg, xe, i, sn, cs) * w_unit;
      ev.impulse[i] = xe[iJ(i)] * impulse_unit;
      peak[i] = std::max(peak[i], force_of(k, seg, xe, i, sn, cs));
      ev.peak_force[i] = peak[i] * force_unit;
    }
    if (carry && foot >= 0) {
      if (kind == EventKind::impact) {
        // Onset: the contact's v0 = -g' is read at an onset time that moves with the
        // state, t* = -grad g . dx / g'; so dv0 = -(grad g' - (g'' / g') grad g) . dx,
        // with g'' the gap's acceleration there (the other feet's forces in it). A v0
        // clamped to its floor does not move.
        const double l = k.lever[foot], r = rate_of(k, seg, xe, foot, sn, cs);
        double acc = -k.G - (seg.S[foot] * sn + seg.C[foot] * cs), torque = 0;
        for (int i = 0; i < k.feet; ++i) {
          const double f = force_of(k, seg, xe, i, sn, cs);
          acc += f;
          torque += k.lever[i] * f;
        }
        acc += l * k.mu * torque;
        const bool clamped = !(-r > k.min_w);
        for (int c = 0; c < columns; ++c)
          X(iW(foot), c) =
              clamped ? 0.0 : -((X(iV, c) + l * X(iQ, c)) - acc / r * (X(iY, c) + l * X(iP, c)));
      } else if (kind == EventKind::liftoff) {
        for (int c = 0; c < columns; ++c) X(iW(foot), c) = 0;
      }
    }
    if (foot >= 0) {
      ev.velocity_before = ev.velocity_after = ev.rate_before[foot];
      if (kind == EventKind::impact) {
        on[foot] = true;
        w[foot] = std::max(-rate_of(k, seg, xe, foot, sn, cs), k.min_w);
      } else if (kind == EventKind::liftoff) {
        on[foot] = false;
        w[foot] = 0;
      }
    }
    const SimTime event_time = (kind == EventKind::horizon && t == t_h) ? horizon : anchor.shifted(t);
    if (!friction)  // frictionless feet slide all the time they are down (as the rigid engine says)
      for (int i = 0; i < k.feet; ++i) ev.slip_time[i] = on_at_start[i] ? event_time.seconds_since(state.time, k.omega) : 0;
    state.time = event_time;
    state.body.surge = surge.position(xe, t, sn, cs) * L;
    state.body.surge_velocity = surge.rate(xe, sn, cs) * w_unit;
    for (int i = 0; i < max_feet; ++i) {
      state.slip[i] = i < k.feet && on[i] && friction ? surge.slip[i] : 0;
      if (i < k.feet && friction) ev.slip_time[i] = surge.slid[i] / k.omega;
    }
    state.body.height = xe[iY] * L;
    state.body.velocity = xe[iV] * w_unit;
    if (k.pitch) {
      state.body.pitch = xe[iP] * L / k.lever_ref;
      state.body.pitch_rate = xe[iQ] * w_unit / k.lever_ref;
    }
    for (int i = 0; i < max_feet; ++i) {
      const bool fo = i < k.feet && on[i];
      state.contact[i] = fo ? FootContact::stuck : FootContact::free;
      state.approach_speed[i] = fo ? w[i] * w_unit : 0.0;
    }
    for (int c = 0; c < columns && carry; ++c) {
      for (int r = 0; r < body_rows; ++r) tangent->body(r, c) = X(r, c) * body_unit[r];
      for (int i = 0; i < k.feet; ++i) tangent->approach(i, c) = X(iW(i), c) * w_unit;
    }
    ev.time = state.time;
    ev.state = state;
    return ev;
  };

  if (!(t_h > 0)) return emit(EventKind::horizon, -1, 0.0, x);

  // 1. Consistency at the state's own time.
  for (int i = 0; i < k.feet; ++i) {
    const double g = gap_of(k, seg, x, i, 0.0, 1.0), r = rate_of(k, seg, x, i, 0.0, 1.0);
    if (!on[i] && ((g <= k.gap_tol && r < 0) || g < -k.gap_tol)) return emit(EventKind::impact, i, 0.0, x);
    if (on[i] && ((g >= -k.gap_tol && r > 0) || g > k.gap_tol)) return emit(EventKind::liftoff, i, 0.0, x);
  }

  const bool any_on = std::any_of(on, on + k.feet, [](bool b) { return b; });

  // 2. Flight: closed form.
  if (!any_on) {
    double best = t_h;
    int foot = -1;
    for (int i = 0; i < k.feet; ++i)
      if (auto r = flight_onset(k, seg, x, i, best)) {
        if (*r < best || foot < 0) { best = *r; foot = i; }
      }
    const Vec xe = flight_state(k, x, best);
    for (int c = 0; c < columns; ++c) {
      X(iY, c) += best * X(iV, c);
      X(iP, c) += best * X(iQ, c);
    }
    return emit(foot >= 0 ? EventKind::impact : EventKind::horizon, foot, best, xe);
  }

  // 3. Contact: integrate.
  const Rhs rhs{k, seg};
  double max_dt = k.max_dt;
  for (int i = 0; i < k.feet; ++i)
    if (on[i]) max_dt = std::min(max_dt, k.tc_factor * std::pow(k.m_eff_ratio[i], 0.4) * std::pow(w[i], -0.2) / o.contact_steps);
  using Stepper = decltype(odeint::make_dense_output(1.0, 1.0, 1.0, odeint::runge_kutta_dopri5<Vec>()));
  Stepper stepper = odeint::make_dense_output(o.abs_tolerance, o.rel_tolerance, max_dt, odeint::runge_kutta_dopri5<Vec>());
  stepper.initialize(x, 0.0, 0.25 * max_dt);
  const auto dense = [&stepper](double t, Vec& out) { stepper.calc_state(t, out); };
  SurgeTracker surge_at_period = surge, surge_prev_period = surge, surge_window = surge;

  // Per-foot value whose first zero is the next event: the gap of a free foot, the
  // indentation of an indenting one; with its derivative (sn, cs: sin t, cos t).
  auto foot_point = [&](const Vec& xs, double t, double sn, double cs, int i) {
    const double g = gap_of(k, seg, xs, i, sn, cs), r = rate_of(k, seg, xs, i, sn, cs);
    return on[i] ? Point{t, -g, -r} : Point{t, g, r};
  };
  // A foot that had its event at t = 0 starts at value 0: it is searched on its divided
  // value v(t) / t (model.md s.6), which starts at v'(0) > 0, so that same root is never
  // found again; one that starts tangentially (v'(0) ~ 0) is not searched before t_guard.
  const double t_guard = o.tangential_start_guard;
  bool divided[max_feet] = {};
  double guard[max_feet] = {};
  auto eval_point = [&](const Vec& xv, double t, double sn, double cs, int i) {
    const Point p = foot_point(xv, t, sn, cs, i);
    if (!divided[i]) return p;
    const double q = p.v / t;
    return Point{t, q, (p.d - q) / t};
  };
  // The current step's quintics for the certified test (see ContactTest), and the
  // search node at t: the sampled Point from the dense output, the certified one.
  StepPoly poly;
  double start_offset[max_feet] = {};  // a divided foot's value below 0 at t = 0, negated
  Vec xs, xa, xb;
  auto dense_node = [&](double t, int i) {
    stepper.calc_state(t, xs);
    const double sn = std::sin(t), cs = std::cos(t);
    return ContactNode{eval_point(xs, t, sn, cs, i), cert_point(poly, seg, i, t, sn, cs)};
  };
  auto dense_value = [&](double t, int i) {
    stepper.calc_state(t, xs);
    return eval_point(xs, t, std::sin(t), std::cos(t), i).v;
  };

  // Samples: the last one per foot, and the last two force samples for the peak.
  ContactNode last[max_feet] = {};  // the certified Point is filled in at each step's start
  double fl_t[max_feet][2], fl_f[max_feet][2];
  {
    Vec dx;
    rhs(x, dx, 0.0);
    for (int i = 0; i < k.feet; ++i) {
      last[i].s = foot_point(x, 0.0, 0.0, 1.0, i);
      if (std::fabs(last[i].s.v) <= 1e3 * k.gap_tol) {
        if (last[i].s.d > t_guard) {
          // v''(0): the gap's acceleration, y'' + r p'' + u'' (u'' = -u), signed like v.
          const double g2 = dx[iV] + k.lever[i] * dx[iQ] - seg.C[i];
          divided[i] = true;
          // Certified over the first step as v - min(v(0), 0): a start below 0 within the
          // touching tolerance is this same event at 0.
          start_offset[i] = std::max(-last[i].s.v, 0.0);
          last[i].s = Point{0.0, last[i].s.d, 0.5 * (on[i] ? -g2 : g2)};
        } else {
          guard[i] = t_guard;
        }
      }
      const double f = force_of(k, seg, x, i, 0.0, 1.0);
      fl_t[i][0] = fl_t[i][1] = 0.0;
      fl_f[i][0] = fl_f[i][1] = f;
      peak[i] = f;
    }
  }
  // Peaks of the current drive period and of the steady window (see the skip below).
  double peak_period[max_feet] = {}, peak_window[max_feet] = {};
  auto note_force = [&](int i, double t, double f) {
    peak[i] = std::max(peak[i], f);
    peak_period[i] = std::max(peak_period[i], f);
    // Parabola through the last three samples when the middle one is a local maximum.
    const double t1 = fl_t[i][0], f1 = fl_f[i][0], t2 = fl_t[i][1], f2 = fl_f[i][1];
    if (f2 > 0 && f1 > 0 && f > 0 && f2 >= f1 && f2 >= f && t2 > t1 && t > t2) {
      const double d1 = (f2 - f1) / (t2 - t1), d2 = (f - f2) / (t - t2);
      const double c = (d2 - d1) / (t - t1);  // second divided difference (< 0)
      if (c < 0) {
        const double tv = 0.5 * (t1 + t2) - d1 / (2 * c);  // vertex
        const double fv = f2 + (tv - t2) * (d1 + c * (tv - t1));
        if (fv > f2 && fv < 1.5 * f2) {
          peak[i] = std::max(peak[i], fv);
          peak_period[i] = std::max(peak_period[i], fv);
        }
      }
    }
    fl_t[i][0] = t2; fl_f[i][0] = f2;
    fl_t[i][1] = t;  fl_f[i][1] = f;
  };

  // Stroboscopic steady-state detection at whole periods of local time.
  double t_period = two_pi;
  Vec x_period = x, x_window = x;
  int steady = 0;  // consecutive periods that repeated to steady_tolerance, since x_window

  // The tangent vectors follow the samples: at tan_t, where the force gradient is tan_g;
  // X_period is X at t_period (where the local time may restart).
  double tan_t = 0;
  ForceGradient tan_g = carry ? force_gradient(k, seg, x, 0.0, 1.0) : ForceGradient{};
  Tangent X_period = X;
  Vec xm;
  auto carry_to = [&](double t, const Vec& xt, double sn, double cs) {
    if (!carry || !(t > tan_t)) return;
    const double tm = 0.5 * (tan_t + t);
    stepper.calc_state(tm, xm);
    const ForceGradient gm = force_gradient(k, seg, xm, std::sin(tm), std::cos(tm));
    const ForceGradient gb = force_gradient(k, seg, xt, sn, cs);
    tangent_rk4(k, X, columns, t - tan_t, tan_g, gm, gb);
    tan_t = t;
    tan_g = gb;
  };

  double sn0 = 0, cs0 = 1;  // sin, cos of the step's start
  for (long steps = 0;; ++steps) {
    if (steps >= o.max_steps) {  // give up: a horizon event that says so (the run ends step_limit)
      const Vec xe = stepper.current_state();
      const double t = stepper.current_time();
      carry_to(t, xe, std::sin(t), std::cos(t));  // (a no-op: the samples carried it to the step's end)
      Event ev = emit(EventKind::horizon, -1, t, xe);
      ev.step_limit = true;
      return ev;
    }
    std::pair<double, double> span;
    try {
      span = stepper.do_step(rhs);
    } catch (const odeint::step_adjustment_error&) {
      throw NumericalError("compliant engine: step size control failed");
    }
    const double t0 = span.first, t1 = span.second;
    // The fit's nodes (the same expressions as the samples', so that those can be reused).
    const double ta = t0 + (t1 - t0) * k.fit_at[0] / k.fit_of, tb = t0 + (t1 - t0) * k.fit_at[1] / k.fit_of;
    stepper.calc_state(ta, xa);
    stepper.calc_state(tb, xb);
    fit_step(k, poly, t0, t1, stepper.previous_state(), xa, xb, stepper.current_state());
    for (int i = 0; i < k.feet; ++i) {
      poly.offset[i] = (divided[i] && t0 == 0) ? start_offset[i] : 0.0;
      if (last[i].s.t == t0) last[i].c = cert_point(poly, seg, i, t0, sn0, cs0);
    }
    const int ns = o.samples_per_step;
    double t_event = 0;
    int foot_event = -1;
    bool at_horizon = false;
    for (int j = 1; j <= ns && foot_event < 0 && !at_horizon; ++j) {
      double t = j == ns ? t1 : t0 + (t1 - t0) * j / ns;
      if (t >= t_h) { t = t_h; at_horizon = true; }
      if (t == t1) xs = stepper.current_state();
      else if (t == ta) xs = xa;
      else if (t == tb) xs = xb;
      else stepper.calc_state(t, xs);
      const Vec xj = xs;
      const double sn = std::sin(t), cs = std::cos(t);
      if (t == t1) sn0 = sn, cs0 = cs;  // the next step's start
      ContactNode nj[max_feet];
      for (int i = 0; i < k.feet; ++i) {
        if (t <= guard[i]) continue;
        if (guard[i] > 0) {  // first sample past the guard: search from the guard on
          last[i] = dense_node(guard[i], i);
          if (last[i].s.v <= 0) {
            if (foot_event < 0 || guard[i] < t_event) { t_event = guard[i]; foot_event = i; }
            continue;
          }
          guard[i] = 0;
        }
        nj[i] = ContactNode{eval_point(xj, t, sn, cs, i), cert_point(poly, seg, i, t, sn, cs)};
        const ContactTest test{poly, seg, i, k.amplitude[i], k.sampled_B4[i], k.search_slack,
                               k.finest_step, o.graze_tolerance, o.max_bisections};
        const std::optional<double> r = first_root([&](double tt) { return dense_node(tt, i); },
                                                   [&](double tt) { return dense_value(tt, i); }, last[i], nj[i],
                                                   test);
        if (r && (foot_event < 0 || *r < t_event)) {
          t_event = *r;
          foot_event = i;
        }
      }
      if (foot_event >= 0) {
        at_horizon = false;
        break;
      }
      for (int i = 0; i < k.feet; ++i) {
        if (t > guard[i]) last[i] = nj[i];
        note_force(i, t, force_of(k, seg, xj, i, sn, cs));
      }
      // A period boundary in this sample interval: the reported integrals and the tangent
      // vectors are taken there too (a steady skip or a re-anchoring restarts from it).
      const bool report_boundary = sample_t < t_period && t_period <= t;
      const bool carry_boundary = carry && t_period > tan_t && t_period <= t;
      if (report_boundary || carry_boundary) {
        Vec xq = xj;
        double sq = sn, cq = cs;
        if (t_period < t) {
          stepper.calc_state(t_period, xq);
          sq = std::sin(t_period), cq = std::cos(t_period);
        }
        if (report_boundary) {
          sample_to(t_period, xq, sq, cq);
          std::copy(sunk, sunk + max_feet, sunk_at_period);
          if (friction) {
            surge.track_to(t_period, xq, dense);
            surge.rebase(xq, t_period);
          }
          surge_at_period = surge;
        }
        if (carry_boundary) {
          carry_to(t_period, xq, sq, cq);
          X_period = X;
        }
      }
      sample_to(t, xj, sn, cs);
      carry_to(t, xj, sn, cs);
      if (friction) surge.track_to(t, xj, dense);
    }
    if (foot_event >= 0) {
      stepper.calc_state(t_event, xs);
      const Vec xe = xs;
      carry_to(t_event, xe, std::sin(t_event), std::cos(t_event));
      if (friction) surge.track_to(t_event, xe, dense);
      return emit(on[foot_event] ? EventKind::liftoff : EventKind::impact, foot_event, t_event, xe);
    }
    if (at_horizon) {
      stepper.calc_state(t_h, xs);
      const Vec xe = xs;
      if (friction) surge.track_to(t_h, xe, dense);
      return emit(EventKind::horizon, -1, t_h, xe);
    }
    // Whole periods passed in this step: steady-state test, skip, re-anchor.
    if (t1 >= t_period) {
      stepper.calc_state(t_period, xs);
      Vec xp = xs;
      double diff = 0;
      for (int c = 0; c < 4; ++c) diff += std::fabs(xp[c] - x_period[c]);
      if (friction) {  // the surge must repeat too before periods are skipped
        diff += std::fabs(surge_at_period.v - surge_prev_period.v);
        if (surge_at_period.slip != surge_prev_period.slip) diff = std::numeric_limits<double>::infinity();
      }
      if (diff <= o.steady_tolerance) {
        if (steady == 0) {
          x_window = x_period;
          surge_window = surge_prev_period;
          for (int i = 0; i < k.feet; ++i) peak_window[i] = 0, sunk_window[i] = sunk_prev_period[i];
          top_window = -std::numeric_limits<double>::infinity();
        }
        for (int i = 0; i < k.feet; ++i) peak_window[i] = std::max(peak_window[i], peak_period[i]);
        top_window = std::max(top_window, top_period);
        ++steady;
      } else {
        steady = 0;
      }
      for (int i = 0; i < k.feet; ++i) peak_period[i] = 0;
      top_period = xp[iY];
      double restart_at = -1;
      bool skipped = false;
      if (o.steady_skip && steady >= o.steady_periods) {
        // Every period repeated, and the state did not drift over the whole window
        // either (a slow contraction would): a periodic steady state, to the tolerance.
        double drift = 0;
        for (int c = 0; c < 4; ++c) drift += std::fabs(xp[c] - x_window[c]);
        const double whole = std::floor((t_h - t_period) / two_pi) - 1;
        if (drift > o.steady_tolerance) {
          steady = 0;
        } else if (whole >= 1) {
          surge_at_period.x += whole * (surge_at_period.x - surge_window.x) / steady;
          for (int i = 0; i < k.feet; ++i)
            surge_at_period.slid[i] += whole * (surge_at_period.slid[i] - surge_window.slid[i]) / steady;
          for (int i = 0; i < k.feet; ++i) {
            xp[iJ(i)] += whole * (xp[iJ(i)] - x_window[iJ(i)]) / steady;
            sunk_at_period[i] += whole * (sunk_at_period[i] - sunk_window[i]) / steady;
            // The skipped periods repeat the steady window: the peak reported from here on
            // is theirs, not that of the decay which led to them (so is the highest point).
            peak[i] = peak_window[i];
          }
          top = top_window;
          anchor = anchor.shifted(t_period + whole * two_pi);
          restart_at = t_period;
          skipped = true;
          steady = 0;
        }
      }
      if (restart_at < 0 && t_period >= two_pi * o.reanchor_periods - 1e-9) {
        anchor = anchor.shifted(t_period);
        restart_at = t_period;
      }
      if (restart_at >= 0) {
        // New local origin at this period boundary (same phase modulo 2 pi when skipping).
        t_h = horizon.phase_since(anchor);
        seg = make_segment(k, anchor.phase, on, w);
        // The surge restarts from the boundary too (the samples past it are integrated again).
        surge = surge_at_period;
        surge.t_ref = surge.t_last = 0;
        for (int i = 0; i < k.feet; ++i) surge.J_ref[i] = xp[iJ(i)], surge.IJ[i] = 0;
        surge_prev_period = surge_at_period = surge;
        stepper.initialize(xp, 0.0, std::min(max_dt, t1 - t0));
        for (int i = 0; i < k.feet; ++i) {
          divided[i] = false;
          guard[i] = 0;
          last[i].s = foot_point(xp, 0.0, 0.0, 1.0, i);
          fl_t[i][0] = fl_t[i][1] = 0.0;
          fl_f[i][0] = fl_f[i][1] = force_of(k, seg, xp, i, 0.0, 1.0);
        }
        t_period = two_pi;
        x_period = xp;
        sn0 = 0, cs0 = 1;
        // The integration restarts at the boundary: so do the reported integrals.
        for (int i = 0; i < k.feet; ++i) {
          sunk[i] = sunk_prev_period[i] = sunk_at_period[i];
          sample_d[i] = indentation(xp, i, 0.0, 1.0);
        }
        sample_t = 0;
        if (carry && skipped) {
          carry = false;  // the periods skipped were not integrated
          tangent->valid = false;
        } else if (carry) {
          X = X_period;
          tan_t = 0;
          tan_g = force_gradient(k, seg, xp, 0.0, 1.0);
        }
        if (!(t_h > 0)) return emit(EventKind::horizon, -1, 0.0, xp);
        continue;
      }
      x_period = xp;
      t_period += two_pi;
      std::copy(sunk_at_period, sunk_at_period + max_feet, sunk_prev_period);
      surge_prev_period = surge_at_period;
    }
  }
}

}  // namespace gallop
