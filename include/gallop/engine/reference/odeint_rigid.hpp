#pragma once
// An independent time-stepping integrator of the rigid contact model (model.md s.3),
// on Boost.Odeint, used to cross-check the event-driven RigidEngine and to give
// `gallop bench` a speed ratio at matched event accuracy. It shares no code with
// RigidEngine: the flight and the constrained (sticking) motion are integrated by a
// controlled Dormand-Prince 5(4) stepper with dense output, contacts and lift-offs are
// found by sign changes of the gaps and normal forces at sample points of each step,
// localised by Brent's method on the dense output, and the impact law (single and
// two-contact Newton impacts, solved by enumerating active sets) is its own.
//
// Same contract as RigidEngine: `advance` moves the state to the next event (impact,
// stick, lift-off) or to the horizon, and the same observers and run loop apply. Same
// conventions too: a landing that comes to rest is an impact with zero rebound (the foot
// left free with zero gap rate) followed, at the same time, by a `stick`; a state that
// is inconsistent at its own time yields the event that resolves it at that time.
// Differences, by design: the chatter tail is cut at `stick_velocity` rather than summed
// (so `chatter_impacts` is always 0); heave-only runs ignore and keep theta.
//
// Limitation, by construction: a sampled sign check can miss a grazing contact, a
// foot that dips below the floor and back between two samples (a double root or a
// dip shorter than the sampling interval). That is why RigidEngine uses guaranteed
// derivative bounds; the cross-checks run on regular orbits with transversal impacts.
#include <array>

#include "gallop/engine/contact_system.hpp"
#include "gallop/engine/event.hpp"

namespace gallop {

struct OdeintOptions {
  // Error tolerances of the step controller. The integrated state is made
  // dimensionless: lengths in units of the largest foot amplitude A (g / omega^2 when
  // every amplitude is zero), time in units of 1 / omega, so velocities are in units of
  // A omega. Per step and per component the local error estimate must stay below
  // abs_tolerance + rel_tolerance * (|x| + dt |x'|).
  double abs_tolerance = 1e-12;
  double rel_tolerance = 1e-12;
  // Largest step, as a fraction of the drive period: it must resolve the drive so
  // that contacts are seen (the sign checks are at most one step apart).
  double max_step_periods = 1.0 / 20.0;
  // Interior sample points per step (besides the step's end) at which every gap and
  // normal force is checked for a sign change, evaluated on the dense output.
  int samples_per_step = 3;
  // Integrate the feet's vibration as extra ODE states (u'' = -omega^2 u per foot,
  // started from the exact u, u' at every event), so the time stepper itself resolves
  // the drive: a genuine time-stepping check, whose accuracy then depends on the
  // tolerances. When false the feet are evaluated in closed form at every sample and
  // only the body is integrated (flight is then exactly polynomial and the check is
  // on event detection, localisation and the impact law alone).
  // Measured event-time error, one flight from a given state: table-limit flights of one
  // period 5e-12 / 6e-14 of a period at tolerances 1e-10 / 1e-12 (integrated feet),
  // 1e-16 with closed-form feet; the nominal crawler's flights of ~5000 periods
  // 2e-8 / 2e-9 / 2e-10 at 1e-11 / 1e-12 / 1e-13 (integrated), 5e-12 (closed form).
  // The integrated feet's phase error grows with the flight's length.
  bool integrate_feet = true;
  // A landing whose rebound e |g'-| is below this (m/s), or any landing when e = 0,
  // comes to rest if the contact force is positive. 0 selects 1e-5 A omega (A the
  // largest foot amplitude), near the smallest bounce the sampled detection resolves.
  // The chatter tail below it (at most 2 v / (|g''| (1 - e)) long) is not summed: the
  // stick starts at the landing that fell below the threshold, that much early.
  double stick_velocity = 0;
  // Simulated time is re-anchored (local time reset, stepper restarted) at least every
  // this many drive periods, so that sin(omega t) is always taken of a small argument.
  int reanchor_periods = 64;
  // Step limit per advance() call; exceeding it throws NumericalError (a run that
  // cannot reach any event or the horizon in reasonable time).
  long max_steps = 200'000'000;
  // Contact logic, dimensionless (lengths in foot amplitudes A, velocities in A omega,
  // accelerations in A omega^2, times in 1/omega): a gap below gap_tolerance touches,
  // a gap rate below rate_tolerance is zero, an acceleration below
  // acceleration_tolerance (1 + g / (A omega^2)) is zero, a free foot deeper than
  // penetration_limit below the floor is an error, feet touching within
  // simultaneous_window (time) strike together, and event times are located by Brent's
  // method to root_tolerance.
  double gap_tolerance = 1e-9;
  double rate_tolerance = 1e-9;
  double acceleration_tolerance = 1e-9;
  double penetration_limit = 1e-7;
  double simultaneous_window = 1e-10;
  double root_tolerance = 1e-14;
};

class OdeintRigid {
 public:
  static constexpr bool compliant = false;  // events carry Newton impulses (engine_concept.hpp)
  // Shares only the geometry (levers, feet, body, e) with the engine it checks. Throws
  // std::invalid_argument on bad tolerances, or with neither gravity nor a moving foot.
  explicit OdeintRigid(const ContactSystem& system, const OdeintOptions& odeint = {});

  // Advance `state` to the next event, or to `horizon` if none comes first, and return
  // that event (kind horizon in the latter case); `state` is left just after it.
  // Throws NumericalError when the state has a foot below the floor or the step
  // controller fails.
  Event advance(State& state, const SimTime& horizon) const;

  const ContactSystem& system() const { return system_; }
  const OdeintOptions& options() const { return odeint_; }

  // Dimensionless constants of the integrated equations (see OdeintOptions): lengths
  // in units of `length`, time in units of 1 / omega.
  struct Scales {
    int feet = 0;
    double length = 1;          // m, the length unit
    double gravity = 0;         // g / (length omega^2)
    double lever_ref = 1;       // m, pitch coordinate p = theta lever_ref / length
    double kappa = 0;           // m lever_ref^2 / I (0 in heave-only runs)
    std::array<double, max_feet> lever{};      // r_i / lever_ref (0 in heave-only runs)
    std::array<double, max_feet> amplitude{};  // A_i / length
    std::array<double, max_feet> phase{};      // psi_i
    double stick_velocity = 0;  // dimensionless
  };
  const Scales& scales() const { return sc_; }

 private:
  ContactSystem system_;
  OdeintOptions odeint_;
  Scales sc_;
};

}  // namespace gallop
