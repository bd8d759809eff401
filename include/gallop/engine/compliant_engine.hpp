#pragma once
// The compliant-contact model (model.md s.3 with a Hertz floor instead of a rigid one):
// the rigid body, heave-only or heave + pitch, carried by massless feet whose vertical
// motion u_i(t) = A_i sin(omega t + psi_i) is prescribed, each foot pressing the floor
// with the Hertz force with matched dissipation of hertz_contact.hpp,
//
//     F_i = max(0, K d_i^(3/2) (1 + chi d_i' / v0_i)),  d_i = -(Y + r_i theta + u_i) > 0,
//     m Y'' = -m g + sum F_i,   I theta'' = sum r_i F_i,
//
// v0_i the approach speed of foot i's current contact, chi = matched_chi(e) so that an
// isolated impact rebounds with the declared restitution.
//
// Method. Flight (no foot indenting) is closed form, as in the rigid model: the first
// onset is found with a guarantee (between samples the gap differs from its cubic
// Hermite interpolant by at most A_i h^4 / 384, the foot's sinusoid being the only
// part with a fourth derivative; intervals that cannot be cleared are bisected).
// While any foot indents the floor the body is integrated in dimensionless form
// (lengths in units of the largest foot amplitude, time in 1/omega) by Boost.Odeint's
// controlled Dormand-Prince 5(4) stepper with dense output, its step bounded by a
// fraction of the drive period and of the Hertz contact time at the contact's
// approach speed. Every step's dense output is sampled; onsets (a free foot's gap
// reaching 0) and releases (an indenting foot's indentation returning to 0) are found
// from sign changes and from Hermite dips between samples, and located by bisection
// on calc_state. This search is guaranteed too, on the solution the events are located
// on: within a step the dense output is Dormand-Prince's continuous extension, a quintic
// in time per component, so the body part of a gap, Y + r_i theta, is a quintic q_i
// (fitted per step from six conditions) and on any interval between samples
//
//     |gap_i''''| <= max |q_i''''| + A_i,   q_i'''' linear in time: max at the ends,
//
// which holds the Hertz forces of every indenting foot (they enter through the stage
// derivatives). The exact solution has no such bound (a force's second derivative grows
// as d^(-1/2) when an indentation vanishes); the polynomial's is finite, and what
// separates it from the exact solution is the integration error, which the tolerances
// control. An interval is cleared only if the sampled test (the feet-only bound 2 A_i on
// the sampled values and rates, as before: it keeps the search path, and so every event
// located, where it was) and this certified one both clear it (a value rising from 0 at
// the start is cleared by the quadratic bound from the same quintic's |q_i''|). What
// cannot be cleared is bisected until finest_search_periods wide with its interpolation
// bound below graze_tolerance; a root is then taken where a look finds the value <= 0,
// and only if the certified interpolant shows no dip-and-return before it. So no
// excursion of a gap below 0 between samples deeper than about
// 2 (graze_tolerance + abs_tolerance) (units of the largest foot amplitude) goes
// unseen, and the event reported is the first zero to that allowance. The impulse
// each foot takes (the force integrated as extra ODE states) and its peak force come
// with every event.
//
// Events. Onset and release are reported with the existing kinds: onset as
// EventKind::impact (velocity_before = velocity_after = the gap rate at onset, < 0),
// release as EventKind::liftoff (the gap rate at release, > 0), and a foot that
// indents the floor is FootContact::stuck in the State. So the run loop, the
// SummaryObserver (contact fraction = time stuck = time indenting) and the classifier
// work unchanged, and in the rigid limit the onset is the rigid impact (same phase,
// same approach rate: the impact map is the same object) while the release is the end
// of the contact. Event::impulse carries, per foot, the force integrated since the
// previous event (N s) and Event::peak_force its largest value there (N).
//
// Friction (ContactSystem::friction, heave-only): the surge rides the integration as a
// passenger of the normal forces (compliant_engine.cpp, SurgeTracker), with slip zeros
// and friction-cone exits seen at the samples and located by bisection on the dense
// output; the integration itself, and so every event, is the same with or without it.
// A steady skip also waits for the surge velocity to repeat.
//
// Steady contact without events (feet that never leave the floor, the body resting at
// Gamma = 0) is detected on the stroboscopic map: when the state repeats over whole
// drive periods to steady_tolerance (CompliantOptions), the remaining whole periods to
// the horizon are skipped (impulses scaled accordingly, and the peak force restarted
// from the peak of the repeating periods, so that a steady state reports its own peak,
// not that of the decay which led to it).
//
// Tangent vectors (advance with a CarriedTangent, carried_tangent.hpp; the Lyapunov
// exponents need them). Between events the variational equations of the body,
// delta x' = (df/dx) delta x + (df/dv0) delta v0, are integrated along each accepted
// step's dense output by the classical Runge-Kutta method, one RK4 step per sample
// interval (the midpoint from calc_state), so the event search, its steps and every
// event are the same with or without them. Flight is closed form. Onset and release
// need no saltation of x: the Hertz force and its derivative vanish at d = 0, so the
// vector field is continuous there. The onset does set the contact's damping speed
// v0 = -g' from the state: delta v0 = -(grad g' - (g'' / g') grad g) . delta x (the
// onset time moves by -grad g . delta x / g'), 0 where v0 is clamped to
// min_approach_speed. The force's gradient grows as d^(1/2) from an onset, which RK4
// integrates to about (steps per contact)^(-3/2) relative: a tangent, not an event,
// is affected. A steady-state skip makes the carried vectors invalid (CarriedTangent::
// valid): the periods skipped were not integrated.
//
// Model/workspace split: a CompliantEngine is constant after construction and can be
// shared by threads; all mutable state lives in the caller's State (including the
// approach speeds of the current contacts, State::approach_speed). Nothing allocates
// in advance().
#include <cmath>
#include <cstdint>
#include <limits>

