// Independent check of the rigid engine's Coulomb friction and surge (friction.hpp,
// model.md s.7): the engine runs event by event, and between its events the surge X, X'
// is propagated here by a separate implementation of the same friction model, with no
// gallop friction code (neither advance_surge nor apply_friction_impulse, nor the
// engine's state.slip): only the vertical dynamics is taken from the engine (event
// times, the stuck set of each interval, its normal forces, the Newton impulses), since
// heave-only the normal problem does not see friction (friction.hpp).
//
//   persistent contact   Boost.Odeint (dense-output Dormand-Prince 5(4)) integrates
//                        X'' = -(mu/m) sum sigma_i N_i and each stuck foot's slip
//                        s_i = X' + h_i' as ODEs in the drive phase; a slip zero is
//                        located on the dense output by TOMS 748 (the technique of
//                        conveyor_reference.hpp)
//   grip                 X' = -h_g' at the gripping foot g; the grip ends where a cone
//                        margin mu N_g -/+ F_g (F_g = m omega^2 h_g + mu sum_j sigma_j N_j)
//                        turns negative, found by a sampled scan (with each margin's
//                        minimum among the samples) and TOMS 748
//   stick-slip switching at any zero slip, the one mode (grip one foot, or slide each
//                        zero-slip foot either way) that is consistent just after the
//                        instant: a gripping foot's cone holds, a sliding foot's slip
//                        moves the way it slides
//   impacts              the impact process in the normal impulse, as a gradient flow:
//                        dX'/dp in -d/dX' [sum_i (mu P_i / m) |X' + h_i'|], p in [0, 1]
//                        (maximal dissipation; each foot's friction opposes its slip
//                        until the slip is zero, a zero-slip foot holds with whatever
//                        part of its cone it needs). One foot: s+ = sign(s-) max(|s-| -
//                        mu P / m, 0); two feet: walked breakpoint by breakpoint
//   chatter tails        a `stick` event that summed a chatter tail: persistent contact
//                        of the stuck set plus the chattering foot over the whole tail
//                        (friction.hpp; rigid_engine.cpp's chatter branch sums from the
//                        state just after the last simulated bounce to the accumulation
//                        point, with the forces of S + {foot})
//   flight               X' constant
//
// Two chains per design: `local` restarts each interval from the engine's X, X' at the
// previous event (the error of one interval); `global` never looks at the engine's
// surge (the accumulated error). Compared after every event: X', X, and each foot's
// sliding time over the interval (Event::slip_time).
//
// Measured (g++ 12, Release; dV in units of the speed scale A omega + g / omega, dX in
// its length per rad, speed_scale / omega, slip time in rad of drive phase; local chain):
//   crawlers (nominal, thesis-calibrated amplitude, e 0.3 / 0.9, mu 0.1 / 0.5,
//   feet.height 1e-3, 1 mV .. 0.1 V): dV <= 4e-16 at 30 V (flights and impacts only:
//   no persistent contact in 2000 events), <= 3e-13 at 1 mV (chatter, grips, reversals);
//   tables (gamma 1.2 .. 5, incl. gamma 3 / tangential 2 / mu 0.3): dV <= 2e-13; in
//   permanent contact (gamma < 1, the engine's period extrapolation): dV <= 3e-12,
//   dX <= 1e-9 over 100-period intervals, slip time <= 6e-11 rad. The two-foot impact
//   law against the gradient flow: 1e-15. Hidden "[friction_crosscheck_sweep]": 2000
//   random designs, dV <= 1e-11, no disagreement.
// The whole [friction_crosscheck] tag runs in about 1.5 s.
//
// Hidden "[friction_chatter_probe]": a summed chatter tail against every bounce simulated
// (chatter summing off). While the foot slides through the tail, the summed tail brakes
// X' by exactly mu v more (v the rate after the last simulated bounce): persistent
// contact over the tail integrates the force to m v 2 / (1 - e), the bounces' impulses sum
// to m v (1 + e) / (1 - e) = int N - m v (the start's upward momentum, which the summing
// removes by projecting the rate to zero). Scaling the chattering foot's force over the
// tail by 1 - m_eff v / int N brings the two within 2e-4 of mu v.
#include "catch_compat.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/math/tools/roots.hpp>
#include <boost/numeric/odeint.hpp>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/engine/friction.hpp"

using namespace gallop;

namespace {

namespace odeint = boost::numeric::odeint;
constexpr double pi = std::numbers::pi;
constexpr double two_pi = 2 * std::numbers::pi;
const SimTime far_away{1'000'000'000'000, 0.0};

// c0 + a sin Phi + b cos Phi.
struct Sinus {
  double c0 = 0, a = 0, b = 0;
  double operator()(double Phi) const { return c0 + a * std::sin(Phi) + b * std::cos(Phi); }
};

// What the reference reads of the contact system: its geometry, nothing of its friction
// code. Scaled units: phase p (rad), velocity in Vs (the speed scale), position in
// Vs / omega.
struct Geometry {
  int feet = 0;
  double omega = 0, mass = 0, mu = 0, Vs = 0;
  std::array<double, 2> ts{}, tc{};
  double kF = 0;  // a force (N) as dV/dp in scaled units: 1 / (m omega Vs)

