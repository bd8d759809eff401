#include "gallop/analysis/flight_clearance.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gallop {
namespace {

constexpr int samples_per_period = 32;
constexpr long max_samples = 200000;  // per stretch

// Foot i's gap over a flight from body state b at drive phase phase0, t seconds in.
struct FlightGap {
  const ContactSystem& sys;
  BodyState b;
  double phase0;
  int i;
  double at(double t) const {
    const double p = phase0 + sys.omega * t;
    return b.height + b.velocity * t - 0.5 * sys.gravity * t * t + sys.lever[i] * (b.pitch + b.pitch_rate * t) +
           sys.foot_position(i, std::sin(p), std::cos(p));
  }
  double rate(double t) const {
    const double p = phase0 + sys.omega * t;
    return b.velocity - sys.gravity * t + sys.lever[i] * b.pitch_rate + sys.foot_velocity(i, std::sin(p), std::cos(p));
  }
};

// The smallest interior minimum of g over [ta, tb] (sampled, then bisected on g').
double stretch_minimum(const FlightGap& g, double ta, double tb, double dt) {
  double best = std::numeric_limits<double>::infinity();
  if (!(tb > ta)) return best;
  const long n = std::min<long>(max_samples, static_cast<long>(std::ceil((tb - ta) / dt)) + 1);
  const double h = (tb - ta) / static_cast<double>(n);
  double t0 = ta, r0 = g.rate(ta);
  for (long k = 1; k <= n; ++k) {
    const double t1 = ta + h * static_cast<double>(k), r1 = g.rate(t1);
    if (r0 < 0 && r1 >= 0) {
      double lo = t0, hi = t1;
      for (int it = 0; it < 60 && hi - lo > 1e-15 * std::max(1.0, hi); ++it) {
        const double mid = 0.5 * (lo + hi);
        (g.rate(mid) < 0 ? lo : hi) = mid;
      }
      best = std::min(best, g.at(0.5 * (lo + hi)));
    }
    t0 = t1;
    r0 = r1;
  }
  return best;
}

}  // namespace

template <ContactEngine Engine>
Clearance flight_clearance(const Engine& engine, const TangentModel& model, int foot, const SectionState& z,
                           int impacts, std::int64_t max_events) {
  Clearance out;
  const ContactSystem& sys = engine.system();
  State st = section_to_state(model, foot, z);
  const SimTime horizon{st.time.cycle + 1'000'000'000LL, st.time.phase};
  const double dt = 2 * std::numbers::pi / (sys.omega * samples_per_period);
  const double unit = sys.gravity / (sys.omega * sys.omega);
  int count = 0;
  for (std::int64_t n = 0; n < max_events && count < impacts; ++n) {
    const State before = st;
    const Event ev = engine.advance(st, horizon);
    if (ev.kind == EventKind::horizon) return out;
    if (sys.stuck_set(before) == 0) {
      const double span = ev.time.seconds_since(before.time, sys.omega);
      for (int i = 0; i < sys.feet; ++i) {
        const FlightGap g{sys, before.body, before.time.phase, i};
        // Within reach: Y + r theta <= A_i + reach, reach = 2 A_i + 4 g / omega^2, where
        // -g/2 t^2 + (V + r W) t + (Y0 + r theta0 - A_i - reach) <= 0: the two ends.
        const double reach = 2 * sys.amplitude[i] + 4 * unit;
        const double a = -0.5 * sys.gravity, b = before.body.velocity + sys.lever[i] * before.body.pitch_rate;
        const double c = before.body.height + sys.lever[i] * before.body.pitch - sys.amplitude[i] - reach;
        const double disc = b * b - 4 * a * c;
        double m = std::numeric_limits<double>::infinity();
        if (disc <= 0) {
          m = stretch_minimum(g, 0, span, dt);  // always within reach
        } else {
          const double r1 = (-b + std::sqrt(disc)) / (2 * a), r2 = (-b - std::sqrt(disc)) / (2 * a);
          const double t_a = std::min(r1, r2), t_b = std::max(r1, r2);
          m = std::min(stretch_minimum(g, 0, std::min(t_a, span), dt), stretch_minimum(g, std::max(t_b, 0.0), span, dt));
        }
        if (m / unit < out.gap) {
          out.gap = m / unit;
          out.foot = i;
        }
      }
    }
    if (ev.kind == EventKind::impact) ++count;
  }
  out.ok = count == impacts;
  return out;
}

template Clearance flight_clearance(const RigidEngine&, const TangentModel&, int, const SectionState&, int,
                                    std::int64_t);

}  // namespace gallop
