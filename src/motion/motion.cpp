// Motion: quadratic + sinusoid, and the guaranteed first-root finder.
//
// The finder works in the frame of `lo`: h = tau - lo, s = omega h, theta = omega lo + phase,
// psi = theta + s,
//
//     f(lo + h) = Q(h) + amp sin(psi),    Q(h) = a0 + a1 h + a2 h^2,
//
// and searches r(h) = f(lo + h) minus its Taylor polynomial of degree K - 1 at lo (K = 0:
// f itself; K >= 1: a root of order K known at lo, RootOptions::root_order). r is again
// "quadratic + sinusoid", r = P(h) + amp sin(psi), with P = Q minus the Taylor terms of the
// whole f. Near lo (|s| < 1) and K >= 1, r is evaluated from the Taylor remainders of
// cos s and sin s by their series, so it is accurate relative to itself (no cancellation
// of f(tau) - f(lo)); elsewhere as P(h) + amp sin(psi).
//
// Guarantee, piece by piece (model.md s.3 and s.6):
//  * r >= P - |amp|: no root where P > |amp| + touch; those stretches are skipped in
//    closed form (at most two intervals remain), and r <= P + |amp| < 0 from the first
//    point where P < -|amp|, which caps the walk.
//  * r'' = 2 P2 - amp omega^2 sin(psi) changes sign only where sin(psi) = kappa, known in
//    closed form (asin), so each remaining interval splits into pieces of one convexity,
//    two per drive period.
//  * concave piece, r(a) > 0: {r >= 0} is an interval, so a root exists iff r(b) <= 0,
//    and it is unique. Convex piece: r' is monotone; if r'(a) >= 0 there is no root, if
//    r'(b) <= 0 a root exists iff r(b) <= 0, else the minimiser is found by a safeguarded
//    Newton on r' (tangent lower bounds exit early) and a root exists iff the minimum is
//    <= touch_tolerance. Every decision is a sign test of r at a point.
//  * A monotone stretch of P plus a clean drive period proves there is no root later.
//  * roots are polished on a bracket where r crosses zero once: Halley steps (r'' comes
//    free with every sample) from the end that moved last, a probe half a tolerance past
//    a converged end, bisection if the bracket stops halving. The right end (r <= 0) is
//    returned.
// Cost: samples near an evaluated one are obtained by rotating its sin and cos with the
// series (no libm call), samples at inflection points from sin = kappa, cos = +-cos(alpha).
#include "gallop/motion/motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "gallop/design/errors.hpp"