  explicit Geometry(const ContactSystem& sys) {
    feet = sys.feet;
    omega = sys.omega;
    mass = sys.mass;
    mu = sys.friction;
    Vs = sys.speed_scale();
    for (int i = 0; i < feet; ++i) ts[i] = sys.ts[i], tc[i] = sys.tc[i];
    kF = 1.0 / (mass * omega * Vs);
  }
  // Tip position h_i (scaled), velocity h_i' (scaled), and d(h_i')/dp = -h_i (scaled).
  double tipx(int i, double Phi) const { return (ts[i] * std::sin(Phi) + tc[i] * std::cos(Phi)) * omega / Vs; }
  double tipv(int i, double Phi) const { return (ts[i] * std::cos(Phi) - tc[i] * std::sin(Phi)) * omega / Vs; }
  double tipa(int i, double Phi) const { return -tipx(i, Phi); }
};

inline bool has(unsigned mask, int i) { return (mask >> i) & 1u; }

struct Counters {
  std::int64_t contact_intervals = 0, flights = 0, chatter_tails = 0;
  std::int64_t impacts = 0, two_foot_impacts = 0, impacts_stopping_slip = 0;
  std::int64_t grips = 0, breakaways = 0, reversals = 0;  // friction sub-events (local chain)
  std::int64_t ambiguous = 0;    // zero-slip decisions with no, or several, consistent modes
  std::int64_t guard_hits = 0;   // a slide from zero slip whose slip had not moved past the guard
  std::int64_t narrow_arcs = 0;  // cone exits through a negative arc narrower than 2e-5 rad
  std::int64_t two_stuck = 0;    // contact intervals with both feet stuck
  std::int64_t slip_state_mismatch = 0;  // engine's state.slip differs from ours (feet still stuck)
  double longest_contact = 0;    // rad
  double longest_flight = 0;     // rad
};

// The surge propagator.
class Reference {
 public:
  explicit Reference(const ContactSystem& sys) : g_(sys), sys_(sys) {}
  const Geometry& geometry() const { return g_; }

  // Mode of the stuck feet: one foot may grip, the others slide with sigma = +-1.
  struct Mode {
    int grip = -1;
    std::array<int, 2> sigma{};
  };

  // Advance X (m), V (m/s) over `span` rad of drive phase from phase Phi0 with the feet
  // of `mask` in persistent contact. Adds each stuck foot's sliding phase to slip.
  // Returns the mode at the end (for the feet of mask).
  Mode interval(unsigned mask, double Phi0, double span, double& X, double& V, std::array<double, 2>& slip,
                Counters& c, bool count, const std::array<double, 2>& force_scale = {1.0, 1.0}) const {
    Mode mode;
    if (!(span > 0)) return mode;
    if (mask == 0 || g_.mu == 0) {
      X += V * span / g_.omega;
      return mode;
    }
    const StuckForces sf = sys_.stuck_forces(mask);
    if (!sf.ok) throw std::runtime_error("inconsistent stuck set");
    N_ = sf.force;
    for (int i = 0; i < 2; ++i) N_[i] = Harmonic{N_[i].c0 * force_scale[i], N_[i].s * force_scale[i], N_[i].c * force_scale[i]};
    mask_ = mask;
    double v = V / g_.Vs, dx = 0, p = 0;
    std::array<double, 2> s{};
    for (int i = 0; i < g_.feet; ++i) s[i] = v + g_.tipv(i, Phi0);
    std::array<bool, 2> zero_start{};
    mode = decide(Phi0, s, zero_start, c);
    int guard_loops = 0;
    while (p < span) {
      if (++guard_loops > 100000) throw std::runtime_error("friction reference: no progress");
      double pe = span;
      int zero_foot = -1;
      bool cone_exit = false;
      if (mode.grip >= 0) {
        const int gf = mode.grip;
        // the cone's margins mu N_g -/+ F_g, F_g = m omega^2 h_g + mu sum_j sigma_j N_j
        Sinus F{0, g_.mass * g_.omega * g_.omega * g_.ts[gf], g_.mass * g_.omega * g_.omega * g_.tc[gf]};
        for (int j = 0; j < g_.feet; ++j)
          if (j != gf && has(mask, j)) {
            F.c0 += g_.mu * mode.sigma[j] * N_[j].c0;
            F.a += g_.mu * mode.sigma[j] * N_[j].s;
            F.b += g_.mu * mode.sigma[j] * N_[j].c;
          }
        const Sinus muN{g_.mu * N_[gf].c0, g_.mu * N_[gf].s, g_.mu * N_[gf].c};
        for (double sg : {1.0, -1.0}) {
          const Sinus m{muN.c0 - sg * F.c0, muN.a - sg * F.a, muN.b - sg * F.b};
          bool narrow = false;
          // from just past p: decide() found the cone holding at p + look_ahead
          const double r = first_negative(m, Phi0, std::min(p + look_ahead, pe), pe, narrow);
          if (r < pe) pe = r, cone_exit = true, zero_foot = -1;
          if (r <= pe && narrow && count) ++c.narrow_arcs;
        }
        for (int j = 0; j < g_.feet; ++j) {
          if (j == gf || !has(mask, j)) continue;
          // sigma_j s_j = sigma_j (h_j' - h_g') while g grips
          const double k = mode.sigma[j] * g_.omega / g_.Vs;
          const Sinus sj{0, -k * (g_.tc[j] - g_.tc[gf]), k * (g_.ts[j] - g_.ts[gf])};
          const double lo = zero_start[j] ? std::min(p + guard, span) : p;
          bool narrow = false;
          const double r = first_nonpositive(sj, Phi0, lo, pe, narrow);
          if (r < pe) pe = r, zero_foot = j, cone_exit = false;
        }
        dx += g_.tipx(gf, Phi0 + p) - g_.tipx(gf, Phi0 + pe);
        v = -g_.tipv(gf, Phi0 + pe);
        for (int j = 0; j < g_.feet; ++j)
          if (j != gf && has(mask, j)) slip[j] += pe - p;
        if (count && cone_exit) ++c.breakaways;
      } else {
        pe = slide(Phi0, p, span, v, s, zero_start, mode, dx, zero_foot, c, count);
        for (int j = 0; j < g_.feet; ++j)
          if (has(mask, j)) slip[j] += pe - p;
      }
      p = pe;
      if (p >= span) break;
      // a friction event at p: re-decide the mode
      for (int i = 0; i < g_.feet; ++i) s[i] = v + g_.tipv(i, Phi0 + p);
      if (zero_foot >= 0) {
        if (mode.grip < 0) v = -g_.tipv(zero_foot, Phi0 + p), s[zero_foot] = 0;  // exactly zero slip
        for (int i = 0; i < g_.feet; ++i) s[i] = i == zero_foot ? 0.0 : v + g_.tipv(i, Phi0 + p);
      }
      if (mode.grip >= 0) s[mode.grip] = 0;
      const Mode before = mode;
      mode = decide(Phi0 + p, s, zero_start, c);
      if (count)
        for (int i = 0; i < g_.feet; ++i) {
          if (!has(mask, i)) continue;
          const bool was_grip = before.grip == i, now_grip = mode.grip == i;
          if (!was_grip && now_grip) ++c.grips;
          if (!was_grip && !now_grip && before.sigma[i] != mode.sigma[i]) ++c.reversals;
        }
    }
    X += dx * g_.Vs / g_.omega;
    V = v * g_.Vs;
    return mode;
  }

