#include "gallop/engine/tangent_map.hpp"

#include <algorithm>
#include <cmath>

namespace gallop {
namespace {

inline bool has(unsigned mask, int i) { return (mask >> i) & 1u; }

// Indices of the coordinates: Y, Y', theta, theta'.
constexpr int iY = 0, iV = 1, iT = 2, iW = 3;

}  // namespace

TangentModel::TangentModel(const Plant& plant, const RigidOptions& options) {
  pitch_ = options.pitch;
  feet_ = static_cast<int>(plant.feet.size());
  omega_ = plant.omega_rad_s;
  gravity_ = plant.gravity;
  inv_mass_ = 1.0 / plant.body.mass_kg;
  inv_inertia_ = pitch_ ? 1.0 / plant.body.pitch_inertia_kgm2 : 0.0;
  e_ = options.restitution;
  double amax = 0;
  for (int i = 0; i < feet_ && i < max_feet; ++i) {
    const FootMotion& f = plant.feet[static_cast<std::size_t>(i)];
    lever_[i] = pitch_ ? f.lever_m : 0.0;
    us_[i] = f.amplitude_m * std::cos(f.phase_rad);
    uc_[i] = f.amplitude_m * std::sin(f.phase_rad);
    amax = std::max(amax, std::fabs(f.amplitude_m));
  }
  rate_scale_ = 1e-9 * (amax * omega_ + gravity_ / omega_);
  weights_ = TangentVector::Ones(dim());
  weights_(iY) = omega_;
  if (pitch_) {
    const double rho = std::sqrt(plant.body.pitch_inertia_kgm2 / plant.body.mass_kg);
    weights_(iT) = omega_ * rho;
    weights_(iW) = rho;
  }
}

unsigned TangentModel::stuck_set(const State& s, int feet) {
  unsigned m = 0;
  for (int i = 0; i < feet && i < max_feet; ++i)
    if (s.contact[static_cast<std::size_t>(i)] == FootContact::stuck) m |= 1u << i;
  return m;
}

TangentVector TangentModel::to_vector(const BodyState& b) const {
  TangentVector x(dim());
  x(iY) = b.height;
  x(iV) = b.velocity;
  if (pitch_) {
    x(iT) = b.pitch;
    x(iW) = b.pitch_rate;
  }
  return x;
}

double TangentModel::foot_position(int i, double phase) const {
  return us_[i] * std::sin(phase) + uc_[i] * std::cos(phase);
}
double TangentModel::foot_velocity(int i, double phase) const {
  return omega_ * (us_[i] * std::cos(phase) - uc_[i] * std::sin(phase));
}
double TangentModel::foot_acceleration(int i, double phase) const {
  return -omega_ * omega_ * foot_position(i, phase);
}

TangentVector TangentModel::gap_gradient(int foot) const {
  TangentVector n = TangentVector::Zero(dim());
  n(iY) = 1;
  if (pitch_) n(iT) = lever_[foot];
  return n;
}

TangentMatrix TangentModel::flight(double dt) const {
  TangentMatrix F = TangentMatrix::Identity(dim(), dim());
  F(iY, iV) = dt;
  if (pitch_) F(iT, iW) = dt;
  return F;
}

namespace {

// Rows J_i = (1, r_i) of the feet in `mask` (acting on (Y, theta) or on (Y', theta')),
// with the Delassus block W = J M^-1 J^T and its pseudo-inverse (a heave-only pair is
// rank one).
struct Contacts {
  int n = 0;
  int foot[max_feet] = {};
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_feet, 2> J;  // n x 2
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_feet, max_feet> Wp;  // pseudo-inverse of W
};

Contacts contacts(unsigned mask, int feet, const double* lever, double inv_mass, double inv_inertia) {
  Contacts c;
  for (int i = 0; i < feet; ++i)
    if (has(mask, i)) c.foot[c.n++] = i;
  c.J.resize(c.n, 2);
  for (int k = 0; k < c.n; ++k) {
    c.J(k, 0) = 1;
    c.J(k, 1) = lever[c.foot[k]];
  }
  Eigen::Matrix2d Minv = Eigen::Matrix2d::Zero();
  Minv(0, 0) = inv_mass;
  Minv(1, 1) = inv_inertia;
  Eigen::MatrixXd W = c.J * Minv * c.J.transpose();
  if (c.n > 0) c.Wp = W.completeOrthogonalDecomposition().pseudoInverse();
  return c;
}

}  // namespace

TangentVector TangentModel::field(const BodyState& b, double phase, unsigned stuck) const {
  double aY = -gravity_, aT = 0;
  if (stuck) {
    Contacts c = contacts(stuck, feet_, lever_, inv_mass_, inv_inertia_);
    Eigen::VectorXd rhs(c.n);
    for (int k = 0; k < c.n; ++k) rhs(k) = gravity_ - foot_acceleration(c.foot[k], phase);
    Eigen::VectorXd N = c.Wp * rhs;
    for (int k = 0; k < c.n; ++k) {
      aY += inv_mass_ * N(k);
      aT += inv_inertia_ * lever_[c.foot[k]] * N(k);
    }
  }
  TangentVector f(dim());
  f(iY) = b.velocity;
  f(iV) = aY;
  if (pitch_) {
    f(iT) = b.pitch_rate;
    f(iW) = aT;
  }
  return f;
}

TangentMatrix TangentModel::projector(unsigned stuck) const {
  const int d = dim();
  TangentMatrix P = TangentMatrix::Identity(d, d);
  if (!stuck) return P;
  Contacts c = contacts(stuck, feet_, lever_, inv_mass_, inv_inertia_);
  const int dofs = pitch_ ? 2 : 1;
  Eigen::Matrix2d Minv = Eigen::Matrix2d::Zero();
  Minv(0, 0) = inv_mass_;
  Minv(1, 1) = inv_inertia_;
  // Rank of the constraints: heave-only any stuck foot fixes Y; with pitch two feet fix both.
  const int rank = pitch_ ? std::min(c.n, 2) : 1;
  if (rank >= dofs) return TangentMatrix::Zero(d, d);  // exactly: the state is fixed by the time
  // Q = I - M^-1 J^T W^+ J on (Y, theta) and, the same, on (Y', theta').
  Eigen::Matrix2d Q = Eigen::Matrix2d::Identity() - Minv * c.J.transpose() * c.Wp * c.J;
  P.setZero();
  P(iY, iY) = Q(0, 0), P(iY, iT) = Q(0, 1), P(iT, iY) = Q(1, 0), P(iT, iT) = Q(1, 1);
  P(iV, iV) = Q(0, 0), P(iV, iW) = Q(0, 1), P(iW, iV) = Q(1, 0), P(iW, iW) = Q(1, 1);
  return P;
}

int TangentModel::projector_rank(unsigned stuck) const {
  if (!stuck) return dim();
  int n = 0;
  for (int i = 0; i < feet_; ++i) n += has(stuck, i) ? 1 : 0;
  // Constraints on (Y, theta): heave-only any stuck foot fixes Y; with pitch two feet fix both
  // (distinct levers), as in projector().
  const int rank = pitch_ ? std::min(n, 2) : 1;
  return std::max(0, dim() - 2 * rank);
}

TangentMatrix TangentModel::jump(const State& before, const Event& ev) const {
  const int d = dim();
  const unsigned S0 = stuck_set(before, feet_), S1 = stuck_set(ev.state, feet_);
  if (ev.kind == EventKind::horizon) return TangentMatrix::Identity(d, d);
  if (ev.kind != EventKind::impact) return projector(S1);  // stick: onto the constraint; lift-off: identity
  const int p = ev.foot;
  const double vminus = ev.velocity_before;
  unsigned active = 0;
  for (int i = 0; i < feet_; ++i)
    if (ev.impulse[static_cast<std::size_t>(i)] > 0) active |= 1u << i;
  if (p < 0 || !(std::fabs(vminus) > rate_scale_) || !active) return projector(S1);  // grazing touch
  const double phase = ev.time.phase;

  // R_x and R_t from the Newton impact of the active set.
  Contacts c = contacts(active, feet_, lever_, inv_mass_, inv_inertia_);
  Eigen::Matrix2d Minv = Eigen::Matrix2d::Zero();
  Minv(0, 0) = inv_mass_;
  Minv(1, 1) = inv_inertia_;
  Eigen::VectorXd Cd(c.n), uacc(c.n);
  for (int k = 0; k < c.n; ++k) {
    const int i = c.foot[k];
    Cd(k) = ev.rate_before[static_cast<std::size_t>(i)] < -rate_scale_ ? 1.0 + e_ : 1.0;
    uacc(k) = foot_acceleration(i, phase);
  }
  // d vel+ / d vel- = I - K J, d vel+ / dt = -K u_A'', K = M^-1 J^T W^+ C.
  Eigen::MatrixXd K = Minv * c.J.transpose() * c.Wp * Cd.asDiagonal();  // 2 x n
  Eigen::Matrix2d Dv = Eigen::Matrix2d::Identity() - K * c.J;
  Eigen::Vector2d Dt = -K * uacc;
  TangentMatrix R = TangentMatrix::Identity(d, d);
  TangentVector Rt = TangentVector::Zero(d);
  R(iV, iV) = Dv(0, 0);
  Rt(iV) = Dt(0);
  if (pitch_) {
    R(iV, iW) = Dv(0, 1), R(iW, iV) = Dv(1, 0), R(iW, iW) = Dv(1, 1);
    Rt(iW) = Dt(1);
  }

  // The state just before: the impulses undone.
  BodyState bm = ev.state.body;
  for (int i = 0; i < feet_; ++i) {
    const double P = ev.impulse[static_cast<std::size_t>(i)];
    bm.velocity -= inv_mass_ * P;
    bm.pitch_rate -= inv_inertia_ * lever_[i] * P;
  }
  const TangentVector fm = field(bm, phase, S0), fp = field(ev.state.body, phase, S1);
  const TangentVector n = gap_gradient(p);
  TangentMatrix S = R + ((fp - R * fm - Rt) / vminus) * n.transpose();
  if (S1) S = projector(S1) * S;
  return S;
}

}  // namespace gallop
