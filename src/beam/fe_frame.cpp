#include "gallop/beam/fe_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "gallop/design/errors.hpp"

namespace gallop {

namespace {

// Resultants of a layered section about the reference line (stator mid-plane).
struct Section {
  double a11 = 0, b11 = 0, d11 = 0, shear = 0;  // N, N m, N m^2, N (kappa G A)
  double i0 = 0, i1 = 0, i2 = 0;                // kg/m, kg, kg m
  void add_layer(double width, double z_bottom, double z_top, double youngs, double density, double poisson) {
    const double z1 = z_top - z_bottom;
    const double z2 = (z_top * z_top - z_bottom * z_bottom) / 2.0;
    const double z3 = (z_top * z_top * z_top - z_bottom * z_bottom * z_bottom) / 3.0;
    a11 += youngs * width * z1;
    b11 += youngs * width * z2;
    d11 += youngs * width * z3;
    i0 += density * width * z1;
    i1 += density * width * z2;
    i2 += density * width * z3;
    const double kappa = 10.0 * (1.0 + poisson) / (12.0 + 11.0 * poisson);
    shear += kappa * youngs / (2.0 * (1.0 + poisson)) * width * z1;
  }
};

// 4-point Gauss-Legendre on [0, 1]: exact to degree 7 (the mass integrand is degree 6).
constexpr double gauss_xi[4] = {0.5 - 0.5 * 0.8611363115940526, 0.5 - 0.5 * 0.3399810435848563,
                                0.5 + 0.5 * 0.3399810435848563, 0.5 + 0.5 * 0.8611363115940526};
constexpr double gauss_w[4] = {0.5 * 0.3478548451374538, 0.5 * 0.6521451548625461, 0.5 * 0.6521451548625461,
                               0.5 * 0.3478548451374538};

// Element boundaries: the ends, the feet and (with the patch) the patch ends; then the
// target count spread over the segments by length (largest remainder, at least one each).
std::vector<double> make_mesh(double length, std::vector<double> breaks, int target) {
  breaks.push_back(0.0);
  breaks.push_back(length);
  for (double& b : breaks) b = std::clamp(b, 0.0, length);
  std::sort(breaks.begin(), breaks.end());
  std::vector<double> cuts;
  for (double b : breaks)
    if (cuts.empty() || b - cuts.back() > 1e-9 * length) cuts.push_back(b);
  if (length - cuts.back() <= 1e-9 * length) cuts.back() = length;
  const int segments = static_cast<int>(cuts.size()) - 1;
  std::vector<int> count(segments);
  std::vector<std::pair<double, int>> remainder;
  int used = 0;
  for (int s = 0; s < segments; ++s) {
    const double share = target * (cuts[s + 1] - cuts[s]) / length;
    count[s] = std::max(1, static_cast<int>(std::floor(share)));
    used += count[s];
    remainder.push_back({share - std::floor(share), s});
  }
  std::sort(remainder.begin(), remainder.end(), [](auto a, auto b) { return a.first > b.first; });
  for (std::size_t k = 0; used < target && k < remainder.size(); ++k, ++used) ++count[remainder[k].second];
  std::vector<double> nodes{0.0};
  for (int s = 0; s < segments; ++s)
    for (int i = 1; i <= count[s]; ++i) nodes.push_back(cuts[s] + (cuts[s + 1] - cuts[s]) * i / count[s]);
  nodes.back() = length;
  return nodes;
}

}  // namespace

FeFrame::FeFrame(const Design& d, const FrameOptions& options) : thickness_(d.stator.thickness) {
  const Stator& st = d.stator;
  const Patch& pz = d.pzt;
  const double x1 = d.patch_start(), x2 = x1 + pz.length;
  const double h = st.thickness;

  std::vector<double> breaks = d.foot_positions();
  if (options.patch) {
    breaks.push_back(x1);
    breaks.push_back(x2);
  }
  node_x_ = make_mesh(st.length, breaks, options.elements > 0 ? options.elements : d.model.fe_elements);

  Section bare, patched;
  bare.add_layer(st.width, -h / 2, h / 2, st.youngs_modulus, st.density, st.poisson);
  patched = bare;
  patched.add_layer(st.width, h / 2, h / 2 + pz.thickness, pz.youngs_modulus, pz.density, st.poisson);
  for (Section* s : {&bare, &patched}) {
    if (!options.rotary_inertia) s->i1 = s->i2 = 0.0;
  }

  const int nodes = static_cast<int>(node_x_.size());
  const int n_el = nodes - 1;
  const int n = 3 * nodes + n_el;
  std::vector<Eigen::Triplet<double>> k_entries, m_entries;
  load_per_volt_ = Eigen::VectorXd::Zero(n);

  for (int e = 0; e < n_el; ++e) {
    const double xa = node_x_[e], xb = node_x_[e + 1], l = xb - xa;
    const double mid = 0.5 * (xa + xb);
    Element el;
    el.node = e;
    el.patched = options.patch && mid > x1 && mid < x2;
    const Section& s = el.patched ? patched : bare;
    const double bending = s.d11 - s.b11 * s.b11 / s.a11;  // about the section's neutral axis
    el.phi = options.shear_deformation ? 12.0 * bending / (s.shear * l * l) : 0.0;
    elements_.push_back(el);

    Eigen::Matrix<double, 7, 7> ke = Eigen::Matrix<double, 7, 7>::Zero(), me = ke;
    for (int g = 0; g < 4; ++g) {
      const Shape sh = shape(el, gauss_xi[g]);
      const double wt = gauss_w[g] * l;
      Eigen::Matrix<double, 7, 1> nu, nw, nt, bu, bt, bg;
      for (int i = 0; i < 7; ++i) {
        nu(i) = sh.u[i];
        nw(i) = sh.w[i];
        nt(i) = sh.th[i];
        bu(i) = sh.du[i];
        bt(i) = sh.dth[i];
        bg(i) = sh.dw[i] - sh.th[i];
      }
      ke += wt * (s.a11 * bu * bu.transpose() - s.b11 * (bu * bt.transpose() + bt * bu.transpose()) +
                  s.d11 * bt * bt.transpose());
      if (options.shear_deformation) ke += wt * s.shear * bg * bg.transpose();
      me += wt * (s.i0 * (nu * nu.transpose() + nw * nw.transpose()) -
                  s.i1 * (nu * nt.transpose() + nt * nu.transpose()) + s.i2 * nt * nt.transpose());
    }
    const auto map = dof_map(e);
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j) {
        k_entries.emplace_back(map[i], map[j], ke(i, j));
        m_entries.emplace_back(map[i], map[j], me(i, j));
      }
  }
  stiffness_.resize(n, n);
  mass_.resize(n, n);
  stiffness_.setFromTriplets(k_entries.begin(), k_entries.end());  // duplicates are summed
  mass_.setFromTriplets(m_entries.begin(), m_entries.end());

