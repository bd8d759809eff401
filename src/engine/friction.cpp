// Coulomb friction and the surge of a heave-only rigid body (friction.hpp, model.md s.7).
#include "gallop/engine/friction.hpp"
#include "gallop/engine/foot_mask.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "gallop/design/errors.hpp"
#include "gallop/engine/laws/coulomb.hpp"
#include "gallop/motion/motion.hpp"
#include "gallop/motion/phase_sincos.hpp"
#include "harmonic_arc.hpp"

namespace gallop {
namespace {


struct Context {
  const ContactSystem& sys;
  const FrictionResolution& res;
  unsigned stuck;
  const std::array<Harmonic, max_feet>& normal;
};

// The tangential force foot g must carry to grip (X'' = -h_g''), the other stuck feet
// sliding as `slip` says, against the load F: F_g = -m h_g'' + mu sum_j sigma_j N_j + F.
Harmonic grip_force(const Context& k, int g, const std::array<std::int8_t, max_feet>& slip) {
  const double mw2 = k.sys.mass * k.sys.omega * k.sys.omega;
  Harmonic F{k.sys.load, mw2 * k.sys.ts[g], mw2 * k.sys.tc[g]};
  for (int j = 0; j < k.sys.feet; ++j)
    if (j != g && has(k.stuck, j)) F.axpy(k.sys.friction * slip[j], k.normal[j]);
  return F;
}
// The cone's two margins mu N_g + F_g (>= 0) and mu N_g - F_g (>= 0) as arcs.
struct Cone {
  detail::Arc plus, minus;
};
// Two feet whose tips move alike (zero drive, or identical feet) grip together, on the
// joint cone of both normal forces.
bool same_tips(const ContactSystem& sys) {
  return sys.feet == 2 && sys.ts[0] == sys.ts[1] && sys.tc[0] == sys.tc[1];
}
Cone cone(const Context& k, int g, const std::array<std::int8_t, max_feet>& slip) {
  const Harmonic F = grip_force(k, g, slip);
  Harmonic plus{}, minus{};
  for (int j = 0; j < k.sys.feet; ++j)
    if (has(k.stuck, j) && (j == g || (slip[j] == 0 && same_tips(k.sys)))) {
      plus.axpy(k.sys.friction, k.normal[j]);
      minus.axpy(k.sys.friction, k.normal[j]);
    }
  plus.axpy(1.0, F);
  minus.axpy(-1.0, F);
  return Cone{detail::make_arc_remembered(plus.c0, plus.s, plus.c, k.res.arc_min),
              detail::make_arc_remembered(minus.c0, minus.s, minus.c, k.res.arc_min)};
}
// The feet's states at the current instant (laws/coulomb.hpp), the cones as arcs.
void decide(const Context& k, const BodyState& b, double Phi, double sp, double cp,
            std::array<std::int8_t, max_feet>& slip) {
  const ContactSystem& sys = k.sys;
  ContactSlips at;
  at.feet = sys.feet;
  at.stuck = k.stuck;
  for (int i = 0; i < sys.feet; ++i)
    if (has(k.stuck, i)) at.slip[i] = sys.slip_velocity(b, i, sp, cp);
  if (sys.feet == 2) {
    const double w2 = sys.omega * sys.omega;
    at.parting = -w2 * ((sys.ts[1] - sys.ts[0]) * sp + (sys.tc[1] - sys.tc[0]) * cp);
  }
  at.same_tips = same_tips(sys);
  const auto verdict = [&](int g, const SlipPattern& pattern) {
    const Cone c = cone(k, g, pattern);
    return ConeVerdict{!detail::nonpos_now(c.plus, Phi, k.res.arc_eps), !detail::nonpos_now(c.minus, Phi, k.res.arc_eps)};
  };
  CoulombLaw(k.res.slip_tolerance).decide(at, slip, verdict);
}

// A function of tau as a Motion: c0 + c1 tau + S sin Phi + C cos Phi, times sign.
Motion motion_of(double c0, double c1, double S, double C, double sign, double Phi0, double w) {
  Motion f;
  f.c0 = sign * c0;
  f.c1 = sign * c1;
  f.omega = w;
  f.amp = std::hypot(S, C);
  f.phase = Phi0 + std::atan2(sign * C, sign * S);
  return f;
}

// The surge over `left` seconds from `now`, friction event by friction event.
void advance_events(const Context& k, SimTime now, double left, BodyState& b, std::array<std::int8_t, max_feet>& slip,
                    std::array<double, max_feet>& slip_time) {
  const ContactSystem& sys = k.sys;
  const double w = sys.omega;
  int stalls = 0;
  while (left > 0) {
    const double Phi = now.phase;
    double sp, cp;
    phase_sincos(Phi, sp, cp);
    decide(k, b, Phi, sp, cp, slip);
    int grip = -1;
    for (int i = 0; i < sys.feet && grip < 0; ++i)
      if (has(k.stuck, i) && slip[i] == 0) grip = i;

    RootOptions ro;
    ro.time_tolerance = k.res.root_time_tol;
    double dt = left;
    int zero_foot = -1;   // a sliding foot whose slip reaches zero at dt
    bool cone_end = false;
    std::int8_t breakaway = 0;
    if (grip >= 0) {
      const Cone c = cone(k, grip, slip);
      const double tp = detail::time_to_nonpos(c.plus, Phi, k.res.arc_eps, w);
      const double tm = detail::time_to_nonpos(c.minus, Phi, k.res.arc_eps, w);
      if (std::min(tp, tm) < dt) dt = std::min(tp, tm), cone_end = true, breakaway = tm <= tp ? -1 : 1;
      for (int j = 0; j < sys.feet; ++j) {
        if (j == grip || !has(k.stuck, j) || slip[j] == 0) continue;
        // s_j = h_j' - h_g' while g grips
        const double S = -w * (sys.tc[j] - sys.tc[grip]), C = w * (sys.ts[j] - sys.ts[grip]);
        const Motion f = motion_of(0, 0, S, C, slip[j], Phi, w);
        const auto r = first_root(f, 0, dt, f.value(0) <= k.res.slip_tolerance, ro);
        if (r && *r < dt) dt = *r, zero_foot = j, cone_end = false;
      }
      const SimTime t1 = now.advanced(dt, w);
      double sp1, cp1;
      phase_sincos(t1.phase, sp1, cp1);
      b.surge -= sys.tip_position(grip, sp1, cp1) - sys.tip_position(grip, sp, cp);
      b.surge_velocity = -sys.tip_velocity(grip, sp1, cp1);
      for (int j = 0; j < sys.feet; ++j)
        if (has(k.stuck, j) && slip[j] != 0) slip_time[j] += dt;
      if (cone_end)
        for (int j = 0; j < sys.feet; ++j)
          if (has(k.stuck, j) && slip[j] == 0) slip[j] = breakaway;
      if (zero_foot >= 0) slip[zero_foot] = 0;  // decided next: it slides the other way (one grip at a time)
      now = t1;
    } else {
      Harmonic acc{-sys.load * sys.inv_mass};
      for (int i = 0; i < sys.feet; ++i)
        if (has(k.stuck, i)) acc.axpy(-sys.friction * sys.inv_mass * slip[i], k.normal[i]);
      const Harmonic X = integrated_twice(acc, b.surge, b.surge_velocity, sp, cp, w);
      for (int i = 0; i < sys.feet; ++i) {
        if (!has(k.stuck, i)) continue;
        // s_i = X' + h_i': X' = X.c1 + 2 X.c2 tau + w (X.s cos Phi - X.c sin Phi)
        const double S = -w * X.c - w * sys.tc[i], C = w * X.s + w * sys.ts[i];
        Motion f = motion_of(X.c1, 2 * X.c2, S, C, slip[i], Phi, w);
        std::optional<double> r;
        if (f.value(0) > k.res.slip_tolerance) {
          r = first_root(f, 0, dt, false, ro);
        } else {
          // sliding starts at zero slip: after a reversal its rate is non-zero (order 1);
          // at a breakaway from grip the rate is zero too (order 2)
          const double accel_scale = sys.friction * sys.gravity + w * w * std::hypot(sys.ts[i], sys.tc[i]);
          ro.root_order = f.derivative(0) > 1e-9 * accel_scale ? 1 : 2;
          r = first_root(f, 0, dt, true, ro);  // the known root at tau = 0
          ro.root_order = 1;
        }
        if (r && *r < dt) dt = *r, zero_foot = i;
      }
      const SimTime t1 = now.advanced(dt, w);
      double sp1, cp1;
      phase_sincos(t1.phase, sp1, cp1);
      b.surge = X.at(dt, sp1, cp1);
      b.surge_velocity = X.rate(dt, sp1, cp1, w);
      for (int i = 0; i < sys.feet; ++i)
        if (has(k.stuck, i)) slip_time[i] += dt;
      if (zero_foot >= 0) {
        b.surge_velocity = -sys.tip_velocity(zero_foot, sp1, cp1);  // exactly zero slip
        slip[zero_foot] = 0;  // grips if the cone holds, else reverses (decide)
      }
      now = t1;
    }
    if (dt > 0) {
      stalls = 0;
    } else if (++stalls > 8) {
      throw NumericalError("friction: no progress at drive phase " + std::to_string(now.phase) +
                           " rad (a stick-slip decision that does not advance time)");
    }
    left -= dt;
  }
}

}  // namespace

void advance_surge(const ContactSystem& sys, const FrictionResolution& res, unsigned stuck,
                   const std::array<Harmonic, max_feet>& normal, const SimTime& start, double duration, BodyState& b,
                   std::array<std::int8_t, max_feet>& slip, std::array<double, max_feet>& slip_time) {
  if (!(duration > 0)) return;
  if (stuck == 0 || sys.friction == 0) {  // no tangential force: the load alone, X'' = -F/m
    const double a = -sys.load * sys.inv_mass;
    b.surge += duration * (b.surge_velocity + 0.5 * a * duration);
    b.surge_velocity += a * duration;
    for (int i = 0; i < sys.feet; ++i)
      if (has(stuck, i)) slip_time[i] += duration;  // frictionless feet slide
    return;
  }
  const Context k{sys, res, stuck, normal};
  const double period = 2 * std::numbers::pi / sys.omega;
  constexpr double whole_periods_before_skip = 64;
  if (duration <= whole_periods_before_skip * period) {
    advance_events(k, start, duration, b, slip, slip_time);
    return;
  }
  // A long persistent contact: period by period until the surge repeats, then the whole
  // periods left at once (the stuck set, and so the forcing, is periodic here).
  SimTime now = start;
  double left = duration;
  while (left > 2 * period) {
    const BodyState before = b;
    const auto slip_before = slip;
    const auto time_before = slip_time;
    advance_events(k, now, period, b, slip, slip_time);
    now = SimTime{now.cycle + 1, now.phase};
    left -= period;
    const double tol = std::max(res.slip_tolerance, 8 * std::numeric_limits<double>::epsilon() * std::fabs(b.surge_velocity));
    if (slip == slip_before && std::fabs(b.surge_velocity - before.surge_velocity) <= tol) {
      const double n = std::floor(left / period) - 1;
      if (n > 0) {
        b.surge += n * (b.surge - before.surge);
        for (int i = 0; i < sys.feet; ++i) slip_time[i] += n * (slip_time[i] - time_before[i]);
        now = SimTime{now.cycle + static_cast<std::int64_t>(n), now.phase};
        left -= n * period;
      }
      break;
    }
  }
  advance_events(k, now, left, b, slip, slip_time);
}

void apply_friction_impulse(const ContactSystem& sys, const std::array<double, max_feet>& normal_impulse, double sp,
                            double cp, double slip_tolerance, BodyState& b) {
  if (sys.friction == 0) return;
  // The impact process in the normal impulse p in [0, 1] (each foot's normal impulse
  // grows as p P_i): dX'/dp = -(mu/m) sum_i P_i sign(s_i), a foot at zero slip taking
  // whatever part of its cone mu P_i keeps it there. Piecewise linear in p: at most one
  // breakpoint per foot.
  std::array<double, max_feet> s{}, cap{};
  std::array<int, max_feet> dir{};  // +1 / -1 sliding, 0 held at zero slip
  for (int i = 0; i < sys.feet; ++i) {
    s[i] = sys.slip_velocity(b, i, sp, cp);
    cap[i] = normal_impulse[i] > 0 ? sys.friction * normal_impulse[i] * sys.inv_mass : 0.0;  // m/s per unit p
    dir[i] = std::fabs(s[i]) <= slip_tolerance ? 0 : (s[i] > 0 ? 1 : -1);
  }
  double dv = 0, p_left = 1;
  for (int pass = 0; pass <= 2 * max_feet && p_left > 0; ++pass) {
    double rate = 0, hold = 0;
    for (int i = 0; i < sys.feet; ++i) {
      if (!(cap[i] > 0)) continue;
      if (dir[i] == 0) hold += cap[i];
      else rate -= cap[i] * dir[i];
    }
    if (std::fabs(rate) <= hold) break;  // the zero-slip feet hold: the slips stay where they are
    rate -= std::copysign(hold, rate);
    for (int i = 0; i < sys.feet; ++i)
      if (cap[i] > 0 && dir[i] == 0) dir[i] = rate > 0 ? 1 : -1;  // dragged off zero slip
    double dp = p_left;
    int reached = -1;
    for (int i = 0; i < sys.feet; ++i) {
      if (!(cap[i] > 0) || dir[i] * rate >= 0) continue;  // moving away from zero slip
      const double p = std::fabs(s[i] + dv) / std::fabs(rate);
      if (p < dp) dp = p, reached = i;
    }
    dv += rate * dp;
    p_left -= dp;
    if (reached >= 0) {
      dv = -s[reached];  // exactly zero slip
      dir[reached] = 0;
    }
  }
  b.surge_velocity += dv;
}

}  // namespace gallop
