#pragma once
// Two-parameter continuation of a fold, a flip or a grazing of a periodic orbit (model.md
// s.9): the curve in the (lambda, mu) plane along which the orbit keeps a multiplier at +1
// (fold) or -1 (flip), or a foot touching the floor mid-flight (grazing): e.g. the exact
// edges of a period-1 window over drive.voltage x contact.restitution.
//
// Extended system in the scaled unknowns of continuation.hpp, x = (z, lambda, mu):
//
//     G(z, lambda, mu) = F^P(z) - z - (2 pi K, 0, ...) = 0     (dim equations)
//     psi(z, lambda, mu) = det(S^-1 DF S - I) = 0              fold
//                       or det(S^-1 DF S + I) = 0              flip
//                       or the flight clearance = 0            grazing (flight_clearance.hpp:
//                          the smallest interior minimum of a free foot's gap)
//
// a curve continued by the same pseudo-arclength predictor-corrector as a branch (its
// derivatives: docs/methods.md, "Two-parameter curves"); a converged point solves G = 0
// and psi = 0 to the tolerance.
// The curve ends where lambda or mu leaves its interval, after max_steps points, where
// the orbit's itinerary changes (grazing, sticking), or where no corrector converges.
//
// Numerics only: no I/O.
#include <functional>
#include <string>
#include <vector>

#include "gallop/analysis/continuation.hpp"
#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/engine/engine_concept.hpp"
#include "gallop/engine/rigid_engine.hpp"

namespace gallop {

// The engine at parameter values (lambda, mu).
template <LinearisableEngine Engine>
using EngineFamily2 = std::function<Engine(double lambda, double mu)>;

struct CurveOptions : ArclengthOptions {  // from, to: lambda's interval
  double from2 = 0, to2 = 0;     // mu's interval; the curve starts towards to2
  double scale = 0, scale2 = 0;  // 0: |to - from|, |to2 - from2|
  // Called after every accepted point of the curve with the points so far (progress).
  std::function<void(std::size_t points)> on_point;
};

struct CurvePoint {
  double value = 0, value2 = 0;  // lambda, mu
  SectionState z;                // phase in [0, 2 pi)
  int foot = 0, impacts = 0;
  std::int64_t cycles = 0;
  std::vector<std::complex<double>> multipliers;
};

struct SpecialPointCurve {
  SpecialPoint type = SpecialPoint::none;
  std::vector<CurvePoint> points;
  std::string end;  // "interval", "max_steps", "grazing", "sticking", "failure: ..."
};

// Follow the fold, flip or grazing `start` (a point of a branch found at mu = mu0, e.g. by
// continue_orbit) in (lambda, mu). Throws std::invalid_argument for another type and
// NumericalError if the extended system does not converge at the start.
template <LinearisableEngine Engine>
SpecialPointCurve follow_special_point(const EngineFamily2<Engine>& engine_at, const BranchPoint& start, double mu0,
                                       const CurveOptions& options);

extern template SpecialPointCurve follow_special_point(const EngineFamily2<RigidEngine>&, const BranchPoint&, double,
                                                       const CurveOptions&);

}  // namespace gallop