  // The friction of an impact with normal impulses P (N s) at phase Phi: the gradient
  // flow of Phi(V) = sum_i c_i |V - b_i|, c_i = mu P_i / m, b_i = -h_i', for unit time.
  // Returns whether some foot ends at zero slip.
  bool impact(const std::array<double, 2>& P, double Phi, double& V) const {
    std::array<double, 2> cw{}, bp{};
    int n = 0;
    for (int i = 0; i < g_.feet; ++i)
      if (P[i] > 0) {
        cw[n] = g_.mu * P[i] / g_.mass;
        bp[n] = -g_.omega * (g_.ts[i] * std::cos(Phi) - g_.tc[i] * std::sin(Phi));
        ++n;
      }
    double budget = 1;
    for (int step = 0; step < 8 && budget > 0; ++step) {
      double dplus = 0, dminus = 0;  // right and left derivatives of Phi at V
      for (int k = 0; k < n; ++k) {
        dplus += V >= bp[k] ? cw[k] : -cw[k];
        dminus += V > bp[k] ? cw[k] : -cw[k];
      }
      if (dminus <= 0 && dplus >= 0) break;  // a minimiser: it stays
      const double dir = dplus < 0 ? 1.0 : -1.0, speed = dplus < 0 ? -dplus : dminus;
      double next = std::numeric_limits<double>::infinity();
      int hit = -1;
      for (int k = 0; k < n; ++k) {
        const double d = dir * (bp[k] - V);
        if (d > 0 && d < next) next = d, hit = k;
      }
      const double t = next / speed;
      if (t >= budget) {
        V += dir * speed * budget;
        budget = 0;
      } else {
        V = bp[hit];  // exactly zero slip
        budget -= t;
      }
    }
    bool at_zero = false;
    for (int k = 0; k < n; ++k) at_zero = at_zero || V == bp[k];
    return at_zero;
  }

 private:
  static constexpr double guard = 1e-9;      // rad: a slide from zero slip is searched past this
  static constexpr double look_ahead = 1e-9; // rad: a zero-slip decision looks this far ahead
  static constexpr double zero_slip = 1e-12; // Vs: a slip this small is zero
  Geometry g_;
  const ContactSystem& sys_;
  mutable std::array<Harmonic, 2> N_{};
  mutable unsigned mask_ = 0;

  double normal(int i, double Phi) const { return N_[i].value(std::sin(Phi), std::cos(Phi)); }

  // The one consistent mode for the feet at zero slip (just after Phi); the others slide
  // their way. zero_start gets the feet that start sliding from zero slip.
  Mode decide(double Phi, const std::array<double, 2>& s, std::array<bool, 2>& zero_start, Counters& c) const {
    Mode base;
    std::array<int, 2> Z{};
    int nz = 0;
    for (int i = 0; i < g_.feet; ++i) {
      zero_start[i] = false;
      if (!has(mask_, i)) continue;
      if (std::fabs(s[i]) <= zero_slip) Z[nz++] = i;
      else base.sigma[i] = s[i] > 0 ? 1 : -1;
    }
    if (nz == 0) return base;
    const double Pd = Phi + look_ahead;
    // candidates: code 0 grip, 1 slide +, 2 slide -, per zero foot
    int combos = 1;
    for (int k = 0; k < nz; ++k) combos *= 3;
    Mode chosen;
    int consistent = 0;
    for (int pass = 0; pass < 2; ++pass)  // grips first
      for (int code = 0; code < combos; ++code) {
        Mode m = base;
        int grips = 0, cc = code;
        for (int k = 0; k < nz; ++k, cc /= 3) {
          const int opt = cc % 3;
          if (opt == 0) m.grip = Z[k], ++grips;
          else m.sigma[Z[k]] = opt == 1 ? 1 : -1;
        }
        if (grips > 1 || (pass == 0) != (grips == 1)) continue;
        bool ok = true;
        if (m.grip >= 0) {
          const int gf = m.grip;
          double F = g_.mass * g_.omega * g_.omega * (g_.ts[gf] * std::sin(Pd) + g_.tc[gf] * std::cos(Pd));
          for (int j = 0; j < g_.feet; ++j)
            if (j != gf && has(mask_, j)) F += g_.mu * m.sigma[j] * normal(j, Pd);
          ok = std::fabs(F) <= g_.mu * normal(gf, Pd);
          for (int k = 0; k < nz && ok; ++k)
            if (Z[k] != gf) ok = m.sigma[Z[k]] * (g_.tipv(Z[k], Pd) - g_.tipv(gf, Pd)) > 0;
        } else {
          double a = 0;
          for (int j = 0; j < g_.feet; ++j)
            if (has(mask_, j)) a -= g_.mu * m.sigma[j] * normal(j, Pd) * g_.kF;
          for (int k = 0; k < nz && ok; ++k) ok = m.sigma[Z[k]] * (a + g_.tipa(Z[k], Pd)) > 0;
        }
        if (ok) {
          if (consistent == 0) chosen = m;
          ++consistent;
        }
      }
    if (consistent != 1) ++c.ambiguous;
    if (consistent == 0) {  // not expected: grip the first zero foot
      chosen = base;
      chosen.grip = Z[0];
    }
    for (int k = 0; k < nz; ++k) zero_start[Z[k]] = chosen.grip != Z[k];
    return chosen;
  }

