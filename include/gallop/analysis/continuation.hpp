#pragma once
// Pseudo-arclength continuation of periodic orbits of the rigid contact model in one
// parameter (docs/model.md s.9): the curve G(z, lambda) = F^P(z; lambda) - z - (2 pi K, 0, ...)
// = 0 in (section point z of periodic_orbit.hpp, parameter lambda), followed through
// folds, along stable and unstable parts alike. Folds, flips and Neimark-Sacker points
// are located by test functions on the multipliers of DF (det(DF - I), det(DF + I), the
// bialternate product) to locate_tolerance relative in lambda; a branch ends where lambda
// leaves [from, to], after max_steps points, or where the orbit's itinerary changes
// (grazing, sticking; a changed chatter count goes on as a new branch with P +/- 1); at
// a flip the doubled branch is followed while switch_depth remains. Units: phase in rad,
// velocities over g / omega, lambda over parameter_scale. Scaling, convergence floor,
// step control and location: docs/methods.md, "Continuation".
//
// Numerics only: no I/O. InputError from the engine family at the start value
// propagates; elsewhere a value the family refuses (a Newton iterate past a key's range)
// is a failed trial, as is one more than half the interval outside it.
#include <complex>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/engine/engine_concept.hpp"
#include "gallop/engine/rigid_engine.hpp"

namespace gallop {

// The engine at parameter value lambda (the CLI: the design with the varied key set,
// through the engine factory). Called for every lambda the continuation visits.
template <LinearisableEngine Engine>
using EngineFamily = std::function<Engine(double lambda)>;

enum class SpecialPoint { none, fold, flip, neimark_sacker, grazing, sticking };
const char* to_string(SpecialPoint s);

// The pseudo-arclength controls a branch and a special-point curve (special_point_curve.hpp)
// share; steps are in the scaled arclength.
struct ArclengthOptions {
  double from = 0, to = 0;        // the parameter's interval
  std::int64_t max_steps = 1000;  // accepted points
  double step = 1e-2;             // first step
  double min_step = 1e-9;
  double max_step = 5e-2;
  int corrector_iterations = 12;
  // Scaled residual a corrector must reach; raised to the rounding floor of the phase
  // over the orbit's span (32 eps 2 pi K), which binds for long flights.
  double tolerance = 1e-11;
  double difference_step = 1e-6;     // parameter derivatives, relative to the scale
  std::int64_t max_events = 100000;  // per return map
};

struct ContinuationOptions : ArclengthOptions {
  double parameter_scale = 0;       // 0: |to - from|; the branch starts at the start orbit's lambda
  double locate_tolerance = 1e-10;  // special points and branch ends, relative in lambda
  int switch_depth = 0;             // flips at which the doubled branch is followed, recursively
  // Called after every accepted point with the points and branches so far (progress).
  std::function<void(std::size_t points, std::size_t branches)> on_point;
};

// One impact of a periodic orbit: the state just after it (section coordinates of its foot).
struct OrbitImpact {
  SectionState z;               // phase in [0, 2 pi)
  int foot = 0;
};

struct BranchPoint {
  int branch = 0;               // index into ContinuationResult::branches
  double value = 0;             // lambda
  double arclength = 0;         // scaled, from the branch's start
  SectionState z;               // the orbit's section point (phase in [0, 2 pi))
  int foot = 0;
  int impacts = 0;              // P
  std::int64_t cycles = 0;      // K
  TangentMatrix jacobian;       // DF at z
  std::vector<std::complex<double>> multipliers;  // largest modulus first
  bool stable = false;          // every |mu| < 1
  bool sticks = false;          // a foot sticks on the orbit
  SpecialPoint special = SpecialPoint::none;
  std::vector<OrbitImpact> orbit;  // its P impacts in order, the first at z (free impacts only)
};

struct Bifurcation {
  SpecialPoint type = SpecialPoint::none;
  int branch = 0;
  std::size_t point = 0;        // index into ContinuationResult::points
  double value = 0;
  int impacts = 0;
  std::int64_t cycles = 0;
  int switched_to = -1;         // a flip: the doubled branch started there (-1: none)
};

struct Branch {
  int parent = -1;              // the branch it was switched from (-1: the start orbit's)
  int impacts = 0;
  std::int64_t cycles = 0;
  std::size_t first = 0, count = 0;  // its points
  std::string end;              // "interval", "max_steps", "grazing", "sticking", "chatter count: P -> P' impacts",
                                // "failure: ..."
};

struct ContinuationResult {
  std::vector<BranchPoint> points;     // branch by branch, in arclength order
  std::vector<Bifurcation> bifurcations;
  std::vector<Branch> branches;
  // Feigenbaum's ratio (l_k - l_{k-1}) / (l_{k+1} - l_k) of the last three flips of the
  // period-doubling cascade (the flips of the successively doubled branches, in order of
  // P); NaN with fewer than three.
  double feigenbaum_ratio = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> cascade;         // those flips' lambdas, P = start's, 2 P, 4 P, ...
};

// Continue the converged periodic orbit `start` of engine_at(lambda0) (solve_periodic_orbit).
// Throws NumericalError if `start` is not converged.
template <LinearisableEngine Engine>
ContinuationResult continue_orbit(const EngineFamily<Engine>& engine_at, const PeriodicOrbit& start, double lambda0,
                                  const ContinuationOptions& options);

extern template ContinuationResult continue_orbit(const EngineFamily<RigidEngine>&, const PeriodicOrbit&, double,
                                                  const ContinuationOptions&);

}  // namespace gallop
