// The compliant-contact engine (compliant_engine.hpp; the method: docs/compliant_engine.md):
// its dimensionless constants, and advance() as a dispatcher over the phases of
// advance.hpp (consistency, flight, contact).
#include "gallop/engine/compliant_engine.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "advance.hpp"
#include "rhs.hpp"

namespace gallop {

using compliant::K;
using compliant::two_pi;

CompliantEngine::CompliantEngine(const ContactSystem& system, const CompliantOptions& options)
    : system_(system), options_(options) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("compliant engine: ") + what);
  };
  require(options.stiffness > 0 && std::isfinite(options.stiffness), "the Hertz constant must be positive and finite");
  require(options.abs_tolerance > 0 && options.rel_tolerance >= 0 && options.max_step_periods > 0 &&
              options.contact_steps >= 1 && options.samples_per_step >= 1 && options.reanchor_periods >= 1 &&
              options.steady_tolerance >= 0 && options.steady_periods >= 1 && options.max_steps >= 1 &&
              options.gap_tolerance >= 0 && options.flight_scan_intervals >= 1 && options.finest_search_periods > 0 &&
              options.graze_tolerance >= 0 && options.max_bisections >= 1,
          "tolerances, steps and sample counts must be positive");
  require(std::isnan(options.chi) || (options.chi >= 0 && std::isfinite(options.chi)), "chi must be finite and >= 0");
  require(!system.pitch || system.friction == 0 || options.mindlin,
          "friction with pitch needs the Mindlin spring (the rigid-tangential model is heave-only)");
  require(!options.mindlin || std::isnan(options.tangential_stiffness) ||
              (options.tangential_stiffness > 0 && std::isfinite(options.tangential_stiffness)),
          "the tangential stiffness must be positive and finite");
  require(!options.mindlin || !std::isnan(options.tangential_stiffness) ||
              (options.shear_modulus > 0 && std::isfinite(options.shear_modulus) && options.foot_radius > 0 &&
               std::isfinite(options.foot_radius)),
          "Mindlin's stiffness needs a positive shear modulus and foot radius");
  require(system.restitution > 0 || !std::isnan(options.chi),
          "e = 0 needs an infinite damping factor in the compliant law (validate() refuses it)");

  K& k = k_;
  k.feet = system.feet;
  k.friction = system.friction;
  k.pitch = system.pitch;
  k.omega = system.omega;
  k.gravity = system.gravity;
  k.mass = system.mass;
  k.inertia = system.inertia;
  const double omega = k.omega, m = k.mass, Kh = options.stiffness;
  const double a_max = system.amplitude_max;
  double r_max = 0;
  for (int i = 0; i < k.feet; ++i) r_max = std::max(r_max, std::fabs(system.lever[i]));
  if (a_max > 0) k.length = a_max;
  else if (k.gravity > 0) k.length = static_indentation(m * k.gravity, Kh);
  else k.length = 1e-6;
  const double L = k.length;
  k.lever_ref = (k.pitch && r_max > 0) ? r_max : 1.0;
  k.G = k.gravity / (L * omega * omega);
  k.load = system.load / (m * L * omega * omega);
  k.kappa = Kh * std::sqrt(L) / (m * omega * omega);
  k.mu = k.pitch ? m * k.lever_ref * k.lever_ref / k.inertia : 0.0;
  k.chi = std::isnan(options.chi) ? matched_chi(system.restitution) : options.chi;
  for (int i = 0; i < k.feet; ++i) {
    k.lever[i] = k.pitch ? system.lever[i] / k.lever_ref : 0.0;
    k.amplitude[i] = system.amplitude[i] / L;
    k.ts[i] = system.ts[i] / L;
    k.tc[i] = system.tc[i] / L;
    k.phase[i] = system.phase[i];
    k.m_eff_ratio[i] = 1.0 / (1.0 + k.mu * k.lever[i] * k.lever[i]);
  }
  k.mindlin = options.mindlin && system.friction > 0;  // no friction, no tangential force
  if (k.mindlin) {
    for (int i = 0; i < k.feet; ++i) {
      k.depth[i] = k.pitch ? system.depth[i] / k.lever_ref : 0.0;
      double kt = options.tangential_stiffness;
      if (std::isnan(kt)) {
        // The foot's share of the weight at rest as the model shares it: the lever rule
        // with pitch, evenly heave-only (or when the centre of mass is not between the feet).
        const double share = static_weight_share(system.lever.data(), k.feet, i);  // heave-only levers are 0
        const double load = share * m * (k.gravity > 0 ? k.gravity : 9.80665);
        kt = mindlin_stiffness(options.shear_modulus, options.foot_radius, static_indentation(load, Kh));
      }
      k.kt[i] = kt / (m * omega * omega);
    }
  }
  const double v_ref = a_max > 0 ? a_max * omega : k.gravity / omega;
  const double v_min = options.min_approach_speed > 0 ? options.min_approach_speed : 1e-3 * v_ref;
  k.min_w = std::max(v_min / (L * omega), 1e-12);
  k.max_dt = two_pi * options.max_step_periods;
  // Elastic contact time in rad: 3.218 omega (m_eff^2 / (K^2 v0))^(1/5), v0 = w L omega.
  k.tc_factor = hertz_elastic_time_factor * omega * std::pow(m * m / (Kh * Kh * L * omega), 0.2);
  k.gap_tol = options.gap_tolerance;
  k.scan_step = two_pi / options.flight_scan_intervals;
  k.finest_step = two_pi * options.finest_search_periods;
  // The contact search's sampled test (see ContactTest): the feet-only bound it has always
  // used, kept in front of the certified test so that the search path is unchanged where
  // that one has nothing to add; the slack covers the dense output's own error.
  for (int i = 0; i < k.feet; ++i) k.sampled_B4[i] = 2.0 * k.amplitude[i] + 1e-12;
  k.search_slack = options.abs_tolerance + 1e-15;
  // The certified test's quintic fit (fit_step): interior nodes a and 1 - a, the samples
  // j / ns nearest 0.3 and 0.7 when there are three or more per step (a well-conditioned
  // fit), else a = 1/3. Weights of c_2..c_5 on (d0, d1, y1, ya, yb) from solving the six
  // conditions in closed form (D = a (a - 1), E = 2a - 1).
  const int ns = options.samples_per_step;
  k.fit_of = ns >= 3 ? ns : 3;
  k.fit_at[0] = ns >= 3 ? std::max(1, static_cast<int>(std::lround(0.3 * ns))) : 1;
  k.fit_at[1] = k.fit_of - k.fit_at[0];
  {
    const double a = static_cast<double>(k.fit_at[0]) / k.fit_of, D = a * (a - 1), E = 2 * a - 1, D2 = D * D;
    const double fw[4][5] = {
        {-(2 * a * a - 2 * a - 1) / D, -1, (3 * a * a - 3 * a - 1) / D, 1 / (a * D * E), 1 / ((a - 1) * D * E)},
        {(a * a - a - 3) / D, (a * a - a - 1) / D, -(2 * a * a * a * a - 4 * a * a * a - 2 * a * a + 4 * a + 1) / D2,
         -(2 * a - 3) / (D2 * E), -(2 * a + 1) / (D2 * E)},
        {3 / D, 2 / D, -(5 * a * a - 5 * a - 2) / D2, (a - 3) / (D2 * E), (a + 2) / (D2 * E)},
        {-1 / D, -1 / D, (2 * a * a - 2 * a - 1) / D2, 1 / (D2 * E), -1 / (D2 * E)},
    };
    for (int n = 0; n < 4; ++n)
      for (int j = 0; j < 5; ++j) k.fit_weight[n][j] = fw[n][j];
  }
}

double CompliantEngine::contact_force(const State& s, int foot) const {
  if (s.contact[foot] != FootContact::stuck) return 0.0;
  HertzLaw law{options_.stiffness, k_.chi};
  const double v0 = std::max(s.approach_speed[foot], k_.min_w * k_.length * k_.omega);
  return law.force(-system_.gap(s, foot), -system_.gap_rate(s, foot), v0);
}

Event CompliantEngine::advance(State& state, const SimTime& horizon, CarriedTangent* tangent) const {
  compliant::Advance a(k_, options_, state, horizon, tangent);
  if (!(a.t_h > 0)) return a.emit(EventKind::horizon, -1, 0.0, a.x);
  if (auto ev = a.resolve_inconsistency()) return *ev;  // 1. consistency at the state's own time
  if (!a.any_on()) return a.flight();                     // 2. flight: closed form
  return compliant::integrate_contact(a);                 // 3. contact: integrate
}

}  // namespace gallop