  // The first phase in [lo, hi] where f (of Phi0 + p) is negative (hi if none). Sampled
  // every 0.05 rad and at f's minima, refined by TOMS 748. `narrow`: the negative arc
  // found is narrower than 2e-5 rad.
  double first_negative(const Sinus& f, double Phi0, double lo, double hi, bool& narrow) const {
    return first_root(f, Phi0, lo, hi, narrow, false);
  }
  double first_nonpositive(const Sinus& f, double Phi0, double lo, double hi, bool& narrow) const {
    return first_root(f, Phi0, lo, hi, narrow, true);
  }
  double first_root(const Sinus& f, double Phi0, double lo, double hi, bool& narrow, bool nonpos) const {
    narrow = false;
    if (!(hi > lo)) return hi;
    auto bad = [&](double v) { return nonpos ? v <= 0 : v < 0; };
    auto fp = [&](double p) { return f(Phi0 + p); };
    if (bad(fp(lo))) return lo;
    // minima of f at Phi = atan2(-a, -b) mod 2 pi
    const double amp = std::hypot(f.a, f.b);
    const double Pmin = amp > 0 ? std::atan2(-f.a, -f.b) : 0.0;
    constexpr double h = 0.05;
    double left = lo, fleft = fp(lo);
    // next minimum after lo
    double pm = amp > 0 ? Pmin - Phi0 : std::numeric_limits<double>::infinity();
    if (amp > 0) pm = lo + std::fmod(std::fmod(pm - lo, two_pi) + two_pi, two_pi);
    for (;;) {
      double t = std::min(left + h, hi);
      if (pm > left && pm < t) t = pm;
      const double ft = fp(t);
      if (bad(ft)) {
        std::uintmax_t iters = 200;
        double root;
        if (ft == 0) {
          root = t;
        } else {
          const auto br = boost::math::tools::toms748_solve(
              fp, left, t, fleft, ft, [](double a, double b) { return b - a <= 1e-15; }, iters);
          root = br.second;  // the side where f is negative
        }
        // width of the arc: the next zero after the minimum
        if (amp > 0 && f.c0 > -amp) {
          // f = c0 - amp cos(Phi - Pmin) < 0 for |Phi - Pmin| < acos(c0 / amp)
          narrow = 2 * std::acos(std::clamp(f.c0 / amp, -1.0, 1.0)) < 2e-5;
        }
        return root;
      }
      if (t >= hi) return hi;
      if (t == pm) pm += two_pi;
      left = t;
      fleft = ft;
    }
  }

