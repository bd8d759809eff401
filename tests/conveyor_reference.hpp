#pragma once
// An independent reference for Coulomb friction on a vibrating plate: the classic
// vibratory conveyor (Blekhman's vibrational transport; Sloot & Kruyt, Powder Technol.
// 87:203, 1996). It uses no gallop code, only the standard library and Boost
// (Odeint and Math's TOMS 748 root finder), so that the event-driven engine's friction
// and surge coordinate can be checked against it.
//
// The model. A rigid block of mass m stays in PERMANENT contact with a plate that moves
// along an inclined straight line,
//     z_p(t) = Av sin(w t),   x_p(t) = Ah sin(w t),
//     Gamma_v = Av w^2 / g (|Gamma_v| < 1: the normal force never vanishes),
//     Gamma_h = Ah w^2 / g.
// Gamma_h > 0 and Gamma_v > 0 together mean the stroke rises toward +x.
// Normal force N = m (g + z_p'') = m g (1 - Gamma_v sin phi), phi = w t.
// Coulomb friction, one coefficient mu (static = kinetic). With X the block's horizontal
// lab position and s = X' - x_p' the slip velocity:
//   stick (s = 0) while the force that keeps it with the plate, m x_p'', fits in the
//         cone: |m x_p''| <= mu N, i.e. |Gamma_h sin phi| <= mu (1 - Gamma_v sin phi);
//   slide otherwise: m X'' = -mu N sign(s).
//
// Units. Every function here works in the phase phi = w t (radians) and measures a
// velocity in units of g / w (multiply by g / w for m/s) and a displacement in g / w^2.
// In them the plate velocity is x_p' = Gamma_h cos phi, and while sliding
//     dX'/dphi = -sigma mu (1 - Gamma_v sin phi),                           sigma = sign(s),
//     ds/dphi  = -sigma mu (1 - Gamma_v sin phi) + Gamma_h sin phi.
// Write g(phi) = Gamma_h sin phi (= -x_p'' / g, the acceleration a stuck block needs from
// friction) and n(phi) = 1 - Gamma_v sin phi (= N / m g). A zero of s at phi* ends in
// forward slip if g > mu n, backward slip if g < -mu n, and sticking otherwise.
//
// (a) Permanent sliding, closed form (conveyor_sliding_closed_form). Steady periodic
// sliding with s > 0 on (a, b) and s < 0 on (b, a + 2 pi), L = b - a in (0, 2 pi):
//   * periodicity of X' (its change over one period is zero):
//       -mu [L + Gamma_v (cos b - cos a)] + mu [(2 pi - L) + Gamma_v (cos a - cos b)] = 0
//       =>  L - pi = Gamma_v (cos a - cos b);
//   * s(a) = s(b) = 0, i.e. the change of s over (a, b) is zero:
//       -mu [L + Gamma_v (cos b - cos a)] + Gamma_h (cos a - cos b) = 0
//       =>  L - Gamma_v (cos a - cos b) = K (cos a - cos b),   K = Gamma_h / mu;
//   so   cos a - cos b = pi / K,   L = b - a = pi (1 + Gamma_v / K),
//   and with c = (a + b) / 2:  sin c = pi / (2 K sin(L/2)) = pi / (2 K cos theta),
//   theta = pi Gamma_v / (2 K)  (sin(L/2) = cos theta, cos(L/2) = -sin theta).
//   Both derivations were checked here (signs included); they hold for either sign of
//   Gamma_h, Gamma_v. The branch: the reversal at a needs g(a) > mu n(a) (s crosses from
//   - to +, s' > 0 on both sides), i.e. (Gamma_h + mu Gamma_v) sin a > mu, and the one at
//   b needs (Gamma_h - mu Gamma_v) sin b < -mu. For Gamma_h > 0, Gamma_v >= 0 these put a
//   in (0, pi) and b in (pi, 2 pi), so c in (pi/2, 3 pi/2) and, with sin c > 0,
//       c = pi - arcsin(pi / (2 K cos theta))      (the other root, arcsin(...), puts a
//   in (-pi, 0), where sin a < 0: never an orbit). The code takes whichever of the two
//   roots meets both reversal conditions, which is this one for Gamma_h > 0, Gamma_v >= 0
//   and its mirror / half-period shift for the other signs.
//   Velocity (units g/w), piecewise:
//       on (a, b):          X' = Gamma_h cos a - mu [(phi - a) + Gamma_v (cos phi - cos a)]
//       on (b, a + 2 pi):   X' = Gamma_h cos b + mu [(phi - b) + Gamma_v (cos phi - cos b)]
//   Mean speed V = (1/2pi) int X' dphi, exactly from those pieces (M = 2 pi - L):
//       V = [L cos a (Gamma_h + mu Gamma_v) + M cos b (Gamma_h - mu Gamma_v)
//            - 2 mu Gamma_v (sin b - sin a)] / (2 pi) - pi mu^2 Gamma_v / Gamma_h,
//   which simplifies (cos a + cos b = -2 cos c sin theta, sin b - sin a = 2 cos c cos theta) to
//       V = -mu cos c [ (K + Gamma_v^2 / K) sin theta + (2 Gamma_v / pi) cos theta ],
//   i.e. for Gamma_h > 0 (cos c = -sqrt(1 - sigma0^2), sigma0 = pi / (2 K cos theta)), and
//   for either sign as sgn(Gamma_h) sgn(Gamma_v) times its value at |Gamma_h|, |Gamma_v|:
//       V = mu sqrt(1 - pi^2 / (4 K^2 cos^2 theta))
//             * [ (K + Gamma_v^2 / K) sin theta + (2 Gamma_v / pi) cos theta ].
//   V is odd in Gamma_h and in Gamma_v, zero at Gamma_v = 0, and tends to
//   mu Gamma_v (pi/2 + 2/pi) as K -> infinity. Transport direction: V has the sign of
//   Gamma_h Gamma_v, so a stroke rising toward +x carries the block toward +x (the plate
//   pushes forward while it accelerates upward, when N is largest).
//   Validity (conveyor_sliding_valid): the equations have a root (|Gamma_v| < |K|,
//   |sin c| <= 1), the two reversal conditions hold strictly (the needed force is outside
//   the cone at each zero of s, so the block never grips), and s has no other zero. The
//   last follows from the first two (on (a, b) s' = -mu + (Gamma_h + mu Gamma_v) sin phi
//   changes sign once, so s rises then falls; likewise on (b, a + 2 pi)), and the code
//   also checks it on a dense grid. At Gamma_v = 0 validity is K > sqrt(1 + pi^2/4).
//   Transient: a start off the orbit decays by the factor per period
//       rho = [(|g| - mu n) / (|g| + mu n)] at a  *  [(|g| - mu n) / (|g| + mu n)] at b
//   (the slope of the reversal map a -> b -> a + 2 pi: s' on either side of each zero),
//   field `contraction`; e.g. 0.818 at K = 20, Gamma_v = 0.2, so large K wants ~150
//   periods of transient for 1e-12. (Any stick ends the transient at once.)
//
// (b) Direct integration (conveyor_run_odeint, conveyor_mean_speed_odeint): Odeint's
// dense-output Dormand-Prince 5(4) over each slide, with true stick-slip switching. The
// slip zero (slide -> stick or reversal) is located on the dense output by TOMS 748
// (Alefeld-Potra-Shi, Brent's successor) to event_tol in phase. The cone exit (stick ->
// slide) is an explicit function of phi: the block leaves the cone where
// (Gamma_h + mu Gamma_v) sin phi = mu (forward) or (Gamma_h - mu Gamma_v) sin phi = -mu
// (backward), solved in closed form (arccos), which is exact to rounding. The block
// starts at rest relative to the plate at phi = 0 (stuck there: g(0) = 0).
//
// (c) Stick-slip, exactly (conveyor_stick_slip_reference): wherever the block grips at
// least once per cycle. Each slide from s = 0 at phi0 with sign sigma has the closed-form
// slip
//   s(phi) = Gamma_h (cos phi0 - cos phi) - sigma mu [(phi - phi0) + Gamma_v (cos phi - cos phi0)]
// (phi0 a cone exit or a reversal); its first zero phi1 is found by TOMS 748 on that
// formula, and int_{phi0}^{phi1} s dphi is exact. From rest at phi = 0 the chains of
// slides from each cone exit to the next stick repeat as soon as an exit phase (mod 2 pi)
// and sign repeat, and V = (displacement over the cycle) / (its length) (the plate's own
// velocity averages to zero over whole periods). A hand-derived stick-slip value that
// shares no integration with (b).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <boost/math/tools/roots.hpp>
#include <boost/numeric/odeint.hpp>

