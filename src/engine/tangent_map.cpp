#include "gallop/engine/tangent_map.hpp"
#include "gallop/engine/foot_mask.hpp"

#include <algorithm>
#include <cmath>

#include "gallop/design/errors.hpp"
#include "gallop/motion/phase_sincos.hpp"

namespace gallop {
namespace {


// Indices of the coordinates: Y, Y', theta, theta'.
constexpr int iY = 0, iV = 1, iT = 2, iW = 3;

}  // namespace

TangentVector tangent_weights(const ContactSystem& system) {
  TangentVector w = TangentVector::Ones(system.pitch ? 4 : 2);
  w(iY) = system.omega;
  if (system.pitch) {
    const double rho = std::sqrt(system.inertia / system.mass);
    w(iT) = system.omega * rho;
    w(iW) = rho;
  }
  return w;
}

TangentModel::TangentModel(const ContactSystem& system, double grazing_rate)
    : system_(system), rate_scale_(grazing_rate * system.speed_scale()), weights_(tangent_weights(system)) {
  if (system.coupled)
    throw InputError("friction.coefficient",
                     "friction with model.pitch=true has no linearisation of rigid contact yet (its Floquet multipliers, "
                     "Newton shooting, continuation): set friction.coefficient=0 or model.pitch=false for this command");
  for (unsigned mask = 0; mask < blocks_.size(); ++mask) blocks_[mask] = make_block(mask);
}

TangentVector TangentModel::to_vector(const BodyState& b) const {
  TangentVector x(dim());
  x(iY) = b.height;
  x(iV) = b.velocity;
  if (pitch()) {
    x(iT) = b.pitch;
    x(iW) = b.pitch_rate;
  }
  return x;
}

TangentVector TangentModel::gap_gradient(int foot) const {
  TangentVector n = TangentVector::Zero(dim());
  n(iY) = 1;
  if (pitch()) n(iT) = system_.lever[foot];
  return n;
}

TangentMatrix TangentModel::flight(double dt) const {
  TangentMatrix F = TangentMatrix::Identity(dim(), dim());
  F(iY, iV) = dt;
  if (pitch()) F(iT, iW) = dt;
  return F;
}

TangentModel::ContactBlock TangentModel::make_block(unsigned mask) const {
  const ContactSystem& sys = system_;
  ContactBlock c;
  for (int i = 0; i < sys.feet; ++i)
    if (has(mask, i)) c.foot[c.n++] = i;
  c.J.resize(c.n, 2);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_feet, max_feet> W(c.n, c.n);
  for (int k = 0; k < c.n; ++k) {
    c.J(k, 0) = 1;
    c.J(k, 1) = sys.lever[c.foot[k]];
    for (int l = 0; l < c.n; ++l) W(k, l) = sys.delassus.w[c.foot[k]][c.foot[l]];
  }
  Eigen::Matrix2d Minv = Eigen::Matrix2d::Zero();
  Minv(0, 0) = sys.inv_mass;
  Minv(1, 1) = sys.inv_inertia;
  const int d = dim();
  c.projector = TangentMatrix::Identity(d, d);
  if (c.n == 0) return c;
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_feet, max_feet> Wp =
      W.completeOrthogonalDecomposition().pseudoInverse();
  c.MJW = Minv * c.J.transpose() * Wp;
  // Rank of the constraints: heave-only any stuck foot fixes Y; with pitch two feet fix both.
  const int dofs = pitch() ? 2 : 1;
  const int rank = pitch() ? std::min(c.n, 2) : 1;
  if (rank >= dofs) {
    c.projector = TangentMatrix::Zero(d, d);  // exactly: the state is fixed by the time
    return c;
  }
  // Q = I - M^-1 J^T W^+ J on (Y, theta) and, the same, on (Y', theta').
  const Eigen::Matrix2d Q = Eigen::Matrix2d::Identity() - c.MJW * c.J;
  TangentMatrix& P = c.projector;
  P.setZero();
  P(iY, iY) = Q(0, 0), P(iY, iT) = Q(0, 1), P(iT, iY) = Q(1, 0), P(iT, iT) = Q(1, 1);
  P(iV, iV) = Q(0, 0), P(iV, iW) = Q(0, 1), P(iW, iV) = Q(1, 0), P(iW, iW) = Q(1, 1);
  return c;
}

TangentVector TangentModel::field(const BodyState& b, double phase, unsigned stuck) const {
  double aY = -system_.gravity, aT = 0;
  if (stuck) {
    const StuckForces f = system_.stuck_forces(stuck);
    double sp, cp;
    phase_sincos(phase, sp, cp);
    for (int i = 0; i < system_.feet; ++i) {
      if (!has(stuck, i)) continue;
      const double N = f.force[i].value(sp, cp);
      aY += system_.inv_mass * N;
      aT += system_.inv_inertia * system_.lever[i] * N;
    }
  }
  TangentVector out(dim());
  out(iY) = b.velocity;
  out(iV) = aY;
  if (pitch()) {
    out(iT) = b.pitch_rate;
    out(iW) = aT;
  }
  return out;
}

TangentMatrix TangentModel::projector(unsigned stuck) const { return blocks_[stuck].projector; }

int TangentModel::projector_rank(unsigned stuck) const {
  if (!stuck) return dim();
  int n = 0;
  for (int i = 0; i < feet(); ++i) n += has(stuck, i) ? 1 : 0;
  // Constraints on (Y, theta): heave-only any stuck foot fixes Y; with pitch two feet fix both
  // (distinct levers), as in projector().
  const int rank = pitch() ? std::min(n, 2) : 1;
  return std::max(0, dim() - 2 * rank);
}

// jump() heave-only, its 2 x 2 algebra written out: the products and sums of the generic
// path below in their order (sums of two terms: the same bits), without Eigen's
// dynamic-size machinery (a sixth of simulate()'s analysis on the crawler). Only Y' is
// reflected, and only Y has a gap gradient (n = (1, 0)).
TangentMatrix TangentModel::heave_jump(const Event& ev, const ContactBlock& c, unsigned S0, unsigned S1, double phase,
                                       double sp, double cp) const {
  double dv = 0, dt = 0;  // (K J)(0, 0) and (-K u'')(0)
  for (int k = 0; k < c.n; ++k) {
    const int i = c.foot[k];
    const double Cd = ev.rate_before[static_cast<std::size_t>(i)] < -rate_scale_ ? 1.0 + system_.restitution : 1.0;
    const double K = c.MJW(0, k) * Cd;
    dv = k == 0 ? K * c.J(k, 0) : dv + K * c.J(k, 0);
    dt = k == 0 ? -K * system_.foot_acceleration(i, sp, cp) : dt + -K * system_.foot_acceleration(i, sp, cp);
  }
  const double R11 = 1.0 - dv, Rt1 = dt;
  BodyState bm = ev.state.body;
  for (int i = 0; i < feet(); ++i) bm.velocity -= system_.inv_mass * ev.impulse[static_cast<std::size_t>(i)];
  const TangentVector fm = field(bm, phase, S0), fp = field(ev.state.body, phase, S1);
  const double vminus = ev.velocity_before;
  // R fm, R = [[1, 0], [0, R11]]; u = (fp - R fm - Rt) / v-; S = R + u (1, 0)
  const double Rfm0 = 1.0 * fm(0) + 0.0 * fm(1), Rfm1 = 0.0 * fm(0) + R11 * fm(1);
  const double u0 = ((fp(0) - Rfm0) - 0.0) / vminus, u1 = ((fp(1) - Rfm1) - Rt1) / vminus;
  TangentMatrix S(2, 2);
  S(0, 0) = 1.0 + u0 * 1.0, S(0, 1) = 0.0 + u0 * 0.0;
  S(1, 0) = 0.0 + u1 * 1.0, S(1, 1) = R11 + u1 * 0.0;
  if (!S1) return S;
  const TangentMatrix& P = blocks_[S1].projector;
  TangentMatrix out(2, 2);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) out(i, j) = P(i, 0) * S(0, j) + P(i, 1) * S(1, j);
  return out;
}

