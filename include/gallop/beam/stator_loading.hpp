#pragma once
// What the drive asks of the stator and the patch (docs/load_and_power.md): the PZT's
// electric field, the stator's peak bending stress and the power the drive feeds the
// modes, from the analytic beam's steady modal response; and the input power of the
// thesis' measured equivalent circuit. Limits (limits.*) are design keys; comparing
// against them is the caller's (the CLI warns).
#include "gallop/design/design.hpp"

namespace gallop {

struct StatorLoading {
  double pzt_field_v_m = 0;  // drive.voltage / pzt.thickness (amplitude), V/m
  // E (h/2) max_x |u''(x)| of the calibrated response (x drive.amplitude_scale), Pa: the
  // stator's peak bending stress amplitude at its surface. NaN where not computed
  // (model.beam=fe, model.kind=table).
  double peak_stress_pa = 0;
  // The patch's work on the modes averaged over a drive period, W: sum_n M_n zeta w_n w^2
  // |eta_n|^2 (= the power modal damping dissipates), times drive.amplitude_scale (the
  // calibration read as extra loss: the same drive force on s times the response). The
  // power the feet pass to the body is not in it (the response is prescribed). NaN where
  // not computed.
  double drive_power_w = 0;
};
// At the drive frequency `drive_hz` (BeamResponse::drive_frequency_hz).
StatorLoading stator_loading(const Design& design, double drive_hz);

// The thesis' measured Butterworth-Van Dyke circuit (Paper II s.9.2): motional branch
// R1, L1, C1 in parallel with C0.
struct EquivalentCircuit {
  double r1, l1, c1, c0;  // ohm, H, F, F
  double series_resonance_hz() const;
};
inline constexpr EquivalentCircuit thesis_forward_circuit{312.17, 667.49e-3, 40.30e-12, 3.51e-9};
inline constexpr EquivalentCircuit thesis_reverse_circuit{136.83, 261.27e-3, 12.12e-12, 3.51e-9};
// The real power the circuit draws at drive.voltage (amplitude V0): V0^2 Re(1/Z1) / 2 (C0
// is lossless). The circuit is the forward one or the reverse one, whichever resonates
// nearer `drive_hz`; with drive.frequency unset the model drives its mode at resonance, so
// the circuit is taken at its own series resonance (V0^2 / 2 R1), else at drive.frequency.
double circuit_input_power_w(const Design& design, double drive_hz);

}  // namespace gallop