namespace gallop::test::conveyor {

inline constexpr double pi = std::numbers::pi;
inline constexpr double two_pi = 2 * std::numbers::pi;

namespace detail {

inline void check_parameters(double gamma_v, double gamma_h, double mu) {
  if (!(std::abs(gamma_v) < 1))
    throw std::invalid_argument("conveyor: |gamma_v| must be < 1 (permanent contact)");
  if (!std::isfinite(gamma_h)) throw std::invalid_argument("conveyor: gamma_h must be finite");
  if (!(mu > 0) || !std::isfinite(mu)) throw std::invalid_argument("conveyor: mu must be > 0");
}

// The phase in [lo, lo + 2 pi) equal to phi modulo 2 pi.
inline double wrap_from(double phi, double lo) {
  double r = std::fmod(phi - lo, two_pi);
  if (r < 0) r += two_pi;
  return lo + r;
}

}  // namespace detail

// ---------------------------------------------------------------------------------------
// (a) Permanent sliding: two slip reversals per period, no sticking.
struct SlidingClosedForm {
  double gamma_v = 0, gamma_h = 0, mu = 0;
  double K = 0;      // gamma_h / mu
  bool exists = false;  // the reversal equations have a real root (|gamma_v| < |K|, |sin c| <= 1)
  bool valid = false;   // ... and it is a true permanent-sliding orbit (see the header)
  double a = 0;      // phase (rad) where s turns positive (forward slip starts)
  double b = 0;      // phase where s turns negative, b = a + L, L in (0, 2 pi)
  double c = 0;      // (a + b) / 2
  // Reversal margins (units of g): g(a) - mu n(a) and -g(b) - mu n(b); the regime needs
  // both > 0 (the force needed to grip is outside the cone at both zeros of s).
  double margin_a = 0, margin_b = 0;
  double mean_speed = 0;  // V, units g / w (the compact formula; 0 when !exists)
  double contraction = 0;  // rho: per-period decay of a start off the orbit

