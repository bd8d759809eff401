// Tangent vectors of the compliant engine (tangent.hpp).
#include "tangent.hpp"

#include <cmath>
#include <type_traits>

namespace gallop::compliant {
namespace {

template <int C>
using TangentOf = Eigen::Matrix<double, Tangent::RowsAtCompileTime, C, Eigen::RowMajor>;

// X' = A(t) X, the variational equations of Rhs (the approach speeds are constant);
// with the Mindlin spring also the surge velocity and the springs: dF_t = -k_t d(delta)
// while a foot holds, -sigma mu dN while it slides (delta is then the cone's, not a state).
template <int C>
TangentOf<C> tangent_rate(const K& k, const Segment& s, const ForceGradient& g, const TangentOf<C>& X) {
  using Row = Eigen::Matrix<double, 1, C>;
  TangentOf<C> dX;  // every row set once below (zero-filling the whole matrix first costs more)
  Row fy = Row::Zero(), fp = Row::Zero(), fx = Row::Zero();
  for (int i = 0; i < max_feet; ++i) {
    dX.row(iW(i)).setZero();
    dX.row(iTD(i)).setZero();
    if (i >= k.feet || !s.on[i]) continue;
    const double l = k.lever[i];
    const Row df =
        -g.a[i] * (X.row(iY) + l * X.row(iP)) - g.b[i] * (X.row(iV) + l * X.row(iQ)) + g.c[i] * X.row(iW(i));
    fy += df;
    fp += l * df;
    if (!k.mindlin) continue;
    const Row dt = s.slide[i] == 0 ? Row(-k.kt[i] * X.row(iTD(i))) : Row((-s.slide[i] * k.friction) * df);
    fx += dt;
    fp += k.depth[i] * dt;
    if (s.slide[i] == 0) dX.row(iTD(i)) = X.row(iTU) + k.depth[i] * X.row(iQ);
  }
  dX.row(iY) = X.row(iV);
  dX.row(iV) = fy;
  dX.row(iP) = X.row(iQ);
  dX.row(iQ) = k.mu * fp;
  dX.row(iTU) = fx;
  return dX;
}

template <int C>
void rk4_of(const K& k, const Segment& s, TangentOf<C>& X, double h, const ForceGradient& ga, const ForceGradient& gm,
            const ForceGradient& gb) {
  using T = TangentOf<C>;
  const T k1 = tangent_rate<C>(k, s, ga, X);
  const T k2 = tangent_rate<C>(k, s, gm, X + (0.5 * h) * k1);
  const T k3 = tangent_rate<C>(k, s, gm, X + (0.5 * h) * k2);
  const T k4 = tangent_rate<C>(k, s, gb, X + h * k3);
  X += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// J. C. Butcher's order-6 method with seven stages, the fewest possible (J. Austral. Math.
// Soc. 4, 179, 1964); its order checked by halving the step on test equations (errors /64).
template <int C>
void rk6_of(const K& k, const Segment& s, TangentOf<C>& X, double h, const ForceGradient& g0, const ForceGradient& g13,
            const ForceGradient& g23, const ForceGradient& g12, const ForceGradient& g1) {
  using T = TangentOf<C>;
  const T k1 = tangent_rate<C>(k, s, g0, X);
  const T k2 = tangent_rate<C>(k, s, g13, X + (h / 3) * k1);
  const T k3 = tangent_rate<C>(k, s, g23, X + (2 * h / 3) * k2);
  const T k4 = tangent_rate<C>(k, s, g13, X + (h / 12) * (k1 + 4 * k2 - k3));
  const T k5 = tangent_rate<C>(k, s, g12, X + (h / 16) * (-k1 + 18 * k2 - 3 * k3 - 6 * k4));
  const T k6 = tangent_rate<C>(k, s, g12, X + (h / 8) * (9 * k2 - 3 * k3 - 6 * k4 + 4 * k5));
  const T k7 = tangent_rate<C>(k, s, g1, X + (h / 44) * (9 * k1 - 36 * k2 + 63 * k3 + 72 * k4 - 64 * k6));
  X += (h / 120) * (11 * (k1 + k7) + 81 * (k3 + k4) - 32 * (k5 + k6));
}

// f on X's first two columns alone where no more are carried (heave-only), else on all four.
template <class F>
void on_columns(Tangent& X, int columns, F f) {
  if (columns <= 2) {
    TangentOf<2> X2 = X.leftCols<2>();
    f(X2);
    X.leftCols<2>() = X2;
  } else {
    f(X);
  }
}

}  // namespace

ForceGradient force_gradient(const K& k, const Segment& s, const Vec& x, double sn, double cs) {
  ForceGradient g;
  for (int i = 0; i < k.feet; ++i) {
    if (!s.on[i]) continue;
    const double d = -gap_of(k, s, x, i, sn, cs);
    if (!(d > 0)) continue;
    const double r = rate_of(k, s, x, i, sn, cs), damping = 1.0 - k.chi * r * s.inv_w[i];
    if (!(damping > 0)) continue;  // force_of clamps the force at 0 here: no gradient
    const double root = std::sqrt(d), d15 = d * root;
    g.a[i] = 1.5 * k.kappa * root * damping;
    g.b[i] = k.kappa * d15 * k.chi * s.inv_w[i];
    g.c[i] = k.kappa * d15 * k.chi * r * s.inv_w[i] * s.inv_w[i];
  }
  return g;
}

void tangent_rk4(const K& k, const Segment& s, Tangent& X, int columns, double h, const ForceGradient& ga,
                 const ForceGradient& gm, const ForceGradient& gb) {
  on_columns(X, columns,
             [&](auto& Xc) { rk4_of<std::decay_t<decltype(Xc)>::ColsAtCompileTime>(k, s, Xc, h, ga, gm, gb); });
}

void tangent_rk6(const K& k, const Segment& s, Tangent& X, int columns, double h, const ForceGradient& g0,
                 const ForceGradient& g13, const ForceGradient& g23, const ForceGradient& g12,
                 const ForceGradient& g1) {
  on_columns(X, columns, [&](auto& Xc) {
    rk6_of<std::decay_t<decltype(Xc)>::ColsAtCompileTime>(k, s, Xc, h, g0, g13, g23, g12, g1);
  });
}

bool smooth_over(const K& k, const Segment& s, const Vec& x0, double sn0, double cs0, const Vec& x1, double sn1,
                 double cs1, double h) {
  for (int i = 0; i < k.feet; ++i) {
    if (!s.on[i]) continue;
    const double d0 = -gap_of(k, s, x0, i, sn0, cs0), d1 = -gap_of(k, s, x1, i, sn1, cs1);
    const double r0 = rate_of(k, s, x0, i, sn0, cs0), r1 = rate_of(k, s, x1, i, sn1, cs1);
    if (!(std::min(d0, d1) > 2 * h * std::max(std::fabs(r0), std::fabs(r1)))) return false;
  }
  return true;
}

TangentCarry::TangentCarry(const K& k, const CarriedTangent* tangent) {
  const double L = k.length;
  feet = k.feet;
  w_unit = L * k.omega;
  carry = tangent && tangent->valid;
  columns = carry ? static_cast<int>(tangent->body.cols()) : 0;
  body_rows = k.pitch ? 4 : 2;
  const double unit[4] = {L, w_unit, L / k.lever_ref, w_unit / k.lever_ref};
  for (int r = 0; r < 4; ++r) body_unit[r] = unit[r];
  mindlin = k.mindlin;
  for (int c = 0; c < columns; ++c) {
    for (int r = 0; r < body_rows; ++r) X(r, c) = tangent->body(r, c) / body_unit[r];
    for (int i = 0; i < k.feet; ++i) X(iW(i), c) = tangent->approach(i, c) / w_unit;
    if (!mindlin) continue;
    if (tangent->surge.cols() > c) X(iTU, c) = tangent->surge(0, c) / w_unit;
    for (int i = 0; i < k.feet; ++i)
      if (tangent->spring.rows() > i && tangent->spring.cols() > c) X(iTD(i), c) = tangent->spring(i, c) / L;
  }
}

void TangentCarry::flight(double t) {
  for (int c = 0; c < columns; ++c) {
    X(iY, c) += t * X(iV, c);
    X(iP, c) += t * X(iQ, c);
  }
}

void TangentCarry::saltation(const K& k, const Segment& seg, EventKind kind, int foot, const Vec& xe, double sn,
                             double cs) {
  if (!carry || foot < 0) return;
  if (kind == EventKind::impact) {
    // Onset: the contact's v0 = -g' is read at an onset time that moves with the
    // state, t* = -grad g . dx / g'; so dv0 = -(grad g' - (g'' / g') grad g) . dx,
    // with g'' the gap's acceleration there (the other feet's forces in it). A v0
    // clamped to its floor does not move.
    const double l = k.lever[foot], r = rate_of(k, seg, xe, foot, sn, cs);
    double acc = -k.G - (seg.S[foot] * sn + seg.C[foot] * cs), torque = 0;
    for (int i = 0; i < k.feet; ++i) {
      const double f = force_of(k, seg, xe, i, sn, cs);
      acc += f;
      torque += k.lever[i] * f;
      if (k.mindlin) torque += k.depth[i] * tangential_force_of(k, seg, xe, i, f, sn, cs);
    }
    acc += l * k.mu * torque;
    const bool clamped = !(-r > k.min_w);
    for (int c = 0; c < columns; ++c)
      X(iW(foot), c) = clamped ? 0.0 : -((X(iV, c) + l * X(iQ, c)) - acc / r * (X(iY, c) + l * X(iP, c)));
  } else if (kind == EventKind::liftoff) {
    for (int c = 0; c < columns; ++c) X(iW(foot), c) = 0;
  }
  // The spring starts unloaded at an onset and is gone at a release, whatever the perturbation.
  for (int c = 0; c < columns && k.mindlin; ++c) X(iTD(foot), c) = 0;
}

void TangentCarry::hold_at_cone(const K& k, const Segment& seg, int foot, std::int8_t sigma, const Vec& x, double sn,
                                double cs, double gap_accel) {
  if (!carry) return;
  const double l = k.lever[foot], r = rate_of(k, seg, x, foot, sn, cs);
  const double damping = 1.0 - k.chi * r * seg.inv_w[foot], damping_rate = -k.chi * gap_accel * seg.inv_w[foot];
  if (std::fabs(damping) < 1e-8 && damping_rate > 0) {
    // Held where the Hertz force leaves its clamp at 0 (N' jumps there, so the margin
    // does too): the time t* is that of damping = 0, and delta = 0 at it, so
    // d(delta) = -s dt* with dt* = -d(damping) / damping'.
    const double slip = slip_of(k, seg, x, foot, sn, cs);
    for (int c = 0; c < columns; ++c) {
      const double dd = -k.chi * seg.inv_w[foot] * (X(iV, c) + l * X(iQ, c)) +
                        k.chi * r * seg.inv_w[foot] * seg.inv_w[foot] * X(iW(foot), c);
      X(iTD(foot), c) = slip * dd / damping_rate;
    }
    return;
  }
  // At a zero of the margin sigma s - cap' the time's shift cancels: d(delta) = sigma mu dN / k_t.
  const ForceGradient g = force_gradient(k, seg, x, sn, cs);
  const double scale = sigma * k.friction / k.kt[foot];
  for (int c = 0; c < columns; ++c) {
    const double dn = -g.a[foot] * (X(iY, c) + l * X(iP, c)) - g.b[foot] * (X(iV, c) + l * X(iQ, c)) +
                      g.c[foot] * X(iW(foot), c);
    X(iTD(foot), c) = scale * dn;
  }
}

void TangentCarry::store(CarriedTangent& tangent) const {
  for (int c = 0; c < columns && carry; ++c) {
    for (int r = 0; r < body_rows; ++r) tangent.body(r, c) = X(r, c) * body_unit[r];
    for (int i = 0; i < feet; ++i) tangent.approach(i, c) = X(iW(i), c) * w_unit;
    if (!mindlin) continue;
    if (tangent.surge.cols() > c) tangent.surge(0, c) = X(iTU, c) * w_unit;
    for (int i = 0; i < feet; ++i)
      if (tangent.spring.rows() > i && tangent.spring.cols() > c) tangent.spring(i, c) = X(iTD(i), c) * body_unit[0];
  }
}

}  // namespace gallop::compliant
