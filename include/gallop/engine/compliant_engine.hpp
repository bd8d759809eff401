#pragma once
// The compliant-contact model (docs/model.md s.3 with a Hertz floor instead of a rigid
// one): the rigid body, heave-only or heave + pitch, on massless feet with prescribed
// vertical motion, each indenting foot pressing the floor with the Hertz force of
// hertz_contact.hpp, F_i = max(0, K d_i^1.5 (1 + chi d_i' / v0_i)). Flight is closed
// form; contact is integrated by Dormand-Prince 5(4) with dense output, onsets and
// releases located on it with a bound between samples. The method, its guarantees,
// friction, the steady skip and the tangents: docs/compliant_engine.md.
//
// Events: an onset is EventKind::impact, a release EventKind::liftoff, an indenting foot
// FootContact::stuck (so the run loop and the observers work unchanged); each event
// carries the force integrated per foot since the previous one (Event::impulse, N s) and
// its peak (Event::peak_force, N).
//
// A CompliantEngine is constant after construction and can be shared by threads; all
// mutable state is the caller's State. Nothing allocates in advance().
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
  // units of the largest foot amplitude, velocities in that times omega, time in 1/omega).
  double abs_tolerance = 1e-10;
  double rel_tolerance = 1e-10;
  double max_step_periods = 1.0 / 16.0;  // largest step, drive periods
  double contact_steps = 16;  // at least this many steps per elastic Hertz contact time at v0
  int samples_per_step = 3;   // dense-output samples per step for events and peaks (3: the certified fit's nodes)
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
  // The contact search's certified test (docs/compliant_engine.md) stops refining an
  // interval it cannot clear once the interval is finest_search_periods wide and its interpolation
  // bound B4 w^4 / 384 is below graze_tolerance (dimensionless): a dip of the gap
  // shallower than about 2 (this + abs_tolerance) may count as a graze, not a contact.
  // Much below abs_tolerance the dense output itself would not resolve it.
  double graze_tolerance = 1e-10;
  // ...or at this depth of bisection in any case (or at a double's resolution in time).
  int max_bisections = 60;
  // Tangential side of each contact where friction acts (docs/compliant_engine.md,
  // "Mindlin"): false, the foot grips or slides at once (heave-only); true, an elastic
  // spring per foot, reset when the foot leaves, its force capped at mu N.
  bool mindlin = false;
  // k_t per foot, N/m; NaN: Mindlin's 8 G* sqrt(R d) at the foot's static indentation d
  // (the body's weight shared as the model shares it at rest), from the two below.
  double tangential_stiffness = std::numeric_limits<double>::quiet_NaN();
  double shear_modulus = std::numeric_limits<double>::quiet_NaN();  // G*, Pa
  double foot_radius = std::numeric_limits<double>::quiet_NaN();    // R, m
  // The integration restarts at every stick or slip of a foot; more than this many in
  // one advance() ends it as max_steps does.
  long max_tangential_events = 20'000'000;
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
  // The same, also mapping `tangent`'s columns forward to the event (docs/compliant_engine.md,
  // "Tangent vectors"; null: none). Its dimensions must be the body's (2 or 4 rows) and
  // the feet's.
  Event advance(State& state, const SimTime& horizon, CarriedTangent* tangent) const;

  // The contact force of foot i in state s (0 unless it is stuck = indenting), N.
  double contact_force(const State& s, int foot) const;
  // Foot i's tangential stiffness (N/m; 0 without the Mindlin spring).
  double tangential_stiffness(int foot) const { return k_.mindlin ? k_.kt[foot] * k_.mass * k_.omega * k_.omega : 0.0; }

  const ContactSystem& system() const { return system_; }
  const CompliantOptions& options() const { return options_; }
  double chi() const { return k_.chi; }
  double stiffness() const { return options_.stiffness; }

 private:
  friend struct CompliantKernel;  // the integration code (src/engine/compliant/)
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
    double friction = 0;              // Coulomb's mu
    double load = 0;                  // the body's load / (m length omega^2), toward -X
    bool mindlin = false;             // the tangential spring (then the surge is integrated)
    double kt[max_feet] = {};         // k_t / (m omega^2)
    double depth[max_feet] = {};      // d_i / lever_ref, the tip below the centre of mass (0 heave-only)
    double ts[max_feet] = {}, tc[max_feet] = {};  // the tips' horizontal motion / length (ContactSystem)
    double phase[max_feet] = {};      // psi_i
    double m_eff_ratio[max_feet] = {};  // m_eff / m = 1 / (1 + mu lever^2)
    double min_w = 0;       // dimensionless floor on the approach speed
    double max_dt = 0;      // drive-based step bound, rad
    double tc_factor = 0;   // elastic contact time (rad) = tc_factor (m_eff/m)^0.4 w^-0.2
    double gap_tol = 0;     // CompliantOptions::gap_tolerance
    double scan_step = 0;   // rad, the flight scan interval
    double finest_step = 0;  // rad, the finest interval of the guaranteed search
    double sampled_B4[max_feet] = {};  // the contact search's sampled test (contact_test.hpp)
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
