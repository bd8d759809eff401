// One advance() of the compliant engine (advance.hpp): setup, the event, consistency and
// flight.
#include "advance.hpp"

#include <algorithm>
#include <cmath>

#include "flight.hpp"
#include "mindlin.hpp"

namespace gallop::compliant {

Advance::Advance(const K& k_, const CompliantOptions& o_, State& state_, const SimTime& horizon_,
                 CarriedTangent* tangent_)
    : k(k_),
      o(o_),
      state(state_),
      horizon(horizon_),
      tangent(tangent_),
      L(k_.length),
      w_unit(k_.length * k_.omega),
      force_unit(k_.mass * k_.length * k_.omega * k_.omega),
      impulse_unit(k_.mass * k_.length * k_.omega),
      surge{&k_, &seg},
      tan(k_, tangent_) {
  x[iY] = state.body.height / L;
  x[iV] = state.body.velocity / w_unit;
  if (k.pitch) {
    x[iP] = state.body.pitch * k.lever_ref / L;
    x[iQ] = state.body.pitch_rate * k.lever_ref / w_unit;
  }
  for (int i = 0; i < k.feet; ++i) {
    on[i] = state.contact[i] == FootContact::stuck;
    w[i] = on[i] ? std::max(state.approach_speed[i] / w_unit, k.min_w) : 0.0;
  }
  anchor = state.time;
  if (k.mindlin) {
    x[iX] = state.body.surge / L;
    x[iU] = state.body.surge_velocity / w_unit;
    for (int i = 0; i < k.feet; ++i) {
      slide[i] = on[i] ? state.slip[i] : 0;
      x[iD(i)] = on[i] ? state.tangential_displacement[i] / L : 0.0;
    }
  }
  seg = make_segment(k, anchor.phase, on, w, slide);
  for (int i = 0; i < k.feet && k.mindlin; ++i)  // the state integrates D = delta - h (rhs.hpp)
    if (on[i]) x[iD(i)] = spring_state(seg, x[iD(i)], i, 0.0, 1.0);
  t_h = horizon.phase_since(anchor);
  friction = k.friction > 0 && !k.mindlin;
  surge.x = state.body.surge / L;
  surge.v = state.body.surge_velocity / w_unit;
  surge.slip = state.slip;
  if (friction) surge.decide(x, 0.0);
  std::copy(on, on + max_feet, on_at_start);

  top = top_period = top_window = x[iY];
  for (int i = 0; i < k.feet; ++i) sample_d[i] = indentation(x, i, 0.0, 1.0);
}

bool Advance::any_on() const {
  return std::any_of(on, on + k.feet, [](bool b) { return b; });
}

Event Advance::emit(EventKind kind, int foot, double t, const Vec& xe) {
  Event ev;
  ev.kind = kind;
  ev.foot = foot;
  const double sn = std::sin(t), cs = std::cos(t);
  sample_to(t, xe, sn, cs);
  ev.max_height = top * L;
  for (int i = 0; i < k.feet; ++i) {
    ev.indentation_time[i] = sunk[i] * L / k.omega;
    ev.rate_before[i] = rate_of(k, seg, xe, i, sn, cs) * w_unit;
    ev.impulse[i] = xe[iJ(i)] * impulse_unit;
    peak[i] = std::max(peak[i], force_of(k, seg, xe, i, sn, cs));
    ev.peak_force[i] = peak[i] * force_unit;
  }
  tan.saltation(k, seg, kind, foot, xe, sn, cs);
  if (k.mindlin && foot >= 0) {  // an onset starts unloaded; a release resets the spring
    slide[foot] = kind == EventKind::impact ? onset_mode(k, seg, xe, foot, sn, cs).slide : std::int8_t{0};
  }
  if (foot >= 0) {
    ev.velocity_before = ev.velocity_after = ev.rate_before[foot];
    if (kind == EventKind::impact) {
      on[foot] = true;
      w[foot] = std::max(-rate_of(k, seg, xe, foot, sn, cs), k.min_w);
    } else if (kind == EventKind::liftoff) {
      on[foot] = false;
      w[foot] = 0;
    }
  }
  store_state(kind, t, xe, sn, cs, ev);
  if (tangent) tan.store(*tangent);
  ev.time = state.time;
  ev.state = state;
  return ev;
}

// The caller's state just after the event (and the slip times, which need its old time).
void Advance::store_state(EventKind kind, double t, const Vec& xe, double sn, double cs, Event& ev) {
  const SimTime event_time = (kind == EventKind::horizon && t == t_h) ? horizon : anchor.shifted(t);
  if (!friction)  // frictionless feet slide all the time they are down (as the rigid engine says)
    for (int i = 0; i < k.feet; ++i) ev.slip_time[i] = on_at_start[i] ? event_time.seconds_since(state.time, k.omega) : 0;
  const double elapsed = event_time.seconds_since(state.time, k.omega);
  state.time = event_time;
  if (k.mindlin) {
    state.body.surge = xe[iX] * L;
    state.body.surge_velocity = xe[iU] * w_unit;
    for (int i = 0; i < max_feet; ++i) {
      const bool fo = i < k.feet && on[i];
      state.slip[i] = fo ? slide[i] : 0;
      // the foot of an onset or a release has no displacement yet, or none left
      state.tangential_displacement[i] = fo && !(ev.foot == i) ? tangential_displacement(k, seg, xe, i, sn, cs) * L : 0.0;
      if (i < k.feet) ev.slip_time[i] = xe[iS(i)] / k.omega;
    }
  } else if (!friction) {
    // no tangential force: the load alone, X'' = -F/m, in closed form over the advance
    const double a = -k.load * L * k.omega * k.omega;
    state.body.surge += elapsed * (state.body.surge_velocity + 0.5 * a * elapsed);
    state.body.surge_velocity += a * elapsed;
    for (int i = 0; i < max_feet; ++i) state.slip[i] = 0;
  } else {
    state.body.surge = surge.position(xe, t, sn, cs) * L;
    state.body.surge_velocity = surge.rate(xe, t, sn, cs) * w_unit;
    for (int i = 0; i < max_feet; ++i) {
      state.slip[i] = i < k.feet && on[i] && friction ? surge.slip[i] : 0;
      if (i < k.feet && friction) ev.slip_time[i] = surge.slid[i] / k.omega;
    }
  }
  state.body.height = xe[iY] * L;
  state.body.velocity = xe[iV] * w_unit;
  if (k.pitch) {
    state.body.pitch = xe[iP] * L / k.lever_ref;
    state.body.pitch_rate = xe[iQ] * w_unit / k.lever_ref;
  }
  for (int i = 0; i < max_feet; ++i) {
    const bool fo = i < k.feet && on[i];
    state.contact[i] = fo ? FootContact::stuck : FootContact::free;
    state.approach_speed[i] = fo ? w[i] * w_unit : 0.0;
  }
}

std::optional<Event> Advance::resolve_inconsistency() {
  for (int i = 0; i < k.feet; ++i) {
    const double g = gap_of(k, seg, x, i, 0.0, 1.0), r = rate_of(k, seg, x, i, 0.0, 1.0);
    if (!on[i] && ((g <= k.gap_tol && r < 0) || g < -k.gap_tol)) return emit(EventKind::impact, i, 0.0, x);
    if (on[i] && ((g >= -k.gap_tol && r > 0) || g > k.gap_tol)) return emit(EventKind::liftoff, i, 0.0, x);
  }
  return std::nullopt;
}

Event Advance::flight() {
  double best = t_h;
  int foot = -1;
  for (int i = 0; i < k.feet; ++i)
    if (auto r = flight_onset(k, seg, x, i, best)) {
      if (*r < best || foot < 0) { best = *r; foot = i; }
    }
  const Vec xe = flight_state(k, x, best);
  tan.flight(best);
  return emit(foot >= 0 ? EventKind::impact : EventKind::horizon, foot, best, xe);
}

}  // namespace gallop::compliant
