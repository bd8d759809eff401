// The Hertz law with matched dissipation: stiffness from the materials and the
// identification chi(e) on the dimensionless one-impact problem (hertz_contact.hpp).
#include "gallop/engine/hertz_contact.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

#include <boost/numeric/odeint.hpp>

#include "gallop/design/design_keys.hpp"

namespace gallop {

double contact_stiffness(const Design& d) {
  if (!std::isnan(d.contact.stiffness)) return d.contact.stiffness;
  const double e_star =
      effective_modulus(d.stator.youngs_modulus, d.stator.poisson, floor_youngs_modulus(d), floor_poisson(d));
  return hertz_constant(e_star, d.feet.radius);
}

double contact_shear_modulus(const Design& d) {
  return effective_shear_modulus(d.stator.youngs_modulus, d.stator.poisson, floor_youngs_modulus(d), floor_poisson(d));
}

namespace {

namespace odeint = boost::numeric::odeint;
using Vec3 = std::array<double, 3>;  // xi, xi', dissipated energy

// xi'' = -max(0, xi^1.5 (1 + chi xi')); the third component integrates the power the
// damping term (and the clamp, if it ever acts) removes: (F - F_elastic) xi'.
struct UnitImpactSystem {
  double chi;
  void operator()(const Vec3& x, Vec3& dx, double) const {
    const double xi = x[0] > 0 ? x[0] : 0.0;
    const double f_el = xi * std::sqrt(xi);
    double f = f_el * (1.0 + chi * x[1]);
    if (f < 0) f = 0;
    dx[0] = x[1];
    dx[1] = -f;
    dx[2] = (f - f_el) * x[1];
  }
};

// h(e) = chi(e) e / (1 - e) at e = k/40, k = 0..40 (the ends are the limits: chi e -> 1
// as e -> 0, chi -> 1.5 (1 - e) as e -> 1). Computed by this file's own root solve at
// tolerance 1e-15; h is smooth and monotone on [0, 1], so a cubic through four nodes
// gives chi to ~1e-7 and the polish below finishes the job.
constexpr std::array<double, 41> h_table = {
    1.0,               1.025641025641025, 1.052631562185914, 1.081071847554357, 1.110906599721739,
    1.141576192923108, 1.172140883437008, 1.201737047138816, 1.229791678947705, 1.256005317789569,
    1.280268679926029, 1.302588228589163, 1.323035134769838, 1.341713559369459, 1.358741841666167,
    1.374241679782174, 1.388332109431381, 1.401126323564886, 1.412730158925709, 1.423241549933251,
    1.432750533271367, 1.441339554925154, 1.449083931934149, 1.456052381468590, 1.462307566219953,
    1.467906627139221, 1.472901687879449, 1.477340323354488, 1.481265989621871, 1.484718415098271,
    1.487733954703460, 1.490345909334882, 1.492584813460185, 1.494478693691779, 1.496053301139349,
    1.497332320191926, 1.498337556168063, 1.499089104071565, 1.499605500460800, 1.499903860241994,
    1.5};

// Lagrange cubic through the four table nodes around e.
double table_chi(double e) {
  const int n = static_cast<int>(h_table.size()) - 1;
  const double u = e * n;
  int k = static_cast<int>(std::floor(u)) - 1;
  if (k < 0) k = 0;
  if (k > n - 3) k = n - 3;
  double h = 0;
  for (int i = 0; i < 4; ++i) {
    double w = 1;
    for (int j = 0; j < 4; ++j)
      if (j != i) w *= (u - (k + j)) / static_cast<double>(i - j);
    h += w * h_table[k + i];
  }
  return h * (1.0 - e) / e;
}

}  // namespace

UnitImpact unit_impact(double chi) {
  if (!(chi >= 0) || !std::isfinite(chi)) throw std::invalid_argument("unit_impact: chi must be finite and >= 0");
  const UnitImpactSystem sys{chi};
  // Series start (xi'' = -(1 + chi) tau^1.5 + O(tau^4)) away from the tau^1.5 corner.
  const double t0 = 1e-4;
  const double a = 1.0 + chi;
  Vec3 x{t0 - a * std::pow(t0, 3.5) / 8.75, 1.0 - a * std::pow(t0, 2.5) / 2.5, chi * std::pow(t0, 2.5) / 2.5};
  auto st = odeint::make_dense_output(1e-15, 1e-15, odeint::runge_kutta_dopri5<Vec3>());
  st.initialize(x, t0, 1e-3);
  UnitImpact out;
  bool past_max = false;
  Vec3 y;
  // Where state component k falls to zero within the last step, by bisection on the dense
  // output; leaves the state there in y.
  const auto zero_of = [&st, &y](int k) {
    double lo = st.previous_time(), hi = st.current_time();
    for (int i = 0; i < 200 && hi - lo > 1e-16 * hi; ++i) {
      const double m = 0.5 * (lo + hi);
      st.calc_state(m, y);
      (y[k] > 0 ? lo : hi) = m;
    }
    st.calc_state(hi, y);
    return hi;
  };
  for (int steps = 0; steps < 1'000'000; ++steps) {
    st.do_step(sys);
    const Vec3& c = st.current_state();
    if (c[0] > 0 && 1.0 + chi * c[1] < 0) out.clamped = true;
    if (!past_max && c[1] <= 0) {
      out.time_of_max = zero_of(1);  // peak indentation: xi' = 0
      out.max_indentation = y[0];
      past_max = true;
    }
    if (c[0] <= 0) {
      out.contact_time = zero_of(0);  // exit: xi = 0
      out.restitution = -y[1];
      out.damping_work = y[2];
      return out;
    }
  }
  throw std::runtime_error("unit_impact: no exit");  // unreachable for finite chi
}

double matched_chi(double e) {
  if (!(e > 0 && e <= 1)) throw std::invalid_argument("matched_chi: restitution must be in (0, 1]");
  if (e == 1) return 0.0;
  thread_local double last_e = -1, last_chi = 0;
  if (e == last_e) return last_chi;
  // e(chi) decreases; e(0) = 1 > e and e(1.1/e) < e/1.1 < e bracket the root.
  double lo = 0, hi = 1.1 / e;
  double c0 = table_chi(e);
  if (!(c0 > lo && c0 < hi)) c0 = 0.5 * (lo + hi);
  double f0 = restitution_of_chi(c0) - e;
  (f0 > 0 ? lo : hi) = c0;
  double c1 = c0 * (1.0 + (f0 > 0 ? 1e-6 : -1e-6));
  double best = c0, best_f = std::fabs(f0);
  for (int it = 0; it < 60 && best_f > 1e-13; ++it) {
    const double f1 = restitution_of_chi(c1) - e;
    (f1 > 0 ? lo : hi) = c1;
    if (std::fabs(f1) < best_f) { best = c1; best_f = std::fabs(f1); }
    if (best_f <= 1e-13) break;
    double c2 = f1 != f0 ? c1 - f1 * (c1 - c0) / (f1 - f0) : 0.5 * (lo + hi);
    if (!(c2 > lo && c2 < hi)) c2 = 0.5 * (lo + hi);
    c0 = c1;
    f0 = f1;
    c1 = c2;
  }
  last_e = e;
  last_chi = best;
  return best;
}

Impact single_impact(double mass, const HertzLaw& law, double v0) {
  const UnitImpact u = unit_impact(law.chi);
  const double d = impact_length(mass, law.stiffness, v0);
  Impact out;
  out.rebound_speed = u.restitution * v0;
  out.contact_time = u.contact_time * d / v0;
  out.max_indentation = u.max_indentation * d;
  out.damping_work = u.damping_work * mass * v0 * v0;
  return out;
}

}  // namespace gallop