#include "gallop/engine/carried_tangent.hpp"
#include "gallop/engine/event.hpp"
#include "gallop/engine/hertz_contact.hpp"
#include "gallop/engine/contact_system.hpp"

namespace gallop {

// The floor and the numerical resolution; the body, the feet, pitch and the restitution
// (e of an isolated impact, 0 < e < 1 unless chi is given) are the ContactSystem's.
struct CompliantOptions {
  double stiffness = std::numeric_limits<double>::quiet_NaN();  // K, N/m^1.5 (required)
  double chi = std::numeric_limits<double>::quiet_NaN();        // NaN: matched_chi(restitution)
  // Error tolerances of the step controller on the dimensionless state (lengths in
  // units of the largest foot amplitude, velocities in that times omega).
  double abs_tolerance = 1e-10;
  double rel_tolerance = 1e-10;
  double max_step_periods = 1.0 / 16.0;  // largest step, drive periods
  double contact_steps = 16;  // at least this many steps per elastic Hertz contact time at v0
  int samples_per_step = 4;   // dense-output samples per step for events and peaks
  // A contact whose approach speed is below this (m/s) is damped as if it came at this
  // speed (the law's 1/v0 would make a grazing contact infinitely stiff in damping).
  // 0 selects 1e-3 x (largest foot amplitude x omega), or of g / omega when no foot moves.
  double min_approach_speed = 0;
  // Skip the whole drive periods left to the horizon once the state (dimensionless,
  // summed over the components) repeats over one period to this for `steady_periods`
  // periods in a row and also has not drifted by more than this over those periods.
  // Above the integrator's noise floor (about 1e-7 at the default tolerances).
  double steady_tolerance = 1e-6;
  int steady_periods = 32;
  bool steady_skip = true;
  int reanchor_periods = 64;  // restart the local time at least this often (drive periods)
  long max_steps = 20'000'000;  // per advance(); exceeded: a horizon event with step_limit set
  // Contact logic, dimensionless (lengths in units of the largest foot amplitude): a
  // gap this small counts as touching.
  double gap_tolerance = 1e-12;
  // The flight search scans the drive period in this many intervals, bisected down to
  // finest_search_periods of a period where the Hermite bound cannot clear them.
  int flight_scan_intervals = 32;
  double finest_search_periods = 1.0 / 8192;
  // A foot whose gap leaves an event tangentially (zero rate) is not searched for its
  // next event before this dimensionless time (rad of drive phase).
  double tangential_start_guard = 1e-9;
  // The contact search's certified test (see Method above) stops refining an interval it
  // cannot clear once the interval is finest_search_periods wide and its interpolation
  // bound B4 w^4 / 384 is below graze_tolerance (dimensionless): a dip of the gap
  // shallower than about 2 (this + abs_tolerance) may count as a graze, not a contact.
  // Much below abs_tolerance the dense output itself would not resolve it.
  double graze_tolerance = 1e-10;
  // ...or at this depth of bisection in any case (or at a double's resolution in time).
  int max_bisections = 60;
};


class CompliantEngine {
 public:
  static constexpr bool compliant = true;  // events carry the forces integrated (engine_concept.hpp)
  // Throws std::invalid_argument on a stiffness that is not positive and finite, on bad
  // tolerances, or on e = 0 without an explicit chi (programming errors: design
  // validation refuses the keys that would lead there).
  CompliantEngine(const ContactSystem& system, const CompliantOptions& options);

