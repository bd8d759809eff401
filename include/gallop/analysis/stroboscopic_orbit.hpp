#pragma once
// Periodic orbits of the compliant engine by Newton shooting on the stroboscopic section,
// and their Floquet multipliers (docs/compliant_engine.md, "Floquet multipliers").
//
// Section: the state at a fixed drive phase. Its coordinates x are the body rows of the
// tangent vectors the engine carries (carried_body_rows: Y, Y' heave-only; Y, Y', theta,
// theta' with pitch), then the approach speed v0 (m/s) of each foot that indents the floor
// at the section and leaves it within the orbit (v0 damps its contact: hybrid state). The
// surge X is neutral (nothing depends on it) and the impulse accumulators are reported
// quantities: neither is a coordinate. A contact that lasts the whole orbit keeps the v0
// of an onset before it: a parameter of the orbit (its multiplier is 1 exactly), held
// fixed. Everything else of the State (surge, springs, slip modes) rides along.
//
// The map P(x) = phi_{K T}(x) runs the engine K drive periods; its Jacobian, the monodromy,
// is the carried tangents' columns started at the unit vectors (saltations at onsets and
// releases included), in batches of a CarriedTangent's column capacity (the trajectory is
// the same for each). Newton solves P(x) = x with M - I, damped by step halving; it has
// converged at `tolerance`, or where a step no longer halves the residual while it is
// within `noise_factor` of the integrator's tolerance (the map is computed to that
// tolerance: below it the residual is the integrator's noise). The Floquet multipliers are
// the eigenvalues of M at the solution.
#include <complex>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/engine/compliant_engine.hpp"
#include "gallop/engine/event.hpp"

namespace gallop {

// The body rows of the tangent vectors the compliant engine carries for `system` (and
// their order: Y, Y', theta, theta'). The one place coordinates meet State fields.
int carried_body_rows(const ContactSystem& system);

// Which coordinates a section has: the body rows, then the approach speeds of `approach_feet`.
struct StroboscopicSection {
  int body_rows = 2;
  std::vector<int> approach_feet;  // feet whose v0 is a coordinate (indenting at the section)
  std::vector<int> held_feet;      // indenting through the whole orbit: v0 a parameter
  int dim() const { return body_rows + static_cast<int>(approach_feet.size()); }
};

Eigen::VectorXd section_coordinates(const StroboscopicSection& section, const State& s);
// `base` with the coordinates replaced by x.
State section_state(const StroboscopicSection& section, const State& base, const Eigen::VectorXd& x);
// Weights making every coordinate a speed over the system's speed scale (omega Y, Y',
// omega rho theta, rho theta', v0; all / speed_scale): the residual's norm.
Eigen::VectorXd section_weights(const StroboscopicSection& section, const ContactSystem& system);

struct StroboscopicMap {
  bool ok = false;
  std::string failure;
  State end;                   // the state K periods later
  Eigen::VectorXd x;           // its coordinates
  Eigen::MatrixXd monodromy;   // dx_end / dx_start (when asked for)
  int events = 0;
  unsigned feet_with_events = 0;  // bit i: foot i had an onset or release on the way
  bool tangents_lost = false;     // the engine could not carry the tangents (failure says so)
};

// Run `engine` from `start` for `cycles` drive periods. `engine` should have its steady
// skip off (CompliantOptions::steady_skip): a skip loses the tangents (then the map fails
// when the monodromy is asked for).
StroboscopicMap stroboscopic_map(const CompliantEngine& engine, const StroboscopicSection& section,
                                 const State& start, std::int64_t cycles, bool monodromy = true,
                                 std::int64_t max_events = 100000);

struct StroboscopicNewtonOptions {
  int max_iterations = 30;
  double tolerance = 1e-13;  // on the weighted residual (section_weights), max norm
  double noise_factor = 1e3;  // x the engine's abs/rel tolerance: the noise floor's ceiling
  int step_halvings = 10;
  double same_orbit = 1e-3;  // the orbit found is the simulated one within this (weighted)
};

struct StroboscopicOrbit {
  bool converged = false;
  std::string failure;
  int iterations = 0;
  double residual = std::numeric_limits<double>::quiet_NaN();  // weighted, at the end
  double start_residual = std::numeric_limits<double>::quiet_NaN();  // at the guess
  std::int64_t cycles = 0;
  StroboscopicSection section;
  State state;                 // the orbit's section state
  double distance = 0;         // weighted distance from the guess
  Eigen::MatrixXd monodromy;   // at the solution
  std::vector<std::complex<double>> multipliers;  // largest modulus first
  double max_modulus = std::numeric_limits<double>::quiet_NaN();
};

// The section through `guess` (its time fixes the phase): approach speeds of the feet
// indenting there are coordinates if the foot has an event within `cycles` periods,
// parameters if not.
StroboscopicSection stroboscopic_section(const CompliantEngine& engine, const State& guess, std::int64_t cycles);

// Newton shooting from `guess` for an orbit of `cycles` drive periods.
StroboscopicOrbit solve_stroboscopic_orbit(const CompliantEngine& engine, const State& guess, std::int64_t cycles,
                                           const StroboscopicNewtonOptions& options = {});

// A section state for the orbit through `on_orbit` (any state on it): the middle of the
// longest stretch between events over the next `cycles` periods (farthest from an event,
// so the section's contact set is the same for every state near it); `ok` false where
// the run fails.
struct SectionGuess {
  bool ok = false;
  std::string failure;
  State state;
};
SectionGuess stroboscopic_guess(const CompliantEngine& engine, const State& on_orbit, std::int64_t cycles);

// The Floquet multipliers of the compliant periodic motion through `on_orbit` of period
// `cycles` drive periods (stability.hpp's FloquetResult): "newton" when shooting
// converged to it, else "monodromy" (the map's Jacobian at the simulated state), with the
// reason in `note`; not computed when the engine cannot carry tangents for this system.
// `engine` is the run's (its steady skip is turned off for the shooting).
FloquetResult compliant_floquet(const CompliantEngine& engine, const State& on_orbit, std::int64_t cycles,
                                const StroboscopicNewtonOptions& options = {});

// Eigenvalues of a square matrix, largest modulus first.
std::vector<std::complex<double>> eigenvalues_by_modulus(const Eigen::MatrixXd& m);

}  // namespace gallop
