// The coupled impact with friction and Stronge's restitution (friction_impact.hpp).
//
// Written once for a scalar type T: double for the impact itself, and a forward-mode
// dual number for its Jacobian (friction_impact_jacobian), so that the derivatives
// follow the same pieces exactly (the laws chosen on the values).
#include "gallop/engine/friction_impact.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "gallop/design/errors.hpp"

namespace gallop {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// A value and its derivatives with respect to (Y', theta', X', Phi).
struct Dual {
  double v = 0;
  std::array<double, 4> d{};
  Dual() = default;
  Dual(double x) : v(x) {}  // NOLINT: constants mix in freely
};
inline Dual operator+(Dual a, const Dual& b) {
  a.v += b.v;
  for (int k = 0; k < 4; ++k) a.d[k] += b.d[k];
  return a;
}
inline Dual operator-(Dual a, const Dual& b) {
  a.v -= b.v;
  for (int k = 0; k < 4; ++k) a.d[k] -= b.d[k];
  return a;
}
inline Dual operator-(Dual a) {
  a.v = -a.v;
  for (double& x : a.d) x = -x;
  return a;
}
inline Dual operator*(const Dual& a, const Dual& b) {
  Dual c;
  c.v = a.v * b.v;
  for (int k = 0; k < 4; ++k) c.d[k] = a.d[k] * b.v + a.v * b.d[k];
  return c;
}
inline Dual operator/(const Dual& a, const Dual& b) {
  Dual c;
  c.v = a.v / b.v;
  for (int k = 0; k < 4; ++k) c.d[k] = (a.d[k] - c.v * b.d[k]) / b.v;
  return c;
}
inline Dual& operator+=(Dual& a, const Dual& b) { return a = a + b; }
inline Dual& operator-=(Dual& a, const Dual& b) { return a = a - b; }
inline Dual sqrt(const Dual& a) {
  Dual c;
  c.v = std::sqrt(a.v);
  for (int k = 0; k < 4; ++k) c.d[k] = c.v > 0 ? a.d[k] / (2 * c.v) : 0.0;
  return c;
}
inline double value(double x) { return x; }
inline double value(const Dual& x) { return x.v; }
inline double sqrt(double x) { return std::sqrt(x); }

// How a contact's tangential impulse follows its normal impulse within one piece.
enum class Tangential : unsigned char { stick, forward, backward };  // forward: slides with s > 0
inline double sign_of(Tangential t) { return t == Tangential::forward ? 1.0 : -1.0; }

// The contact velocities the process tracks: normal rate and slip per foot.
template <class T>
struct Rates {
  std::array<T, max_feet> normal{}, slip{};
};

// One piece's impulse rates per unit of the striker's normal impulse, and the contact
// velocity rates they give.
template <class T>
struct Piece {
  std::array<T, max_feet> dn{}, dt{};  // dP_n,i / dP, dP_t,i / dP
  Rates<T> rate;                       // d(normal rate) / dP, d(slip) / dP
  double violation = inf;              // how far the piece's assumptions fail (0: none)
};

template <class T>
Rates<T> rates_of(const ContactSystem& sys, const std::array<T, max_feet>& dn, const std::array<T, max_feet>& dt) {
  Rates<T> r;
  for (int i = 0; i < sys.feet; ++i)
    for (int j = 0; j < sys.feet; ++j) {
      r.normal[i] += sys.delassus.w[i][j] * dn[j] + sys.w_nt(i, j) * dt[j];
      r.slip[i] += sys.w_tn(i, j) * dn[j] + sys.w_tt(i, j) * dt[j];
    }
  return r;
}

// Solve the n x n system A x = y (n <= 3) by Gaussian elimination with partial pivoting
// (on the coefficients' values). The matrix is constant (the Delassus blocks and mu):
// only y carries derivatives.
template <class T>
bool solve_small(int n, double A[3][3], T y[3], T x[3]) {
  for (int c = 0; c < n; ++c) {
    int piv = c;
    for (int r = c + 1; r < n; ++r)
      if (std::fabs(A[r][c]) > std::fabs(A[piv][c])) piv = r;
    if (!(std::fabs(A[piv][c]) > 0)) return false;
    if (piv != c) {
      for (int k = 0; k < n; ++k) std::swap(A[c][k], A[piv][k]);
      std::swap(y[c], y[piv]);
    }
    for (int r = c + 1; r < n; ++r) {
      const double f = A[r][c] / A[c][c];
      for (int k = c; k < n; ++k) A[r][k] -= f * A[c][k];
      y[r] -= f * y[c];
    }
  }
  for (int c = n - 1; c >= 0; --c) {
    T s = y[c];
    for (int k = c + 1; k < n; ++k) s -= A[c][k] * x[k];
    x[c] = s / A[c][c];
  }
  return true;
}

// The piece for striker p and held contact h (-1: none) under the given assumptions:
// p's tangential law tp; h active (takes normal impulse, its normal rate held at zero)
// with tangential law th, or inactive. Its impulse rates depend on the laws alone (the
// Delassus blocks and mu): constants, whatever T.
template <class T>
Piece<T> make_piece(const ContactSystem& sys, int p, int h, Tangential tp, bool active, Tangential th,
                    const Rates<T>& now, double slip_tol, double rate_tol) {
  const double mu = sys.friction;
  // Unknowns: lambda (p sticks: dP_t,p), alpha (h active: dP_n,h), beta (h sticks: dP_t,h).
  int n = 0;
  int col_lambda = -1, col_alpha = -1, col_beta = -1;
  if (tp == Tangential::stick) col_lambda = n++;
  if (h >= 0 && active) {
    col_alpha = n++;
    if (th == Tangential::stick) col_beta = n++;
  }
  auto impulses = [&](const double x[3], std::array<double, max_feet>& dn, std::array<double, max_feet>& dt) {
    dn = {};
    dt = {};
    dn[p] = 1;
    dt[p] = col_lambda >= 0 ? x[col_lambda] : -mu * sign_of(tp);
    if (col_alpha >= 0) {
      dn[h] = x[col_alpha];
      dt[h] = col_beta >= 0 ? x[col_beta] : -mu * sign_of(th) * x[col_alpha];
    }
  };
  // The conditions: ds_p = 0 (p sticks), dv_n,h = 0 (h active), ds_h = 0 (h sticks).
  auto residual = [&](const double x[3], double out[3]) {
    std::array<double, max_feet> dn, dt;
    impulses(x, dn, dt);
    const Rates<double> r = rates_of(sys, dn, dt);
    int k = 0;
    if (col_lambda >= 0) out[k++] = r.slip[p];
    if (col_alpha >= 0) out[k++] = r.normal[h];
    if (col_beta >= 0) out[k++] = r.slip[h];
  };
  double x[3] = {0, 0, 0};
  if (n > 0) {  // linear: A x = -residual(0), columns from unit vectors
    double r0[3], A[3][3], y[3];
    residual(x, r0);
    for (int c = 0; c < n; ++c) {
      double e[3] = {0, 0, 0}, rc[3];
      e[c] = 1;
      residual(e, rc);
      for (int k = 0; k < n; ++k) A[k][c] = rc[k] - r0[k];
    }
    for (int k = 0; k < n; ++k) y[k] = -r0[k];
    if (!solve_small(n, A, y, x)) return Piece<T>{};
  }
  std::array<double, max_feet> dn, dt;
  impulses(x, dn, dt);
  const Rates<double> rate = rates_of(sys, dn, dt);
  Piece<T> pc;
  for (int i = 0; i < max_feet; ++i) {
    pc.dn[i] = dn[i], pc.dt[i] = dt[i];
    pc.rate.normal[i] = rate.normal[i], pc.rate.slip[i] = rate.slip[i];
  }
  // Violations, relative to the striker's own normal compliance (rates per unit impulse).
  const double scale = sys.delassus.w[p][p];
  double v = 0;
  const auto tangential_ok = [&](int i, Tangential t, double dn_i, double dt_i) {
    if (t == Tangential::stick) return std::fmax(0.0, std::fabs(dt_i) - mu * dn_i) / (1 + mu);
    // sliding: with a clear slip it opposes it (chosen so); from zero slip the slip must
    // move the assumed way
    const double s = value(now.slip[i]);
    if (std::fabs(s) > slip_tol) return s * sign_of(t) > 0 ? 0.0 : inf;
    return std::fmax(0.0, -sign_of(t) * rate.slip[i]) / scale;
  };
  v = std::fmax(v, tangential_ok(p, tp, 1.0, dt[p]));
  if (h >= 0) {
    if (active) {
      v = std::fmax(v, std::fmax(0.0, -dn[h]));  // dP_n,h / dP: dimensionless already
      v = std::fmax(v, tangential_ok(h, th, dn[h], dt[h]));
    } else if (value(now.normal[h]) <= rate_tol) {
      v = std::fmax(v, std::fmax(0.0, -rate.normal[h]) / scale);
    }
  }
  pc.violation = v;
  return pc;
}

// The piece that holds now: every combination of the laws, the first consistent one (in
// the order stick, then slide; active, then inactive), else the least violating.
template <class T>
Piece<T> choose_piece(const ContactSystem& sys, int p, int h, const Rates<T>& now, double slip_tol, double rate_tol) {
  const auto laws = [&](int i, Tangential out[3]) {
    const double s = value(now.slip[i]);
    if (std::fabs(s) > slip_tol) {
      out[0] = s > 0 ? Tangential::forward : Tangential::backward;
      return 1;
    }
    out[0] = Tangential::stick, out[1] = Tangential::forward, out[2] = Tangential::backward;
    return 3;
  };
  Tangential lp[3], lh[3];
  const int np = laws(p, lp);
  const int nh = h >= 0 ? laws(h, lh) : 0;
  const bool can_be_active = h >= 0 && value(now.normal[h]) <= rate_tol;
  Piece<T> best;
  constexpr double tiny = 1e-12;
  for (int a = 0; a < np; ++a) {
    if (can_be_active)
      for (int c = 0; c < nh; ++c) {
        const Piece<T> pc = make_piece(sys, p, h, lp[a], true, lh[c], now, slip_tol, rate_tol);
        if (pc.violation <= tiny) return pc;
        if (pc.violation < best.violation) best = pc;
      }
    const Piece<T> pc = make_piece(sys, p, h, lp[a], false, Tangential::stick, now, slip_tol, rate_tol);
    if (pc.violation <= tiny) return pc;
    if (pc.violation < best.violation) best = pc;
  }
  return best;
}

// One striker's impact process; adds the impulses to `out_n`, `out_t` and updates `now`.
template <class T>
void strike(const ContactSystem& sys, int p, int h, double slip_tol, double rate_tol, Rates<T>& now,
            std::array<T, max_feet>& out_n, std::array<T, max_feet>& out_t) {
  const double e2 = sys.restitution * sys.restitution;
  T work_compression = 0, work_restitution = 0;
  bool compressing = value(now.normal[p]) < 0;
  for (int pieces = 0;; ++pieces) {
    if (pieces > 64)
      throw NumericalError("impact with friction: the impact process did not end within 64 stick-slip pieces");
    const Piece<T> pc = choose_piece(sys, p, h, now, slip_tol, rate_tol);
    const double a = value(pc.rate.normal[p]);
    if (!(a > 0))
      throw NumericalError("impact with friction: the striking foot's normal rate does not grow with its impulse "
                           "(a Painleve jam)");
    // The piece's length: to the first slip reaching zero, held contact landing, end of
    // compression, or end of restitution (chosen on the values; T carries the lengths'
    // derivatives).
    T len = inf;
    double len_v = inf;
    int event = 0, which = -1;  // 1 slip zero, 2 held lands, 3 compression ends, 4 restitution ends
    for (int i = 0; i < sys.feet; ++i) {
      const bool sliding = std::fabs(value(now.slip[i])) > slip_tol && (i == p || (i == h && value(pc.dn[h]) > 0));
      if (sliding && value(now.slip[i]) * value(pc.rate.slip[i]) < 0) {
        const T l = -now.slip[i] / pc.rate.slip[i];
        if (value(l) < len_v) len = l, len_v = value(l), event = 1, which = i;
      }
    }
    if (h >= 0 && value(now.normal[h]) > rate_tol && value(pc.rate.normal[h]) < 0) {
      const T l = -now.normal[h] / pc.rate.normal[h];
      if (value(l) < len_v) len = l, len_v = value(l), event = 2, which = h;
    }
    if (compressing) {
      const T l = -now.normal[p] / pc.rate.normal[p];
      if (value(l) <= len_v) len = l, len_v = value(l), event = 3;
    } else {
      // v x + a x^2 / 2 = R, the normal work still to do (v >= 0, a > 0)
      T R = -e2 * work_compression - work_restitution;
      if (!(value(R) > 0)) R = 0;
      T v = now.normal[p];
      if (!(value(v) > 0)) v = 0;
      const T l = value(R) > 0 ? 2 * R / (v + sqrt(v * v + 2 * a * R)) : T(0);
      if (value(l) <= len_v) len = l, len_v = value(l), event = 4;
    }
    const T work = len * (now.normal[p] + 0.5 * pc.rate.normal[p] * len);
    (compressing ? work_compression : work_restitution) += work;
    for (int i = 0; i < sys.feet; ++i) {
      out_n[i] += pc.dn[i] * len;
      out_t[i] += pc.dt[i] * len;
      now.normal[i] += pc.rate.normal[i] * len;
      now.slip[i] += pc.rate.slip[i] * len;
    }
    if (event == 1) now.slip[which] = 0;
    if (event == 2) now.normal[which] = 0;
    if (event == 3) {
      now.normal[p] = 0;
      compressing = false;
    }
    if (event == 4 || (!compressing && !(e2 > 0))) return;
  }
}

// The whole impact on contact velocities `now`: every striker in turn.
template <class T>
void process(const ContactSystem& sys, unsigned contacts, double rate_tol, double slip_tol, Rates<T>& now,
             std::array<T, max_feet>& out_n, std::array<T, max_feet>& out_t) {
  for (int round = 0;; ++round) {
    int p = -1;
    for (int i = 0; i < sys.feet; ++i)
      if ((contacts >> i & 1u) && value(now.normal[i]) < -rate_tol && (p < 0 || value(now.normal[i]) < value(now.normal[p])))
        p = i;
    if (p < 0) break;
    if (round > 64) throw NumericalError("impact with friction: two feet kept striking in turn beyond 64 rounds");
    const int other = 1 - p;
    const int h = sys.feet == 2 && (contacts >> other & 1u) && value(now.normal[other]) >= -rate_tol ? other : -1;
    strike(sys, p, h, slip_tol, rate_tol, now, out_n, out_t);
  }
}

}  // namespace

