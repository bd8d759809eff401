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
  // A local minimum of f at or below this value counts as a (grazing) root.
  double touch_tolerance = 0.0;
  // Width of the bracket at which a root is accepted, in units of tau.
  double time_tolerance = 1e-15;
};

// First tau in (lo, hi] with f(tau) <= 0, given f > 0 just after lo.
// When `root_at_lo` is true, f(lo) = 0 is a known root with f'(lo) > 0 (the foot just
// left the floor) and the search runs on f / (tau - lo). Returns nullopt when f stays
// positive on (lo, hi]. Far-away stretches where the quadratic part alone keeps f
// away from zero (|amp| below it) are skipped analytically.
std::optional<double> first_root(const Motion& f, double lo, double hi, bool root_at_lo = false,
                                 const RootOptions& options = {});

}  // namespace gallop
