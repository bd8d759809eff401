// analyze(): a design in, its modes and the feet's steady motion out (beam.hpp).
#include <cmath>
#include <cstdio>
#include <complex>
#include <numbers>
#include <initializer_list>
#include <string>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/beam/euler_bernoulli.hpp"
#include "gallop/beam/fe_frame.hpp"
#include "gallop/beam/rigid_body.hpp"

namespace gallop {

namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;

BeamResponse table_limit(const Design& d) {
  const TableLimit& t = d.table;
  BeamResponse r;
  r.drive_frequency_hz = t.frequency;
  r.plant.omega_rad_s = two_pi * t.frequency;
  r.plant.gravity = standard_gravity;
  r.plant.body.mass_kg = t.mass;  // heave only: no centre-of-mass offset, no pitch inertia
  FootMotion foot;
  const double omega = r.plant.omega_rad_s;
  foot.amplitude_m = t.gamma * standard_gravity / (omega * omega);
  // The gap is Y - s(t) with the table at s = A sin(omega t): in the engine's terms
  // u(t) = -s(t) = A sin(omega t + pi).
  foot.phase_rad = std::numbers::pi;
  foot.gamma = t.gamma;
  // The table's horizontal motion s_h = A_h sin(omega t), in phase with the vertical: the
  // foot moves relative to the table by -s_h (kept as a non-negative amplitude).
  const double horizontal = t.tangential_gamma * standard_gravity / (omega * omega);
  foot.tangential_amplitude_m = std::fabs(horizontal);
  foot.tangential_phase_rad = horizontal > 0 ? std::numbers::pi : 0.0;
  r.plant.feet.push_back(foot);
  return r;
}

// One foot's steady motion from its vertical and tangential phasors (u = Im(Z e^{i omega t})).
FootMotion foot_motion(double x, double com_x, std::complex<double> vertical, std::complex<double> tangential,
                       double omega, double scale) {
  FootMotion f;
  f.x_m = x;
  f.lever_m = x - com_x;
  f.amplitude_m = scale * std::abs(vertical);
  f.phase_rad = std::arg(vertical);
  f.tangential_amplitude_m = scale * std::abs(tangential);
  f.tangential_phase_rad = std::arg(tangential);
  f.gamma = f.amplitude_m * omega * omega / standard_gravity;
  return f;
}

// The drive frequency: drive.frequency if set, else mode drive.mode of the model.
double drive_omega(const Design& d, const std::vector<ModeInfo>& modes) {
  if (!std::isnan(d.drive.frequency)) return two_pi * d.drive.frequency;
  if (d.drive.mode > static_cast<int>(modes.size()))
    throw InputError("drive.mode", "mode " + std::to_string(d.drive.mode) + " is beyond the " +
                                       std::to_string(modes.size()) + " modes modelled (raise model.modes)");
  return two_pi * modes[d.drive.mode - 1].frequency_hz;
}

// Each foot's tip depth below the centre of mass (com_height above the stator's bottom face).
void set_depths(const Design& d, double com_height, BeamResponse& r) {
  for (FootMotion& f : r.plant.feet) f.depth_m = com_height + d.feet.height;
}

BeamResponse crawler_analytic(const Design& d, const RigidBody& body) {
  const FreeFreeBeam beam(d.stator, d.model.modes);
  BeamResponse r;
  for (const auto& mode : beam.modes()) {
    ModeInfo info;
    info.n = mode.number();
    info.frequency_hz = beam.angular_frequency(mode.number()) / two_pi;
    info.kind = ModeKind::bending;  // the Euler-Bernoulli model has no axial modes
    info.nodes_m = mode.nodes();
    r.modes.push_back(std::move(info));
  }
  const double omega = drive_omega(d, r.modes);
  const double x1 = d.patch_start(), x2 = x1 + d.pzt.length;
  const auto eta = beam.modal_amplitudes(x1, x2, patch_moment_amplitude(d), omega, d.damping.total());
  r.drive_frequency_hz = omega / two_pi;
  r.plant.omega_rad_s = omega;
  r.plant.body = body;
  for (double x : d.foot_positions())
    r.plant.feet.push_back(foot_motion(x, body.com_x_m, beam.deflection(eta, x),
                                       beam.axial_at_depth(eta, x, 0.5 * d.stator.thickness + d.feet.height), omega,
                                       d.drive.amplitude_scale));
  return r;
}

BeamResponse crawler_fe(const Design& d, const RigidBody& body) {
  const FeFrame frame(d);
  const auto modes = elastic_modes(frame, d.model.modes);
  if (static_cast<int>(modes.size()) < d.model.modes)
    throw InputError("model.modes", "the mesh has only " + std::to_string(modes.size()) +
                                        " elastic modes (raise model.fe_elements)");
  BeamResponse r;
  for (std::size_t i = 0; i < modes.size(); ++i) {
    ModeInfo info;
    info.n = static_cast<int>(i) + 1;
    info.frequency_hz = modes[i].frequency_hz;
    info.kind = modes[i].kind;
    info.nodes_m = modes[i].nodes_m;
    r.modes.push_back(std::move(info));
  }
  const double omega = drive_omega(d, r.modes);
  // Modal superposition rather than a direct damped solve: zeta is a modal quantity (one
  // ratio per mode, as in the analytic model, so the two models compare like for like),
  // the patch's loads are self-equilibrated so the rigid-body modes take nothing, and the
  // sum is over the same number of modes as the analytic model.
  const Eigen::VectorXcd q = steady_response(frame, modes, d.drive.voltage, omega, d.damping.total());
  r.drive_frequency_hz = omega / two_pi;
  r.plant.omega_rad_s = omega;
  r.plant.body = body;
  const double tip_depth = 0.5 * d.stator.thickness + d.feet.height;
  for (double x : d.foot_positions()) {
    const FrameDisplacementPhasor u = frame.displacement(q, x);
    // The foot's tip is at z = -(h/2 + feet.height) below the reference line (the
    // stator's mid-plane): u_x = u0 - z theta = u0 + (h/2 + height) theta.
    r.plant.feet.push_back(foot_motion(x, body.com_x_m, u.transverse, u.axial + tip_depth * u.rotation, omega,
                                       d.drive.amplitude_scale));
  }
  return r;
}

std::string format_double(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// The key most likely to have caused an out-of-range derived quantity: of those it
// depends on, the one whose change from its default moves the quantity the most, i.e.
// decades away from the default times the quantity's power law exponent in that key.
struct Influence {
  const char* key;
  double exponent;
};
std::string culprit_of(const Design& d, std::initializer_list<Influence> keys) {
  const Design nominal;
  std::string best = keys.begin()->key;
  double largest = -1;
  for (const Influence& k : keys) {
    double v = 0, v0 = 0;
    try {
      v = std::stod(get_key(d, k.key));
      v0 = std::stod(get_key(nominal, k.key));
    } catch (const std::exception&) {
      continue;  // not numeric, or unset
    }
    const double a = std::fabs(v), a0 = std::fabs(v0);
    const double decades = a > 0 && a0 > 0 ? std::fabs(std::log10(a / a0)) : (a == a0 ? 0.0 : 1e300);
    if (decades * k.exponent > largest) {
      largest = decades * k.exponent;
      best = k.key;
    }
  }
  return best;
}

std::string key_text(const Design& d, const std::string& key) {
  try {
    return key + "=" + get_key(d, key);
  } catch (const std::exception&) {
    return key;
  }
}

// The derived quantities a run needs, range-checked like the keys (validate() checks
// the keys; their combination can still put the drive, the mass or the feet's motion
// outside anything meaningful): the drive frequency a mode gives inside drive.frequency's
// own range [1, 1e8] Hz, a positive finite mass and pitch inertia, finite feet motion.
void check_derived(const Design& d, const BeamResponse& r) {
  // A bending frequency goes as h / L^2 sqrt(E / rho) (the patch adds a layer in the FE frame).
  const std::initializer_list<Influence> frequency = {
      {"stator.length", 2},        {"stator.thickness", 1},   {"stator.youngs_modulus", 0.5},
      {"stator.density", 0.5},     {"pzt.thickness", 0.5},    {"pzt.youngs_modulus", 0.25},
      {"pzt.density", 0.25}};
  // The mass goes as each layer's volume times its density.
  const std::initializer_list<Influence> mass = {
      {"stator.length", 1}, {"stator.thickness", 1}, {"stator.width", 1}, {"stator.density", 1},
      {"pzt.length", 1},    {"pzt.thickness", 1},    {"pzt.density", 1}};
  const double f = r.drive_frequency_hz;
  if (std::isnan(d.drive.frequency) && !(f >= min_frequency_hz && f <= max_frequency_hz)) {
    const std::string key = culprit_of(d, frequency);
    throw InputError(key, key_text(d, key) + " puts the drive (mode " + std::to_string(d.drive.mode) + ") at " +
                              format_double(f) + " Hz, outside drive.frequency's range: " + frequency_range_text());
  }
  const auto& b = r.plant.body;
  if (!(b.mass_kg > 0 && std::isfinite(b.mass_kg)) || !(b.pitch_inertia_kgm2 >= 0 && std::isfinite(b.pitch_inertia_kgm2))) {
    const std::string key = culprit_of(d, mass);
    throw InputError(key, key_text(d, key) + " gives a body mass of " + format_double(b.mass_kg) + " kg and pitch inertia " +
                              format_double(b.pitch_inertia_kgm2) + " kg m^2: must be positive and finite");
  }
  for (std::size_t i = 0; i < r.plant.feet.size(); ++i) {
    const FootMotion& m = r.plant.feet[i];
    // Linear beam theory: a foot's deflection is small against the beam itself.
    if (std::isfinite(m.amplitude_m) && std::isfinite(m.gamma) && std::isfinite(m.phase_rad) &&
        m.amplitude_m <= d.stator.length)
      continue;
    // Amplitude: linear in the drive, inverse in the damping and the beam's stiffness.
    const std::string key = culprit_of(d, {{"drive.voltage", 1}, {"drive.amplitude_scale", 1}, {"pzt.d31", 1},
                                           {"damping.zeta", 1}, {"stator.youngs_modulus", 1}, {"stator.thickness", 2},
                                           {"stator.width", 1}, {"stator.length", 2}, {"stator.density", 1},
                                           {"pzt.length", 1}, {"pzt.thickness", 1}, {"pzt.youngs_modulus", 1}});
    throw InputError(key, key_text(d, key) + " gives foot " + std::to_string(i) + " an amplitude of " +
                              format_double(m.amplitude_m) + " m (Gamma " + format_double(m.gamma) +
                              "): must be finite and below the stator's length (linear beam theory)");
  }
}

}  // namespace

BeamResponse analyze(const Design& design) {
  // validate() is the one range check of the keys; below, only what needs the computed
  // modes: the derived quantities (check_derived).
  validate(design);
  if (design.model.kind == ModelKind::table) return table_limit(design);
  const MassProperties mass = mass_properties(design);
  const RigidBody& body = mass.body;
  if (design.model.beam == BeamKind::fe) {
    try {
      BeamResponse r = crawler_fe(design, body);
      check_derived(design, r);
      set_depths(design, mass.com_height_m, r);
      return r;
    } catch (const NumericalError&) {
      // Keys absurd enough to break the frame's eigenproblem (a density of 1e-300) put
      // the analytic beam's drive or body out of range too: name the key, as there.
      check_derived(design, crawler_analytic(design, body));
      throw;
    }
  }
  BeamResponse r = crawler_analytic(design, body);
  check_derived(design, r);
  set_depths(design, mass.com_height_m, r);
  return r;
}

}  // namespace gallop