namespace gallop {

double Motion::value(double tau) const {
  return c0 + tau * (c1 + c2 * tau) + amp * std::sin(omega * tau + phase);
}

double Motion::derivative(double tau) const {
  return c1 + 2 * c2 * tau + amp * omega * std::cos(omega * tau + phase);
}

double Motion::second_derivative(double tau) const {
  return 2 * c2 - amp * omega * omega * std::sin(omega * tau + phase);
}

double Motion::divided_value(double tau, double tau0) const {
  // f(tau) - f(tau0) = (tau - tau0) [c1 + c2 (tau + tau0)]
  //                    + 2 amp cos(omega (tau + tau0)/2 + phase) sin(omega (tau - tau0)/2)
  const double h = tau - tau0;
  if (h == 0) return derivative(tau0);
  const double half = 0.5 * omega * h;
  // sin(half) / h, without underflow trouble for tiny h
  const double ratio =
      std::fabs(half) < 1e-8 ? 0.5 * omega * (1 - half * half / 6) : std::sin(half) / h;
  return c1 + c2 * (tau + tau0) + 2 * amp * std::cos(0.5 * omega * (tau + tau0) + phase) * ratio;
}

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kInvTwoPi = 1 / kTwoPi;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// x - 2 pi k in [-pi, pi] as libm reduces it: 2 pi in three parts of <= 30 bits, so that
// k * part is exact for |k| < 2^23 (Cody-Waite); beyond that, the plain remainder.
inline double reduce(double x) {
  constexpr double P1 = 6.283185303211212, P2 = 3.9683743166540886e-09, P3 = 2.068073192717642e-18;
  const double k = std::floor(x * kInvTwoPi + 0.5);
  if (std::fabs(k) < 8388608.0) return ((x - k * P1) - k * P2) - k * P3;
  return std::remainder(x, kTwoPi);
}

constexpr double inv_fact(int n) {
  double f = 1;
  for (int i = 2; i <= n; ++i) f *= i;
  return 1 / f;
}

// sin x - x and cos x - 1 + x^2/2 by their series, |x| < 1 (truncation < 2e-19 relative).
inline void series(double x, double& sms, double& c2r) {
  constexpr double s3 = -inv_fact(3), s5 = inv_fact(5), s7 = -inv_fact(7), s9 = inv_fact(9),
                   s11 = -inv_fact(11), s13 = inv_fact(13), s15 = -inv_fact(15),
                   s17 = inv_fact(17), s19 = -inv_fact(19);
  constexpr double k4 = inv_fact(4), k6 = -inv_fact(6), k8 = inv_fact(8), k10 = -inv_fact(10),
                   k12 = inv_fact(12), k14 = -inv_fact(14), k16 = inv_fact(16),
                   k18 = -inv_fact(18), k20 = inv_fact(20);
  const double z = x * x;
  double ps, pc;
  if (z < 1e-8) {  // |x| < 1e-4: the next terms are below 1e-24 relative
    ps = s3 + z * (s5 + z * s7);
    pc = k4 + z * (k6 + z * k8);
  } else if (z < 1e-3) {  // likewise
    ps = s3 + z * (s5 + z * (s7 + z * (s9 + z * s11)));
    pc = k4 + z * (k6 + z * (k8 + z * (k10 + z * k12)));
  } else {
    ps = s3 + z * (s5 + z * (s7 + z * (s9 + z * (s11 + z * (s13 + z * (s15 + z * (s17 +
                                                                            z * s19)))))));
    pc = k4 + z * (k6 + z * (k8 + z * (k10 + z * (k12 + z * (k14 + z * (k16 + z * (k18 +
                                                                              z * k20)))))));
  }
  sms = x * z * ps;
  c2r = z * z * pc;
}

// One sample of the searched function r at h: value, first and second derivative, and
// sin and cos of psi = theta + omega h (to rotate from). The magnitude of the terms summed
// into the value (its rounding error is ~eps times it) is computed when asked for
// (Finder::magnitude); a sample near lo keeps the one term that needs its series.
struct Sample {
  double h = 0, v = 0, d = 0, dd = 0;
  double sn = 0, cs = 1;
  double series_mag = 0;  // near lo: |amp| (|E_K| + |O_K|)
  int gen = 0;            // rotations since sin and cos were last evaluated directly
  bool near = false;      // evaluated from the Taylor remainders at lo (Finder::near_lo)
};

// {h : a h^2 + b h + c <= 0} as at most two closed intervals (ends may be infinite).
struct Intervals {
  int n = 0;
  double lo[2] = {0, 0}, hi[2] = {0, 0};
  void add(double l, double h) {
    lo[n] = l;
    hi[n] = h;
    ++n;
  }
};

Intervals nonpositive(double a, double b, double c) {
  Intervals out;
  if (a == 0) {
    if (b > 0) out.add(-kInf, -c / b);
    else if (b < 0) out.add(-c / b, kInf);
    else if (c <= 0) out.add(-kInf, kInf);
    return out;
  }
  const double disc = b * b - 4 * a * c;
  if (!(disc >= 0)) {
    if (a < 0) out.add(-kInf, kInf);
    return out;
  }
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));  // no cancellation
  double r1 = 0, r2 = 0;
  if (q != 0) {
    r1 = q / a;
    r2 = c / q;
    if (r1 > r2) std::swap(r1, r2);
  }
  if (a > 0) {
    out.add(r1, r2);
  } else {
    out.add(-kInf, r1);
    out.add(r2, kInf);
  }
  return out;
}