TangentMatrix TangentModel::jump(const State& before, const Event& ev) const {
  const int d = dim();
  const unsigned S0 = stuck_set(before), S1 = stuck_set(ev.state);
  if (ev.kind == EventKind::horizon) return TangentMatrix::Identity(d, d);
  if (ev.kind != EventKind::impact) return projector(S1);  // stick: onto the constraint; lift-off: identity
  const int p = ev.foot;
  const double vminus = ev.velocity_before;
  unsigned active = 0;
  for (int i = 0; i < feet(); ++i)
    if (ev.impulse[static_cast<std::size_t>(i)] > 0) active |= 1u << i;
  if (p < 0 || !(std::fabs(vminus) > rate_scale_) || !active) return projector(S1);  // grazing touch
  double sp, cp;
  const double phase = ev.time.phase;
  phase_sincos(phase, sp, cp);

  // R_x and R_t from the Newton impact of the active set.
  const ContactBlock& c = blocks_[active];
  if (!pitch()) return heave_jump(ev, c, S0, S1, phase, sp, cp);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, max_feet, 1> Cd(c.n), uacc(c.n);
  for (int k = 0; k < c.n; ++k) {
    const int i = c.foot[k];
    Cd(k) = ev.rate_before[static_cast<std::size_t>(i)] < -rate_scale_ ? 1.0 + system_.restitution : 1.0;
    uacc(k) = system_.foot_acceleration(i, sp, cp);
  }
  // d vel+ / d vel- = I - K J, d vel+ / dt = -K u_A'', K = M^-1 J^T W^+ C.
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 2, max_feet> K = c.MJW * Cd.asDiagonal();  // 2 x n
  const Eigen::Matrix2d Dv = Eigen::Matrix2d::Identity() - K * c.J;
  const Eigen::Vector2d Dt = -K * uacc;
  TangentMatrix R = TangentMatrix::Identity(d, d);
  TangentVector Rt = TangentVector::Zero(d);
  R(iV, iV) = Dv(0, 0);
  Rt(iV) = Dt(0);
  if (pitch()) {
    R(iV, iW) = Dv(0, 1), R(iW, iV) = Dv(1, 0), R(iW, iW) = Dv(1, 1);
    Rt(iW) = Dt(1);
  }

  // The state just before: the impulses undone.
  BodyState bm = ev.state.body;
  for (int i = 0; i < feet(); ++i) {
    const double P = ev.impulse[static_cast<std::size_t>(i)];
    bm.velocity -= system_.inv_mass * P;
    bm.pitch_rate -= system_.inv_inertia * system_.lever[i] * P;
  }
  const TangentVector fm = field(bm, phase, S0), fp = field(ev.state.body, phase, S1);
  const TangentVector n = gap_gradient(p);
  TangentMatrix S = R + ((fp - R * fm - Rt) / vminus) * n.transpose();
  if (S1) S = projector(S1) * S;
  return S;
}

}  // namespace gallop