  if (options.patch) {
    // N_p per volt and its moment about the reference line, applied at the patch ends.
    const double axial_force = st.width * pz.d31 * pz.youngs_modulus;
    const double lever = 0.5 * (h + pz.thickness);
    auto node_of = [&](double x) {
      const auto it = std::min_element(node_x_.begin(), node_x_.end(),
                                       [x](double a, double b) { return std::abs(a - x) < std::abs(b - x); });
      return static_cast<int>(it - node_x_.begin());
    };
    const int a = node_of(x1), b = node_of(x2);
    load_per_volt_(3 * a) -= axial_force;
    load_per_volt_(3 * b) += axial_force;
    load_per_volt_(3 * a + 2) += axial_force * lever;
    load_per_volt_(3 * b + 2) -= axial_force * lever;
  }
}

std::array<int, 7> FeFrame::dof_map(int e) const {
  const int a = 3 * e, b = 3 * (e + 1);
  const int bubble = 3 * static_cast<int>(node_x_.size()) + e;
  return {a, a + 1, a + 2, b, b + 1, b + 2, bubble};
}

FeFrame::Shape FeFrame::shape(const Element& e, double xi) const {
  const double l = node_x_[e.node + 1] - node_x_[e.node];
  const double p = e.phi, q = 1.0 / (1.0 + p);
  const double x2 = xi * xi, x3 = x2 * xi;
  Shape s{};
  // Axial: linear + bubble 4 xi (1 - xi).
  s.u[0] = 1.0 - xi;
  s.u[3] = xi;
  s.u[6] = 4.0 * xi * (1.0 - xi);
  s.du[0] = -1.0 / l;
  s.du[3] = 1.0 / l;
  s.du[6] = 4.0 * (1.0 - 2.0 * xi) / l;
  // Transverse and rotation: interdependent interpolation (Friedman & Kosmatka 1993).
  s.w[1] = q * (2 * x3 - 3 * x2 - p * xi + 1 + p);
  s.w[2] = q * l * (x3 - (2 + p / 2) * x2 + (1 + p / 2) * xi);
  s.w[4] = -q * (2 * x3 - 3 * x2 - p * xi);
  s.w[5] = q * l * (x3 - (1 - p / 2) * x2 - (p / 2) * xi);
  s.dw[1] = q * (6 * x2 - 6 * xi - p) / l;
  s.dw[2] = q * (3 * x2 - (4 + p) * xi + (1 + p / 2));
  s.dw[4] = -q * (6 * x2 - 6 * xi - p) / l;
  s.dw[5] = q * (3 * x2 - (2 - p) * xi - p / 2);
  s.th[1] = 6 * q * (x2 - xi) / l;
  s.th[2] = q * (3 * x2 - (4 + p) * xi + 1 + p);
  s.th[4] = -6 * q * (x2 - xi) / l;
  s.th[5] = q * (3 * x2 - (2 - p) * xi);
  s.dth[1] = 6 * q * (2 * xi - 1) / (l * l);
  s.dth[2] = q * (6 * xi - (4 + p)) / l;
  s.dth[4] = -6 * q * (2 * xi - 1) / (l * l);
  s.dth[5] = q * (6 * xi - (2 - p)) / l;
  return s;
}