template <int K>
class Finder {
 public:
  Finder(const Motion& f, double lo, double hi, const RootOptions& o)
      : lo_(lo), hi_(hi), H_(hi - lo), touch_(std::max(0.0, o.touch_tolerance)),
        time_tol_(std::max(0.0, o.time_tolerance)), max_pieces_(o.max_pieces) {
    double amp = f.amp, w = f.omega, ph = f.phase;
    if (w < 0) {  // amp sin(w t + ph) = -amp sin(|w| t - ph)
      w = -w;
      ph = -ph;
      amp = -amp;
    }
    double a0 = f.c0 + lo * (f.c1 + f.c2 * lo);
    const double a1 = f.c1 + 2 * f.c2 * lo;
    const double a2 = f.c2;
    if (w == 0) {  // the sinusoid is a constant
      a0 += amp * std::sin(ph);
      amp = 0;
    }
    amp_ = amp;
    w_ = w;
    aw_ = amp * w;
    aww_ = aw_ * w;
    inv_w_ = w > 0 ? 1 / w : 0;
    if (amp != 0) {
      // (an event's phase plus an offset from lo = 0 needs no reduction: theta_ is only
      // ever added to and reduced again)
      theta_ = lo == 0 && std::fabs(ph) <= 4 * std::numbers::pi ? ph : reduce(w * lo + ph);
      given_ = o.sin_at_lo == o.sin_at_lo && o.cos_at_lo == o.cos_at_lo && w == f.omega;
      if (given_) {
        st_ = o.sin_at_lo;
        ct_ = o.cos_at_lo;
      } else if (K > 0) {  // K = 0 needs sin theta only when lo is inside the band
        st_ = std::sin(theta_);
        ct_ = std::cos(theta_);
      }
    }
    const double st = st_, ct = ct_;
    switch (K) {
      case 0:
        p0_ = a0, p1_ = a1, p2_ = a2;
        break;
      case 1:
        q1_ = a1, q2_ = a2;
        p0_ = -amp * st, p1_ = a1, p2_ = a2;
        lead_ = a1 + aw_ * ct;
        next_ = 2 * a2 - aww_ * st;
        break;
      case 2:
        q2_ = a2;
        p0_ = -amp * st, p1_ = -aw_ * ct, p2_ = a2;
        lead_ = 2 * a2 - aww_ * st;
        next_ = -aww_ * w * ct;
        break;
      default:  // 3: the quadratic part of f drops out entirely
        p0_ = -amp * st, p1_ = -aw_ * ct, p2_ = 0.5 * aww_ * st;
        lead_ = -aww_ * w * ct;
        break;
    }
    lead_over_fact_ = lead_ * inv_fact(K);
    // r >= lead h^K / K! - M h^(K+1) / (K+1)! with M >= |r^(K+1)|: no root before
    // (K + 1) lead / M (with K = 1 the quadratic part's curvature counts too)
    if (K > 0) {
      const double M = K == 1   ? std::fabs(aww_) + 2 * std::fabs(a2)
                       : K == 2 ? std::fabs(aww_) * w
                                : std::fabs(aww_) * w * w;
      safe_ = M > 0 ? 0.99 * (K + 1) * lead_ / M : kInf;
    }
    finite_ = std::isfinite(a0) && std::isfinite(a1) && std::isfinite(a2) && std::isfinite(aww_) &&
              std::isfinite(ph) && std::isfinite(lo);
  }

  bool finite() const { return finite_; }

  // f falls to or below zero right after lo: the precondition fails, contact persists.
  bool contact_at_lo() {
    if (K == 0) {
      if (p0_ > std::fabs(amp_)) return false;
      start_ = at(0);  // the walk starts here when lo is inside the band: one sine, not two
      have_start_ = true;
      return !(start_.v > 0);
    }
    if (lead_ < 0) return true;
    return lead_ == 0 && K < 3 && next_ < 0;
  }

  std::optional<double> run() {
    const double A = std::fabs(amp_);
    const double margin = 8 * kEps * (std::fabs(p0_) + A);
    const Intervals band = nonpositive(p2_, p1_, p0_ - (A + touch_ + margin));
    out_ = nonpositive(p2_, p1_, p0_ + (A + margin));
    long pieces = 0;
    bool ready = false;
    for (int i = 0; i < band.n; ++i) {
      const double hs = std::max(band.lo[i], 0.0);
      const double he = std::min(band.hi[i], H_);
      if (!(he > 0) || hs > he || he <= safe_) continue;  // safe_: too close to the known root at lo
      if (!ready) setup_curvature(), ready = true;
      if (auto h = walk(hs, he, pieces)) return to_tau(*h);
    }
    return std::nullopt;
  }

