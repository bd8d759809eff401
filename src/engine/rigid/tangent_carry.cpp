// The rigid engine's carried tangents under coupled friction (tangent_carry.hpp).
#include "tangent_carry.hpp"

#include <algorithm>

#include "contact_resolution.hpp"
#include "gallop/engine/friction_impact.hpp"
#include "gallop/motion/phase_sincos.hpp"
#include "stick_slip.hpp"

namespace gallop::rigid {
namespace {

// ---------------------------------------------------------------------------------
// Coupled friction's tangent vectors (carried_tangent.hpp, with X' in the surge row):
// mapped through each sub-interval of the engine from the states before and after it,
// so that the engine itself is the same code with or without them. Between events the
// forces depend on the phase alone (the flow's Jacobian is free flight's); a slip zero
// (its time depends on the state) crosses with the saltation of the force's jump; an
// impact with the saltation of the impact process (its Jacobian differentiated along the
// process's pieces, friction_impact_jacobian);
// sticking projects onto the constraints (a gripping foot's slip too); lift-off and a
// grip's end (their times fixed by the phase, the forces continuous) are the identity.

// The vector field (Y', Y'', theta', theta'', X'') of the mode in force for stuck set A
// (table entry mi) at body state b and phase (sp, cp).
std::array<double, 5> coupled_field(const Konst& k, unsigned A, int mi, const BodyState& b, double sp, double cp) {
  const ContactSystem& sys = k.sys;
  double aY = -sys.gravity, aT = 0, aX = -sys.load * sys.inv_mass;
  const Forces& f = k.tab.forces[mi];
  for (int i = 0; i < sys.feet; ++i) {
    if (!has(A, i)) continue;
    const double N = f.N[i].at(0, sp, cp), F = f.F[i].at(0, sp, cp);
    aY += sys.inv_mass * N;
    aT += sys.inv_inertia * (sys.lever[i] * N + sys.depth[i] * F);
    aX += sys.inv_mass * F;
  }
  return {b.velocity, aY, b.pitch_rate, aT, aX};
}

// k with the slip pattern decide_slips gives state s at its time (on copies).
Konst decided(const Konst& k, const State& s) {
  Konst out = k;
  State c = s;
  double sp, cp;
  phase_sincos(s.time.phase, sp, cp);
  decide_slips(out, c, s.time.phase, sp, cp);
  return out;
}

struct CoupledTangent {
  const Konst& k;
  CarriedTangent& t;
  int columns() const { return static_cast<int>(t.body.cols()); }
  double get(int row, int c) const { return row < 4 ? t.body(row, c) : t.surge(0, c); }
  void set(int row, int c, double v) { (row < 4 ? t.body(row, c) : t.surge(0, c)) = v; }

