#pragma once
// First root of a smooth function sampled as Points (value and derivative), with a test
// that can exclude a root between two of them: between two points a function with
// |f''''| <= B4 is within B4 w^4 / 384 of its cubic Hermite interpolant. The event
// location of the compliant engine (docs/compliant_engine.md, "Event location").
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace gallop::compliant {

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
inline double hermite_min(const Point& a, const Point& b, double& where) {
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
inline bool dips_and_returns(const Point& a, const Point& b, double beta) {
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

}  // namespace gallop::compliant
