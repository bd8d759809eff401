#pragma once
// Analytic free-free Euler-Bernoulli beam: modes and the steady response to the
// patch's two end couples (docs/model.md s.2, misprints corrected).
//
// Conventions: x runs along the stator from its end (0 <= x <= L), u is the transverse
// displacement, positive up (away from the floor). A steady response is a complex
// phasor Z(x) with u(x, t) = Im(Z(x) e^{i omega t}) = |Z| sin(omega t + arg Z).
#include <complex>
#include <vector>

#include "gallop/design/design.hpp"

namespace gallop {

// The n-th positive root (n = 1, 2, ...) of cosh(x) cos(x) = 1: beta_n L of the free-free
// beam (4.73004074, 7.85320462, ...), to full double precision.
double free_free_root(int n);

// Mode n of a free-free beam of length L, in the thesis' form (Eqs. 2-3):
//   U_n(x) = sinh(bx) + sin(bx) + C_n (cosh(bx) + cos(bx)),
//   C_n = -(sinh bL - sin bL) / (cosh bL - cos bL).
// Evaluated in a cancellation-free form, so high modes keep their digits.
class FreeFreeMode {
 public:
  FreeFreeMode(int n, double length);

  int number() const { return n_; }
  double beta() const { return beta_; }          // beta_n, 1/m
  double shape_constant() const { return c_; }   // C_n
  double shape(double x) const;                   // U_n(x)
  double slope(double x) const;                   // U_n'(x)
  double curvature(double x) const;               // U_n''(x)
  // N_n = integral of U_n^2 over [0, L] = L U_n(L)^2 / 4 (closed form: docs/methods.md).
  double norm() const;
  // The n + 1 zeros of U_n inside (0, L), ascending, to ~1e-15 L.
  std::vector<double> nodes() const;

 private:
  // Cancellation-free pieces of the standard shape V = cosh + cos - s (sinh + sin),
  // s = (cosh bL - cos bL)/(sinh bL - sin bL); U_n = C_n V since C_n = -1/s.
  double standard(double x, int derivative) const;
  int n_;
  double length_, beta_, c_, s_, one_minus_s_;
};

// A uniform free-free beam with its first `modes` bending modes: the steel stator
// alone (the patch's stiffness and mass are left out, as in the thesis' Paper I).
class FreeFreeBeam {
 public:
  FreeFreeBeam(const Stator& stator, int modes);

  double length() const { return length_; }
  double thickness() const { return thickness_; }
  double flexural_rigidity() const { return flexural_rigidity_; }  // EI, N m^2
  double mass_per_length() const { return mass_per_length_; }      // rho A, kg/m
  const std::vector<FreeFreeMode>& modes() const { return modes_; }
  // omega_n = beta_n^2 sqrt(EI / rho A), rad/s (1-based n).
  double angular_frequency(int n) const;

  // Steady modal amplitudes eta_n (phasors, n = 1..modes) for the drive
  //   rho A u_tt + c u_t + EI u_xxxx = -(M_p)_xx,  M_p = moment_amplitude [H(x-x1) - H(x-x2)] sin(omega t):
  //   eta_n = F_n / (omega_n^2 - omega^2 + 2 i zeta omega_n omega),
  //   F_n = -moment_amplitude (U_n'(x2) - U_n'(x1)) / (rho A N_n).
  // The minus sign is the PDE's: a contracting patch on top (d31 V < 0) bends the beam
  // concave up over the patch (see patch_moment_amplitude).
  std::vector<std::complex<double>> modal_amplitudes(double x1, double x2, double moment_amplitude,
                                                     double omega, double zeta) const;
  // Transverse displacement phasor at x from modal amplitudes.
  std::complex<double> deflection(const std::vector<std::complex<double>>& eta, double x) const;
  // Axial displacement phasor of the bottom fibre (the feet's tips) at x. Plane sections
  // stay plane and normal: a fibre at height z above the neutral axis moves by -z u'(x)
  // along +x, so the bottom fibre (z = -h/2) moves by +(h/2) u'(x).
  std::complex<double> bottom_fibre_axial(const std::vector<std::complex<double>>& eta, double x) const;
  // The same for a point at `depth` below the neutral axis (a foot's tip: h/2 + its height).
  std::complex<double> axial_at_depth(const std::vector<std::complex<double>>& eta, double x, double depth) const;

 private:
  double length_, thickness_, flexural_rigidity_, mass_per_length_;
  std::vector<FreeFreeMode> modes_;
};

// M_p0 = b r_p d31 E_p V0 with r_p = (h + h_p)/2, the distance from the stator's
// neutral axis (its mid-plane) to the patch's mid-plane. N m.
double patch_moment_amplitude(const Design& design);

}  // namespace gallop
