#pragma once
// The linearised dynamics of the rigid contact model (model.md s.3, s.5): how a small
// perturbation of the body state travels through flights, impacts, sticking and
// lift-off. The tangent vector is the perturbation at FIXED time of
//
//     x = (Y, Y', theta, theta')   (heave + pitch, dimension 4)
//     x = (Y, Y')                  (heave-only, dimension 2)
//
// Between events the stuck set S is fixed and every contact force is a function of the
// drive phase alone (model.md s.3: N = W_SS^-1 (g - u_S'')), so the flow is affine in x
// and its Jacobian is exactly the free-flight one, [[1, dt], [0, 1]] per coordinate.
//
// At an impact at time t* (event function h = g_p(x, t), the struck foot p's gap, with
// gradient n = dh/dx and rate dh/dt = g_p'- < 0) the reset x+ = R(x-, t) is the Newton
// impact of the active contacts A (the feet that took an impulse):
//
//     vel+ = vel- + M^-1 J_A^T P_A,  P_A = -W_AA^+ C_A (J_A vel- + u_A'(t)),
//     C = diag(1 + e for an approaching foot, 1 for a foot held at zero rate),
//
// and the perturbation crosses it through the saltation matrix of a time-dependent
// event and reset,
//
//     S = R_x + (f+ - R_x f- - R_t) n^T / g_p'-,
//
// with f-, f+ the vector fields before and after (stuck sets before and after) and R_t
// the explicit time derivative of the reset (the feet move). One Newton impact of
// one foot has det S = e^2 (heave-only exactly; with pitch det S = e^2 too, the reset
// being a rank-one reflection scaled by -e along M^-1 J^T).
//
// Sticking (a chatter tail summed to its accumulation point, a zero-rate landing) puts
// the state on the constraint g_i = g_i' = 0 of the new stuck set: the perturbation
// loses its components along the constraint, i.e. it is projected M-orthogonally onto
// the constraint's tangent space, for positions and for velocities alike. Heave-only,
// one stuck foot fixes (Y, Y') completely: the projection is exactly zero, nearby
// trajectories coincide from then on (a superstable, infinitely contracting step).
// Lift-off happens where a force that depends on the phase alone reaches zero, at a
// time independent of the state, with the force (so the field) continuous there: the
// identity. A grazing contact (|g'-| below the rate resolution) has a square-root
// singular map and is passed with the identity too.
#include <array>

#include <Eigen/Dense>

#include "gallop/engine/contact_system.hpp"
#include "gallop/engine/event.hpp"

namespace gallop {

using TangentMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;
using TangentVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>;

// Weights of the norm Lyapunov estimators renormalise with (omega Y, Y', omega rho theta,
// rho theta', rho the radius of gyration): every component a speed.
TangentVector tangent_weights(const ContactSystem& system);

class TangentModel {
 public:
  // The linearisation of the rigid engine on `system` (RigidEngine::linearisation()):
  // an impact slower than grazing_rate x the system's speed scale is a grazing touch.
  explicit TangentModel(const ContactSystem& system, double grazing_rate = 1e-9);

  const ContactSystem& system() const { return system_; }
  int dim() const { return system_.pitch ? 4 : 2; }
  bool pitch() const { return system_.pitch; }
  int feet() const { return system_.feet; }
  double omega() const { return system_.omega; }
  double gravity() const { return system_.gravity; }
  double restitution() const { return system_.restitution; }

  // Flow Jacobian over dt seconds (any stuck set).
  TangentMatrix flight(double dt) const;
  // The vector field dx/dt at body state b, drive phase Phi, stuck set `stuck` (bit i: foot i).
  TangentVector field(const BodyState& b, double phase, unsigned stuck) const;
  // Projector onto the tangent space of the constraints of `stuck` (identity when empty).
  TangentMatrix projector(unsigned stuck) const;
  // Its rank, exactly: dim() when nothing is stuck, 0 heave-only with any foot stuck,
  // 2 with pitch and one foot stuck, 0 with pitch and both.
  int projector_rank(unsigned stuck) const;
  // The linearised jump at `ev`, reached from the state `before` (the state just after the
  // previous event, or the initial state: it holds the stuck set in force before `ev`).
  TangentMatrix jump(const State& before, const Event& ev) const;

  // Gradient of foot i's gap with respect to x, and the foot's motion at phase Phi.
  TangentVector gap_gradient(int foot) const;
  double foot_position(int foot, double phase) const { return system_.foot_position(foot, std::sin(phase), std::cos(phase)); }
  double foot_velocity(int foot, double phase) const { return system_.foot_velocity(foot, std::sin(phase), std::cos(phase)); }
  double lever(int foot) const { return system_.lever[foot]; }

  // tangent_weights(system()).
  const TangentVector& weights() const { return weights_; }

  unsigned stuck_set(const State& s) const { return system_.stuck_set(s); }
  TangentVector to_vector(const BodyState& b) const;

 private:
  // Per set of feet (bit i: foot i): the rows J_i = (1, r_i), M^-1 J^T W^+ (W = J M^-1 J^T
  // the Delassus block; a heave-only pair is rank one) and the constraint projector. They
  // depend on the system alone: computed once, not at every event.
  struct ContactBlock {
    int n = 0;
    int foot[max_feet] = {};
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_feet, 2> J;    // n x 2
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 2, max_feet> MJW;  // 2 x n
    TangentMatrix projector;
  };
  ContactBlock make_block(unsigned mask) const;
  // jump() of an impact, heave-only (tangent_map.cpp)
  TangentMatrix heave_jump(const Event& ev, const ContactBlock& c, unsigned S0, unsigned S1, double phase, double sp,
                           double cp) const;

  ContactSystem system_;
  double rate_scale_ = 0;  // m/s: a rate this small is zero (grazing)
  TangentVector weights_;
  std::array<ContactBlock, 1u << max_feet> blocks_;
};

}  // namespace gallop
