// analyze(): a design in, its modes and the feet's steady motion out (beam.hpp).
#include <cmath>
#include <complex>
#include <numbers>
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
  const auto eta = beam.modal_amplitudes(x1, x2, patch_moment_amplitude(d), omega, d.damping.zeta);
  r.drive_frequency_hz = omega / two_pi;
  r.plant.omega_rad_s = omega;
  r.plant.body = body;
  for (double x : d.foot_positions())
    r.plant.feet.push_back(foot_motion(x, body.com_x_m, beam.deflection(eta, x), beam.bottom_fibre_axial(eta, x), omega,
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
  const Eigen::VectorXcd q = steady_response(frame, modes, d.drive.voltage, omega, d.damping.zeta);
  r.drive_frequency_hz = omega / two_pi;
  r.plant.omega_rad_s = omega;
  r.plant.body = body;
  const double half_thickness = 0.5 * d.stator.thickness;
  for (double x : d.foot_positions()) {
    const FrameDisplacementPhasor u = frame.displacement(q, x);
    // The foot's tip is on the bottom fibre, z = -h/2: u_x = u0 - z theta = u0 + (h/2) theta.
    r.plant.feet.push_back(foot_motion(x, body.com_x_m, u.transverse, u.axial + half_thickness * u.rotation, omega,
                                       d.drive.amplitude_scale));
  }
  return r;
}

}  // namespace

BeamResponse analyze(const Design& design) {
  // validate() is the one range check; below, only what needs the computed modes.
  validate(design);
  if (design.model.kind == ModelKind::table) return table_limit(design);
  const RigidBody body = rigid_body(design);
  return design.model.beam == BeamKind::fe ? crawler_fe(design, body) : crawler_analytic(design, body);
}

}  // namespace gallop