int FeFrame::element_at(double x) const {
  const auto it = std::upper_bound(node_x_.begin(), node_x_.end(), x);
  const int e = static_cast<int>(it - node_x_.begin()) - 1;
  return std::clamp(e, 0, elements() - 1);
}

FrameDisplacement FeFrame::displacement(const Eigen::VectorXd& q, double x) const {
  const int e = element_at(x);
  const double xi = (x - node_x_[e]) / (node_x_[e + 1] - node_x_[e]);
  const Shape s = shape(elements_[e], xi);
  const auto map = dof_map(e);
  FrameDisplacement r;
  for (int i = 0; i < 7; ++i) {
    r.axial += s.u[i] * q(map[i]);
    r.transverse += s.w[i] * q(map[i]);
    r.rotation += s.th[i] * q(map[i]);
  }
  return r;
}

FrameDisplacementPhasor FeFrame::displacement(const Eigen::VectorXcd& q, double x) const {
  const FrameDisplacement re = displacement(Eigen::VectorXd(q.real()), x);
  const FrameDisplacement im = displacement(Eigen::VectorXd(q.imag()), x);
  return {{re.axial, im.axial}, {re.transverse, im.transverse}, {re.rotation, im.rotation}};
}

double FeFrame::axial_energy_fraction(const Eigen::VectorXd& q) const {
  const int nodes = static_cast<int>(node_x_.size());
  Eigen::VectorXd axial = Eigen::VectorXd::Zero(dofs()), bending = axial;
  for (int i = 0; i < dofs(); ++i) (i >= 3 * nodes || i % 3 == 0 ? axial : bending)(i) = q(i);
  const double ta = axial.dot(mass_ * axial), tb = bending.dot(mass_ * bending);
  return ta / (ta + tb);
}

std::vector<double> FeFrame::transverse_zeros(const Eigen::VectorXd& q) const {
  // Each element's w is a cubic: 12 sub-cells separate its (at most three) roots,
  // bisection on the interpolant polishes them. Roots at the very ends are not nodes.
  std::vector<double> zeros;
  constexpr int cells = 12;
  const double tiny = 1e-12 * length();
  for (int e = 0; e < elements(); ++e) {
    const double xa = node_x_[e], l = node_x_[e + 1] - xa;
    auto w = [&](double xi) {
      const Shape s = shape(elements_[e], xi);
      const auto map = dof_map(e);
      double r = 0;
      for (int i = 0; i < 7; ++i) r += s.w[i] * q(map[i]);
      return r;
    };
    double a = 0, fa = w(0);
    for (int c = 1; c <= cells; ++c) {
      const double b = static_cast<double>(c) / cells, fb = w(b);
      // A sign change in (a, b]; a zero exactly at a cell end is counted once, on its left.
      if ((fa < 0 && fb >= 0) || (fa > 0 && fb <= 0)) {
        double lo = a, hi = b, flo = fa;
        for (int it = 0; it < 100 && (hi - lo) * l > 1e-15 * length(); ++it) {
          const double m = 0.5 * (lo + hi), fm = w(m);
          if ((fm < 0) == (flo < 0) && fm != 0) { lo = m; flo = fm; } else { hi = m; }
        }
        const double x = xa + 0.5 * (lo + hi) * l;
        if (x > tiny && x < length() - tiny && (zeros.empty() || x - zeros.back() > tiny)) zeros.push_back(x);
      }
      a = b;
      fa = fb;
    }
  }
  return zeros;
}

