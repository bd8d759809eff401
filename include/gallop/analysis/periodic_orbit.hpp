#pragma once
// Periodic orbits of the rigid contact model by Newton shooting on the impact map, and
// their Floquet multipliers (model.md s.5).
//
// Section: the state just after a Newton impact of foot p, with every foot free,
//
//     z = (phi, Y')                      heave-only
//     z = (phi, Y', theta, theta')       heave + pitch
//
// phi = omega t mod 2 pi the impact phase; the height follows from the contact,
// Y = -r_p theta - u_p(phi). The return map F takes z through the engine's own events
// until the `impacts`-th following Newton impact (which must again be of foot p), K
// drive periods later for a periodic orbit. Every foot's gap is checked at the section
// state and after every event: a section point that puts another foot below the floor
// (its gap at foot p's strike negative) is no state of the orbit, and the map fails there
// (floor_clearance; between events the engine's first-contact search keeps the gaps
// non-negative). Its Jacobian DF is analytic (tangent_map.hpp;
// docs/methods.md, "Periodic orbits"). Newton solves F(z) = z + (2 pi K, 0, ...) with
// DF - I, damped by step halving, to NewtonOptions' tolerance or, when rounding binds,
// rounding_floor. The Floquet multipliers are the eigenvalues of DF at the solution.
#include <complex>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "gallop/engine/engine_concept.hpp"
#include "gallop/engine/event.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "gallop/engine/tangent_map.hpp"