  // A slide (no grip) from p over at most [p, span]: Dormand-Prince on (V, X, s_0, s_1).
  // Returns where it ends (a slip zero of zero_foot, or span); v, s, dx updated.
  double slide(double Phi0, double p0, double span, double& v, std::array<double, 2>& s,
               const std::array<bool, 2>& zero_start, const Mode& mode, double& dx, int& zero_foot, Counters& c,
               bool count) const {
    using Y = std::array<double, 4>;
    const unsigned mask = mask_;
    auto rhs = [&](const Y& y, Y& dy, double p) {
      const double Phi = Phi0 + p;
      const double sp = std::sin(Phi), cp = std::cos(Phi);
      double a = 0;
      for (int j = 0; j < g_.feet; ++j)
        if (has(mask, j)) a -= g_.mu * mode.sigma[j] * N_[j].value(sp, cp) * g_.kF;
      dy[0] = a;
      dy[1] = y[0];
      for (int j = 0; j < 2; ++j)
        dy[2 + j] = j < g_.feet && has(mask, j) ? a - (g_.ts[j] * sp + g_.tc[j] * cp) * g_.omega / g_.Vs : 0.0;
    };
    Y y{v, 0.0, zero_start[0] ? 0.0 : s[0], zero_start[1] ? 0.0 : s[1]};
    auto stepper = odeint::make_dense_output(1e-13, 1e-13, 0.1, odeint::runge_kutta_dopri5<Y>());
    stepper.initialize(y, p0, 1e-4);
    zero_foot = -1;
    for (int steps = 0;; ++steps) {
      if (steps > 10000000) throw std::runtime_error("friction reference: too many steps");
      const auto [t0, t1] = stepper.do_step(rhs);
      const double hi = std::min(t1, span);
      double best = std::numeric_limits<double>::infinity();
      for (int i = 0; i < g_.feet; ++i) {
        if (!has(mask, i)) continue;
        const double sg = mode.sigma[i];
        auto f = [&](double p) {
          Y yy;
          stepper.calc_state(p, yy);
          return sg * yy[2 + i];
        };
        const double lo_i = zero_start[i] ? p0 + guard : p0;
        double left = std::max(t0, lo_i);
        if (!(left < hi)) continue;
        double fl = f(left);
        if (!(fl > 0)) {
          if (left == lo_i && zero_start[i] && count) ++c.guard_hits;
          if (left < best) best = left, zero_foot = i;
          continue;
        }
        for (int k = 1; k <= 4; ++k) {
          const double t = k == 4 ? hi : left + (hi - left) * k / 4;
          const double ft = f(t);
          if (ft > 0) {
            left = t;
            fl = ft;
            continue;
          }
          double te = t;
          if (ft < 0) {
            std::uintmax_t iters = 200;
            const auto br = boost::math::tools::toms748_solve(
                f, left, t, fl, ft, [](double a, double b) { return b - a <= 1e-14; }, iters);
            te = 0.5 * (br.first + br.second);
          }
          if (te < best) best = te, zero_foot = i;
          break;
        }
      }
      if (best <= hi) {
        stepper.calc_state(best, y);
        v = y[0];
        dx += y[1];
        for (int j = 0; j < 2; ++j) s[j] = y[2 + j];
        return best;
      }
      if (t1 >= span) {
        stepper.calc_state(span, y);
        v = y[0];
        dx += y[1];
        for (int j = 0; j < 2; ++j) s[j] = y[2 + j];
        zero_foot = -1;
        return span;
      }
    }
  }
};

struct Worst {
  double dv_local = 0, dx_local = 0, slip_local = 0;     // Vs, Vs/omega, rad
  double dv_global = 0, dx_global = 0, slip_global = 0;
  std::int64_t at_event = -1;  // where dv_local was worst
  double dx_per_rad = 0;       // dx_local / max(1, span)
};

struct Case {
  std::string name;
  Design design;
  int events = 2000;
  std::int64_t horizon_periods = 0;  // > 0: each advance stops after at most this many periods
};

Design crawler() { return Design{}; }

std::vector<Case> cases() {
  std::vector<Case> cs(64);
  int n = 0;
  cs[n++] = {"nominal (e 0.6, mu 0.25)", crawler()};
  {
    Design d = crawler();
    d.drive.amplitude_scale = 0.17454867847972394;
    cs[n++] = {"thesis-calibrated amplitude", d};
  }
  for (double e : {0.3, 0.9}) {
    Design d = crawler();
    d.contact.restitution = e;
    cs[n++] = {"restitution " + std::to_string(e).substr(0, 3), d};
  }
  for (double mu : {0.1, 0.5}) {
    Design d = crawler();
    d.friction.coefficient = mu;
    cs[n++] = {"mu " + std::to_string(mu).substr(0, 3), d};
  }
  {
    Design d = crawler();
    d.feet.height = 1e-3;
    cs[n++] = {"feet.height 1e-3", d};
  }
  {
    Design d = crawler();
    d.drive.amplitude_scale = 0.17454867847972394;
    d.contact.restitution = 0.3;
    cs[n++] = {"calibrated, e 0.3", d};
  }
  auto table = [](double gamma, double tg, double mu, double e) {
    Design d;
    d.model.kind = ModelKind::table;
    d.table.gamma = gamma;
    d.table.tangential_gamma = tg;
    d.friction.coefficient = mu;
    d.contact.restitution = e;
    return d;
  };
  cs[n++] = {"table gamma 3, tg 2, mu 0.3", table(3, 2, 0.3, 0.6)};
  cs[n++] = {"table gamma 1.5, tg 1, mu 0.5, e 0.3", table(1.5, 1, 0.5, 0.3)};
  cs[n++] = {"table gamma 5, tg -4, mu 0.2, e 0.8", table(5, -4, 0.2, 0.8)};
  for (double volts : {1e-3, 2e-3, 5e-3, 1e-2, 3e-2, 1e-1})
    for (double e : {0.3, 0.6}) {
      Design d = crawler();
      d.drive.voltage = volts;
      d.contact.restitution = e;
      cs[n++] = {"crawler " + std::to_string(volts) + " V e " + std::to_string(e).substr(0, 3), d};
    }
  for (double mu : {0.6, 1.0}) {
    Design d = crawler();
    d.drive.voltage = 1e-3;
    d.contact.restitution = 0.3;
    d.friction.coefficient = mu;
    cs[n++] = {"crawler 1 mV e 0.3 mu " + std::to_string(mu).substr(0, 3), d};
  }
  cs[n++] = {"table gamma 1.2, tg 1, mu 0.3", table(1.2, 1, 0.3, 0.6)};
  // permanent contact (the vibratory conveyor): intervals of many periods, the engine's
  // period-by-period extrapolation
  cs[n++] = {"table gamma 0.5, tg 1, mu 0.3 (conveyor)", table(0.5, 1, 0.3, 0.6), 40, 100};
  cs[n++] = {"table gamma 0.8, tg 3, mu 0.2 (sliding)", table(0.8, 3, 0.2, 0.6), 40, 100};
  cs[n++] = {"table gamma 0.5, tg 0.5, mu 0.3 (stick-slip)", table(0.5, 0.5, 0.3, 0.6), 40, 100};
  cs[n++] = {"table gamma 0.3, tg -0.6, mu 0.4 (stick-slip)", table(0.3, -0.6, 0.4, 0.3), 40, 100};
  cs.resize(n);
  return cs;
}

struct Result {
  Worst w;
  Counters c;
  std::int64_t events = 0;
  std::array<std::int64_t, 4> kinds{};  // impact, stick, liftoff, horizon
  std::string fail;                      // non-strict runs: the first event out of tolerance
};

Result run_case(const Design& design, int n_events, std::int64_t horizon_periods, bool strict = true) {
  const BeamResponse beam = analyze(design);
  const ContactSystem sys = contact_system(design, beam);
  const RigidEngine engine = make_rigid_engine(design, beam);
  State st = initial_state(design, sys);
  const Reference ref(sys);
  const Geometry& g = ref.geometry();
  Result r;
  double Xg = st.body.surge, Vg = st.body.surge_velocity;
  for (int k = 0; k < n_events; ++k) {
    const State prev = st;
    const SimTime horizon = horizon_periods > 0 ? SimTime{prev.time.cycle + horizon_periods, prev.time.phase} : far_away;
    const Event ev = engine.advance(st, horizon);
    ++r.events;
    ++r.kinds[static_cast<int>(ev.kind)];
    const double span = ev.time.phase_since(prev.time);
    const unsigned S = sys.stuck_set(prev);
    const bool chatter = ev.chatter_impacts > 0;
    const unsigned mask = chatter ? (S | (1u << ev.foot)) : S;
    if (span > 0) {
      if (mask) {
        ++r.c.contact_intervals;
        r.c.longest_contact = std::max(r.c.longest_contact, span);
        if (mask == 3u) ++r.c.two_stuck;
        if (chatter) ++r.c.chatter_tails;
      } else {
        ++r.c.flights;
      }
    }
    // local: from the engine's surge at the previous event
    double X = prev.body.surge, V = prev.body.surge_velocity;
    std::array<double, 2> slip{}, slip_g{};
    // A summed chatter tail: the chattering foot's force scaled so that its integral over
    // the tail is the bounces' total normal impulse, int N - m_eff v (friction.hpp).
    std::array<double, 2> scale{1.0, 1.0};
    if (chatter && span > 0) {
      const double v = sys.gap_rate(prev, ev.foot);
      const Harmonic N = sys.stuck_forces(mask).force[ev.foot];
      const double sa = std::sin(prev.time.phase), ca = std::cos(prev.time.phase);
      const double sb = std::sin(ev.time.phase), cb = std::cos(ev.time.phase);
      const double integral = N.integral(sys.omega, span, sa, ca, sb, cb);
      if (integral > 0) scale[ev.foot] = 1 - sys.effective_mass(ev.foot) * v / integral;
    }
    const Reference::Mode mode = ref.interval(mask, prev.time.phase, span, X, V, slip, r.c, true, scale);
    const Reference::Mode mode_g = ref.interval(mask, prev.time.phase, span, Xg, Vg, slip_g, r.c, false, scale);
    (void)mode_g;
    int with_impulse = 0;
    for (int i = 0; i < sys.feet; ++i) with_impulse += ev.impulse[i] > 0;
    if (ev.kind == EventKind::impact && with_impulse > 0) {
      REQUIRE(!chatter);
      ++r.c.impacts;
      if (with_impulse == 2) ++r.c.two_foot_impacts;
      if (ref.impact(ev.impulse, ev.time.phase, V)) ++r.c.impacts_stopping_slip;
      ref.impact(ev.impulse, ev.time.phase, Vg);
    }
    // the engine's slip state of the feet that stay stuck through the event
    if (span > 0)
      for (int i = 0; i < sys.feet; ++i) {
        if (!has(mask, i) || st.contact[i] != FootContact::stuck || ev.kind == EventKind::impact) continue;
        const int ours = mode.grip == i ? 0 : mode.sigma[i];
        if (ours != st.slip[i]) ++r.c.slip_state_mismatch;
      }
    const double xs = g.Vs / g.omega;
    const double dv = std::fabs(st.body.surge_velocity - V) / g.Vs;
    const double dx = std::fabs(st.body.surge - X) / xs;
    const double dvg = std::fabs(st.body.surge_velocity - Vg) / g.Vs;
    const double dxg = std::fabs(st.body.surge - Xg) / xs;
    double ds = 0, dsg = 0;
    for (int i = 0; i < sys.feet; ++i) {
      ds = std::max(ds, std::fabs(ev.slip_time[i] * g.omega - slip[i]));
      dsg = std::max(dsg, std::fabs(ev.slip_time[i] * g.omega - slip_g[i]));
    }
    CAPTURE(k, to_string(ev.kind), ev.foot, ev.time.cycle, ev.time.phase, span, mask, ev.chatter_impacts,
            prev.body.surge_velocity, st.body.surge_velocity, V, slip[0], slip[1], ev.slip_time[0] * g.omega,
            ev.slip_time[1] * g.omega);
    if (dv > r.w.dv_local) r.w.dv_local = dv, r.w.at_event = k;
    r.w.dx_local = std::max(r.w.dx_local, dx);
    r.w.dx_per_rad = std::max(r.w.dx_per_rad, dx / std::max(1.0, span));
    r.c.longest_flight = std::max(r.c.longest_flight, mask ? 0.0 : span);
    r.w.slip_local = std::max(r.w.slip_local, ds);
    r.w.dv_global = std::max(r.w.dv_global, dvg);
    r.w.dx_global = std::max(r.w.dx_global, dxg);
    r.w.slip_global = std::max(r.w.slip_global, dsg);
    // X' to 1e-9 of the speed scale; X to 1e-9 of the scale per rad of the interval
    // (plus the rounding of X itself); sliding time to 1e-8 rad
    const bool ok = dv <= 1e-9 &&
                    dx <= 1e-9 * std::max(1.0, span) + 8 * std::numeric_limits<double>::epsilon() * std::fabs(X) / xs &&
                    ds <= 1e-8;
    if (strict) {
      REQUIRE(dv <= 1e-9);
      REQUIRE(dx <= 1e-9 * std::max(1.0, span) + 8 * std::numeric_limits<double>::epsilon() * std::fabs(X) / xs);
      REQUIRE(ds <= 1e-8);
    } else if (!ok) {
      char buf[1024];
      std::snprintf(buf, sizeof buf,
                    "event %d %s foot %d at cycle %lld phase %.17g (span %.6g rad, stuck %u, chatter %d): "
                    "X' before %.17g, engine %.17g, reference %.17g (dV %.3g); slip engine %.10g %.10g, ref %.10g "
                    "%.10g; engine slip state %d %d, ref mode grip %d sigma %d %d",
                    k, to_string(ev.kind), ev.foot, static_cast<long long>(ev.time.cycle), ev.time.phase, span, mask,
                    ev.chatter_impacts, prev.body.surge_velocity, st.body.surge_velocity, V, dv,
                    ev.slip_time[0] * g.omega, ev.slip_time[1] * g.omega, slip[0], slip[1], st.slip[0], st.slip[1],
                    mode.grip, mode.sigma[0], mode.sigma[1]);
      r.fail = buf;
      return r;
    }
  }
  return r;
}

}  // namespace

