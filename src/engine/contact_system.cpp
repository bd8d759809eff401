#include "gallop/engine/contact_system.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace gallop {
namespace {

void require(bool condition, const char* what) {
  if (!condition) throw std::invalid_argument(std::string("contact system: ") + what);
}

}  // namespace

ContactSystem::ContactSystem(const Plant& plant, bool with_pitch, double e, double mu, double F) {
  const int n = static_cast<int>(plant.feet.size());
  require(n >= 1 && n <= max_feet, "the plant must have one or two feet");
  require(plant.omega_rad_s > 0 && std::isfinite(plant.omega_rad_s), "the drive frequency must be positive and finite");
  require(plant.gravity >= 0 && std::isfinite(plant.gravity), "gravity must be non-negative and finite");
  require(plant.body.mass_kg > 0 && std::isfinite(plant.body.mass_kg), "the body mass must be positive and finite");
  require(!with_pitch || (plant.body.pitch_inertia_kgm2 > 0 && std::isfinite(plant.body.pitch_inertia_kgm2)),
          "heave + pitch needs a positive, finite pitch inertia");
  require(e >= 0 && e < 1, "the restitution must be in [0, 1)");
  require(mu >= 0 && std::isfinite(mu), "the friction coefficient must be non-negative and finite");
  require(std::isfinite(F), "the load must be finite");
  for (const FootMotion& f : plant.feet)
    require(std::isfinite(f.amplitude_m) && std::isfinite(f.phase_rad) && std::isfinite(f.lever_m) && std::isfinite(f.depth_m) &&
                std::isfinite(f.tangential_amplitude_m) && std::isfinite(f.tangential_phase_rad),
            "the feet's motion must be finite");

  feet = n;
  pitch = with_pitch;
  omega = plant.omega_rad_s;
  gravity = plant.gravity;
  mass = plant.body.mass_kg;
  inertia = plant.body.pitch_inertia_kgm2;
  inv_mass = 1.0 / mass;
  inv_inertia = pitch ? 1.0 / inertia : 0.0;
  restitution = e;
  friction = mu;
  load = F;
  for (int i = 0; i < n; ++i) {
    const FootMotion& f = plant.feet[static_cast<std::size_t>(i)];
    lever[i] = pitch ? f.lever_m : 0.0;
    depth[i] = pitch ? f.depth_m : 0.0;
    amplitude[i] = f.amplitude_m;
    phase[i] = f.phase_rad;
    us[i] = f.amplitude_m * std::cos(f.phase_rad);
    uc[i] = f.amplitude_m * std::sin(f.phase_rad);
    amplitude_max = std::max(amplitude_max, std::fabs(f.amplitude_m));
    ts[i] = f.tangential_amplitude_m * std::cos(f.tangential_phase_rad);
    tc[i] = f.tangential_amplitude_m * std::sin(f.tangential_phase_rad);
  }
  delassus.n = n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) delassus.w[i][j] = inv_mass + lever[i] * lever[j] * inv_inertia;
  coupled = pitch && friction > 0;
  if (coupled) {
    // Every sliding pattern's normal compliance K_ij = W_ij - mu sigma_j W_nt(i, j) must be a
    // P-matrix (positive diagonal, and with two feet a positive determinant): a sliding
    // foot's normal force then answers its gap's acceleration the right way.
    const double tol = 1e-9 * inv_mass;
    for (int pattern = 0; pattern < 4; ++pattern) {
      const double sigma[2] = {pattern & 1 ? -1.0 : 1.0, pattern & 2 ? -1.0 : 1.0};
      double K[2][2] = {};
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) K[i][j] = delassus.w[i][j] - friction * sigma[j] * w_nt(i, j);
      for (int i = 0; i < n; ++i) painleve_free = painleve_free && K[i][i] > tol;
      if (n == 2) painleve_free = painleve_free && K[0][0] * K[1][1] - K[0][1] * K[1][0] > tol * inv_mass;
    }
  }
}

double ContactSystem::length_scale() const { return amplitude_max + gravity / (omega * omega); }
double ContactSystem::speed_scale() const { return amplitude_max * omega + gravity / omega; }

