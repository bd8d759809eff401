#pragma once
// Finite-element planar frame of the stator with the patch as a second layer
// (docs/model.md s.2, the FE frame): axial u0, transverse w and section rotation theta
// (counter-clockwise) on one reference line, the stator's mid-plane; u_x = u0 - z theta.
// Timoshenko bending without shear locking (interdependent interpolation), the patch's
// stiffness, mass and drive (axial force b d31 E_p V and its moment at the patch ends)
// over [x1, x2]. Why: the stubby stator (L/h = 5.6) needs shear, rotary inertia and
// axial modes. Element, energies and loads: docs/methods.md, "FE frame".
#include <array>
#include <complex>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design.hpp"

namespace gallop {

struct FrameOptions {
  int elements = 0;                // 0: design.model.fe_elements (the count is a target; at least one per segment)
  bool shear_deformation = true;   // false: shear rigid, phi = 0 (Euler-Bernoulli kinematics)
  bool rotary_inertia = true;      // false: drop I1, I2 (the inertia of the section's rotation)
  bool patch = true;               // false: bare stator, no patch stiffness, mass or drive
};

// Displacement of the reference line at one x.
struct FrameDisplacement {
  double axial = 0;       // u0, m
  double transverse = 0;  // w, m
  double rotation = 0;    // theta, rad
};
struct FrameDisplacementPhasor {
  std::complex<double> axial, transverse, rotation;
};

class FeFrame {
 public:
  explicit FeFrame(const Design& design, const FrameOptions& options = {});

  int dofs() const { return static_cast<int>(stiffness_.rows()); }
  int elements() const { return static_cast<int>(node_x_.size()) - 1; }
  const std::vector<double>& node_x() const { return node_x_; }
  double length() const { return node_x_.back(); }
  double stator_thickness() const { return thickness_; }
  // Assembled matrices (banded, stored sparse; .toDense() for small meshes).
  const Eigen::SparseMatrix<double>& stiffness() const { return stiffness_; }
  const Eigen::SparseMatrix<double>& mass() const { return mass_; }
  // Nodal loads of one volt on the patch (zero without the patch).
  const Eigen::VectorXd& load_per_volt() const { return load_per_volt_; }

  // Interpolated displacement of the reference line at x in [0, L] for a DOF vector q.
  FrameDisplacement displacement(const Eigen::VectorXd& q, double x) const;
  FrameDisplacementPhasor displacement(const Eigen::VectorXcd& q, double x) const;
  // Fraction of q's kinetic energy (q^T M q) carried by the axial DOFs (u0 and bubbles),
  // with the axial-rotation coupling I1 left out of both parts.
  double axial_energy_fraction(const Eigen::VectorXd& q) const;
  // Zeros of the transverse shape w(x) inside (0, L).
  std::vector<double> transverse_zeros(const Eigen::VectorXd& q) const;

 private:
  struct Element {
    int node = 0;         // left node; the right one is node + 1
    double phi = 0;       // shear parameter of the interpolation
    bool patched = false;
  };
  int element_at(double x) const;
  // Local shape functions at xi in [0, 1] for (u_a, w_a, th_a, u_b, w_b, th_b, bubble):
  // values of u0, w, theta and their x-derivatives.
  struct Shape {
    double u[7], w[7], th[7], du[7], dw[7], dth[7];
  };
  Shape shape(const Element& e, double xi) const;
  std::array<int, 7> dof_map(int element) const;

  std::vector<double> node_x_;
  std::vector<Element> elements_;
  double thickness_ = 0;
  Eigen::SparseMatrix<double> stiffness_, mass_;
  Eigen::VectorXd load_per_volt_;
};

// One elastic mode, M-normalised (shape^T M shape = 1).
struct FeMode {
  double omega_rad_s = 0;
  double frequency_hz = 0;
  ModeKind kind = ModeKind::bending;
  double axial_energy_fraction = 0;  // > 1/2: axial (extensional)
  std::vector<double> nodes_m;       // zeros of the transverse shape inside (0, L)
  Eigen::VectorXd shape;
};

// Elastic modes in frequency order from K q = omega^2 M q, the three zero-frequency
// rigid-body modes of the free-free frame dropped. `count` < 0: every elastic mode of the
// mesh (dense, O(n^3)); otherwise the first `count`, fewer if the mesh has fewer
// (subspace iteration on the banded matrices, O(n) per iteration; docs/methods.md).
// Throws NumericalError if the rigid-body modes are not found at zero frequency or the
// iteration does not converge.
std::vector<FeMode> elastic_modes(const FeFrame& frame, int count = -1);

// Steady response (phasor of the DOFs, q(t) = Im(Q e^{i omega t})) to V(t) = voltage sin(omega t)
// by modal superposition over `modes` with modal damping zeta on every mode:
//   Q = sum_n shape_n (shape_n . f) / (omega_n^2 - omega^2 + 2 i zeta omega_n omega).
Eigen::VectorXcd steady_response(const FeFrame& frame, const std::vector<FeMode>& modes, double voltage,
                                 double omega, double zeta);

}  // namespace gallop
