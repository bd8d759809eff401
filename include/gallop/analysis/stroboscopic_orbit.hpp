#pragma once
// Periodic orbits of the compliant engine by Newton shooting on the stroboscopic section,
// and their Floquet multipliers (docs/compliant_engine.md, "Floquet multipliers").
//
// Section: the state at a fixed drive phase. Its coordinates x are the body rows of the
// tangent vectors the engine carries (carried_body_rows: Y, Y' heave-only; Y, Y', theta,
// theta' with pitch), then the approach speed v0 (m/s) of each foot that indents the floor
// at the section and leaves it within the orbit (v0 damps its contact: hybrid state); with
// pitch and Mindlin friction (section_has_surge) also the surge velocity X' (m/s) and the
// spring delta_i (m) of each foot holding elastically at the section (a sliding foot's
// delta is the cone's, mu N / k_t, and a free foot has none: no coordinate). The surge X
// is neutral (nothing depends on it) and the impulse accumulators are reported
// quantities: neither is a coordinate. A contact that lasts the whole orbit keeps the v0
// of an onset before it: a parameter of the orbit (its multiplier is 1 exactly), held
// fixed. Everything else of the State (X, the sliding feet's springs, the modes) rides along.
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

// Whether the section of `engine`'s orbits has X' and the holding springs as coordinates:
// with pitch and a tangential force (Mindlin, mu > 0) they turn the body. Heave-only they
// do not act on the vertical motion, and without friction X' is constant: left out.
bool section_has_surge(const CompliantEngine& engine);

// Which coordinates a section has: the body rows, the approach speeds of `approach_feet`,
// X' if `surge`, the springs of `spring_feet`; in that order.
struct StroboscopicSection {
  int body_rows = 2;
  std::vector<int> approach_feet;  // feet whose v0 is a coordinate (indenting at the section)
  std::vector<int> held_feet;      // indenting through the whole orbit: v0 a parameter
  bool surge = false;              // X' a coordinate
  std::vector<int> spring_feet;    // feet holding elastically at the section: delta a coordinate
  int surge_row() const { return body_rows + static_cast<int>(approach_feet.size()); }
  int spring_row(std::size_t k) const { return surge_row() + (surge ? 1 : 0) + static_cast<int>(k); }
  int dim() const { return spring_row(spring_feet.size()); }
};

Eigen::VectorXd section_coordinates(const StroboscopicSection& section, const State& s);
// `base` with the coordinates replaced by x.
State section_state(const StroboscopicSection& section, const State& base, const Eigen::VectorXd& x);
// Weights making every coordinate a speed over the system's speed scale (omega Y, Y',
// omega rho theta, rho theta', v0, X', omega delta; all / speed_scale): the residual's norm.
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
  bool prestress_conserved = false;  // section_multipliers' (one multiplier 1 left out)
};

// The multipliers of a section's monodromy, largest modulus first. Where both feet hold
// elastically through the whole orbit, delta_0 - delta_1 - (d_0 - d_1) theta is conserved
// (delta_i' = X' + d_i theta' + h_i' for both): the orbits form a family along it, its
// multiplier is 1 exactly, and it is left out like a held approach speed (found where
// c^T M = c^T holds to 1e-7 of M in weighted coordinates; the others are M's on c's
// orthogonal complement, which M maps into itself).
struct SectionMultipliers {
  std::vector<std::complex<double>> multipliers;
  bool prestress_conserved = false;
};
SectionMultipliers section_multipliers(const StroboscopicSection& section, const ContactSystem& system,
                                       const Eigen::MatrixXd& monodromy);

// The section through `guess` (its time fixes the phase): approach speeds of the feet
// indenting there are coordinates if the foot has an event within `cycles` periods,
// parameters if not; with section_has_surge, X' and the springs of the feet holding there.
StroboscopicSection stroboscopic_section(const CompliantEngine& engine, const State& guess, std::int64_t cycles);

// Newton shooting from `guess` for an orbit of `cycles` drive periods.
StroboscopicOrbit solve_stroboscopic_orbit(const CompliantEngine& engine, const State& guess, std::int64_t cycles,
                                           const StroboscopicNewtonOptions& options = {});

// A section state for the orbit through `on_orbit` (any state on it): the middle of the
// longest stretch between events over the next `cycles` periods (farthest from an event,
// so the section's contact set is the same for every state near it); with
// section_has_surge the springs' stick and slip count as events too (they are not the
// engine's events: seen at `mode_samples` stops per period); `ok` false where the run fails.
struct SectionGuess {
  bool ok = false;
  std::string failure;
  State state;
};
SectionGuess stroboscopic_guess(const CompliantEngine& engine, const State& on_orbit, std::int64_t cycles,
                                int mode_samples = 64);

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