TEST_CASE("friction cross-check: the engine's surge against an independent Odeint stick-slip integration",
          "[friction_crosscheck]") {
  const bool report = std::getenv("GALLOP_FRICTION_REPORT") != nullptr;
  for (const Case& cs : cases()) {
    CAPTURE(cs.name);
    const auto t0 = std::chrono::steady_clock::now();
    const Result r = run_case(cs.design, cs.events, cs.horizon_periods);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (report) {
      std::printf(
          "%-38s dV %.1e (ev %lld) dX %.1e (%.1e per rad; longest flight %.1e rad) slip %.1e | global dV %.1e dX "
          "%.1e slip %.1e | %.2f s\n"
          "    contact %lld (both %lld, chatter %lld, longest %.2f rad) flights %lld impacts %lld (two-foot %lld, "
          "to zero slip %lld) grips %lld breakaways %lld reversals %lld ambiguous %lld guard %lld narrow %lld "
          "slip-state mismatch %lld\n    events: impact %lld stick %lld liftoff %lld horizon %lld\n",
          cs.name.c_str(), r.w.dv_local, static_cast<long long>(r.w.at_event), r.w.dx_local, r.w.dx_per_rad,
          r.c.longest_flight, r.w.slip_local,
          r.w.dv_global, r.w.dx_global, r.w.slip_global, secs, static_cast<long long>(r.c.contact_intervals),
          static_cast<long long>(r.c.two_stuck), static_cast<long long>(r.c.chatter_tails), r.c.longest_contact,
          static_cast<long long>(r.c.flights), static_cast<long long>(r.c.impacts),
          static_cast<long long>(r.c.two_foot_impacts), static_cast<long long>(r.c.impacts_stopping_slip),
          static_cast<long long>(r.c.grips), static_cast<long long>(r.c.breakaways),
          static_cast<long long>(r.c.reversals), static_cast<long long>(r.c.ambiguous),
          static_cast<long long>(r.c.guard_hits), static_cast<long long>(r.c.narrow_arcs),
          static_cast<long long>(r.c.slip_state_mismatch), static_cast<long long>(r.kinds[0]),
          static_cast<long long>(r.kinds[1]), static_cast<long long>(r.kinds[2]), static_cast<long long>(r.kinds[3]));
      std::fflush(stdout);
    }
    CHECK(r.events == cs.events);
    CHECK(r.c.ambiguous == 0);
    CHECK(r.w.dv_global <= 1e-8);
  }
}