FrictionImpact friction_impact(const ContactSystem& sys, unsigned contacts, double sp, double cp, double rate_tol,
                               double slip_tol, BodyState& b) {
  FrictionImpact out;
  Rates<double> now;
  for (int i = 0; i < sys.feet; ++i) {
    now.normal[i] = sys.gap_rate(b, i, sp, cp);
    now.slip[i] = sys.slip_velocity(b, i, sp, cp);
  }
  process(sys, contacts, rate_tol, slip_tol, now, out.normal, out.tangential);
  double dn = 0, dth = 0, dt = 0;
  for (int i = 0; i < sys.feet; ++i) {
    dn += out.normal[i];
    dt += out.tangential[i];
    dth += sys.lever[i] * out.normal[i] + sys.depth[i] * out.tangential[i];
  }
  b.velocity += sys.inv_mass * dn;
  b.surge_velocity += sys.inv_mass * dt;
  b.pitch_rate += sys.inv_inertia * dth;
  return out;
}

FrictionImpactJacobian friction_impact_jacobian(const ContactSystem& sys, unsigned contacts, double phase,
                                                double rate_tol, double slip_tol, const BodyState& b) {
  // seed (Y', theta', X', Phi)
  Dual vy(b.velocity), vt(b.pitch_rate), vx(b.surge_velocity), sp(std::sin(phase)), cp(std::cos(phase));
  vy.d[0] = 1, vt.d[1] = 1, vx.d[2] = 1;
  sp.d[3] = cp.v, cp.d[3] = -sp.v;
  Rates<Dual> now;
  const double w = sys.omega;
  for (int i = 0; i < sys.feet; ++i) {
    now.normal[i] = vy + sys.lever[i] * vt + w * (sys.us[i] * cp - sys.uc[i] * sp);
    now.slip[i] = vx + w * (sys.ts[i] * cp - sys.tc[i] * sp);
    if (sys.pitch) now.slip[i] += sys.depth[i] * vt;
  }
  std::array<Dual, max_feet> pn{}, pt{};
  process(sys, contacts, rate_tol, slip_tol, now, pn, pt);
  Dual dn = 0, dth = 0, dt = 0;
  for (int i = 0; i < sys.feet; ++i) {
    dn += pn[i];
    dt += pt[i];
    dth += sys.lever[i] * pn[i] + sys.depth[i] * pt[i];
  }
  const Dual after[3] = {vy + sys.inv_mass * dn, vt + sys.inv_inertia * dth, vx + sys.inv_mass * dt};
  FrictionImpactJacobian J;
  for (int r = 0; r < 3; ++r) {
    J.velocity[r] = after[r].v;
    for (int c = 0; c < 4; ++c) J.derivative[r][c] = after[r].d[c];
  }
  return J;
}

}  // namespace gallop