 private:
  // ---- samples of r ----------------------------------------------------------------
  // r = P(h) + amp sin(psi), given sin and cos of psi
  Sample plain(double h, double sn, double cs) const {
    Sample p;
    p.h = h;
    p.sn = sn;
    p.cs = cs;
    p.v = p0_ + h * (p1_ + p2_ * h) + amp_ * sn;
    p.d = p1_ + 2 * p2_ * h + aw_ * cs;
    p.dd = 2 * p2_ - aww_ * sn;
    return p;
  }

  // K >= 1 and |s| < 1: r from the Taylor remainders of cos s and sin s at lo
  Sample near_lo(double h) const {
    const double s = w_ * h;
    double sms, c2r;
    series(s, sms, c2r);
    const double cm1 = c2r - 0.5 * s * s, sn = s + sms;  // cos s - 1, sin s
    // cos s and sin s minus their Taylor terms of degree < m, m = 0..3
    const double E[4] = {1 + cm1, cm1, cm1, c2r};
    const double O[4] = {sn, sn, sms, sms};
    constexpr int m1 = K > 0 ? K - 1 : 0, m2 = K > 1 ? K - 2 : 0;
    Sample p;
    p.h = h;
    p.v = h * (q1_ + q2_ * h) + amp_ * (st_ * E[K] + ct_ * O[K]);
    p.d = q1_ + 2 * q2_ * h + aw_ * (ct_ * E[m1] - st_ * O[m1]);
    p.dd = 2 * q2_ - aww_ * (st_ * E[m2] + ct_ * O[m2]);
    p.series_mag = std::fabs(amp_) * (std::fabs(E[K]) + std::fabs(O[K]));
    p.near = true;
    p.sn = st_ * (1 + cm1) + ct_ * sn;
    p.cs = ct_ * (1 + cm1) - st_ * sn;
    return p;
  }

  bool use_near_lo(double h) const { return K > 0 && amp_ != 0 && std::fabs(w_ * h) < 1.0; }

  Sample at(double h) const {
    if (amp_ == 0) return plain(h, 0, 0);
    if (use_near_lo(h)) return near_lo(h);
    if (given_ && h == 0) return plain(h, st_, ct_);
    const double psi = theta_ + w_ * h;
    return plain(h, std::sin(psi), std::cos(psi));
  }

  // Within 2 rad of an evaluated sample, sin and cos of psi are rotated from it by the
  // half-angle series: no libm call. Each rotation adds an ulp or two, so chains stop at two.
  Sample at(double h, const Sample& from) const {
    if (amp_ == 0) return plain(h, 0, 0);
    if (use_near_lo(h)) return near_lo(h);
    const double ds = w_ * (h - from.h);
    if (!(std::fabs(ds) < 2.0) || from.gen >= 2) return at(h);
    const double x = 0.5 * ds;
    double sms, c2r;
    series(x, sms, c2r);
    const double sx = x + sms, cx = 1 + (c2r - 0.5 * x * x);  // sin, cos of ds/2
    const double cm1 = -2 * sx * sx, sn = 2 * sx * cx;        // cos ds - 1, sin ds
    Sample p = plain(h, from.sn + (from.sn * cm1 + from.cs * sn),
                     from.cs + (from.cs * cm1 - from.sn * sn));
    p.gen = from.gen + 1;
    return p;
  }

  // At an inflection point sin(psi) = kappa and cos(psi) = kind cos(alpha).
  Sample at_inflection(double h, int kind) const {
    if (use_near_lo(h)) return near_lo(h);
    return plain(h, kappa_, kind * cos_alpha_);
  }

  // Rounding error bound of a sample's value: sums of mag, sin and cos within an ulp,
  // plus an ulp or so per rotation.
  double noise(const Sample& p) const { return (2 + p.gen) * kEps * magnitude(p); }
  double magnitude(const Sample& p) const {
    const double h = std::fabs(p.h);
    if (p.near)
      return h * (std::fabs(q1_) + std::fabs(q2_ * p.h)) + p.series_mag +
             h * (std::fabs(p.d) + std::fabs(q1_) + 2 * std::fabs(q2_ * p.h));
    return std::fabs(p0_) + std::fabs(amp_) + h * (std::fabs(p1_) + std::fabs(p2_ * p.h)) +
           h * (std::fabs(p.d) + std::fabs(p1_) + 2 * std::fabs(p2_ * p.h));
  }

