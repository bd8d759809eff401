// The rigid engine's chattering tails (chatter_tail.hpp).
#include "chatter_tail.hpp"

#include <algorithm>
#include <optional>

#include "contact_resolution.hpp"
#include "gallop/motion/phase_sincos.hpp"
#include "stick_slip.hpp"

namespace gallop::rigid {
namespace {

// Impacts summed into a chatter tail: bounces until a flight is shorter than the time
// resolution of SimTime (the series itself is infinite).
constexpr double sim_time_resolution = 1e-15;  // rad: a phase in [0, 2 pi) resolves ~1e-15
int chatter_count(double flight, double e, double omega) {
  if (!(e > 0)) return 1;
  double res = sim_time_resolution / omega;
  if (!(flight > res)) return 1;
  double nb = std::log(res / flight) / std::log(e);
  return static_cast<int>(std::min(1e9, std::ceil(nb) + 1));
}

}  // namespace

std::optional<Event> chatter_tail(const Konst& k, State& st, const Configuration& c, double T, double sp0, double cp0) {
  const int n = k.sys.feet;
  const unsigned S = c.stuck;
  const double Phi0 = st.time.phase;
  // Chattering: a foot that just bounced with a tiny rate into a gap accelerating back
  // towards the floor; sum the geometric series of bounces to its accumulation point.
  for (int i = 0; i < n; ++i) {
    if (!has(c.rising, i)) continue;
    const Harmonic& F = k.tab.accel[k.mode(S)][i];  // gap_accel(k.sys, S, fS, i)
    double a = F.c0 + F.s * sp0 + F.c * cp0;
    if (!(a < 0)) continue;
    double flight = 2 * c.rate[i] / -a;
    double e = k.sys.restitution;
    double tail = flight / (1 - e);
    double jerk = k.tab.jerk[k.mode(S)][i];  // bound on |g'''|
    // The velocity criterion alone is not enough: with a tiny |a| (near a zero of the
    // contact force) the tail would span a large part of a period, over which a can change
    // sign and the foot truly lift off. Below chatter_velocity it still must be short.
    bool summable = jerk * tail <= k.opt.chatter_tolerance * -a ||
                    (c.rate[i] <= k.opt.chatter_velocity && tail * k.sys.omega <= k.opt.chatter_tail_phase);
    if (!summable || !(tail < T)) continue;
    unsigned A0 = S | bit(i);
    const Forces& f0 = stuck_forces(k, A0);
    if (!f0.ok) continue;
    BodyState b = st.body;
    project(k, b, A0, sp0, cp0, true);
    Mode m0 = make_mode(k, A0, f0, b, sp0, cp0);
    bool clear = true;
    for (int j = 0; j < n && clear; ++j)
      if (!has(A0, j))
        clear = !(search_gap(k, m0, j, c.start[j], Phi0, tail, gap_resolution(k, b, j),
                             gap_motion(k, m0, j, Phi0), sp0, cp0) <=
                  tail);
    if (!clear) continue;
    SimTime t1 = st.time.advanced(tail, k.sys.omega);
    double sp1, cp1;
    phase_sincos(t1.phase, sp1, cp1);
    eval_body(k, m0, tail, sp1, cp1, b);
    unsigned A = stuck_set(k, A0, t1.phase);
    if (!has(A, i)) continue;
    Event ev;
    ev.rate_before[i] = -c.rate[i];
    for (int j = 0; j < n; ++j)
      if (j != i) ev.rate_before[j] = k.sys.gap_rate(b, j, sp1, cp1);
    // The tail's friction as that of persistent contact over it, with foot i's force
    // scaled so that it delivers the tail's own normal impulse m_eff v (1 + e) / (1 - e)
    // (the bounces' sum) rather than its integral 2 m_eff v / (1 - e): the projection
    // above already took the rebound's m_eff v out of the body.
    Forces ff = f0;
    {
      const Harmonic& N = f0.N[i];
      const double delivered = N.integral(k.sys.omega, tail * k.sys.omega, sp0, cp0, sp1, cp1);
      const double scale = delivered > 0 ? 1 - k.sys.effective_mass(i) * c.rate[i] / delivered : 1.0;
      ff.N[i].c0 *= scale, ff.N[i].s *= scale, ff.N[i].c *= scale;
    }
    {
      // Coupled, with theta' held at its value over the tail: the slip is X' + d theta' + h',
      // so friction.hpp's law runs on X' + d theta' (the feet share one depth d).
      const double turn = k.sys.coupled ? k.sys.depth[0] * st.body.pitch_rate : 0.0;
      State tail_state = st;
      if (k.sys.coupled) tail_state.body.surge_velocity += turn, tail_state.body.pitch_rate = 0;
      surge_over(k, A0, ff, tail_state, tail, ev.slip_time, true);
      st.slip = tail_state.slip;
      b.surge = tail_state.body.surge - turn * tail;
      b.surge_velocity = tail_state.body.surge_velocity - turn;
    }
    st.time = t1;
    st.body = b;
    snap(k, st.body, A0, A, sp1, cp1);
    for (int j = 0; j < n; ++j)
      if (has(A0, j)) st.contact[static_cast<size_t>(j)] = has(A, j) ? FootContact::stuck : FootContact::free;
    release_slip(st, n);
    ev.kind = EventKind::stick;
    ev.foot = i;
    ev.velocity_before = -c.rate[i];
    ev.velocity_after = 0;
    ev.chatter_impacts = chatter_count(flight, e, k.sys.omega);
    ev.time = st.time;
    ev.state = st;
    return ev;
  }
  return std::nullopt;
}

}  // namespace gallop::rigid