// The impact law alone: heave-only, two feet never take an impulse together in the runs
// above (an impact while the other foot is stuck lifts it with no impulse), so the
// two-foot impact process is checked here directly, apply_friction_impulse against the
// gradient flow, on random impulses, phases and velocities (a quarter of them starting
// exactly at a foot's zero slip).
TEST_CASE("friction cross-check: the two-foot impact law against the gradient flow", "[friction_crosscheck]") {
  for (double height : {0.0, 1e-3}) {
    Design d;
    d.feet.height = height;
    const BeamResponse beam = analyze(d);
    const ContactSystem sys = contact_system(d, beam);
    REQUIRE(sys.feet == 2);
    const Reference ref(sys);
    const double Vs = sys.speed_scale(), tol = 1e-12 * Vs;
    std::uint64_t seed = 12345;
    auto uniform = [&](double lo, double hi) {
      seed ^= seed << 13, seed ^= seed >> 7, seed ^= seed << 17;
      return lo + (hi - lo) * static_cast<double>(seed >> 11) / 9007199254740992.0;
    };
    double worst = 0;
    int two = 0;
    for (int k = 0; k < 20000; ++k) {
      const double Phi = uniform(0, two_pi), sp = std::sin(Phi), cp = std::cos(Phi);
      std::array<double, 2> P{};
      for (int i = 0; i < 2; ++i) P[i] = uniform(0, 1) < 0.15 ? 0.0 : uniform(0, 3) * sys.mass * Vs / sys.friction;
      two += P[0] > 0 && P[1] > 0;
      double V = uniform(-2, 2) * Vs;
      if (uniform(0, 1) < 0.25) V = -sys.tip_velocity(uniform(0, 1) < 0.5 ? 0 : 1, sp, cp);
      BodyState b;
      b.surge_velocity = V;
      apply_friction_impulse(sys, P, sp, cp, tol, b);
      double Vr = V;
      ref.impact(P, Phi, Vr);
      CAPTURE(k, Phi, P[0], P[1], V, b.surge_velocity, Vr);
      const double dv = std::fabs(b.surge_velocity - Vr) / Vs;
      worst = std::max(worst, dv);
      REQUIRE(dv <= 1e-12);
    }
    if (std::getenv("GALLOP_FRICTION_REPORT"))
      std::printf("impact law, feet.height %.0e: %d two-foot impacts of 20000, worst |dV| %.1e Vs\n", height, two,
                  worst);
  }
}

// A wider, randomised search (hidden: run with "[friction_crosscheck_sweep]"): tables and
// crawlers over gamma / voltage, tangential gamma, mu, e, feet.height; reports any design
// where the two sides disagree instead of stopping at the first.
TEST_CASE("friction cross-check: randomised designs", "[.][friction_crosscheck_sweep]") {
  const char* env = std::getenv("GALLOP_FRICTION_SWEEP");
  const int n_designs = env ? std::atoi(env) : 200;
  std::uint64_t seed = 0x9e3779b97f4a7c15ull;
  auto uniform = [&](double lo, double hi) {
    seed ^= seed << 13, seed ^= seed >> 7, seed ^= seed << 17;
    return lo + (hi - lo) * static_cast<double>(seed >> 11) / 9007199254740992.0;
  };
  int failures = 0;
  for (int k = 0; k < n_designs; ++k) {
    Design d;
    char name[256];
    std::int64_t horizon = 0;
    if (k % 2 == 0) {
      d.model.kind = ModelKind::table;
      d.table.gamma = uniform(0.2, 6);
      d.table.tangential_gamma = uniform(-5, 5);
      if (d.table.gamma < 1) horizon = 100;
      std::snprintf(name, sizeof name, "table gamma %.4g tg %.4g", d.table.gamma, d.table.tangential_gamma);
    } else {
      d.drive.voltage = std::pow(10.0, uniform(-3.5, 1.5));
      d.feet.height = uniform(0, 1) < 0.3 ? uniform(0, 2e-3) : 0.0;
      if (uniform(0, 1) < 0.3) d.drive.amplitude_scale = 0.17454867847972394;
      std::snprintf(name, sizeof name, "crawler %.4g V scale %.3g feet.height %.3g", d.drive.voltage,
                    d.drive.amplitude_scale, d.feet.height);
    }
    d.friction.coefficient = uniform(0.02, 1.5);
    d.contact.restitution = uniform(0, 1) < 0.1 ? 0.0 : uniform(0, 0.95);
    std::string label = std::string(name) + " mu " + std::to_string(d.friction.coefficient) + " e " +
                        std::to_string(d.contact.restitution);
    Result r;
    try {
      r = run_case(d, horizon ? 40 : 400, horizon, false);
    } catch (const std::exception& ex) {
      r.fail = std::string("exception: ") + ex.what();
    }
    if (!r.fail.empty() || r.c.ambiguous > 0) {
      ++failures;
      std::printf("DISAGREE %s: %s (ambiguous %lld)\n", label.c_str(), r.fail.c_str(),
                  static_cast<long long>(r.c.ambiguous));
    } else if (std::getenv("GALLOP_FRICTION_REPORT")) {
      std::printf("ok %s: dV %.1e slip %.1e contact %lld grips %lld reversals %lld\n", label.c_str(), r.w.dv_local,
                  r.w.slip_local, static_cast<long long>(r.c.contact_intervals), static_cast<long long>(r.c.grips),
                  static_cast<long long>(r.c.reversals));
    }
    std::fflush(stdout);
  }
  CHECK(failures == 0);
}