  double tol(double h) const {
    return std::max({time_tol_, 4 * kEps * (std::fabs(lo_) + std::fabs(h)),
                     std::numeric_limits<double>::min()});
  }

  double to_tau(double h) const {
    double tau = lo_ + h;
    if (tau <= lo_) tau = std::nextafter(lo_, kInf);
    return std::min(tau, hi_);
  }

  // ---- convexity pieces -----------------------------------------------------------
  void setup_curvature() {
    single_ = true;
    single_convex_ = p2_ >= 0;  // also right for a linear r
    if (amp_ == 0 || aww_ == 0) return;
    const double kappa = (K == 3) ? st_ : 2 * p2_ / aww_;
    if (!(std::fabs(kappa) < 1)) {  // r'' never changes sign (|2 p2| >= |amp| omega^2 > 0)
      single_convex_ = p2_ > 0;
      return;
    }
    single_ = false;
    const double alpha = std::asin(kappa);  // sin(psi) > kappa on psi in (alpha, pi - alpha)
    double b1 = alpha - theta_;
    b1 -= kTwoPi * std::floor(b1 * kInvTwoPi);
    beta1_ = b1;                           // s where such an "upper" arc starts, in [0, 2 pi)
    w_up_ = std::numbers::pi - 2 * alpha;  // its length, in (0, 2 pi)
    up_convex_ = amp_ < 0;                 // r'' = amp omega^2 (kappa - sin(psi))
    kappa_ = kappa;
    cos_alpha_ = std::sqrt((1 - kappa) * (1 + kappa));
  }

  // A convexity piece in s = omega h: the arc [.., se) and whether it is an upper arc
  // (sin(psi) > kappa), whose phase base is beta1 + 2 pi k.
  struct Piece {
    double base = 0, se = kInf;
    bool up = false;
  };

  // The convexity piece that starts at h0 (the next one when h0 is at its end).
  Piece piece_after(double h0) const {
    Piece c;
    if (single_) return c;
    const double s0 = w_ * h0;
    const double tiny = 16 * kEps * std::max(1.0, std::fabs(s0));
    c.base = beta1_ + kTwoPi * std::floor((s0 - beta1_) * kInvTwoPi);
    c.up = (s0 - c.base) < w_up_;
    c.se = c.up ? c.base + w_up_ : c.base + kTwoPi;
    for (int i = 0; i < 4 && c.se - s0 <= tiny; ++i) c = next_piece(c);  // at a boundary (or a sliver)
    return c;
  }

  // The piece after c, which ends where c ends: no floor, no reduction.
  Piece next_piece(Piece c) const {
    if (single_) return c;
    if (c.up) {
      c.se = c.base + kTwoPi;  // the lower arc [base + w_up, base + 2 pi)
    } else {
      c.base += kTwoPi;  // the next upper arc [base + 2 pi, base + 2 pi + w_up)
      c.se = c.base + w_up_;
    }
    c.up = !c.up;
    return c;
  }

  // A piece's end (in h), convexity and `kind`: 0 none (infinite), +1 a point where
  // psi = alpha (mod 2 pi), -1 one where psi = pi - alpha.
  void piece_end(const Piece& c, double& end, bool& convex, int& kind) const {
    if (single_) {
      end = kInf;
      convex = single_convex_;
      kind = 0;
      return;
    }
    end = c.se * inv_w_;
    convex = c.up ? up_convex_ : !up_convex_;
    kind = c.up ? -1 : +1;
  }

  // ---- the walk over one interval where a root is possible -----------------------
  double cap_after(double h) const {  // first point >= h where r < 0 is certain (inf: none)
    double c = kInf;
    for (int i = 0; i < out_.n; ++i)
      if (out_.hi[i] >= h) c = std::min(c, std::max(out_.lo[i], h));
    return c;
  }

  // Where P is nondecreasing on [x0, inf), r(h + T) >= r(h): one clean drive period after
  // x0 proves that no root follows.
  double periodic_stop(double hs) const {
    if (amp_ == 0) return kInf;
    double x0 = kInf;
    if (p2_ > 0) x0 = std::max(hs, -p1_ / (2 * p2_));
    else if (p2_ == 0 && p1_ >= 0) x0 = hs;
    return x0 + kTwoPi / w_;
  }