  // Advance `state` to the next onset or release, or to `horizon` if none comes first,
  // and return that event (kind horizon in the latter case); `state` is left just after
  // it. A state inconsistent at its own time (a free foot below the floor and
  // approaching it; an indenting foot flagged with no indentation and leaving) first
  // yields the event that resolves it, at that same time. Throws NumericalError when the
  // step controller fails; past max_steps it returns a horizon event with step_limit set
  // (the state where it stopped), so the run ends RunEnd::step_limit.
  Event advance(State& state, const SimTime& horizon) const { return advance(state, horizon, nullptr); }
  // The same, also mapping `tangent`'s columns forward to the event (see "Tangent
  // vectors" above; null: none). Its dimensions must be the body's (2 or 4 rows) and the
  // feet's.
  Event advance(State& state, const SimTime& horizon, CarriedTangent* tangent) const;

  // The contact force of foot i in state s (0 unless it is stuck = indenting), N.
  double contact_force(const State& s, int foot) const;

  const ContactSystem& system() const { return system_; }
  const CompliantOptions& options() const { return options_; }
  double chi() const { return k_.chi; }
  double stiffness() const { return options_.stiffness; }

 private:
  friend struct CompliantKernel;  // the integration code (compliant_engine.cpp)
  // Dimensionless constants derived once from the system (lengths in units of the
  // largest foot amplitude, time in 1/omega).
  struct Constants {
    int feet = 0;
    bool pitch = false;
    double omega = 0, gravity = 0, mass = 0, inertia = 0;
    double length = 1;     // m, the length unit
    double lever_ref = 1;  // m: p = theta lever_ref / length
    double G = 0;          // g / (length omega^2)
    double kappa = 0;      // K length^0.5 / (m omega^2)
    double mu = 0;         // m lever_ref^2 / I (0 heave-only)
    double chi = 0;
    double lever[max_feet] = {};      // r_i / lever_ref (0 heave-only)
    double amplitude[max_feet] = {};  // A_i / length
    double friction = 0;              // Coulomb's mu (heave-only)
    double ts[max_feet] = {}, tc[max_feet] = {};  // the tips' horizontal motion / length (ContactSystem)
    double phase[max_feet] = {};      // psi_i
    double m_eff_ratio[max_feet] = {};  // m_eff / m = 1 / (1 + mu lever^2)
    double min_w = 0;       // dimensionless floor on the approach speed
    double max_dt = 0;      // drive-based step bound, rad
    double tc_factor = 0;   // elastic contact time (rad) = tc_factor (m_eff/m)^0.4 w^-0.2
    double gap_tol = 0;     // CompliantOptions::gap_tolerance
    double scan_step = 0;   // rad, the flight scan interval
    double finest_step = 0;  // rad, the finest interval of the guaranteed search
    double sampled_B4[max_feet] = {};  // the contact search's sampled test (compliant_engine.cpp)
    double search_slack = 0;           // its allowance, and the certified test's, for the dense output's error
    int fit_at[2] = {1, 2}, fit_of = 3;  // the certified test's fit nodes, s = fit_at / fit_of
    double fit_weight[4][5] = {};        // c_2..c_5 of that fit on (d0, d1, y1, ya, yb)
  };

  ContactSystem system_;
  CompliantOptions options_;
  Constants k_;
};

// (Its speed for `gallop bench`, compliant_periods_per_second: engine_bench.hpp.)

}  // namespace gallop