  // Block velocity X'(phi), units g / w (meaningful when exists).
  double velocity(double phi) const {
    const double p = detail::wrap_from(phi, a);
    if (p < b) return gamma_h * std::cos(a) - mu * ((p - a) + gamma_v * (std::cos(p) - std::cos(a)));
    return gamma_h * std::cos(b) + mu * ((p - b) + gamma_v * (std::cos(p) - std::cos(b)));
  }
  // Slip velocity s = X' - x_p', units g / w.
  double slip(double phi) const { return velocity(phi) - gamma_h * std::cos(phi); }
  // V from the exact piecewise integrals (a check on the compact formula).
  double mean_speed_piecewise() const {
    if (!exists) return 0;
    const double L = b - a, M = two_pi - L;
    const double forward = gamma_h * std::cos(a) * L -
                           mu * (L * L / 2 + gamma_v * (std::sin(b) - std::sin(a)) - gamma_v * std::cos(a) * L);
    const double backward = gamma_h * std::cos(b) * M +
                            mu * (M * M / 2 + gamma_v * (std::sin(a) - std::sin(b)) - gamma_v * std::cos(b) * M);
    return (forward + backward) / two_pi;
  }
};

inline SlidingClosedForm conveyor_sliding_closed_form(double gamma_v, double gamma_h, double mu) {
  detail::check_parameters(gamma_v, gamma_h, mu);
  SlidingClosedForm r;
  r.gamma_v = gamma_v;
  r.gamma_h = gamma_h;
  r.mu = mu;
  r.K = gamma_h / mu;
  if (gamma_h == 0 || !(std::abs(gamma_v) < std::abs(r.K))) return r;  // L would leave (0, 2 pi)
  const double K = r.K;
  const double L = pi * (1 + gamma_v / K);
  const double theta = pi * gamma_v / (2 * K);
  const double sin_c = pi / (2 * K * std::sin(L / 2));
  if (!(std::abs(sin_c) <= 1)) return r;
  r.exists = true;
  auto margins = [&](double c, double& ma, double& mb) {
    const double a = c - L / 2, b = c + L / 2;
    ma = gamma_h * std::sin(a) - mu * (1 - gamma_v * std::sin(a));
    mb = -gamma_h * std::sin(b) - mu * (1 - gamma_v * std::sin(b));
  };
  const double c1 = std::asin(sin_c), c2 = pi - c1;
  double ma1, mb1, ma2, mb2;
  margins(c1, ma1, mb1);
  margins(c2, ma2, mb2);
  // The root meeting both reversal conditions; c2 (= pi - arcsin) when neither does, the
  // branch of gamma_h > 0, gamma_v >= 0 (the header's derivation).
  const bool ok1 = ma1 > 0 && mb1 > 0, ok2 = ma2 > 0 && mb2 > 0;
  const double c = (ok1 && !ok2) ? c1 : c2;
  r.c = detail::wrap_from(c, 0);
  r.a = r.c - L / 2;
  r.b = r.c + L / 2;
  margins(r.c, r.margin_a, r.margin_b);
  {
    auto ratio = [&](double p) {
      const double g = std::abs(gamma_h * std::sin(p)), mn = mu * (1 - gamma_v * std::sin(p));
      return (g - mn) / (g + mn);
    };
    r.contraction = ratio(r.a) * ratio(r.b);
  }
  // V = -mu cos c [(K + gv^2/K) sin theta + (2 gv/pi) cos theta], written on |K|, |gv|
  // with the sign sgn(gamma_h) sgn(gamma_v) so that it is exactly odd in each.
  {
    const double k = std::abs(K), gv = std::abs(gamma_v), th = std::abs(theta);
    const double s0 = pi / (2 * k * std::cos(th));
    const double v = mu * std::sqrt(1 - s0 * s0) * ((k + gv * gv / k) * std::sin(th) + (2 * gv / pi) * std::cos(th));
    r.mean_speed = (gamma_h < 0) != (gamma_v < 0) ? -v : v;
  }
  bool valid = r.margin_a > 0 && r.margin_b > 0;
  // s > 0 inside (a, b) and s < 0 inside (b, a + 2 pi), on a dense grid.
  constexpr int n = 2048;
  const double M = two_pi - L;
  for (int i = 1; i < n && valid; ++i) {
    if (!(r.slip(r.a + L * i / n) > 0)) valid = false;
    if (!(r.slip(r.b + M * i / n) < 0)) valid = false;
  }
  r.valid = valid;
  return r;
}

// Whether the permanent-sliding closed form describes the motion at these parameters.
inline bool conveyor_sliding_valid(double gamma_v, double gamma_h, double mu) {
  return conveyor_sliding_closed_form(gamma_v, gamma_h, mu).valid;
}

// ---------------------------------------------------------------------------------------
// Cone exits: the slip arcs where the needed force leaves the cone. Forward arc:
// (gamma_h + mu gamma_v) sin phi > mu; backward arc: (gamma_h - mu gamma_v) sin phi < -mu.
// Each is one arc per period, (entry, entry + width), or none.
struct SlipArc {
  bool exists = false;
  double entry = 0;  // in [0, 2 pi)
  double width = 0;
  int sign = 0;  // +1 forward, -1 backward
};

inline std::array<SlipArc, 2> conveyor_slip_arcs(double gamma_v, double gamma_h, double mu) {
  std::array<SlipArc, 2> arcs;
  const double alpha[2] = {gamma_h + mu * gamma_v, -(gamma_h - mu * gamma_v)};  // alpha sin phi > mu
  for (int k = 0; k < 2; ++k) {
    SlipArc& arc = arcs[k];
    arc.sign = k == 0 ? 1 : -1;
    if (!(std::abs(alpha[k]) > mu)) continue;
    const double peak = alpha[k] > 0 ? pi / 2 : 3 * pi / 2;
    const double delta = std::acos(mu / std::abs(alpha[k]));
    arc.exists = true;
    arc.entry = detail::wrap_from(peak - delta, 0);
    arc.width = 2 * delta;
  }
  return arcs;
}

// ---------------------------------------------------------------------------------------
// (b) Direct time integration with stick-slip switching.
struct ConveyorOdeintOptions {
  double abs_tol = 1e-12;    // Dormand-Prince error tolerances (s in g/w, X - x_p in g/w^2)
  double rel_tol = 1e-12;
  double event_tol = 1e-14;  // slip-zero location on the dense output, in phase (rad)
  double max_step = 0.25;    // largest step in phase (rad)
  double first_step = 1e-3;  // first step of each slide
};

struct ConveyorRun {
  double mean_speed = 0;      // (X(phi2) - X(phi1)) / (phi2 - phi1), units g / w
  double stuck_fraction = 0;  // fraction of [phi1, phi2] spent stuck
  std::int64_t sticks = 0;      // slide -> stick events in the window
  std::int64_t reversals = 0;   // slide -> opposite slide events in the window
  std::int64_t cone_exits = 0;  // stick -> slide events in the window
  std::int64_t steps = 0;       // Dormand-Prince steps over the whole run
};

// Integrates from rest relative to the plate at phi = 0 over periods_transient +
// periods_mean periods; the window [phi1, phi2] is the last periods_mean periods.
inline ConveyorRun conveyor_run_odeint(double gamma_v, double gamma_h, double mu, int periods_transient,
                                       int periods_mean, const ConveyorOdeintOptions& opt = {}) {
  namespace odeint = boost::numeric::odeint;
  detail::check_parameters(gamma_v, gamma_h, mu);
  if (periods_transient < 0 || periods_mean < 1)
    throw std::invalid_argument("conveyor: periods_transient >= 0 and periods_mean >= 1");
  using State = std::array<double, 2>;  // {s, X - x_p}, relative to the start of the slide

  const auto arcs = conveyor_slip_arcs(gamma_v, gamma_h, mu);
  // The first cone exit at or after phase phi (local), and its slip sign; inf if none.
  auto next_exit = [&](double phi, int& sign) {
    double best = std::numeric_limits<double>::infinity();
    for (const SlipArc& arc : arcs) {
      if (!arc.exists) continue;
      double e = detail::wrap_from(arc.entry, phi - two_pi);  // last entry at or before phi ...
      if (e > phi) e -= two_pi;
      // ... still inside its arc (only by rounding: the caller sticks only outside the
      // cone): leave now; otherwise the next entry.
      const double t = phi < e + arc.width ? phi : e + two_pi;
      if (t < best) {
        best = t;
        sign = arc.sign;
      }
    }
    return best;
  };

  // Phases are local, kept in [0, 2 pi) at each event: absolute = 2 pi base + phi.
  std::int64_t base = 0;
  double phi = 0;
  double shift = 0;  // X - x_p accumulated up to the start of the current phase
  const std::int64_t p1 = periods_transient, p2 = std::int64_t(periods_transient) + periods_mean;
  auto local_mark = [&](std::int64_t p) { return two_pi * double(p - base); };
  bool have1 = false;
  double x1 = 0, x2 = 0;
  double stuck = 0;
  ConveyorRun run;
  bool sliding = false;
  int sigma = 0;
  constexpr double guard = 1e-9;  // a slide's zero is sought past phi0 + guard (s(phi0) = 0)

  auto stepper = odeint::make_dense_output(opt.abs_tol, opt.rel_tol, opt.max_step, odeint::runge_kutta_dopri5<State>());

  for (;;) {
    while (phi >= two_pi) {
      phi -= two_pi;
      ++base;
    }
    const double m1 = local_mark(p1), m2 = local_mark(p2);
    if (!sliding) {
      int sign = 0;
      const double exit = next_exit(phi, sign);
      const double lo = std::max(phi, m1), hi = std::min(exit, m2);
      if (hi > lo) stuck += hi - lo;
      if (!have1 && m1 <= exit) {
        x1 = shift;
        have1 = true;
      }
      if (m2 <= exit) {
        x2 = shift;
        break;
      }
      if (exit >= m1) ++run.cone_exits;
      phi = exit;
      sigma = sign;
      sliding = true;
      continue;
    }
    // A slide with slip sign sigma from phi (s = 0 there).
    const double sg = sigma;
    auto rhs = [&](const State& y, State& dy, double t) {
      const double sp = std::sin(t);
      dy[0] = -sg * mu * (1 - gamma_v * sp) + gamma_h * sp;
      dy[1] = y[0];
    };
    const double phi0 = phi;
    stepper.initialize(State{0.0, 0.0}, phi0, opt.first_step);
    State y;
    auto f = [&](double t) {
      stepper.calc_state(t, y);
      return sg * y[0];
    };
    bool done = false;
    for (;;) {
      if (++run.steps > 100000000) throw std::runtime_error("conveyor: too many steps");
      const auto [t0, t1] = stepper.do_step(rhs);
      double t_event = std::numeric_limits<double>::quiet_NaN();
      if (t1 > phi0 + guard) {
        double left = std::max(t0, phi0 + guard);
        double f_left = f(left);
        if (!(f_left > 0)) {
          t_event = left;
        } else {
          for (int k = 1; k <= 4; ++k) {
            const double t = k == 4 ? t1 : left + (t1 - left) * k / 4;
            const double ft = f(t);
            if (ft > 0) {
              left = t;
              f_left = ft;
              continue;
            }
            if (ft == 0) {
              t_event = t;
            } else {
              std::uintmax_t iters = 200;
              const auto tol = [&](double lo_, double hi_) { return hi_ - lo_ <= opt.event_tol; };
              const auto br = boost::math::tools::toms748_solve(f, left, t, f_left, ft, tol, iters);
              t_event = (br.first + br.second) / 2;
            }
            break;
          }
        }
      }
      const bool event = !std::isnan(t_event);
      const double t_end = event ? t_event : t1;
      if (!have1 && m1 >= t0 && m1 <= t_end) {
        stepper.calc_state(m1, y);
        x1 = shift + y[1];
        have1 = true;
      }
      if (m2 >= t0 && m2 <= t_end) {
        stepper.calc_state(m2, y);
        x2 = shift + y[1];
        done = true;
        break;
      }
      if (!event) continue;
      stepper.calc_state(t_event, y);
      shift += y[1];
      phi = t_event;
      const double sp = std::sin(phi), g = gamma_h * sp, n = 1 - gamma_v * sp;
      const bool in_window = t_event >= m1;
      if (g > mu * n) {
        sigma = 1;
        if (in_window) ++run.reversals;
      } else if (g < -mu * n) {
        sigma = -1;
        if (in_window) ++run.reversals;
      } else {
        sliding = false;
        if (in_window) ++run.sticks;
      }
      break;
    }
    if (done) break;
  }
  const double span = two_pi * periods_mean;
  run.mean_speed = (x2 - x1) / span;  // X - x_p and X differ by x_p, equal at phi1, phi2
  run.stuck_fraction = stuck / span;
  return run;
}

// The mean speed (units g / w) after periods_transient periods, over periods_mean
// periods; stuck_fraction, when given, gets the fraction of that time spent stuck.
inline double conveyor_mean_speed_odeint(double gamma_v, double gamma_h, double mu, int periods_transient,
                                         int periods_mean, double* stuck_fraction = nullptr,
                                         const ConveyorOdeintOptions& opt = {}) {
  const ConveyorRun run = conveyor_run_odeint(gamma_v, gamma_h, mu, periods_transient, periods_mean, opt);
  if (stuck_fraction) *stuck_fraction = run.stuck_fraction;
  return run.mean_speed;
}

// ---------------------------------------------------------------------------------------
// (c) Stick-slip, exactly: a sequence of closed-form slides between sticks.
struct StickSlipOrbit {
  bool valid = false;        // the block sticks at least once per cycle (found within the caps)
  int cycle_periods = 0;     // the orbit's period, in plate periods (0: never leaves the cone)
  int sticks_per_cycle = 0;  // slide -> stick events per cycle
  int reversals_per_cycle = 0;
  double first_exit = 0;      // phase of the cycle's first cone exit (rad, in [0, 2 pi))
  double mean_speed = 0;      // units g / w
  double stuck_fraction = 1;  // fraction of the cycle spent stuck
};

inline StickSlipOrbit conveyor_stick_slip_reference(double gamma_v, double gamma_h, double mu) {
  detail::check_parameters(gamma_v, gamma_h, mu);
  StickSlipOrbit r;
  const auto arcs = conveyor_slip_arcs(gamma_v, gamma_h, mu);
  if (!arcs[0].exists && !arcs[1].exists) {  // stuck for ever: moves with the plate
    r.valid = true;
    return r;
  }
  // The first cone exit at or after phi (never inside an arc here: the block grips).
  auto next_entry = [&](double phi, int& sign) {
    double best = std::numeric_limits<double>::infinity();
    for (const SlipArc& arc : arcs) {
      if (!arc.exists) continue;
      const double e = detail::wrap_from(arc.entry, phi);
      if (e < best) {
        best = e;
        sign = arc.sign;
      }
    }
    return best;
  };
  // One slide from s = 0 at p0 with sign sg: its first slip zero (NaN if none within a
  // period) and int s dphi over it (units g / w^2).
  auto slide = [&](double p0, double sg, double& integral) {
    auto f = [&](double p) {
      return sg * (gamma_h * (std::cos(p0) - std::cos(p)) -
                   sg * mu * ((p - p0) + gamma_v * (std::cos(p) - std::cos(p0))));
    };
    constexpr int n = 4096;
    const double h = two_pi / n;
    double left = p0 + h, f_left = f(left);
    double p1 = std::numeric_limits<double>::quiet_NaN();
    double step = h;  // the scan's stride past left
    if (!(f_left > 0)) {
      // A slide shorter than h (an arc barely wider than a point): a finer start.
      double hh = h / 2;
      while (hh > 1e-13 && !(f(p0 + hh) > 0)) hh /= 2;
      if (!(hh > 1e-13)) {
        integral = 0;
        return p0;  // no measurable slide
      }
      left = p0 + hh;
      f_left = f(left);
      step = hh;
    }
    // A slide ends within a period: sigma s(p0 + 2 pi) = -2 pi mu.
    for (int i = 0; i < n + 64; ++i) {
      const double t = left + step, ft = f(t);
      if (ft > 0) {
        left = t;
        f_left = ft;
        step = std::min(h, 2 * step);
        continue;
      }
      std::uintmax_t iters = 200;
      const auto br = boost::math::tools::toms748_solve(
          f, left, t, f_left, ft, [](double lo, double hi) { return hi - lo <= 1e-15; }, iters);
      p1 = (br.first + br.second) / 2;
      break;
    }
    if (std::isnan(p1)) return p1;
    const double d = p1 - p0, ds = std::sin(p1) - std::sin(p0);
    integral = gamma_h * (d * std::cos(p0) - ds) - sg * mu * (d * d / 2 + gamma_v * ds - gamma_v * std::cos(p0) * d);
    return p1;
  };
  // From rest at phi = 0: chains of slides (reversals) from each cone exit to the next
  // stick. The exit phase mod 2 pi and sign fix what follows, so the motion is periodic
  // once an exit repeats: at most two distinct ones.
  struct Start {
    double phase;  // absolute (rad)
    int sign;
    double shift, moving;  // displacement and sliding time before it
    int sticks, reversals;
  };
  Start seen[4];
  int n_seen = 0;
  int sign = 0;
  double phi = next_entry(0.0, sign), shift = 0, moving = 0;
  int sticks = 0, reversals = 0;
  for (int chain = 0; chain < 4; ++chain) {
    for (int k = 0; k < n_seen; ++k) {
      const Start& st = seen[k];
      const double cycle = phi - st.phase;
      if (st.sign == sign && std::abs(detail::wrap_from(cycle, -pi)) < 1e-9) {  // repeats
        r.valid = true;
        r.cycle_periods = int(std::lround(cycle / two_pi));
        r.sticks_per_cycle = sticks - st.sticks;
        r.reversals_per_cycle = reversals - st.reversals;
        r.first_exit = detail::wrap_from(st.phase, 0);
        r.mean_speed = (shift - st.shift) / cycle;
        r.stuck_fraction = 1 - (moving - st.moving) / cycle;
        return r;
      }
    }
    seen[n_seen++] = Start{phi, sign, shift, moving, sticks, reversals};
    // The chain from this exit: slides until the block grips.
    double sg = sign;
    for (int seg = 0;; ++seg) {
      if (seg > 64) return r;  // never grips: permanent sliding, not this regime
      double integral = 0;
      const double p1 = slide(phi, sg, integral);
      if (std::isnan(p1)) return r;
      if (p1 == phi) {  // no measurable slide: it grips at once
        ++sticks;
        break;
      }
      shift += integral;
      moving += p1 - phi;
      phi = p1;
      const double sp = std::sin(phi), g = gamma_h * sp, nn = 1 - gamma_v * sp;
      if (g > mu * nn || g < -mu * nn) {
        sg = g > 0 ? 1 : -1;
        ++reversals;
        continue;
      }
      ++sticks;
      break;
    }
    phi = next_entry(phi, sign);
  }
  return r;
}

}  // namespace gallop::test::conveyor