  std::optional<double> walk(double hs, double he, long& pieces) const {
    Sample x = have_start_ && hs == 0 && !std::signbit(hs) ? start_ : at(hs);
    if (hs > 0 && x.v <= 0) return hs;  // at the band's entry f >= touch up to rounding
    double cap = cap_after(hs);
    const double stop = periodic_stop(hs);
    Piece piece = piece_after(x.h);
    for (bool first = true;; first = false) {
      double b;
      bool convex;
      int kind;
      // after a piece walked to its natural end, the next one follows it (no floor)
      if (!first) piece = x.h == piece.se * inv_w_ ? next_piece(piece) : piece_after(x.h);
      piece_end(piece, b, convex, kind);
      if (cap > x.h && cap < b) b = cap, kind = 0;
      const bool last = b >= he;
      if (last) b = he, kind = 0;
      if (convex && x.d >= 0 && last) return std::nullopt;  // increasing to the end
      const Sample y = kind != 0 ? at_inflection(b, kind) : at(b, x);
      if (!convex) {
        if (y.v <= 0) return solve(x, y);
      } else if (x.d < 0) {
        if (y.d <= 0) {
          if (y.v <= 0) return solve(x, y);
        } else if (y.v < -noise(y)) {
          return solve(x, y);
        } else if (auto r = valley(x, y)) {
          return r;
        }
      }
      if (y.v <= 0) return solve(x, y);  // only rounding gets here; keeps r(x) > 0 below
      if (last || b >= stop) return std::nullopt;
      if (++pieces > max_pieces_)
        throw NumericalError("first_root: more than " + std::to_string(max_pieces_) +
                             " curvature pieces walked (a quadratic part hovering within "
                             "rounding of the sinusoid amplitude)");
      if (cap <= b) cap = cap_after(b);
      x = y;
    }
  }

  // ---- a convex piece whose minimum is inside: r(a) > 0, r'(a) < 0 < r'(b) ----------
  std::optional<double> valley(const Sample& a, const Sample& b) const {
    Sample zl = a, zr = b, xl = a, best = a.v <= b.v ? a : b, cur, aL = a, aR = b;
    bool have = false;
    double step_old = b.h - a.h;
    for (int it = 0; it < 200; ++it) {
      // r >= max of the tangents at zl and zr (convexity): exit if that stays above touch
      const double t = (zr.v - zl.v - zr.d * (zr.h - zl.h)) / (zl.d - zr.d);
      const double lb = zl.v + zl.d * t;
      if (lb > touch_ + 16 * kEps * (magnitude(zl) + magnitude(zr))) return std::nullopt;
      const double w = zr.h - zl.h;
      const double tl = tol(zr.h);
      if (w <= tl) break;
      double c = kNaN;
      if (!have) {
        c = zl.h - zl.d * w / (zr.d - zl.d);  // secant on r'
      } else if (cur.dd > 0) {
        const double step = cur.d / cur.dd;  // Newton on r'
        if (std::fabs(step) <= 0.5 * step_old) {
          c = cur.h - step;
          step_old = std::fabs(step);
        }
      }
      if (!(c > zl.h && c < zr.h)) {
        c = zl.h + 0.5 * w;
        step_old = 0.5 * w;
      }
      cur = at(c, c - aL.h < aR.h - c ? aL : aR);  // rotated from anchors, never chained
      if (cur.gen == 0) (cur.d < 0 ? aL : aR) = cur;
      have = true;
      if (cur.v < best.v) best = cur;
      if (cur.v < -noise(cur)) return solve(xl, cur);
      if (cur.d < 0) {
        zl = cur;
        if (cur.v > 0) xl = cur;  // before the minimum: before any root too
      } else if (cur.d > 0) {
        zr = cur;
      } else {
        break;  // exactly stationary
      }
      if (cur.dd > 0 && std::fabs(cur.d) <= 0.25 * tl * cur.dd) break;  // Newton step < tol
    }
    // a minimum within rounding of [0, touch] is a grazing contact: its tangency point
    if (best.v > touch_ + noise(best)) return std::nullopt;
    if (best.v >= -noise(best)) return best.h;
    return solve(xl, best);
  }