namespace {

constexpr int rigid_modes = 3;  // two translations and the pitch of the free-free frame

struct Eigenpairs {
  Eigen::VectorXd values;   // ascending, rigid-body ones included
  Eigen::MatrixXd vectors;  // M-orthonormal columns
};

Eigenpairs solve_dense(const FeFrame& frame) {
  // Jacobi scaling D K D y = lambda D M D y with D = diag(M)^-1/2 puts the translations and
  // the (much lighter) rotations on one footing before the Cholesky of M.
  const Eigen::VectorXd scale = Eigen::VectorXd(frame.mass().diagonal()).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd k = scale.asDiagonal() * frame.stiffness().toDense() * scale.asDiagonal();
  const Eigen::MatrixXd m = scale.asDiagonal() * frame.mass().toDense() * scale.asDiagonal();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(k, m, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (solver.info() != Eigen::Success) throw NumericalError("fe_frame: generalized eigenproblem failed");
  return {solver.eigenvalues(), scale.asDiagonal() * solver.eigenvectors()};
}

// Lowest `wanted` eigenpairs by subspace iteration: X <- (K + s M)^-1 M X, then Rayleigh-Ritz
// on span(X). The shift s > 0 makes K + s M positive definite (K is singular, free-free).
// Column i converges like ((lambda_i + s)/(lambda_p+1 + s))^k, p = subspace size.
Eigenpairs solve_subspace(const FeFrame& frame, int wanted) {
  // The same Jacobi scaling as the dense path: without it the light rotation DOFs make
  // K + s M badly conditioned and the Ritz values stall at ~1e-9.
  const Eigen::VectorXd scale = Eigen::VectorXd(frame.mass().diagonal()).cwiseSqrt().cwiseInverse();
  const Eigen::SparseMatrix<double> k = scale.asDiagonal() * frame.stiffness() * scale.asDiagonal();
  const Eigen::SparseMatrix<double> m = scale.asDiagonal() * frame.mass() * scale.asDiagonal();
  const int n = frame.dofs();
  const int p = std::min(n, std::max(2 * wanted, wanted + 8));
  // Shift: first a guess from the diagonal, then, once the lowest elastic Ritz value has
  // settled to 1e-3, a tenth of it. The shift only sets the rate; any s > 0 is exact.
  // With unit mass diagonal the largest stiffness diagonal bounds lambda_max within a small factor.
  const double lambda_max = Eigen::VectorXd(k.diagonal()).maxCoeff();
  double shift = 1e-6 * lambda_max;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> factor;
  auto refactor = [&](double s) {
    shift = s;
    factor.compute(Eigen::SparseMatrix<double>(k + s * m));
    if (factor.info() != Eigen::Success) throw NumericalError("fe_frame: K + s M factorisation failed");
  };
  refactor(shift);
  int retunes = 0;

  // Deterministic start: a fixed pseudo-random block (an LCG), so no eigenvector is missed
  // by orthogonality and the result never depends on the run.
  Eigen::MatrixXd x(n, p);
  std::uint64_t seed = 0x9E3779B97F4A7C15ull;
  for (int j = 0; j < p; ++j)
    for (int i = 0; i < n; ++i) {
      seed = seed * 6364136223846793005ull + 1442695040888963407ull;
      x(i, j) = static_cast<double>(seed >> 11) * 0x1.0p-53 - 0.5;
    }
  Eigen::VectorXd previous = Eigen::VectorXd::Constant(p, -1.0);
  Eigenpairs out;
  for (int it = 0; it < 500; ++it) {
    Eigen::MatrixXd y = factor.solve(m * x);
    for (int j = 0; j < p; ++j) y.col(j).normalize();  // keeps the Ritz matrices well scaled
    const Eigen::MatrixXd kr = y.transpose() * (k * y);
    const Eigen::MatrixXd mr = y.transpose() * (m * y);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ritz(kr, mr, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
    if (ritz.info() != Eigen::Success) throw NumericalError("fe_frame: Rayleigh-Ritz step failed");
    x = y * ritz.eigenvectors();
    const Eigen::VectorXd& lambda = ritz.eigenvalues();
    // Converged when every wanted eigenvalue is steady and every wanted elastic pair's residual
    // |K x - lambda M x| is small, both down to the round-off floor ~ eps lambda_max of the
    // mesh (fine Euler-Bernoulli meshes have lambda_max / lambda_1 ~ 1e10): eigenvalues to
    // 1e-12 of themselves (rigid ones to 1e-9 of the first elastic one), residuals to 1e-8.
    const double floor = 1e3 * std::numeric_limits<double>::epsilon() * lambda_max;
    bool done = it > 0;
    const double first_elastic = std::abs(lambda(std::min(rigid_modes, wanted - 1)));
    for (int i = 0; i < wanted && done; ++i) {
      const double tol = std::max(floor, i < rigid_modes ? 1e-9 * first_elastic : 1e-12 * std::abs(lambda(i)));
      done = std::abs(lambda(i) - previous(i)) <= tol;
    }
    for (int i = rigid_modes; i < wanted && done; ++i) {
      const Eigen::VectorXd kx = k * x.col(i), mx = lambda(i) * (m * x.col(i));
      done = (kx - mx).norm() <= std::max(1e-8, floor / lambda(i)) * (kx.norm() + mx.norm());
    }
    if (retunes < 3 && wanted > rigid_modes && it > 0) {
      const double first = lambda(rigid_modes), before = previous(rigid_modes);
      if (first > 0 && std::abs(first - before) < 1e-3 * first && (shift < 0.01 * first || shift > 0.5 * first)) {
        ++retunes;
        refactor(0.1 * first);
        previous = lambda;
        continue;
      }
    }
    previous = lambda;
    if (done) {
      out.values = lambda.head(wanted);
      out.vectors = scale.asDiagonal() * x.leftCols(wanted);
      return out;
    }
  }
  throw NumericalError("fe_frame: subspace iteration did not converge");
}

}  // namespace

std::vector<FeMode> elastic_modes(const FeFrame& frame, int count) {
  if (count == 0) return {};
  const int available = frame.dofs() - rigid_modes;
  // The subspace iteration pays off when few modes of a large mesh are wanted.
  const bool dense = count < 0 || 3 * (count + rigid_modes) > frame.dofs();
  const int wanted = count < 0 ? available : std::min(count, available);
  const Eigenpairs pairs = dense ? solve_dense(frame) : solve_subspace(frame, wanted + rigid_modes);
  const Eigen::VectorXd& lambda = pairs.values;
  // Round-off puts the rigid eigenvalues at ~eps lambda_max, far below 1e-4 lambda_1 on any sane mesh.
  if (lambda.size() <= rigid_modes || std::abs(lambda(rigid_modes - 1)) > 1e-4 * lambda(rigid_modes))
    throw NumericalError("fe_frame: the three rigid-body modes were not found at zero frequency");

  std::vector<FeMode> modes;
  for (int i = rigid_modes; i < rigid_modes + wanted; ++i) {
    FeMode mode;
    mode.omega_rad_s = std::sqrt(std::max(lambda(i), 0.0));
    mode.frequency_hz = mode.omega_rad_s / (2.0 * std::numbers::pi);
    mode.shape = pairs.vectors.col(i);
    mode.shape /= std::sqrt(mode.shape.dot(frame.mass() * mode.shape));  // M-normalised
    mode.axial_energy_fraction = frame.axial_energy_fraction(mode.shape);
    mode.kind = mode.axial_energy_fraction > 0.5 ? ModeKind::axial : ModeKind::bending;
    // A purely axial mode of the bare stator has no transverse shape to have nodes in.
    if (mode.axial_energy_fraction < 1.0 - 1e-10) mode.nodes_m = frame.transverse_zeros(mode.shape);
    modes.push_back(std::move(mode));
  }
  return modes;
}

Eigen::VectorXcd steady_response(const FeFrame& frame, const std::vector<FeMode>& modes, double voltage,
                                 double omega, double zeta) {
  Eigen::VectorXcd q = Eigen::VectorXcd::Zero(frame.dofs());
  const Eigen::VectorXd load = voltage * frame.load_per_volt();
  for (const auto& mode : modes) {
    const double wn = mode.omega_rad_s;
    const std::complex<double> gain =
        mode.shape.dot(load) / std::complex<double>(wn * wn - omega * omega, 2.0 * zeta * wn * omega);
    q += gain * mode.shape.cast<std::complex<double>>();
  }
  return q;
}

}  // namespace gallop