namespace gallop {

struct SectionState {
  double phase = 0;       // rad, the impact phase (any real: the start is at cycle 0 plus this)
  double velocity = 0;    // Y' just after the impact, m/s
  double pitch = 0;       // theta, rad (heave + pitch)
  double pitch_rate = 0;  // theta' just after the impact, rad/s (heave + pitch)
};

// The state the section point z of foot `foot` stands for, at cycle 0.
State section_to_state(const TangentModel& model, int foot, const SectionState& z);

// The smallest gap of any foot in state s (m) and whose it is; `through` when it is below
// the rounding level of the gap (the engine's contact resolution, 1e-12 of the length
// scale, plus 8 eps of the gap's terms): a foot through the floor.
struct FloorClearance {
  double gap = std::numeric_limits<double>::infinity();
  int foot = -1;
  bool through = false;
};
FloorClearance floor_clearance(const ContactSystem& system, const State& s);

struct ReturnMap {
  bool ok = false;
  std::string failure;          // why not (wrong foot, event bound, a foot stuck at the end)
  SimTime start, end;           // the start (cycle 0 + z0.phase) and the end point's times
  SectionState z;               // the section point after `impacts` Newton impacts (phase in [0, 2 pi))
  TangentMatrix jacobian;       // dz1/dz0 (when asked for)
  bool sticks = false;          // the trajectory stuck on the way
  int events = 0;
  // The kinds and feet of its events in order, folded into one number: two maps with the
  // same itinerary took the same sequence of impacts, sticks and lift-offs (continuation
  // ends a branch where it changes: grazing, sticking).
  std::uint64_t itinerary = 0;
  // The smallest gap of any foot at the section state and after every event, m (the
  // kink minimum of a foot that is not struck: its gap at another foot's strike).
  double floor_gap = std::numeric_limits<double>::infinity();
  int floor_foot = -1;          // whose
};

// Run the engine from section point z of `foot` through `impacts` Newton impacts.
// Written against the engine concept (any engine with a linearisation; instantiated
// in periodic_orbit.cpp for RigidEngine); `model` is engine.linearisation().
template <LinearisableEngine Engine>
ReturnMap return_map(const Engine& engine, const TangentModel& model, int foot, const SectionState& z, int impacts,
                     bool jacobian = true, std::int64_t max_events = 100000);

struct NewtonOptions {
  int max_iterations = 40;
  double tolerance = 1e-12;  // on the scaled residual (phase in rad, velocities over a speed scale)
  int step_halvings = 12;    // damping: a step that does not lower the residual is halved up to this often
  // At the rounding floor a stalled Newton counts as converged when its residual is
  // within this factor of `tolerance`.
  double floor_factor = 1e3;
  // stability.hpp: the orbit Newton found is the simulated one when its section point
  // is within this of the guess (phase in rad; velocity relative to the speed scale).
  double same_orbit = 1e-3;
};

struct PeriodicOrbit {
  bool converged = false;
  std::string failure;
  int iterations = 0;
  double residual = 0;          // scaled residual at the end
  int foot = 0;
  int impacts = 0;              // Newton impacts in one period of the orbit
  std::int64_t cycles = 0;      // K
  SectionState z;               // the orbit's section point
  TangentMatrix jacobian;       // DF at z
  std::vector<std::complex<double>> multipliers;  // eigenvalues of DF, largest modulus first
  double max_modulus = 0;
  bool sticks = false;          // the orbit contains a sticking phase
  bool blocked = false;         // Newton stopped where every step's map failed (not converged
                                // unless within tolerance: not a rounding floor)
};

// Newton shooting from the guess z of `foot`, for an orbit of `impacts` impacts over
// `cycles` drive periods.
template <LinearisableEngine Engine>
PeriodicOrbit solve_periodic_orbit(const Engine& engine, const TangentModel& model, int foot,
                                   const SectionState& guess, int impacts, std::int64_t cycles,
                                   const NewtonOptions& options = {});

// A P-impact orbit over K drive periods without a simulated one to start from: Newton
// from a scan of `phases` impact phases per foot, at the post-impact velocity
// Y' = g pi K / (omega P) of a body that returns to a still floor 2 pi K / (omega P)
// later. The first stable orbit found, else the first converged one; not converged
// (failure says so) when there is none.
template <LinearisableEngine Engine>
PeriodicOrbit scan_periodic_orbit(const Engine& engine, const TangentModel& model, int impacts, std::int64_t cycles,
                                  int phases = 64, const NewtonOptions& options = {});

// The Floquet multipliers of a periodic motion found by simulation (stability.hpp).
struct FloquetResult {
  bool computed = false;
  std::string method;           // "newton": of the Newton-refined orbit; "monodromy": of the
                                // simulated orbit's last period (no free-impact section, or
                                // Newton failed); empty when not computed
  std::vector<std::complex<double>> multipliers;  // largest modulus first
  double max_modulus = std::numeric_limits<double>::quiet_NaN();
  int iterations = 0;           // Newton
  double residual = std::numeric_limits<double>::quiet_NaN();  // Newton's scaled residual
  std::string note;             // why Newton was not used, when it was not
};

// The residual F(z) - z - (2 pi K, 0, ...) that rounding alone leaves, per component
// (unscaled: rad, m/s, ...): 2 eps (|DF_i0| 2 pi (K + events) + sum_j>0 |DF_ij| |z_j|).
// Why: an orbit whose impacts amplify (an alternating two-foot gait) cannot be solved
// more finely (docs/methods.md, "Periodic orbits").
TangentVector rounding_floor(const TangentMatrix& jacobian, const SectionState& z, std::int64_t cycles, int events);

// Eigenvalues of a tangent matrix, largest modulus first.
std::vector<std::complex<double>> multipliers_of(const TangentMatrix& m);

// The fixed-time tangent map over a recorded stretch of a run: `events` in order, the
// first reached from `start` (the product of their flights and jumps). Over one period
// of a periodic orbit it is the monodromy matrix, whose eigenvalues are the Floquet
// multipliers.
TangentMatrix monodromy(const TangentModel& model, const State& start, const std::vector<Event>& events);

extern template ReturnMap return_map(const RigidEngine&, const TangentModel&, int, const SectionState&, int, bool,
                                     std::int64_t);
extern template PeriodicOrbit solve_periodic_orbit(const RigidEngine&, const TangentModel&, int,
                                                   const SectionState&, int, std::int64_t, const NewtonOptions&);
extern template PeriodicOrbit scan_periodic_orbit(const RigidEngine&, const TangentModel&, int, std::int64_t, int,
                                                  const NewtonOptions&);

}  // namespace gallop
