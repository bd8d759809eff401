// The drive's demands on the stator (stator_loading.hpp), each against a second,
// independent computation: the modal damping's dissipation against the patch's couples'
// work on the beam's end rotations (the modal sum against the deflection's slopes); the
// peak stress against the deflection's second difference; the equivalent circuit at its
// series resonance and at its half-power point in closed form.
#include <cmath>
#include <complex>
#include <numbers>

#include "catch_compat.hpp"
#include "cli_runner.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/beam/euler_bernoulli.hpp"
#include "gallop/beam/stator_loading.hpp"
#include "gallop/design/design_keys.hpp"

using namespace gallop;
using gallop::test::contains_text;
using gallop::test::run_cli;

namespace {
Design calibrated(double drive_hz_offset = 0) {
  Design d;
  set_key(d, "drive.amplitude_scale", "0.17454867847972394");
  if (drive_hz_offset != 0) d.drive.frequency = analyze(d).drive_frequency_hz + drive_hz_offset;
  validate(d);
  return d;
}
}  // namespace

TEST_CASE("stator loading: the modes' damping takes what the patch's couples work on the end rotations", "[load]") {
  for (double offset : {0.0, 300.0, -2000.0}) {  // on resonance and off it (the other modes then count more)
    INFO("drive offset " << offset << " Hz");
    const Design d = calibrated(offset);
    const double hz = analyze(d).drive_frequency_hz, w = 2 * std::numbers::pi * hz;
    const StatorLoading s = stator_loading(d, hz);
    // The couples -M_p0 sin(wt) at x1 and +M_p0 sin(wt) at x2 (the load -(M_p)_xx), working
    // on the beam's slope rates there: P = (M_p0 w / 2) Im(theta(x2) - theta(x1)).
    const FreeFreeBeam beam(d.stator, d.model.modes);
    const double x1 = d.patch_start(), x2 = x1 + d.pzt.length, M = patch_moment_amplitude(d);
    const auto eta = beam.modal_amplitudes(x1, x2, M, w, d.damping.zeta);
    const std::complex<double> dtheta = beam.axial_at_depth(eta, x2, 1.0) - beam.axial_at_depth(eta, x1, 1.0);
    const double couples = d.drive.amplitude_scale * 0.5 * M * w * std::imag(dtheta);
    CHECK(s.drive_power_w > 0);
    CHECK(s.drive_power_w == Approx(couples).epsilon(1e-10));
  }
}

TEST_CASE("stator loading: the peak stress is E h/2 times the deflection's largest second difference", "[load]") {
  const Design d = calibrated();
  const double hz = analyze(d).drive_frequency_hz;
  const StatorLoading s = stator_loading(d, hz);
  const FreeFreeBeam beam(d.stator, d.model.modes);
  const double x1 = d.patch_start(), x2 = x1 + d.pzt.length;
  const auto eta = beam.modal_amplitudes(x1, x2, patch_moment_amplitude(d), 2 * std::numbers::pi * hz, d.damping.zeta);
  const double L = d.stator.length, h = L / 4000;
  double top = 0;
  for (int k = 1; k < 4000; ++k) {
    const double x = k * h;
    top = std::max(top, std::abs(beam.deflection(eta, x + h) - 2.0 * beam.deflection(eta, x) + beam.deflection(eta, x - h)) /
                            (h * h));
  }
  CHECK(s.peak_stress_pa == Approx(d.stator.youngs_modulus * 0.5 * d.stator.thickness * d.drive.amplitude_scale * top)
                                .epsilon(1e-4));
  CHECK(s.pzt_field_v_m == d.drive.voltage / d.pzt.thickness);
}

TEST_CASE("stator loading: the equivalent circuit draws V^2 / 2 R1 at resonance and half of it at X1 = R1", "[load]") {
  const Design d = calibrated();
  const EquivalentCircuit& c = thesis_forward_circuit;
  CHECK(c.series_resonance_hz() == Approx(30.69e3).epsilon(2e-3));  // the measured forward resonance, 30.71 kHz
  const double p0 = d.drive.voltage * d.drive.voltage / (2 * c.r1);
  CHECK(circuit_input_power_w(d, analyze(d).drive_frequency_hz) == Approx(p0).epsilon(1e-12));
  // w L - 1/(w C) = R1: w = (R1 + sqrt(R1^2 + 4 L / C)) / (2 L)
  Design off = d;
  off.drive.frequency = (c.r1 + std::sqrt(c.r1 * c.r1 + 4 * c.l1 / c.c1)) / (2 * c.l1) / (2 * std::numbers::pi);
  CHECK(circuit_input_power_w(off, off.drive.frequency) == Approx(0.5 * p0).epsilon(1e-9));
  // the reverse drive near 89 kHz takes the reverse circuit
  Design rev = d;
  rev.drive.frequency = thesis_reverse_circuit.series_resonance_hz();
  CHECK(circuit_input_power_w(rev, rev.drive.frequency) ==
        Approx(d.drive.voltage * d.drive.voltage / (2 * thesis_reverse_circuit.r1)).epsilon(1e-9));
}

TEST_CASE("stator loading: past a limit one warning line names it and within it none", "[load]") {
  const auto quiet = run_cli("modes --set drive.amplitude_scale=0.17454867847972394");
  CHECK(quiet.exit_code == 0);
  CHECK(quiet.err.find("limits.") == std::string::npos);
  const auto loud = run_cli("modes --set limits.stator_stress=1e6");
  CHECK(loud.exit_code == 0);
  CHECK_THAT(loud.err, contains_text("limits.stator_stress"));
  CHECK(loud.err.find("limits.pzt_field") == std::string::npos);
  const auto field = run_cli("modes --set limits.pzt_field=1e4");
  CHECK_THAT(field.err, contains_text("limits.pzt_field"));
  for (const char* bad : {"limits.pzt_field=inf", "limits.stator_stress=0", "power.input=watts"}) {
    const auto r = run_cli(std::string("modes --set ") + bad);
    INFO(bad << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, contains_text(std::string(bad).substr(0, std::string(bad).find('='))));
  }
}
