// Tests of gallop::Motion and the guaranteed first-root finder (include/gallop/motion.hpp).
//
// The reference for the finder is an independent brute-force scan in long double: cells
// where a trivially rigorous bound (quadratic part minus |amp|) is positive are skipped,
// every other cell is sampled densely (far below the drive period and the features the
// generators produce), every discrete local minimum of the samples is refined by
// golden-section search, and crossings are refined by bisection. It does not use the
// finder's curvature pieces.
#include "catch_compat.hpp"

#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "gallop/design/errors.hpp"
#include "gallop/motion/phase_sincos.hpp"
#include "gallop/motion/motion.hpp"

using gallop::first_root;
using gallop::Motion;
using gallop::RootOptions;

namespace {

using LD = long double;
constexpr double kPi = std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kG = 9.80665;

LD f_ld(const Motion& m, LD t) {
  return m.c0 + t * (m.c1 + m.c2 * t) + m.amp * std::sin(LD(m.omega) * t + m.phase);
}
LD d_ld(const Motion& m, LD t) {
  return m.c1 + 2 * m.c2 * t + LD(m.amp) * m.omega * std::cos(LD(m.omega) * t + m.phase);
}
LD dd_ld(const Motion& m, LD t) {
  return 2 * m.c2 - LD(m.amp) * m.omega * m.omega * std::sin(LD(m.omega) * t + m.phase);
}
// f(t) - f(t0) without cancellation (half-angle identity), in long double
LD diff_ld(const Motion& m, LD t, LD t0) {
  const LD h = t - t0;
  return h * (m.c1 + m.c2 * (t + t0)) +
         2 * LD(m.amp) * std::cos(LD(m.omega) * (t + t0) / 2 + m.phase) *
             std::sin(LD(m.omega) * h / 2);
}

// Rounding scale of evaluating f at t in doubles (what "zero" means at t).
double noise_at(const Motion& m, double t) {
  return kEps * (std::fabs(m.c0) + std::fabs(m.c1 * t) + std::fabs(m.c2 * t * t) +
                 std::fabs(m.amp) * (1 + std::fabs(m.omega * t + m.phase)));
}
// ... and of f(t) - f(lo) computed without cancellation (root_at_lo searches)
double noise_from(const Motion& m, double t, double lo) {
  const double h = t - lo;
  // the phase omega lo + phase itself is only known to eps |omega lo + phase|
  const double q = std::fabs(m.c1) + std::fabs(m.c2) * (std::fabs(t) + std::fabs(lo));
  return kEps * (std::fabs(h) * q +
                 std::fabs(m.amp) * std::min(2.0, std::fabs(m.omega * h)) *
                     (1 + std::fabs(m.omega * (t + lo) / 2 + m.phase)) +
                 std::fabs(h * m.amp * m.omega) * (1 + std::fabs(m.omega * lo + m.phase)));
}

// ---- the brute-force reference ---------------------------------------------------
struct Scan {
  std::optional<double> crossing;  // refined first point where F <= 0
  std::optional<double> negative;  // first point found where F < -thr (clearly negative)
  int minima = 0;                  // local minima refined (diagnostics)
};

// F(t): the searched function (long double), F = B(t) + amp sin(omega t + phase) with the
// quadratic B(t) = b0 + b1 t + b2 t^2, so F >= B - |amp|: the bound used to skip cells.
// thr(t): what counts as clearly negative. F(lo) is taken as +0 (f > 0 just after lo, or
// the known root there).
template <class Fn, class Thr>
Scan reference_scan(const Motion& m, Fn&& F, LD b0, LD b1, LD b2, Thr&& thr, double lo, double hi,
                    double cell, int per_cell) {
  Scan out;
  const LD A = std::fabs(LD(m.amp));
  auto B = [&](LD t) { return b0 + t * (b1 + b2 * t); };
  auto bound = [&](LD a, LD b) {  // min of B over [a, b] minus |amp|
    LD lo_b = std::min(B(a), B(b));
    if (b2 > 0) {
      const LD v = -b1 / (2 * b2);
      if (v > a && v < b) lo_b = std::min(lo_b, B(v));
    }
    return lo_b - A;
  };
  auto Fv = [&](LD t) { return t <= lo ? LD(0) : F(t); };
  auto bisect = [&](LD a, LD b) {  // F(a) > 0 >= F(b)
    for (int i = 0; i < 200 && b - a > 1e-19L * (1 + std::fabs(b)); ++i) {
      const LD c = a + (b - a) / 2;
      if (Fv(c) > 0) a = c;
      else b = c;
    }
    return b;
  };
  auto golden = [&](LD a, LD b, LD& tm) {  // minimum of F on [a, b]
    const LD r = (std::sqrt(LD(5)) - 1) / 2;
    LD x1 = b - r * (b - a), x2 = a + r * (b - a), f1 = Fv(x1), f2 = Fv(x2);
    for (int i = 0; i < 90; ++i) {
      if (f1 < f2) { b = x2; x2 = x1; f2 = f1; x1 = b - r * (b - a); f1 = Fv(x1); }
      else { a = x1; x1 = x2; f1 = f2; x2 = a + r * (b - a); f2 = Fv(x2); }
    }
    tm = f1 < f2 ? x1 : x2;
    return std::min(f1, f2);
  };
  const long ncells = static_cast<long>(std::ceil((hi - lo) / cell));
  std::vector<LD> t(per_cell + 3), v(per_cell + 3);
  constexpr long chunk = 64;
  for (long c = 0; c < ncells; ++c) {
    const LD a = LD(lo) + LD(cell) * c, b = std::min(LD(hi), a + LD(cell));
    if (c % chunk == 0 && bound(a, std::min(LD(hi), a + LD(cell) * chunk)) > 0) {
      c += chunk - 1;  // a whole chunk of cells is above the band
      continue;
    }
    if (bound(a, b) > 0) continue;
    const LD dt = (b - a) / per_cell;
    for (int i = 0; i <= per_cell + 2; ++i) {  // one extra sample each side
      t[i] = a + dt * (i - 1);
      v[i] = Fv(t[i]);
    }
    std::optional<LD> cross, neg;
    auto take_cross = [&](LD x) { if (x > lo && x <= hi && (!cross || x < *cross)) cross = x; };
    auto take_neg = [&](LD x) { if (x > lo && x <= hi && (!neg || x < *neg)) neg = x; };
    for (int i = 1; i <= per_cell + 1; ++i) {
      if (t[i] <= lo || t[i] > hi) continue;
      if (v[i] <= 0 && v[i - 1] > 0) take_cross(bisect(t[i - 1], t[i]));
      else if (v[i] <= 0 && t[i - 1] <= lo) take_cross(bisect(LD(lo), t[i]));
      if (v[i] < -thr(double(t[i]))) take_neg(t[i]);
      if (i <= per_cell && v[i] <= v[i - 1] && v[i] <= v[i + 1]) {  // a discrete local minimum
        ++out.minima;
        LD tm;
        const LD a2 = std::max(t[i - 1], LD(lo)), b2 = std::min(t[i + 1], LD(hi));
        const LD fm = golden(a2, b2, tm);
        if (fm <= 0 && Fv(a2) > 0) take_cross(bisect(a2, tm));
        if (fm < -thr(double(tm))) {
          // the first clearly negative point of this dip
          LD x = a2, y = tm;
          for (int k = 0; k < 200; ++k) {
            const LD mid = x + (y - x) / 2;
            if (Fv(mid) < -thr(double(mid))) y = mid;
            else x = mid;
          }
          take_neg(y);
        }
      }
    }
    if (cross && !out.crossing) out.crossing = double(*cross);
    if (neg && !out.negative) out.negative = double(*neg);
    if (out.crossing && out.negative) break;
  }
  return out;
}

// Reference for first_root(m, lo, hi, root_at_lo) (root order 1 when root_at_lo).
Scan reference(const Motion& m, double lo, double hi, bool root_at_lo, double thr_factor = 4) {
  const double T = m.omega > 0 ? 2 * kPi / m.omega : hi - lo;
  const double cell = std::min(hi - lo, T / 8);
  if (root_at_lo) {  // F = f(t) - f(lo)
    return reference_scan(
        m, [&](LD t) { return diff_ld(m, t, lo); }, m.c0 - f_ld(m, lo), m.c1, m.c2,
        [&](double t) { return thr_factor * noise_from(m, t, lo); }, lo, hi, cell, 256);
  }
  return reference_scan(
      m, [&](LD t) { return f_ld(m, t); }, m.c0, m.c1, m.c2,
      [&](double t) { return thr_factor * noise_at(m, t); }, lo, hi, cell, 256);
}

// Reference for a root of order K = 2 or 3 at lo: F = f minus its Taylor polynomial of
// degree K - 1 at lo (in long double), F = B + amp sin with B = q minus that polynomial.
Scan reference_order(const Motion& m, double lo, double hi, int K, double cell, int per_cell) {
  const LD f0 = f_ld(m, lo), f1 = d_ld(m, lo), f2 = K > 2 ? dd_ld(m, lo) : 0;
  auto F = [&](LD t) {
    const LD h = t - lo;
    return f_ld(m, t) - (f0 + f1 * h + f2 * h * h / 2);
  };
  const LD b2 = m.c2 - f2 / 2, b1 = m.c1 - f1 + f2 * lo;
  const LD b0 = m.c0 - f0 + f1 * lo - f2 / 2 * lo * lo;
  return reference_scan(
      m, F, b0, b1, b2, [&](double t) { return 64 * noise_at(m, t); }, lo, hi, cell, per_cell);
}

// The finder's tolerance on a returned root near t.
double root_tol(double t, const RootOptions& o = {}) {
  return std::max(o.time_tolerance, 4 * kEps * std::fabs(t)) + 8 * kEps * std::fabs(t);
}

// Check a finder result against the reference; returns a description on failure.
std::string check_against_reference(const Motion& m, double lo, double hi, bool ral,
                                    const std::optional<double>& r, const Scan& s,
                                    double thr_factor = 4) {
  auto fmt = [](double x) {
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", x);
    return std::string(b);
  };
  auto F = [&](double t) { return ral ? double(diff_ld(m, t, lo)) : double(f_ld(m, t)); };
  auto thr = [&](double t) { return thr_factor * (ral ? noise_from(m, t, lo) : noise_at(m, t)); };
  if (s.negative && !r) return "missed: reference is clearly negative at " + fmt(*s.negative);
  if (!r) return "";
  if (!(*r > lo && *r <= hi)) return "root " + fmt(*r) + " outside (lo, hi]";
  if (!(F(*r) <= thr(*r))) return "not a root: F(" + fmt(*r) + ") = " + fmt(F(*r));
  if (s.negative && *r > *s.negative + root_tol(*s.negative))
    return "late: root " + fmt(*r) + " after clearly negative point " + fmt(*s.negative);
  return "";
}

Motion impact_motion(double amp, double omega, double phase, double v0, double c2, double lo = 0) {
  // f(lo) = 0 (up to rounding), f'(lo) = v0
  Motion m{0, 0, c2, amp, omega, phase};
  m.c1 = v0 - 2 * c2 * lo - amp * omega * std::cos(omega * lo + phase);
  m.c0 = -(lo * (m.c1 + c2 * lo) + amp * std::sin(omega * lo + phase));
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------------------
TEST_CASE("Motion value and derivatives match finite differences", "[motion]") {
  const Motion m{0.3, -1.1, 0.45, 0.7, 3.0, 0.4};
  for (double t : {-2.0, 0.0, 0.37, 1.9, 5.0}) {
    const double h1 = 1e-5, h2 = 1e-4;
    const double fd1 = (m.value(t + h1) - m.value(t - h1)) / (2 * h1);
    const double fd2 = (m.value(t + h2) - 2 * m.value(t) + m.value(t - h2)) / (h2 * h2);
    CHECK(m.value(t) == Approx(double(f_ld(m, t))).epsilon(1e-14));
    CHECK(m.derivative(t) == Approx(fd1).epsilon(1e-8));
    CHECK(m.second_derivative(t) == Approx(fd2).epsilon(1e-5));
    CHECK(m.derivative(t) == Approx(double(d_ld(m, t))).epsilon(1e-13));
    CHECK(m.second_derivative(t) == Approx(double(dd_ld(m, t))).epsilon(1e-13));
  }
}

TEST_CASE("divided_value is the difference quotient, without cancellation", "[motion]") {
  const Motion m{2.7e-6 * 0.3, 0.41, -kG / 2, 2.7e-6, 1.9e5, 1.3};
  SECTION("well conditioned: equals (f(t) - f(t0)) / (t - t0)") {
    for (double dt : {1e-3, 0.05, 0.5}) {
      const double t0 = 0.02, t = t0 + dt;
      const double q = (m.value(t) - m.value(t0)) / (t - t0);
      CHECK(m.divided_value(t, t0) == Approx(q).epsilon(1e-12));
      CHECK(m.divided_value(t0, t) == Approx(q).epsilon(1e-12));
    }
  }
  SECTION("close to t0: relative accuracy where the naive quotient is noise") {
    const double t0 = 0.02;
    for (double dt : {1e-9, 1e-12, 1e-15, 1e-17}) {
      const double t = t0 + dt;
      const double h = t - t0;  // the representable offset
      const double exact = double(diff_ld(m, t, t0) / h);
      CHECK(m.divided_value(t, t0) == Approx(exact).epsilon(1e-12));
    }
    CHECK(m.divided_value(t0, t0) == m.derivative(t0));
    CHECK(m.divided_value(std::nextafter(t0, 1.0), t0) == Approx(m.derivative(t0)).epsilon(1e-12));
  }
  SECTION("tiny offsets from zero") {
    CHECK(m.divided_value(1e-300, 0) == Approx(m.derivative(0)).epsilon(1e-14));
  }
}

// ---------------------------------------------------------------------------------------
TEST_CASE("first_root: pure quadratic (amp = 0) and omega = 0", "[motion][root]") {
  SECTION("simple crossing, closed form") {
    const Motion m{1.0, 0.5, -kG / 2, 0, 0, 0};
    const double exact = (0.5 + std::sqrt(0.25 + 2 * kG)) / kG;
    auto r = first_root(m, 0, 10);
    REQUIRE(r);
    CHECK(*r == Approx(exact).epsilon(1e-14));
    CHECK(m.value(*r) <= 1e-14);
  }
  SECTION("convex parabola dipping below zero: first of the two roots") {
    const Motion m{1.0, -3.0, 1.0, 0, 0, 0};  // roots (3 -+ sqrt 5)/2
    auto r = first_root(m, 0, 10);
    REQUIRE(r);
    CHECK(*r == Approx((3 - std::sqrt(5.0)) / 2).epsilon(1e-14));
  }
  SECTION("exact double root (tangency) is found at the vertex") {
    const Motion m{1.0, -2.0, 1.0, 0, 0, 0};  // (t - 1)^2
    auto r = first_root(m, 0, 10);
    REQUIRE(r);
    CHECK(*r == Approx(1.0).margin(1e-7));  // a double root is conditioned like sqrt(eps)
    CHECK(m.value(*r) <= 1e-15);
  }
  SECTION("vertex above zero: no root, also with hi = +inf") {
    const Motion m{1.0 + 1e-9, -2.0, 1.0, 0, 0, 0};
    CHECK_FALSE(first_root(m, 0, 10));
    CHECK_FALSE(first_root(m, 0, std::numeric_limits<double>::infinity()));
    CHECK(first_root(m, 0, 10, false, {.touch_tolerance = 1e-8}) == Approx(1.0).margin(1e-7));
  }
  SECTION("omega = 0 folds the sinusoid into the constant") {
    const Motion m{1.0, -1.0, 0, 0.5, 0, kPi / 6};  // 1.25 - t
    auto r = first_root(m, 0, 10);
    REQUIRE(r);
    CHECK(*r == Approx(1.25).epsilon(1e-14));
  }
  SECTION("negative omega is the mirrored sinusoid") {
    const Motion a{0.2, 0.1, -0.3, 0.8, 5.0, 0.7}, b{0.2, 0.1, -0.3, -0.8, -5.0, -0.7};
    auto ra = first_root(a, 0, 10), rb = first_root(b, 0, 10);
    REQUIRE(ra);
    REQUIRE(rb);
    CHECK(*ra == Approx(*rb).epsilon(1e-13));
  }
}

TEST_CASE("first_root: roots at hi and empty intervals", "[motion][root]") {
  SECTION("root exactly at hi") {
    const Motion m{1.0, -1.0, 0, 0, 0, 0};
    auto r = first_root(m, 0, 1.0);
    REQUIRE(r);
    CHECK(*r == 1.0);
    CHECK_FALSE(first_root(m, 0, std::nextafter(1.0, 0.0)));
  }
  SECTION("concave: root exactly at hi") {
    const Motion m{1.0, 0, -1.0, 0, 0, 0};  // 1 - t^2
    auto r = first_root(m, 0, 1.0);
    REQUIRE(r);
    CHECK(*r == 1.0);
    CHECK_FALSE(first_root(m, 0, std::nextafter(1.0, 0.0)));
  }
  SECTION("sinusoid root just inside or just outside hi") {
    const Motion m{0, 0, 0, 1.0, 1.0, 0};  // sin t, root at pi
    auto r = first_root(m, 0.5, kPi + 1e-9);
    REQUIRE(r);
    CHECK(*r == Approx(kPi).margin(4e-15));
    CHECK(m.value(*r) <= 4 * kEps);
    CHECK_FALSE(first_root(m, 0.5, kPi - 1e-9));
  }
  SECTION("degenerate intervals") {
    const Motion m{1.0, -1.0, 0, 0, 0, 0};
    CHECK_FALSE(first_root(m, 2.0, 2.0));
    CHECK_FALSE(first_root(m, 2.0, 1.0));
    CHECK_FALSE(first_root(m, 0.0, std::numeric_limits<double>::quiet_NaN()));
  }
  SECTION("precondition violations report contact at lo") {
    const Motion m{-1e-3, 1.0, 0, 0, 0, 0};
    CHECK(first_root(m, 0, 1) == 0.0);  // f(lo) < 0
    const Motion down = impact_motion(2.7e-6, 1.9e5, 0.3, -0.2, -kG / 2);
    CHECK(first_root(down, 0, 1, true) == 0.0);  // moving into the floor after the "impact"
  }
  SECTION("bad options and inputs throw") {
    const Motion m{1.0, -1.0, 0, 0, 0, 0};
    CHECK_THROWS_AS(first_root(m, 0, 1, true, {.root_order = 4}), std::invalid_argument);
    const Motion bad{std::numeric_limits<double>::quiet_NaN(), 0, 0, 1, 1, 0};
    CHECK_THROWS_AS(first_root(bad, 0, 1), gallop::NumericalError);
  }
}

TEST_CASE("first_root: constant + sinusoid (normal forces reaching zero)", "[motion][root]") {
  const double w = 2 * kPi * 30e3;
  SECTION("simple crossing, closed form") {
    const Motion m{0.5, 0, 0, 1.0, w, 0.3};  // sin(psi) = -1/2 first at psi = 7 pi / 6
    auto r = first_root(m, 0, 1e-3);
    REQUIRE(r);
    CHECK(*r == Approx((7 * kPi / 6 - 0.3) / w).margin(2e-15));
  }
  SECTION("exact tangency: f = 1 - sin(omega t) touches zero at a quarter period") {
    const Motion m{1.0, 0, 0, -1.0, w, 0};
    auto r = first_root(m, 0, 1e-3);
    REQUIRE(r);
    CHECK(*r == Approx(0.25 * 2 * kPi / w).margin(2e-8 / w));
    CHECK(m.value(*r) <= 4 * kEps);
  }
  SECTION("tangency 1e-15 below zero: the crossing or the tangency point, nothing earlier") {
    const Motion m{1.0 - 1e-15, 0, 0, -1.0, w, 0};
    const double tq = 0.25 * 2 * kPi / w, half = std::sqrt(2e-15) / w;
    auto r = first_root(m, 0, 1e-3);
    REQUIRE(r);
    CHECK(*r >= tq - half - 3e-8 / w);  // the crossing is known to ~ rounding / slope
    CHECK(*r <= tq + 1e-12 / w);
    CHECK(m.value(*r) <= 4 * kEps);
  }
  SECTION("dip 1e-14 below zero: its first crossing") {
    const Motion m{1.0 - 1e-14, 0, 0, -1.0, w, 0};
    const double tq = 0.25 * 2 * kPi / w, half = std::acos(1 - 1e-14) / w;
    auto r = first_root(m, 0, 1e-3);
    REQUIRE(r);
    CHECK(*r == Approx(tq - half).margin(0.1 * half));
  }
  SECTION("minimum 1e-13 above zero: no root, unless within touch_tolerance") {
    const Motion m{1.0 + 1e-13, 0, 0, -1.0, w, 0};
    CHECK_FALSE(first_root(m, 0, 1e-3));
    auto r = first_root(m, 0, 1e-3, false, {.touch_tolerance = 1e-12});
    REQUIRE(r);
    CHECK(*r == Approx(0.25 * 2 * kPi / w).margin(1e-12 / w));
  }
  SECTION("lift-off force at Gamma = 1e4 (Gamma sin phi = 1)") {
    const double A = 2.7e-6, g = kG, mass = 0.011;
    for (double psi : {0.0, 0.5, 1.0, 2.5, 3.1}) {  // N(0) > 0: the foot is stuck at t = 0
      // N = m (g - u''), u = A sin(w t + psi): N = m g + m A w^2 sin(w t + psi)
      const Motion N{mass * g, 0, 0, mass * A * w * w, w, psi};
      auto r = first_root(N, 0, 1.0);
      REQUIRE(r);
      const Scan s = reference(N, 0, 1.0, false);
      REQUIRE(s.crossing);
      CHECK(*r == Approx(*s.crossing).margin(1e-15));
      CHECK(check_against_reference(N, 0, 1.0, false, r, s) == "");
    }
  }
  SECTION("exact tangencies c0 = |amp| at random amplitudes, frequencies and phases") {
    // the minimum is exactly zero; rounding may put the computed one on either side, and
    // a graze within rounding must not be missed (model.md s.6: Gamma close to 1)
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> U(0, 1);
    for (int i = 0; i < 400; ++i) {
      const double A = std::pow(10.0, -8 + 8 * U(rng)) * (U(rng) < 0.5 ? -1 : 1);
      const double W = 2 * kPi * std::pow(10.0, 5 * U(rng)), ph = 2 * kPi * U(rng);
      const double lo = U(rng) < 0.5 ? 0 : 10 * U(rng) / W;
      const Motion m{std::fabs(A), 0, 0, A, W, ph};
      const double T = 2 * kPi / W;
      auto r = first_root(m, lo, lo + 2 * T);
      INFO("case " << i << std::setprecision(17) << " A " << A << " W " << W << " ph " << ph
                   << " lo " << lo);
      REQUIRE(r);
      // the first minimum after lo: sin(W t + ph) = -sign(A)
      const double target = A > 0 ? 1.5 * kPi : 0.5 * kPi;
      double tm = (target - ph) / W;
      while (tm <= lo) tm += T;
      while (tm - T > lo) tm -= T;
      CHECK(*r == Approx(tm).margin(4e-8 * T));
      CHECK(m.value(*r) <= 8 * kEps * std::fabs(A));
    }
  }
  SECTION("lift-off at Gamma = 1: a double root every period") {
    const Motion N{1.0, 0, 0, 1.0, w, 0.9};  // 1 + sin: zero at psi = 3 pi / 2
    auto r = first_root(N, 0, 1.0);
    REQUIRE(r);
    CHECK(*r == Approx((1.5 * kPi - 0.9) / w).margin(2e-8 / w));
  }
  SECTION("Gamma just below 1 never lifts off; the walk stops after one period") {
    const Motion N{1.0, 0, 0, 1.0 - 1e-9, w, 0.9};
    CHECK_FALSE(first_root(N, 0, 1e6, false, {.max_pieces = 8}));
  }
}

TEST_CASE("first_root: a dip far narrower than any sampling step", "[motion][root]") {
  // The negative excursion lasts 1e-6 of a period: amp (1 - cos(pi 1e-6)) below the band.
  const double w = 2 * kPi * 30e3, A = 1.0;
  const double half = kPi * 1e-6;  // half-width of the dip in phase
  const Motion m{A * std::cos(half), 0, 0, A, w, 0.4};  // zero where sin(psi) = -cos(half)
  const double first = (1.5 * kPi - half - 0.4) / w;
  auto r = first_root(m, 0, 1e-3);
  REQUIRE(r);
  CHECK(*r == Approx(first).margin(1e-6 * half / w));
  CHECK(m.value(*r) <= 0);
  // the same kind of dip on top of a slow convex quadratic whose vertex touches the band,
  // with a minimum of the sinusoid right at the vertex: 1e-10 |amp| deep, 2e-6 periods wide
  const double amp = 2.7e-6, W = 1.9e5, tv = 0.01, c2 = kG / 2;
  const Motion ball{amp * (1 - 1e-10) + c2 * tv * tv, -2 * c2 * tv, c2, amp, W,
                    std::remainder(1.5 * kPi - W * tv, 2 * kPi)};
  const Scan s = reference(ball, 0, 0.02, false);
  auto rb = first_root(ball, 0, 0.02);
  INFO("reference crossing " << (s.crossing ? *s.crossing : -1.0));
  CHECK(check_against_reference(ball, 0, 0.02, false, rb, s) == "");
  REQUIRE(s.crossing);
  REQUIRE(rb);
  CHECK(*rb == Approx(*s.crossing).margin(1e-12));
}

TEST_CASE("first_root: landing after a long high flight", "[motion][root]") {
  // c0 ~ 1e-2 m, c1 ~ 0.5 m/s, c2 = -g/2, amp 2.7e-6 m, omega 1.9e5 rad/s: thousands of
  // drive periods of flight, then the first crossing of the vibrating band.
  const double A = 2.7e-6, w = 1.9e5;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 12; ++i) {
    const Motion m{1e-2 * (0.5 + U(rng)), 0.3 + 0.4 * U(rng), -kG / 2, A, w, 2 * kPi * U(rng)};
    const double hi = 0.25;
    auto r = first_root(m, 0, hi);
    const Scan s = reference(m, 0, hi, false);
    INFO("case " << i);
    REQUIRE(s.crossing);
    REQUIRE(r);
    CHECK(check_against_reference(m, 0, hi, false, r, s) == "");
    CHECK(*r == Approx(*s.crossing).margin(2e-15));
    CHECK(*r > 1000 * 2 * kPi / w);  // a long flight indeed
  }
  SECTION("landing not before hi") {
    const Motion m{1e-2, 0.5, -kG / 2, A, w, 0.3};
    CHECK_FALSE(first_root(m, 0, 0.1));
    CHECK(first_root(m, 0, 0.2));
  }
}

TEST_CASE("first_root with root_at_lo: the struck foot just left the floor", "[motion][root]") {
  const double A = 2.7e-6, w = 1.9e5;
  SECTION("amp = 0: exact flight time 2 v0 / g for tiny and large slopes") {
    for (double v0 : {1e-12, 1e-9, 1e-3, 0.5, 10.0}) {
      for (double lo : {0.0, 0.37}) {
        const Motion m = impact_motion(0, 0, 0, v0, -kG / 2, lo);
        auto r = first_root(m, lo, lo + 10, true);
        REQUIRE(r);
        const double v = double(d_ld(m, lo));  // v0 as the rounded coefficients have it
        CHECK(*r - lo == Approx(2 * v / kG).epsilon(1e-9).margin(4 * kEps * lo));
      }
    }
  }
  SECTION("vibrating foot: never lo itself or a root within rounding of lo") {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> U(0, 1);
    for (double v0 : {1e-12, 1e-9, 1e-6, 1e-3, 0.05, 0.5, 3.0}) {
      for (int i = 0; i < 6; ++i) {
        // local time, as the engine keeps it; a slope below |amp| omega eps |omega lo| is
        // not representable at large lo (model.md s.6), so lo stays small for tiny slopes
        const double lo = i % 2 ? 0.0 : (v0 < 1e-6 ? 1e-5 : 1.0) * (0.0123 + U(rng));
        const Motion m = impact_motion(A, w, 2 * kPi * U(rng), v0, -kG / 2, lo);
        const double hi = lo + 1.0;
        auto r = first_root(m, lo, hi, true);
        INFO("v0 " << v0 << " lo " << lo << " phase " << m.phase);
        REQUIRE(r);
        CHECK(*r > lo);
        // f(lo + h) >= v0 h - max|f''| h^2 / 2: no return before 2 v0 / max|f''|
        const double fdd = 2 * std::fabs(m.c2) + std::fabs(m.amp) * w * w;
        CHECK(*r - lo >= 2 * double(d_ld(m, lo)) / fdd * (1 - 1e-9) - 4 * kEps * lo);
        const Scan s = reference(m, lo, hi, true);
        CHECK(check_against_reference(m, lo, hi, true, r, s) == "");
        if (s.crossing) CHECK(*r <= *s.crossing + root_tol(*s.crossing));
      }
    }
  }
  SECTION("the plain gap would report the impact again") {
    const Motion m = impact_motion(A, w, 0.7, 1e-6, -kG / 2, 0.0123);
    auto r = first_root(m, 0.0123, 1.0, true);
    REQUIRE(r);
    CHECK(*r - 0.0123 > 1e-12);
  }
}

TEST_CASE("first_root with root_order 2 and 3 (lift-off from sticking)", "[motion][root]") {
  const double A = 2.7e-6, w = 1.9e5, T = 2 * kPi / w;
  SECTION("order 3: gap = gap' = gap'' = 0 at lift-off, gap''' > 0") {
    for (double gamma : {1.5, 30.0, 1e4}) {
      for (double lo : {0.0, 0.0371}) {
        const double Au = kG * gamma / (w * w);
        // sin(theta) = -1/Gamma, cos(theta) < 0
        const double theta = kPi + std::asin(1 / gamma);
        Motion m{0, 0, -kG / 2, Au, w, theta - w * lo};
        m.c1 = -2 * m.c2 * lo - Au * w * std::cos(theta);
        m.c0 = -(lo * (m.c1 + m.c2 * lo) + Au * std::sin(theta));
        const RootOptions o{.root_order = 3};
        auto r = first_root(m, lo, lo + 0.5, true, o);
        INFO("Gamma " << gamma << " lo " << lo);
        REQUIRE(r);
        CHECK(*r - lo > 1e-3 * T);
        const Scan s = reference_order(m, lo, lo + 0.5, 3, T / 8, 512);
        REQUIRE(s.crossing);
        CHECK(*r == Approx(*s.crossing).margin(1e-9 * T));
      }
    }
  }
  SECTION("order 2: gap = gap' = 0 with gap'' > 0 (a zero-velocity touch, foot receding)") {
    const double theta = -kPi / 2 + 0.3;  // sin(theta) < 0: u'' > 0 pulls the foot away
    const double lo = 0.01;
    Motion m{0, 0, -kG / 2, A, w, theta - w * lo};
    m.c1 = -2 * m.c2 * lo - A * w * std::cos(theta);
    m.c0 = -(lo * (m.c1 + m.c2 * lo) + A * std::sin(theta));
    REQUIRE(dd_ld(m, lo) > 0);
    auto r = first_root(m, lo, lo + 0.1, true, {.root_order = 2});
    REQUIRE(r);
    CHECK(*r - lo > 1e-3 * T);
    const Scan s = reference_order(m, lo, lo + 0.1, 2, T / 8, 512);
    REQUIRE(s.crossing);
    CHECK(*r == Approx(*s.crossing).margin(1e-9 * T));
  }
}

TEST_CASE("first_root with root_order 2 and 3: a next root right after lo", "[motion][root]") {
  // r = f - Taylor_{K-1} ~ r^(K)(lo) h^K / K! + r^(K+1)(lo) h^(K+1) / (K+1)! with the
  // leading coefficient small: the next root is at a few thousandths of a radian.
  const double w = 1.9e5, T = 2 * kPi / w;
  auto build = [&](double A, double theta, double c2, double lo) {
    Motion m{0, 0, c2, A, w, theta - w * lo};
    m.c1 = -2 * c2 * lo - A * w * std::cos(theta);
    m.c0 = -(lo * (m.c1 + c2 * lo) + A * std::sin(theta));
    return m;
  };
  for (double lo : {0.0, 2e-4}) {
    SECTION("order 2, f''(lo) = 1e-3 A w^2 > 0 > f'''(lo); lo = " + std::to_string(lo)) {
      const double A = 2.7e-6, theta = 0.3, eps_c = 1e-3 * A * w * w;
      const Motion m = build(A, theta, (A * w * w * std::sin(theta) + eps_c) / 2, lo);
      const LD f2 = dd_ld(m, lo);
      REQUIRE(f2 > 0);
      auto r = first_root(m, lo, lo + T, true, {.root_order = 2});
      REQUIRE(r);
      const double expect = 3 * double(f2) / (A * w * w * w * std::cos(theta));  // -3 f''/f'''
      CHECK(*r - lo == Approx(expect).epsilon(0.02));
      const Scan s = reference_order(m, lo, lo + T, 2, T / 64, 1024);
      REQUIRE(s.crossing);
      CHECK(*r == Approx(*s.crossing).margin(1e-6 * expect));
    }
    SECTION("order 3, f'''(lo) = A w^3 sin(1e-3) > 0 > f''''(lo); lo = " + std::to_string(lo)) {
      const double delta = 1e-3, theta = -kPi / 2 - delta, A = kG / (w * w * std::cos(delta));
      const Motion m = build(A, theta, A * w * w * std::sin(theta) / 2, lo);
      auto r = first_root(m, lo, lo + T, true, {.root_order = 3});
      REQUIRE(r);
      const double expect = 4 * std::tan(delta) / w;  // -4 f'''/f''''
      CHECK(*r - lo == Approx(expect).epsilon(0.02));
      const Scan s = reference_order(m, lo, lo + T, 3, T / 64, 1024);
      REQUIRE(s.crossing);
      CHECK(*r == Approx(*s.crossing).margin(1e-6 * expect));
    }
  }
}

TEST_CASE("first_root: the piece walk is bounded", "[motion][root]") {
  SECTION("a non-decreasing quadratic part within rounding of |amp|: one period proves it") {
    // inside the band's rounding margin, never touching: only the periodicity argument
    // (r(t + T) >= r(t) where the quadratic part does not decrease) ends the walk
    for (double c1 : {0.0, 1e-30}) {
      const Motion m{1.0 + 2e-15, c1, 0, -1.0, 2 * kPi, 0.4};
      CHECK_FALSE(first_root(m, 0, 1e6, false, {.max_pieces = 8}));
    }
    const Motion bowl{1.0 + 2e-15, 0, 1e-30, -1.0, 2 * kPi, 0.4};
    CHECK_FALSE(first_root(bowl, 0, 1e6, false, {.max_pieces = 8}));
  }
  // A quadratic part decreasing inside the rounding margin of |amp| for ever: the only
  // case the analytic bounds cannot cut short.
  const Motion m{1.0 + 2e-15, -1e-30, 0, -1.0, 2 * kPi, 0};
  CHECK_FALSE(first_root(m, 0, 1000));
  CHECK_THROWS_AS(first_root(m, 0, 1000, false, {.max_pieces = 100}), gallop::NumericalError);
  // a far-away root behind a huge analytically skipped stretch is cheap
  const Motion far{1.0, 0, -1e-12, 1e-3, 2 * kPi * 1e5, 0.3};
  auto r = first_root(far, 0, 1e7, false, {.max_pieces = 16});
  REQUIRE(r);
  const double enter = std::sqrt((1 - 1e-3) * 1e12);  // q = |amp| there
  CHECK(*r >= enter - 1e-6);
  CHECK(*r <= enter + 2e-5);
}

TEST_CASE("first_root: a returned crossing is a root to rounding accuracy", "[motion][root]") {
  // Found by the fuzz with a 3x threshold: a slow near-tangent dip (slope 8e-5 at the
  // crossing) where chained rotations of sin and cos once left the answer 3e-14 s early.
  const Motion m{0.00085015730974499597, 0, -6.3899026698091044e-06, -0.00085015730974499315,
                 31.550942477812136, 0.81415702919275545};
  auto r = first_root(m, 0, 10);
  REQUIRE(r);
  CHECK(double(f_ld(m, *r)) <= 2 * noise_at(m, *r));
  const Scan s = reference(m, 0, 10, false, 2);
  REQUIRE(s.crossing);
  CHECK(*r == Approx(*s.crossing).margin(1e-14));
}

TEST_CASE("first_root: results are invariant under a shift of lo", "[motion][root]") {
  // the same physical function written in a frame shifted by 1000 drive periods
  const double w = 1.9e5, A = 2.7e-6, sh = 1000 * 2 * kPi / w;
  const Motion m = impact_motion(A, w, 2.1, 0.3, -kG / 2, 0.0);
  Motion ms = m;  // ms(t) = m(t - sh)
  ms.c0 = m.c0 - m.c1 * sh + m.c2 * sh * sh;
  ms.c1 = m.c1 - 2 * m.c2 * sh;
  ms.phase = m.phase - w * sh;
  auto r = first_root(m, 0, 0.2, true), rs = first_root(ms, sh, sh + 0.2, true);
  REQUIRE(r);
  REQUIRE(rs);
  CHECK(*rs - sh == Approx(*r).margin(1e-13));
}

TEST_CASE("first_root agrees with a brute-force reference on random motions",
          "[motion][root][fuzz]") {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> U(0, 1);
  auto logU = [&](double a, double b) { return std::pow(10.0, a + (b - a) * U(rng)); };
  auto sgn = [&]() { return U(rng) < 0.5 ? -1.0 : 1.0; };
  int with_root = 0, without = 0, at_lo = 0, grazing = 0, total = 0;
  const int n = 3000;
  for (int i = 0; i < n; ++i) {
    const int family = i % 4;
    Motion m;
    double lo = 0, hi = 0;
    bool ral = false;
    RootOptions opt;
    if (family <= 1) {
      // scale-free: amplitude, period, curvature and slope ratios across magnitudes
      const double T = logU(-6, 1), w = 2 * kPi / T, A = logU(-8, 0);
      m.amp = sgn() * A;
      m.omega = w;
      m.phase = 2 * kPi * U(rng);
      m.c2 = U(rng) < 0.25 ? 0 : sgn() * logU(-4, 0.5) * A * w * w;
      m.c1 = U(rng) < 0.25 ? 0 : sgn() * logU(-3, 0.7) * A * w;
      lo = U(rng) < 0.5 ? 0 : T * (10 * U(rng) - 5);
      hi = lo + T * logU(-1, 1.3);
      if (family == 0) {
        const double u0 = U(rng) < 0.2 ? 1 + sgn() * logU(-13, -3) : 3.5 * U(rng) - 0.5;
        m.c0 = u0 * A - (m.c1 * lo + m.c2 * lo * lo);  // f(lo) ~ around the band
      } else {
        ral = true;
        m = impact_motion(m.amp, w, m.phase, logU(-6, 0.7) * A * w, m.c2, lo);
      }
    } else if (family == 2) {
      // physical flights: heights, velocities and drive of the crawler, long flights
      const double A = logU(-7, -5), w = 2 * kPi * logU(3.5, 5);
      ral = U(rng) < 0.5;
      const double c2 = -kG / 2 * (0.5 + 1.5 * U(rng));
      lo = U(rng) < 0.5 ? 0 : U(rng) * 0.1;
      if (ral) {
        m = impact_motion(A, w, 2 * kPi * U(rng), logU(-5, 0), c2, lo);
      } else {
        m = Motion{0, (2 * U(rng) - 1), c2, A, w, 2 * kPi * U(rng)};
        m.c0 = logU(-5.5, -2) - (m.c1 * lo + c2 * lo * lo);
      }
      const double v = std::fabs(double(d_ld(m, lo))) + std::sqrt(std::fabs(4 * c2 * m.c0));
      hi = lo + std::max(2 * v / std::fabs(2 * c2) * (0.3 + U(rng)), 4 * 2 * kPi / w);
    } else {
      // near tangency: constant + sinusoid or a slow quadratic at the band's edge
      const double T = logU(-5, 0), w = 2 * kPi / T, A = logU(-6, 1);
      const double delta = U(rng) < 0.2 ? 0 : sgn() * logU(-15, -5);
      m = Motion{A * (1 + delta), 0, 0, sgn() * A, w, 2 * kPi * U(rng)};
      if (U(rng) < 0.5) m.c2 = sgn() * logU(-6, -2) * A * w * w;
      if (U(rng) < 0.5) m.c1 = sgn() * logU(-6, -2) * A * w;
      if (U(rng) < 0.3) opt.touch_tolerance = logU(-14, -8) * A;
      lo = 0;
      hi = T * logU(-0.5, 1);
    }
    const double flo = double(f_ld(m, lo));
    if (!ral && std::fabs(flo) < 64 * noise_at(m, lo)) continue;  // f(lo) ~ 0: ambiguous
    ++total;
    std::optional<double> r;
    REQUIRE_NOTHROW(r = first_root(m, lo, hi, ral, opt));
    INFO("case " << i << " family " << family << " ral " << ral << std::setprecision(17) << " m{"
                 << m.c0 << ", " << m.c1 << ", " << m.c2 << ", " << m.amp << ", " << m.omega << ", "
                 << m.phase << "} lo " << lo << " hi " << hi << " touch " << opt.touch_tolerance);
    if (!ral && flo < 0) {  // precondition violated: contact persists
      CHECK(r == lo);
      ++at_lo;
      continue;
    }
    const Scan s = reference(m, lo, hi, ral);
    std::string bad = check_against_reference(m, lo, hi, ral, r, s);
    if (!bad.empty() && opt.touch_tolerance > 0 && r) {
      // a grazing root within touch_tolerance is a root by definition
      const double F = ral ? double(diff_ld(m, *r, lo)) : double(f_ld(m, *r));
      if (F <= opt.touch_tolerance + 16 * noise_at(m, *r)) bad.clear(), ++grazing;
    }
    CHECK(bad == "");
    if (r) {
      ++with_root;
      // well-conditioned crossings agree with the reference's bisection
      if (s.crossing && *r >= *s.crossing - root_tol(*s.crossing)) {
        const double slope = std::fabs(double(d_ld(m, *s.crossing)));
        const double nz = ral ? noise_from(m, *s.crossing, lo) : noise_at(m, *s.crossing);
        const double cond = 16 * nz / slope;
        if (cond < 1e-9 * (hi - lo)) CHECK(*r <= *s.crossing + root_tol(*s.crossing) + cond);
      }
    } else {
      ++without;
    }
  }
  // the generators must exercise both outcomes
  CHECK(total > 2500);
  CHECK(with_root > total / 4);
  CHECK(without > total / 10);
  INFO("with root " << with_root << ", without " << without << ", at lo " << at_lo
                    << ", grazing " << grazing);
  CHECK(at_lo > 0);
}

TEST_CASE("phase_sincos gives std::sin and std::cos bit for bit, remembered or not", "[motion]") {
  // The engine, the tangent map and the observers ask for an event's phase in turn; the
  // two-entry memory must never hand out another phase's values.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0, 2 * kPi);
  std::vector<double> phases;
  for (int i = 0; i < 2000; ++i) phases.push_back(U(rng));
  int mismatches = 0;
  auto check = [&](double p) {
    double s, c;
    gallop::phase_sincos(p, s, c);
    const double es = std::sin(p), ec = std::cos(p);
    if (std::memcmp(&s, &es, sizeof s) != 0 || std::memcmp(&c, &ec, sizeof c) != 0) ++mismatches;
  };
  for (std::size_t i = 0; i + 2 < phases.size(); ++i) {
    check(phases[i]);      // new
    check(phases[i]);      // remembered
    check(phases[i + 1]);  // new, the other entry
    check(phases[i]);      // the first, still remembered
    check(phases[i + 2]);  // evicts one of them
    check(std::nextafter(phases[i + 2], 10.0));  // one ulp away: not the same phase
  }
  check(0.0);
  check(-0.0);  // equal to 0.0, and sin(-0) = -0: must not be served sin(+0)
  double s = 1, c = 1;
  gallop::phase_sincos(std::numeric_limits<double>::quiet_NaN(), s, c);
  CHECK(std::isnan(s));
  CHECK(std::isnan(c));
  CHECK(mismatches == 0);
}

TEST_CASE("first_root: sin and cos handed in at lo give the finder own root and are used", "[motion][root]") {
  // a foot just left the floor (known root at lo) and a clear foot, physical scales
  const double w = 2 * kPi * 50, A = 1e-4;
  for (const bool ral : {true, false}) {
    for (double phase : {0.3, 2.1, 4.0, 5.9}) {
      const double lo = 0.013;
      const Motion m = ral ? impact_motion(A, w, phase, 0.05, -kG / 2, lo)
                           : Motion{3 * A, 0.01, -kG / 2, A, w, phase};
      INFO("root at lo " << ral << ", phase " << phase);
      const double psi = w * lo + m.phase;
      RootOptions given;
      given.sin_at_lo = std::sin(psi);
      given.cos_at_lo = std::cos(psi);
      const auto own = first_root(m, lo, lo + 1, ral), handed = first_root(m, lo, lo + 1, ral, given);
      REQUIRE(own);
      REQUIRE(handed);
      CHECK(*handed == Approx(*own).margin(root_tol(*own)));
      if (!ral) continue;  // a clear start outside the band samples nothing at lo
      RootOptions wrong;  // the sinusoid a quarter period on: a different function at lo
      wrong.sin_at_lo = std::cos(psi);
      wrong.cos_at_lo = -std::sin(psi);
      const auto off = first_root(m, lo, lo + 1, ral, wrong);
      CHECK((!off || std::fabs(*off - *own) > 1e3 * root_tol(*own)));
    }
  }
}