  // ---- bracketed polish: r(x) > 0 (or x = 0 at the known root), r(y) <= 0, and r crosses
  // zero once on [x, y] ------------------------------------------------------------------
  // Halley step from p toward the root (r' < 0 there); Newton if Halley's correction
  // would more than double the step; NaN if r' >= 0.
  static double halley(const Sample& p) {
    if (!(p.d < 0)) return kNaN;
    const double d2 = p.d * p.d, den = 2 * d2 - p.v * p.dd;
    return den > d2 ? p.h - 2 * p.v * p.d / den : p.h - p.v / p.d;
  }

  // `predicted`: Halley's step from the moving end when the caller has it (else NaN)
  double step_from(bool left, const Sample& x, const Sample& y, double tl, double predicted = kNaN) const {
    double c;
    if (left && x.h == 0 && K > 0) {
      // r(0) = 0 at the known root: interpolate r / h^K, which starts at lead / K!
      double hk = y.h;
      for (int i = 1; i < K; ++i) hk *= y.h;
      const double g0 = lead_over_fact_, gy = y.v / hk;
      c = g0 > 0 && gy <= 0 ? g0 * y.h / (g0 - gy) : kNaN;
      if (K < 3 && c == c) {
        // with the known slope of r / h^K at 0 too: the interpolating quadratic's root
        const double g1 = next_ * inv_fact(K + 1), a = (gy - g0 - g1 * y.h) / (y.h * y.h);
        const Intervals q = nonpositive(a, g1, g0);
        for (int i = 0; i < q.n; ++i)
          if (q.lo[i] > 0 && q.lo[i] <= y.h) {
            c = q.lo[i];
            break;
          }
      }
    } else {
      c = predicted == predicted ? predicted : halley(left ? x : y);
    }
    // a predicted step below the tolerance becomes a probe half a tolerance past it,
    // which closes the bracket from the other side
    if (left) {
      if (c >= x.h) c = std::max(c, x.h + 0.5 * tl);
    } else if (c <= y.h) {
      c = std::min(c, y.h - 0.5 * tl);
    }
    return (c > x.h && c < y.h) ? c : kNaN;
  }

  double solve(Sample x, Sample y) const {
    Sample ax = x, ay = y;  // samples are rotated from these anchors, never chained
    // first from the end predicting the shorter Newton step (from the known root at 0: the
    // chord of r / h^K), then from the end that moved last (after an overshoot that is the
    // new end, right next to the root)
    bool from_x = (x.h == 0 && K > 0) ||
                  (x.d < 0 && !(y.d < 0 && std::fabs(y.v * x.d) < std::fabs(x.v * y.d)));
    double last_step = kInf, predicted = kNaN;
    int slow = 0;
    for (int it = 0; it < 200; ++it) {
      const double w = y.h - x.h;
      const double tl = tol(y.h);
      if (w <= tl) break;
      double c = step_from(from_x, x, y, tl, predicted);
      if (!(c == c)) c = step_from(!from_x, x, y, tl);
      // Halley converging from one side leaves the other end in place; bisect only when
      // the steps themselves stop shrinking fast (twice in a row), or there is no step
      const double step = (c == c) ? std::min(c - x.h, y.h - c) : kInf;
      slow = step > 0.25 * last_step ? slow + 1 : 0;
      last_step = step;
      if (!(c == c) || slow >= 2) {
        c = x.h + 0.5 * w;
        slow = 0;
        last_step = 0.5 * w;
      }
      const Sample p = at(c, c - ax.h < ay.h - c ? ax : ay);
      from_x = p.v > 0;
      if (p.gen == 0) (from_x ? ax : ay) = p;
      if (from_x) x = p;
      else y = p;
      predicted = halley(p);
      const double closed = close_from(p, predicted, x, y, tol(y.h));
      if (closed == closed) return closed;
    }
    return y.h;
  }

