// The event-driven rigid-contact engine (rigid_engine.hpp, model.md s.3, s.6,
// docs/rigid_engine.md): between two events the stuck set is fixed and everything is closed
// form; advance_once dispatches over the phases in this folder: the contact configuration
// and its problems at an instant (contact_resolution), chattering tails (chatter_tail), the
// next lift-off or contact (flight_search), friction at the stuck feet (stick_slip) and,
// coupled, the tangents carried (tangent_carry).
#include "gallop/engine/rigid_engine.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>

#include "chatter_tail.hpp"
#include "contact_resolution.hpp"
#include "flight_search.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/motion/phase_sincos.hpp"
#include "modes.hpp"
#include "stick_slip.hpp"
#include "tangent_carry.hpp"

namespace gallop {
namespace rigid {
namespace {

// The free feet whose first contact is the event's or simultaneous with it.
unsigned hit_feet(const Konst& k, const NextEvent& next) {
  unsigned hit = 0;
  for (int j = 0; j < k.sys.feet; ++j)
    if (next.hit[j] <= next.time + k.simultaneous_dt) hit |= bit(j);
  return hit;
}

// The interval's end: the horizon, a lift-off or a contact (resolved), after `next.time`
// seconds of mode m.
Event end_interval(const Konst& k, State& st, const Mode& m, const Forces& fS, const NextEvent& next,
                   const SimTime& horizon, double T, double sp0, double cp0) {
  const unsigned S = m.stuck;
  const double Phi0 = st.time.phase;
  if (!(next.time <= T)) {
    // Nothing before the horizon.
    double sp1, cp1;
    phase_sincos(horizon.phase, sp1, cp1);
    Event ev;
    surge_over(k, S, fS, st, T, ev.slip_time);
    if (k.sys.coupled) account_mode(k, m, Phi0, sp0, cp0, T, sp1, cp1, ev);
    st.time = horizon;
    eval_body(k, m, T, sp1, cp1, st.body);
    snap(k, st.body, S, S, sp1, cp1);
    fill_rates(k, st.body, sp1, cp1, ev);
    ev.time = st.time;
    ev.state = st;
    return ev;
  }

  SimTime t1 = st.time.advanced(next.time, k.sys.omega);
  double sp1, cp1;
  phase_sincos(t1.phase, sp1, cp1);
  std::array<double, max_feet> slip_time{};
  surge_over(k, S, fS, st, next.time, slip_time);
  if (!next.liftoff && !k.sys.coupled) {  // the commonest end: a contact, no sustained forces to carry
    st.time = t1;
    eval_body(k, m, next.time, sp1, cp1, st.body);
    Event ev = resolve_contact(k, st, hit_feet(k, next), next.foot, sp1, cp1);
    ev.slip_time = slip_time;
    return ev;
  }
  Event sustained;  // coupled: the interval's forces and pitch
  if (k.sys.coupled) account_mode(k, m, Phi0, sp0, cp0, next.time, sp1, cp1, sustained);
  st.time = t1;
  eval_body(k, m, next.time, sp1, cp1, st.body);
  if (next.liftoff) {
    Event ev;
    ev.slip_time = slip_time;
    ev.sustained_impulse = sustained.sustained_impulse, ev.peak_force = sustained.peak_force;
    ev.max_pitch = sustained.max_pitch;
    snap(k, st.body, S, S, sp1, cp1);
    fill_rates(k, st.body, sp1, cp1, ev);
    st.contact[static_cast<size_t>(next.foot)] = FootContact::free;
    st.slip[static_cast<size_t>(next.foot)] = 0;
    ev.kind = EventKind::liftoff;
    ev.foot = next.foot;
    ev.velocity_before = ev.rate_before[next.foot];
    ev.velocity_after = ev.velocity_before;
    ev.time = st.time;
    ev.state = st;
    return ev;
  }
  Event ev = resolve_contact(k, st, hit_feet(k, next), next.foot, sp1, cp1);
  ev.slip_time = slip_time;
  ev.sustained_impulse = sustained.sustained_impulse, ev.peak_force = sustained.peak_force;
  ev.max_pitch = sustained.max_pitch;
  return ev;
}

// One interval of the engine: its event, or (coupled friction) a slip reaching zero or a
// grip ending first, after which `friction_event` is set and the state is left there.
Event advance_once(Konst& k, State& st, const SimTime& horizon, bool& friction_event) {
  const int n = k.sys.feet;
  double T = horizon.seconds_since(st.time, k.sys.omega);
  const double Phi0 = st.time.phase;
  double sp0, cp0;
  phase_sincos(Phi0, sp0, cp0);

  if (!(T > 0)) {
    Event ev;
    fill_rates(k, st.body, sp0, cp0, ev);
    ev.time = st.time;
    ev.state = st;
    return ev;
  }

  // The contact configuration now.
  const Configuration c = configuration(k, st, sp0, cp0);
  const unsigned S = c.stuck;
  if (k.sys.coupled) decide_slips(k, st, Phi0, sp0, cp0);

  // A free foot on the floor and moving into it: impact now.
  if (c.approaching) return resolve_contact(k, st, c.approaching | c.resting | c.rising, lowest(c.approaching), sp0, cp0);

  // Stuck feet's forces; zero-rate feet: who sticks, who separates.
  const Forces& fS = stuck_forces(k, S);
  std::array<Arc, max_feet> arcS{};
  bool release = false;
  for (int i = 0; i < n; ++i)
    if (has(S, i)) {
      arcS[i] = k.tab.force_arc[k.mode(S)][i];
      release = release || nonpos_now(arcS[i], Phi0, k.opt.arc_phase_tolerance);
    }
  if (c.resting || release) {
    unsigned C = S | c.resting;
    unsigned A = stuck_set(k, C, Phi0);
    if (A != S) return change_contacts(k, st, S, C, A, sp0, cp0);
  }

  if (std::optional<Event> tail = chatter_tail(k, st, c, T, sp0, cp0)) return *tail;

  // The next event: first lift-off of a stuck foot, first contact of a free foot; coupled,
  // a slip zero or a grip's end before it.
  Mode m = make_mode(k, S, fS, st.body, sp0, cp0);
  const NextEvent next = next_event(k, st, c, m, arcS, T, sp0, cp0);
  if (k.sys.coupled && S != 0) {
    Event ev;
    if (friction_event_first(k, st, m, fS, next.time, T, sp0, cp0, ev)) {
      friction_event = true;
      return ev;
    }
  }
  return end_interval(k, st, m, fS, next, horizon, T, sp0, cp0);
}

// Coupled friction: slip zeros and grip ends change the forces, so they end intervals;
// they are not section points, so they stay inside one advance (their sliding time
// carried to the event that ends it). With `tangent`, its columns are carried along.
Event advance_coupled(Konst& k, State& st, const SimTime& horizon, CarriedTangent* tangent, double rate_tol) {
  const ContactSystem& system = k.sys;
  bool friction_event = false;
  std::array<double, max_feet> slip_time{}, sustained{}, peak{};
  double max_pitch = std::numeric_limits<double>::quiet_NaN();
  // A long persistent contact repeats its stick-slip cycle every period once the gait
  // has settled: a friction event that finds the state of one a period earlier (same
  // phase, contacts, slips and body state, X' to rounding) skips the whole periods left
  // but one at once, as friction.hpp does heave-only (the motion is periodic there, and
  // that period held friction events only). Carried tangents cannot follow the skip.
  struct Mark {
    State state;
    std::array<double, max_feet> slip_time, sustained;
  };
  std::array<Mark, 8> marks{};
  int nmarks = 0, next_mark = 0;
  bool skipped = false;
  int stalls = 0;
  const double period = 2 * pi / system.omega;
  for (;;) {
    const State before = st;
    friction_event = false;
    Event ev = advance_once(k, st, horizon, friction_event);
    if (tangent && tangent->valid) carry(k, before, ev, st, friction_event, *tangent);
    for (int i = 0; i < system.feet; ++i) {
      slip_time[i] += ev.slip_time[i];
      sustained[i] += ev.sustained_impulse[i];
      peak[i] = std::max(peak[i], ev.peak_force[i]);
    }
    if (!std::isnan(ev.max_pitch)) max_pitch = std::isnan(max_pitch) ? ev.max_pitch : std::max(max_pitch, ev.max_pitch);
    if (!friction_event) {
      ev.slip_time = slip_time;
      ev.sustained_impulse = sustained;
      ev.peak_force = peak;
      ev.max_pitch = max_pitch;
      return ev;
    }
    stalls = st.time.cycle == before.time.cycle && st.time.phase == before.time.phase ? stalls + 1 : 0;
    if (stalls > 8)
      throw NumericalError("rigid engine: a stick-slip decision that does not advance time, at drive phase " +
                           std::to_string(st.time.phase) + " rad");
    if (skipped) continue;
    for (int m = 0; m < nmarks; ++m) {
      const State& a = marks[m].state;
      const auto close = [](double x, double y, double scale) { return std::fabs(x - y) <= 1e-12 * scale; };
      const double L = system.length_scale(), V = system.speed_scale(), R = system.pitch ? 1.0 : 0.0;
      if (a.time.cycle + 1 != st.time.cycle || std::fabs(a.time.phase - st.time.phase) > 1e-9 || a.contact != st.contact ||
          a.slip != st.slip || !close(a.body.height, st.body.height, L) || !close(a.body.velocity, st.body.velocity, V) ||
          !close(a.body.pitch, st.body.pitch, R) || !close(a.body.pitch_rate, st.body.pitch_rate, R * system.omega) ||
          std::fabs(a.body.surge_velocity - st.body.surge_velocity) >
              std::max(rate_tol, 8 * std::numeric_limits<double>::epsilon() * std::fabs(st.body.surge_velocity)))
        continue;
      const double n = std::floor(horizon.seconds_since(st.time, system.omega) / period) - 1;
      if (n > 0) {
        st.body.surge += n * (st.body.surge - a.body.surge);
        for (int i = 0; i < system.feet; ++i) {
          slip_time[i] += n * (slip_time[i] - marks[m].slip_time[i]);
          sustained[i] += n * (sustained[i] - marks[m].sustained[i]);
        }
        st.time = SimTime{st.time.cycle + static_cast<std::int64_t>(n), st.time.phase};
        if (tangent) tangent->valid = false;
      }
      skipped = true;
      break;
    }
    if (!skipped) {
      marks[static_cast<std::size_t>(next_mark)] = Mark{st, slip_time, sustained};
      next_mark = (next_mark + 1) % 8;
      nmarks = std::min(nmarks + 1, 8);
    }
  }
}

}  // namespace
}  // namespace rigid

using namespace rigid;

RigidEngine::RigidEngine(const ContactSystem& system, const RigidOptions& options)
    : system_(system), options_(options) {
  for (double t : {options.chatter_velocity, options.chatter_tail_phase, options.chatter_tolerance,
                   options.gap_tolerance, options.rate_tolerance, options.simultaneous_phase,
                   options.root_phase_tolerance, options.arc_phase_tolerance, options.tangency_half_width,
                   options.grazing_rate})
    if (!(t >= 0) || !std::isfinite(t)) throw std::invalid_argument("rigid engine: tolerances must be finite and >= 0");
  double length = system.length_scale(), speed = system.speed_scale();
  if (!(length > 0)) length = 1e-6, speed = 1e-6 * system.omega;  // nothing moves and no gravity
  gap_tol_ = options.gap_tolerance * length;
  rate_tol_ = options.rate_tolerance * speed;
  simultaneous_dt_ = options.simultaneous_phase / system.omega;
  root_time_tol_ = options.root_phase_tolerance / system.omega;

  if (system.coupled && !system.painleve_free)
    throw std::invalid_argument("rigid engine: friction this strong makes the coupled contact ill posed (Painleve)");
  auto tables = std::make_shared<RigidTables>();
  Konst k{system_, options_, *tables, gap_tol_, rate_tol_, simultaneous_dt_, root_time_tol_};
  fill_tables(k, *tables);
  tables_ = std::move(tables);
}

Event RigidEngine::advance(State& st, const SimTime& horizon) const {
  Konst k{system_, options_, *tables_, gap_tol_, rate_tol_, simultaneous_dt_, root_time_tol_};
  bool friction_event = false;
  if (!system_.coupled) return advance_once(k, st, horizon, friction_event);
  return advance_coupled(k, st, horizon, nullptr, rate_tol_);
}

Event RigidEngine::advance(State& st, const SimTime& horizon, CarriedTangent* tangent) const {
  if (!system_.coupled) throw std::logic_error("rigid engine: carried tangents are for coupled friction only (else linearisation())");
  Konst k{system_, options_, *tables_, gap_tol_, rate_tol_, simultaneous_dt_, root_time_tol_};
  return advance_coupled(k, st, horizon, tangent, rate_tol_);
}

}  // namespace gallop