StuckForces ContactSystem::stuck_forces(unsigned stuck) const {
  StuckForces f;
  if (stuck == 0) return f;
  if (stuck != 3u) {
    const int i = stuck & 1u ? 0 : 1;
    const Harmonic a = free_gap_acceleration(i);
    const double s = -1.0 / delassus.w[i][i];
    f.force[i] = Harmonic{a.c0 * s, a.s * s, a.c * s};
    return f;
  }
  // Both feet: the 2x2 system per component (constant, sine, cosine).
  const Harmonic a0 = free_gap_acceleration(0), a1 = free_gap_acceleration(1);
  std::array<double, max_feet> z{};
  bool ok = detail::solve_block(delassus, {a0.c0, a1.c0}, 3u, z);
  f.force[0].c0 = z[0];
  f.force[1].c0 = z[1];
  ok = detail::solve_block(delassus, {a0.s, a1.s}, 3u, z) && ok;
  f.force[0].s = z[0];
  f.force[1].s = z[1];
  ok = detail::solve_block(delassus, {a0.c, a1.c}, 3u, z) && ok;
  f.force[0].c = z[0];
  f.force[1].c = z[1];
  f.ok = ok;
  return f;
}

StuckForces ContactSystem::stuck_forces(unsigned stuck, const std::array<std::int8_t, max_feet>& slip) const {
  StuckForces f;
  if (stuck == 0) return f;
  // Unknowns: N_i for each stuck foot, then one tangential force for the gripping foot
  // (or the pair's shared one). A sliding foot's tangential force is -mu sigma_i N_i.
  int feet_in[max_feet] = {}, nn = 0, grip = -1;
  for (int i = 0; i < feet; ++i)
    if (stuck >> i & 1u) {
      feet_in[nn++] = i;
      if (slip[i] == 0 && grip < 0) grip = i;
    }
  const bool joint = nn == 2 && slip[feet_in[0]] == 0 && slip[feet_in[1]] == 0;
  const int n = nn + (grip >= 0 ? 1 : 0);
  // d(tangential force of foot j) / d(unknown k)
  const auto tangential_of = [&](int j, int k) {
    if (k < nn) return feet_in[k] == j && slip[j] != 0 ? -friction * slip[j] : 0.0;
    return slip[j] == 0 && (j == grip || joint) ? 1.0 : 0.0;
  };
  const auto normal_of = [&](int j, int k) { return k < nn && feet_in[k] == j ? 1.0 : 0.0; };
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 3> rhs = Eigen::Matrix<double, 3, 3>::Zero();  // columns: c0, s, c
  const double w2 = omega * omega;
  for (int r = 0; r < nn; ++r) {  // gap accelerations of the stuck feet
    const int i = feet_in[r];
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < feet; ++j)
        A(r, k) += delassus.w[i][j] * normal_of(j, k) + w_nt(i, j) * tangential_of(j, k);
    const Harmonic a = free_gap_acceleration(i);
    rhs(r, 0) = -a.c0, rhs(r, 1) = -a.s, rhs(r, 2) = -a.c;
  }
  if (grip >= 0) {  // the gripping tip's slip acceleration: h_g'' + the forces' = 0
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < feet; ++j) A(nn, k) += w_tn(grip, j) * normal_of(j, k) + w_tt(grip, j) * tangential_of(j, k);
    rhs(nn, 0) = load * inv_mass;  // the load's -F/m on the slip acceleration, moved over
    rhs(nn, 1) = w2 * ts[grip], rhs(nn, 2) = w2 * tc[grip];
  }
  const Eigen::MatrixXd An = A.topLeftCorner(n, n);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(An);
  if (!lu.isInvertible()) {
    f.ok = false;
    return f;
  }
  const Eigen::MatrixXd x = lu.solve(rhs.topRows(n));
  for (int j = 0; j < feet; ++j) {
    Harmonic N{}, F{};
    for (int k = 0; k < n; ++k) {
      N.c0 += normal_of(j, k) * x(k, 0), N.s += normal_of(j, k) * x(k, 1), N.c += normal_of(j, k) * x(k, 2);
      F.c0 += tangential_of(j, k) * x(k, 0), F.s += tangential_of(j, k) * x(k, 1), F.c += tangential_of(j, k) * x(k, 2);
    }
    f.force[j] = N;
    f.tangential[j] = F;
  }
  return f;
}

}  // namespace gallop