  // The bracket closed from sample p's Taylor expansion, without another sample: with
  // |r'''| <= |amp| omega^3, r(p.h + s) is within R(s) = |amp| omega^3 |s|^3 / 6 (plus the
  // rounding of d and dd) of m(s) = v + d s + dd s^2 / 2, the value's own rounding trusted
  // as a probe's sign would be. Around the model's root s* (Halley's
  // step), [s* - e, s* + e] is a bracket when m - R > 0 at its left end and m + R <= 0 at
  // its right end; if it is at most tl wide, its right end (inside [x, y]) is returned,
  // else NaN.
  // `c`: Halley's step from p.
  double close_from(const Sample& p, double c, const Sample& x, const Sample& y, double tl) const {
    if (!(c == c) || (K > 0 && p.h == 0)) return kNaN;  // NaN: r'(p) >= 0
    const double s = c - p.h, as = std::fabs(s), ad = -p.d;
    const double m3 = std::fabs(aww_) * w_ / 6;
    if (m3 * as * as * as > 0.25 * tl * ad) return kNaN;  // the cubic term alone is too wide
    const double g = 4 + p.gen;
    const double nd = 2 * g * kEps * (std::fabs(p1_) + std::fabs(q1_) + 2 * (std::fabs(p2_) + std::fabs(q2_)) * std::fabs(p.h) + std::fabs(aw_));
    const double ndd = 2 * g * kEps * (2 * (std::fabs(p2_) + std::fabs(q2_)) + std::fabs(aww_));
    const auto model = [&](double t) { return p.v + t * (p.d + 0.5 * p.dd * t); };
    const auto bound = [&](double t) {
      const double a = std::fabs(t);
      return a * (nd + a * (0.5 * ndd + a * m3)) +
             4 * kEps * (std::fabs(p.v) + a * (std::fabs(p.d) + a * std::fabs(p.dd)));
    };
    const double num = std::fabs(model(s)) + bound(as + tl);
    if (!(3 * num <= 0.75 * tl * ad)) return kNaN;  // 2 e <= tl, e below
    const double e = 1.5 * num / ad + 0.125 * tl;
    const double sl = s - e, sr = s + e;
    const bool left_known = p.h + sl <= x.h, right_known = p.h + sr >= y.h;
    if (!left_known && !(model(sl) - bound(sl) > 0)) return kNaN;
    if (!right_known && !(model(sr) + bound(sr) <= 0)) return kNaN;
    if (right_known) return y.h;
    return p.h + sr > x.h ? p.h + sr : kNaN;
  }

  // frame and options
  double lo_, hi_, H_;
  double touch_, time_tol_;
  long max_pieces_;
  // r = P(h) + amp sin(theta + omega h); near lo (K >= 1) r = q1 h + q2 h^2 + amp * remainders
  double p0_ = 0, p1_ = 0, p2_ = 0, q1_ = 0, q2_ = 0;
  double inv_w_ = 0;  // 1 / omega (0 for omega = 0)
  double amp_ = 0, w_ = 0, theta_ = 0, st_ = 0, ct_ = 1, aw_ = 0, aww_ = 0;
  double lead_ = 0, next_ = 0, lead_over_fact_ = 0;  // K >= 1: r^(K)(0) and r^(K+1)(0)
  double safe_ = 0;                                    // K >= 1: r > 0 on (0, safe_]
  bool finite_ = true;
  bool given_ = false;  // st_, ct_ from RootOptions::sin_at_lo, cos_at_lo
  Sample start_;  // K = 0: the sample at lo, when contact_at_lo needed it
  bool have_start_ = false;
  // convexity pieces
  bool single_ = true, single_convex_ = true, up_convex_ = false;
  double beta1_ = 0, w_up_ = 0, kappa_ = 0, cos_alpha_ = 1;
  Intervals out_;
};

template <int K>
std::optional<double> search(const Motion& f, double lo, double hi, const RootOptions& options) {
  Finder<K> finder(f, lo, hi, options);
  if (!finder.finite()) throw NumericalError("first_root: non-finite Motion coefficients or lo");
  if (finder.contact_at_lo()) return lo;
  return finder.run();
}

}  // namespace

std::optional<double> first_root(const Motion& f, double lo, double hi, bool root_at_lo,
                                 const RootOptions& options) {
  if (!(hi > lo)) return std::nullopt;
  if (!root_at_lo) return search<0>(f, lo, hi, options);
  switch (options.root_order) {
    case 1: return search<1>(f, lo, hi, options);
    case 2: return search<2>(f, lo, hi, options);
    case 3: return search<3>(f, lo, hi, options);
    default:
      throw std::invalid_argument("first_root: RootOptions::root_order must be 1, 2 or 3, got " +
                                  std::to_string(options.root_order));
  }
}

}  // namespace gallop
