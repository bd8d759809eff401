// The coupled impact with friction and Stronge's restitution (friction_impact.hpp).
#include "gallop/engine/friction_impact.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "gallop/design/errors.hpp"

namespace gallop {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// How a contact's tangential impulse follows its normal impulse within one piece.
enum class Tangential : unsigned char { stick, forward, backward };  // forward: slides with s > 0
inline double sign_of(Tangential t) { return t == Tangential::forward ? 1.0 : -1.0; }

// The contact velocities the process tracks: normal rate and slip per foot.
struct Rates {
  std::array<double, max_feet> normal{}, slip{};
};

// One piece's impulse rates per unit of the striker's normal impulse, and the contact
// velocity rates they give.
struct Piece {
  std::array<double, max_feet> dn{}, dt{};  // dP_n,i / dP, dP_t,i / dP
  Rates rate;                               // d(normal rate) / dP, d(slip) / dP
  double violation = inf;                   // how far the piece's assumptions fail (0: none)
};

Rates rates_of(const ContactSystem& sys, const std::array<double, max_feet>& dn, const std::array<double, max_feet>& dt) {
  Rates r;
  for (int i = 0; i < sys.feet; ++i)
    for (int j = 0; j < sys.feet; ++j) {
      r.normal[i] += sys.delassus.w[i][j] * dn[j] + sys.w_nt(i, j) * dt[j];
      r.slip[i] += sys.w_tn(i, j) * dn[j] + sys.w_tt(i, j) * dt[j];
    }
  return r;
}

// Solve the n x n system A x = y (n <= 3) by Gaussian elimination with partial pivoting.
bool solve_small(int n, double A[3][3], double y[3], double x[3]) {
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
    double s = y[c];
    for (int k = c + 1; k < n; ++k) s -= A[c][k] * x[k];
    x[c] = s / A[c][c];
  }
  return true;
}

// The piece for striker p and held contact h (-1: none) under the given assumptions:
// p's tangential law tp; h active (takes normal impulse, its normal rate held at zero)
// with tangential law th, or inactive.
Piece make_piece(const ContactSystem& sys, int p, int h, Tangential tp, bool active, Tangential th,
                 const Rates& now, double slip_tol, double rate_tol) {
  const double mu = sys.friction;
  // Unknowns: lambda (p sticks: dP_t,p), alpha (h active: dP_n,h), beta (h sticks: dP_t,h).
  // Impulse rates are affine in them; build the columns by unit impulses.
  int n = 0;
  int col_lambda = -1, col_alpha = -1, col_beta = -1;
  if (tp == Tangential::stick) col_lambda = n++;
  if (h >= 0 && active) {
    col_alpha = n++;
    if (th == Tangential::stick) col_beta = n++;
  }
  // Impulse rates for unknown vector x: base + sum x_k e_k.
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
    const Rates r = rates_of(sys, dn, dt);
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
    if (!solve_small(n, A, y, x)) return Piece{};
  }
  Piece pc;
  impulses(x, pc.dn, pc.dt);
  pc.rate = rates_of(sys, pc.dn, pc.dt);
  // Violations, relative to the striker's own normal compliance (rates per unit impulse).
  const double scale = sys.delassus.w[p][p];
  double v = 0;
  const auto tangential_ok = [&](int i, Tangential t, double dn_i, double dt_i) {
    if (t == Tangential::stick) return std::fmax(0.0, std::fabs(dt_i) - mu * dn_i) / (1 + mu);
    // sliding: with a clear slip it opposes it (chosen so); from zero slip the slip must
    // move the assumed way
    if (std::fabs(now.slip[i]) > slip_tol) return now.slip[i] * sign_of(t) > 0 ? 0.0 : inf;
    return std::fmax(0.0, -sign_of(t) * pc.rate.slip[i]) / scale;
  };
  v = std::fmax(v, tangential_ok(p, tp, 1.0, pc.dt[p]));
  if (h >= 0) {
    if (active) {
      v = std::fmax(v, std::fmax(0.0, -pc.dn[h]));  // dP_n,h / dP: dimensionless already
      v = std::fmax(v, tangential_ok(h, th, pc.dn[h], pc.dt[h]));
    } else if (now.normal[h] <= rate_tol) {
      v = std::fmax(v, std::fmax(0.0, -pc.rate.normal[h]) / scale);
    }
  }
  pc.violation = v;
  return pc;
}

