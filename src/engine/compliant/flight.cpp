// Flight (flight.hpp): gap_i = c0 + c1 t - G t^2 / 2 + u_i(t), searched by first_root
// with the exact bound |gap''''| <= A_i.
#include "flight.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hermite.hpp"

namespace gallop::compliant {
namespace {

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

struct FlightGap {
  double c0, c1, G, S, C;
  double value(double t) const { return c0 + t * (c1 - 0.5 * G * t) + S * std::sin(t) + C * std::cos(t); }
  Point point(double t) const {
    const double sn = std::sin(t), cs = std::cos(t);
    return {t, c0 + t * (c1 - 0.5 * G * t) + S * sn + C * cs, c1 - G * t + S * cs - C * sn};
  }
  double quadratic(double t) const { return c0 + t * (c1 - 0.5 * G * t); }
};

}  // namespace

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


}  // namespace gallop::compliant