  void flow(double dt) {
    if (!(dt > 0)) return;
    t.body.row(0) += dt * t.body.row(1);
    t.body.row(2) += dt * t.body.row(3);
  }
  // x += u (n . x) for every column
  void rank_one(const std::array<double, 5>& u, const std::array<double, 5>& n) {
    for (int c = 0; c < columns(); ++c) {
      double nx = 0;
      for (int r = 0; r < 5; ++r) nx += n[r] * get(r, c);
      for (int r = 0; r < 5; ++r) set(r, c, get(r, c) + u[r] * nx);
    }
  }
  // onto the constraints of stuck set A (M-orthogonally, positions and velocities), and a
  // gripping foot's slip X' + d theta' + h' = 0
  void project(unsigned A, const Konst& after) {
    const ContactSystem& sys = k.sys;
    if (A == 3u) {
      t.body.setZero();
    } else if (A != 0) {
      const int i = lowest(A);
      const double W = sys.delassus.w[i][i], a = sys.inv_mass / W, b = sys.inv_inertia * sys.lever[i] / W;
      for (int c = 0; c < columns(); ++c)
        for (int r : {0, 1}) {  // (Y, theta) and (Y', theta')
          const double y = t.body(r, c), th = t.body(r + 2, c), g = y + sys.lever[i] * th;
          t.body(r, c) = y - a * g;
          t.body(r + 2, c) = th - b * g;
        }
    }
    for (int g = 0; g < sys.feet; ++g)
      if (has(A, g) && after.slip[g] == 0) {
        for (int c = 0; c < columns(); ++c) t.surge(0, c) = -sys.depth[g] * t.body(3, c);
        break;
      }
  }
};

}  // namespace

// Carry the tangent through one sub-interval of advance_once: from `before` to the event
// `ev`, the state `after` just after it.
void carry(const Konst& k, const State& before, const Event& ev, const State& after, bool friction_event,
           CarriedTangent& tangent) {
  const ContactSystem& sys = k.sys;
  CoupledTangent T{k, tangent};
  const unsigned S0 = sys.stuck_set(before), S1 = sys.stuck_set(after);
  const Konst kb = decided(k, before);
  const int mb = kb.mode(S0);
  const double dt = after.time.seconds_since(before.time, sys.omega);
  T.flow(dt);
  double sp, cp;
  const double Phi = after.time.phase;
  phase_sincos(Phi, sp, cp);
  if (friction_event) {
    for (int i = 0; i < sys.feet; ++i) {
      if (!has(S0, i) || kb.slip[i] == 0 || after.slip[static_cast<size_t>(i)] != 0) continue;
      // foot i's slip reached zero: the saltation of the forces' jump
      const Konst ka = decided(k, after);
      const int ma = ka.mode(S1);
      const auto fm = coupled_field(kb, S0, mb, after.body, sp, cp), fp = coupled_field(ka, S1, ma, after.body, sp, cp);
      const double tip_acc = -sys.omega * sys.omega * (sys.ts[i] * sp + sys.tc[i] * cp);
      const double sdot = fm[4] + sys.depth[i] * fm[3] + tip_acc;
      if (!(std::fabs(sdot) > 0)) return;
      std::array<double, 5> u{};
      for (int r = 0; r < 5; ++r) u[r] = (fp[r] - fm[r]) / sdot;
      T.rank_one(u, {0, 0, 0, sys.depth[i], 1});
      return;
    }
    return;  // a grip ended: the identity
  }
  const Konst ka = decided(k, after);
  const int ma = ka.mode(S1);
  if (ev.kind == EventKind::stick) {
    T.project(S1, ka);
    return;
  }
  if (ev.kind != EventKind::impact || ev.foot < 0) return;  // lift-off, horizon: the identity
  const int p = ev.foot;
  const double vminus = ev.velocity_before;
  if (!(std::fabs(vminus) > 1e-9 * sys.speed_scale())) {  // a grazing touch
    T.project(S1, ka);
    return;
  }
  // The state just before the impact: the interval's mode from `before`.
  double sp0, cp0;
  phase_sincos(before.time.phase, sp0, cp0);
  BodyState pre = before.body;
  if (dt > 0) {
    const Mode m = make_mode(kb, S0, k.tab.forces[mb], before.body, sp0, cp0);
    eval_body(kb, m, dt, sp, cp, pre);
  }
  unsigned C = S0 | bit(p);
  double rtol = 0;
  for (int i = 0; i < sys.feet; ++i) {
    if (sys.gap(pre, i, sp, cp) <= gap_resolution(k, pre, i)) C |= bit(i);
    rtol = std::max(rtol, rate_resolution(k, pre, i));
  }
  // R_x on the velocities and R_t: the impact process differentiated along its pieces
  const FrictionImpactJacobian D = friction_impact_jacobian(sys, C, Phi, rtol, k.rate_tol, pre);
  double J[3][3], Rt[3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) J[r][c] = D.derivative[r][c];
    Rt[r] = sys.omega * D.derivative[r][3];
  }
  // S = R + (f+ - R f- - R_t) n^T / g'-, n the striker's gap gradient (1, 0, r_p, 0, 0)
  const auto fm = coupled_field(kb, S0, mb, pre, sp, cp), fp = coupled_field(ka, S1, ma, after.body, sp, cp);
  const int vel[3] = {1, 3, 4};  // rows of Y', theta', X'
  std::array<double, 5> Rfm = fm;
  for (int r = 0; r < 3; ++r) {
    Rfm[vel[r]] = 0;
    for (int c = 0; c < 3; ++c) Rfm[vel[r]] += J[r][c] * fm[vel[c]];
  }
  std::array<double, 5> u{};
  for (int r = 0; r < 5; ++r) u[r] = (fp[r] - Rfm[r]) / vminus;
  for (int r = 0; r < 3; ++r) u[vel[r]] -= Rt[r] / vminus;
  const std::array<double, 5> n{1, 0, sys.lever[p], 0, 0};
  for (int c = 0; c < T.columns(); ++c) {
    double x[5], nx = 0;
    for (int r = 0; r < 5; ++r) x[r] = T.get(r, c), nx += n[r] * x[r];
    double y[5] = {x[0], 0, x[2], 0, 0};
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) y[vel[r]] += J[r][q] * x[vel[q]];
    for (int r = 0; r < 5; ++r) T.set(r, c, y[r] + u[r] * nx);
  }
  if (S1) T.project(S1, ka);
}

}  // namespace gallop::rigid
