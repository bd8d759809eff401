// The stator's loading by the drive (stator_loading.hpp, docs/load_and_power.md).
#include "gallop/beam/stator_loading.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "gallop/beam/euler_bernoulli.hpp"

namespace gallop {

StatorLoading stator_loading(const Design& d, double drive_hz) {
  StatorLoading out;
  out.pzt_field_v_m = d.drive.voltage / d.pzt.thickness;
  out.peak_stress_pa = out.drive_power_w = std::numeric_limits<double>::quiet_NaN();
  if (d.model.kind != ModelKind::crawler || d.model.beam != BeamKind::analytic) return out;
  const FreeFreeBeam beam(d.stator, d.model.modes);
  const double omega = 2 * std::numbers::pi * drive_hz, s = d.drive.amplitude_scale;
  const double x1 = d.patch_start(), x2 = x1 + d.pzt.length;
  const auto eta = beam.modal_amplitudes(x1, x2, patch_moment_amplitude(d), omega, d.damping.total());
  double power = 0;
  for (std::size_t i = 0; i < eta.size(); ++i) {
    const FreeFreeMode& mode = beam.modes()[i];
    const double modal_mass = beam.mass_per_length() * mode.norm(), wn = beam.angular_frequency(mode.number());
    power += modal_mass * d.damping.total() * wn * omega * omega * std::norm(eta[i]);
  }
  out.drive_power_w = s * power;
  // The curvature's largest amplitude over the stator, on a grid fine against the modes'
  // wavelength (the highest mode has model.modes + 1 half waves).
  const int samples = 400 * (d.model.modes + 1);
  double top = 0;
  for (int k = 0; k <= samples; ++k) {
    const double x = beam.length() * k / samples;
    std::complex<double> c = 0;
    for (std::size_t i = 0; i < eta.size(); ++i) c += eta[i] * beam.modes()[i].curvature(x);
    top = std::max(top, std::abs(c));
  }
  out.peak_stress_pa = d.stator.youngs_modulus * 0.5 * d.stator.thickness * s * top;
  return out;
}

double EquivalentCircuit::series_resonance_hz() const { return 1.0 / (2 * std::numbers::pi * std::sqrt(l1 * c1)); }

double circuit_input_power_w(const Design& d, double drive_hz) {
  const EquivalentCircuit& fwd = thesis_forward_circuit;
  const EquivalentCircuit& rev = thesis_reverse_circuit;
  const EquivalentCircuit& c = std::fabs(std::log(drive_hz / fwd.series_resonance_hz())) <=
                                       std::fabs(std::log(drive_hz / rev.series_resonance_hz()))
                                   ? fwd
                                   : rev;
  const double f = std::isnan(d.drive.frequency) ? c.series_resonance_hz() : d.drive.frequency;
  const double w = 2 * std::numbers::pi * f;
  const std::complex<double> z1(c.r1, w * c.l1 - 1.0 / (w * c.c1));
  return 0.5 * d.drive.voltage * d.drive.voltage * std::real(1.0 / z1);
}

}  // namespace gallop
