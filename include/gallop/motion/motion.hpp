#pragma once
// The closed-form function class every gap and contact force of the rigid engine
// belongs to between events: a quadratic in local time plus one sinusoid at the
// drive frequency,
//
//     f(tau) = c0 + c1 tau + c2 tau^2 + amp sin(omega tau + phase),
//
// and a root finder that returns the FIRST root after a given time with a
// guarantee: the answer comes from exact curvature intervals (f'' is itself
// constant + sinusoid, so the places where f changes from convex to concave are
// known in closed form), never from sign checks at sample points. Grazing
// contacts (double roots, dips shorter than any step) are therefore found.
#include <limits>
#include <optional>

namespace gallop {

struct Motion {
  double c0 = 0, c1 = 0, c2 = 0;          // quadratic part
  double amp = 0, omega = 0, phase = 0;   // sinusoid (amp may be any sign; omega >= 0)

  double value(double tau) const;
  double derivative(double tau) const;
  double second_derivative(double tau) const;
  // f(tau) / (tau - tau0) for a function known to vanish at tau0, evaluated without
  // the cancellation of f(tau) - f(tau0) (model.md s.6: just after an impact the gap
  // is zero and searching the gap itself finds that same root again).
  double divided_value(double tau, double tau0) const;
};

struct RootOptions {
  // A local minimum of f at or below this value counts as a (grazing) root and its
  // tangency point is returned. A minimum within the rounding error of f of zero (on
  // either side) is treated the same way, so an exact double root is never missed; a
  // minimum further below zero gives its first crossing.
  double touch_tolerance = 0.0;
  // Width of the bracket at which a root is accepted, in units of tau. A width of a
  // few ulps of tau is always accepted, so 0 means "as tight as doubles allow".
  double time_tolerance = 1e-15;
  // Only with root_at_lo: the order of the known root at lo. 1: f(lo) = 0 < f'(lo)
  // (a foot leaving the floor after an impact). 2: f(lo) = f'(lo) = 0 < f''(lo).
  // 3: f(lo) = f'(lo) = f''(lo) = 0 < f'''(lo) (a foot lifting off from sticking, where
  // the normal force and so the relative acceleration cross zero). The search runs on
  // f minus its Taylor polynomial of degree root_order - 1 at lo, divided by
  // (tau - lo)^root_order: the computed residues of those low derivatives at lo are
  // treated as rounding and never produce a root within rounding of lo.
  int root_order = 1;
  // Safety bound on the curvature pieces walked (2 per drive period). The walk is
  // bounded analytically in every case but pathological near-constant ones (a
  // quadratic part hovering within rounding of |amp| for this many pieces); exceeding
  // it throws NumericalError.
  long max_pieces = 1L << 20;
  // sin and cos of omega lo + phase when the caller has them (an event's phase, rotated
  // by a tabulated offset): the finder then evaluates no sinusoid at lo. NaN: its own.
  double sin_at_lo = std::numeric_limits<double>::quiet_NaN();
  double cos_at_lo = std::numeric_limits<double>::quiet_NaN();
};

// First tau in (lo, hi] with f(tau) <= 0, given f > 0 just after lo (hi may be +inf).
// When `root_at_lo` is true, f(lo) = 0 is a known root with f'(lo) > 0 (the foot just
// left the floor) and the search runs on f / (tau - lo) (see RootOptions::root_order
// for roots of higher order). Returns nullopt when f stays positive on (lo, hi].
// Far-away stretches where the quadratic part alone keeps f away from zero (|amp|
// below it) are skipped analytically.
// The result r satisfies lo < r <= hi and f(r) <= 0 up to the rounding of f (or
// f(r) <= touch_tolerance at a grazing minimum). Precondition violations are not
// errors: if f(lo) <= 0 (root_at_lo false), or f falls below zero right after lo
// (root_at_lo true with the leading derivative at lo negative), lo itself is returned,
// meaning "contact persists". Returns nullopt if hi <= lo or either is NaN.
// Throws NumericalError for non-finite coefficients or lo, or past max_pieces, and
// std::invalid_argument for a root_order other than 1, 2 or 3; nothing otherwise, and
// it never allocates.
std::optional<double> first_root(const Motion& f, double lo, double hi, bool root_at_lo = false,
                                 const RootOptions& options = {});

}  // namespace gallop