// The piece that holds now: every combination of the laws, the first consistent one (in
// the order stick, then slide; active, then inactive), else the least violating.
Piece choose_piece(const ContactSystem& sys, int p, int h, const Rates& now, double slip_tol, double rate_tol) {
  const auto laws = [&](int i, Tangential out[3]) {
    if (std::fabs(now.slip[i]) > slip_tol) {
      out[0] = now.slip[i] > 0 ? Tangential::forward : Tangential::backward;
      return 1;
    }
    out[0] = Tangential::stick, out[1] = Tangential::forward, out[2] = Tangential::backward;
    return 3;
  };
  Tangential lp[3], lh[3];
  const int np = laws(p, lp);
  const int nh = h >= 0 ? laws(h, lh) : 0;
  const bool can_be_active = h >= 0 && now.normal[h] <= rate_tol;
  Piece best;
  constexpr double tiny = 1e-12;
  for (int a = 0; a < np; ++a) {
    if (can_be_active)
      for (int c = 0; c < nh; ++c) {
        const Piece pc = make_piece(sys, p, h, lp[a], true, lh[c], now, slip_tol, rate_tol);
        if (pc.violation <= tiny) return pc;
        if (pc.violation < best.violation) best = pc;
      }
    const Piece pc = make_piece(sys, p, h, lp[a], false, Tangential::stick, now, slip_tol, rate_tol);
    if (pc.violation <= tiny) return pc;
    if (pc.violation < best.violation) best = pc;
  }
  return best;
}

// One striker's impact process; adds the impulses to `out` and updates `now`.
void strike(const ContactSystem& sys, int p, int h, double slip_tol, double rate_tol, Rates& now, FrictionImpact& out) {
  const double e2 = sys.restitution * sys.restitution;
  double work_compression = 0, work_restitution = 0;
  bool compressing = now.normal[p] < 0;
  for (int pieces = 0;; ++pieces) {
    if (pieces > 64)
      throw NumericalError("impact with friction: the impact process did not end within 64 stick-slip pieces");
    const Piece pc = choose_piece(sys, p, h, now, slip_tol, rate_tol);
    const double a = pc.rate.normal[p];
    if (!(a > 0))
      throw NumericalError("impact with friction: the striking foot's normal rate does not grow with its impulse "
                           "(a Painleve jam)");
    // The piece's length: to the first slip reaching zero, held contact landing, end of
    // compression, or end of restitution.
    double len = inf;
    int event = 0, which = -1;  // 1 slip zero, 2 held lands, 3 compression ends, 4 restitution ends
    for (int i = 0; i < sys.feet; ++i) {
      const bool sliding = std::fabs(now.slip[i]) > slip_tol && (i == p || (i == h && pc.dn[h] > 0));
      if (sliding && now.slip[i] * pc.rate.slip[i] < 0) {
        const double l = -now.slip[i] / pc.rate.slip[i];
        if (l < len) len = l, event = 1, which = i;
      }
    }
    if (h >= 0 && now.normal[h] > rate_tol && pc.rate.normal[h] < 0) {
      const double l = -now.normal[h] / pc.rate.normal[h];
      if (l < len) len = l, event = 2, which = h;
    }
    if (compressing) {
      const double l = -now.normal[p] / a;
      if (l <= len) len = l, event = 3;
    } else {
      // v x + a x^2 / 2 = R, the normal work still to do (v >= 0, a > 0)
      const double R = std::fmax(0.0, -e2 * work_compression - work_restitution);
      const double v = std::fmax(0.0, now.normal[p]);
      const double l = 2 * R / (v + std::sqrt(v * v + 2 * a * R));
      if (l <= len) len = l, event = 4;
    }
    const double work = len * (now.normal[p] + 0.5 * a * len);
    (compressing ? work_compression : work_restitution) += work;
    for (int i = 0; i < sys.feet; ++i) {
      out.normal[i] += pc.dn[i] * len;
      out.tangential[i] += pc.dt[i] * len;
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

}  // namespace

FrictionImpact friction_impact(const ContactSystem& sys, unsigned contacts, double sp, double cp, double rate_tol,
                               double slip_tol, BodyState& b) {
  FrictionImpact out;
  Rates now;
  for (int i = 0; i < sys.feet; ++i) {
    now.normal[i] = sys.gap_rate(b, i, sp, cp);
    now.slip[i] = sys.slip_velocity(b, i, sp, cp);
  }
  for (int round = 0;; ++round) {
    int p = -1;
    for (int i = 0; i < sys.feet; ++i)
      if ((contacts >> i & 1u) && now.normal[i] < -rate_tol && (p < 0 || now.normal[i] < now.normal[p])) p = i;
    if (p < 0) break;
    if (round > 64) throw NumericalError("impact with friction: two feet kept striking in turn beyond 64 rounds");
    const int other = 1 - p;
    const int h = sys.feet == 2 && (contacts >> other & 1u) && now.normal[other] >= -rate_tol ? other : -1;
    strike(sys, p, h, slip_tol, rate_tol, now, out);
  }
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

}  // namespace gallop