// The chatter tail's friction against every bounce simulated (hidden, a probe): from the
// state before each summed tail, the engine without chatter summing (every bounce an
// impact, each with its friction impulse) to just past the tail's end, against the
// summed tail there.
TEST_CASE("friction cross-check: chatter tail against simulated bounces", "[.][friction_chatter_probe]") {
  for (double gamma : {3.0, 1.5})
    for (double e : {0.1, 0.3, 0.6, 0.8})
     for (double mu : {0.3, 1.5}) {
      Design d;
      d.model.kind = ModelKind::table;
      d.table.gamma = gamma;
      d.table.tangential_gamma = 2;
      d.friction.coefficient = mu;
      d.contact.restitution = e;
      const BeamResponse beam = analyze(d);
      const ContactSystem sys = contact_system(d, beam);
      const RigidEngine A(sys);
      const Reference ref(sys);
      Counters cnt;
      double worst_fixed = 0, worst_fixed_rel = 0;
      RigidOptions ob;
      ob.chatter_velocity = 0;
      ob.chatter_tolerance = 0;
      const RigidEngine B(sys, ob);
      State a = initial_state(d, sys);
      const double Vs = sys.speed_scale();
      int tails = 0, sliding_tails = 0;
      double worst_dev = 0, worst_diff = 0, worst_dy = 0;
      for (int k = 0; k < 4000 && tails < 300; ++k) {
        const State before = a;
        const Event ev = A.advance(a, far_away);
        if (ev.chatter_impacts == 0) continue;
        ++tails;
        const SimTime t = ev.time.shifted(1e-8);
        State a2 = a, b = before;
        A.advance(a2, t);
        for (int nb = 0; nb < 100000; ++nb)
          if (B.advance(b, t).kind == EventKind::horizon) break;
        const double diff = (a2.body.surge_velocity - b.body.surge_velocity) / Vs;
        worst_dy = std::max(worst_dy, std::fabs(a2.body.height - b.body.height) / sys.length_scale());
        const double sp = std::sin(before.time.phase), cp = std::cos(before.time.phase);
        const double s = before.body.surge_velocity + sys.tip_velocity(0, sp, cp);
        const double v = -ev.velocity_before;  // the rate after the last simulated bounce
        // slides through the tail if the tail's whole friction, mu int N / m, cannot stop it
        const double whole = sys.friction * v * 2 / (1 - e);
        if (std::fabs(s) > 2 * whole) {
          ++sliding_tails;
          const double pred = (s > 0 ? -1 : 1) * sys.friction * v / Vs;
          worst_dev = std::max(worst_dev, std::fabs(diff - pred) / std::fabs(pred));
        }
        worst_diff = std::max(worst_diff, std::fabs(diff));
        {
          // the proposed fix: the tail as persistent contact under the chattering foot's
          // force scaled so that its integral is the bounces' total impulse, int N - m v
          const unsigned mask = sys.stuck_set(before) | (1u << ev.foot);
          const double span = ev.time.phase_since(before.time);
          const Harmonic N = sys.stuck_forces(mask).force[ev.foot];
          const double sa = std::sin(before.time.phase), ca = std::cos(before.time.phase);
          const double sb = std::sin(ev.time.phase), cb = std::cos(ev.time.phase);
          const double integral = N.integral(sys.omega, span, sa, ca, sb, cb);
          std::array<double, 2> scale{1.0, 1.0};
          scale[ev.foot] = 1 - sys.effective_mass(ev.foot) * v / integral;
          double X = before.body.surge, V = before.body.surge_velocity;
          std::array<double, 2> sl{};
          ref.interval(mask, before.time.phase, span, X, V, sl, cnt, false, scale);
          const double dfix = (V - b.body.surge_velocity) / Vs;
          worst_fixed = std::max(worst_fixed, std::fabs(dfix));
          worst_fixed_rel = std::max(worst_fixed_rel, std::fabs(dfix) / (sys.friction * v / Vs));
        }
        if (tails <= 2)
          std::printf("gamma %.1f e %.1f tail %d: slip %.3e Vs, v %.3e Vs: X' summed - bounces %.6e Vs, mu v %.6e Vs\n",
                      gamma, e, tails, s / Vs, v / Vs, diff, sys.friction * v / Vs);
      }
      std::printf("  gamma %.1f e %.1f: %d tails (%d sliding through): worst |X' diff| %.3e Vs; sliding ones: worst "
                  "|diff - mu v sign| / (mu v) %.3e; worst height diff %.2e (length scale)\n",
                  gamma, e, tails, sliding_tails, worst_diff, worst_dev, worst_dy);
      std::printf("     mu %.1f; with the force scaled by 1 - m v / int N: worst |X' diff| %.3e Vs = %.3e of mu v\n", mu,
                  worst_fixed, worst_fixed_rel);
      {  // the mean speed over periods 1000..3000, summed tails against every bounce
        State a1 = initial_state(d, sys), b1 = a1;
        double xa = 0, xb = 0;
        for (std::int64_t p : {1000, 3000}) {
          const SimTime h{p, 0.0};
          while (A.advance(a1, h).kind != EventKind::horizon) {}
          while (B.advance(b1, h).kind != EventKind::horizon) {}
          if (p == 1000) xa = a1.body.surge, xb = b1.body.surge;
        }
        const double T = 2000 * two_pi / sys.omega;
        const double va = (a1.body.surge - xa) / T, vb = (b1.body.surge - xb) / T;
        std::printf("     mean speed (periods 1000-3000): summed %.6e m/s, every bounce %.6e m/s (rel diff %.2e); "
                    "heights %.3e apart\n",
                    va, vb, (va - vb) / vb, std::fabs(a1.body.height - b1.body.height));
      }
    }
}
