#include "gallop/beam/stator_loading.hpp"
#include "gallop/analysis/simulate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <optional>
#include <type_traits>
#include <variant>

#include "gallop/analysis/stability.hpp"
#include "gallop/analysis/stroboscopic_orbit.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/engine/impact_law.hpp"
#include "gallop/motion/motion.hpp"
#include "gallop/motion/phase_sincos.hpp"

namespace gallop {

namespace {

constexpr double two_pi = 6.283185307179586476925286766559;

// Largest c0 + s sin(Phi) + c cos(Phi) over Phi in [pa, pa + span] (sa, ca and sb, cb:
// sin and cos at the two ends).
double harmonic_max(const Harmonic& h, double pa, double span, double sa, double ca, double sb, double cb) {
  return h.max_over(pa, span, sa, ca, sb, cb);
}

// Largest y(tau) over [0, dt], or `above` if y cannot exceed it. Where the quadratic part
// is monotone, y(tau + T) - y(tau) keeps one sign (T the drive period), so the largest
// value of such a stretch lies within a period of its rising end: the maxima there are
// zeros of y' (a line plus a sinusoid), found by the guaranteed root finder.
double largest_value(const Motion& y, double dt, double above) {
  double top = std::max({above, y.value(0), y.value(dt)});
  if (!(dt > 0)) return top;
  double quad_top = std::max(0.0, dt * (y.c1 + y.c2 * dt));
  const double vertex = y.c2 != 0 ? -y.c1 / (2 * y.c2) : -1;
  if (vertex > 0 && vertex < dt) quad_top = std::max(quad_top, vertex * (y.c1 + y.c2 * vertex));
  if (y.c0 + quad_top + std::fabs(y.amp) <= top) return top;
  const Motion rate{y.c1, 2 * y.c2, 0, y.amp * y.omega, y.omega, y.phase + 0.25 * two_pi};
  const Motion fall{-rate.c0, -rate.c1, 0, -rate.amp, rate.omega, rate.phase};
  const double period = two_pi / y.omega;
  double cuts[3] = {0, dt, dt};
  const int stretches = vertex > 0 && vertex < dt ? (cuts[1] = vertex, 2) : 1;
  for (int k = 0; k < stretches; ++k) {
    const double a = cuts[k], b = cuts[k + 1], mid = 0.5 * (a + b);
    const bool rising = y.c1 + 2 * y.c2 * mid >= 0;
    double lo = rising ? std::max(a, b - period) : a;
    const double hi = rising ? b : std::min(b, a + period);
    // Alternately the next maximum (y' falls to 0) and the next minimum (y' rises to 0).
    const double r0 = rate.value(lo);
    bool at_root = r0 == 0, up = at_root ? rate.derivative(lo) > 0 : r0 > 0;
    if (at_root && !up) top = std::max(top, y.value(lo));
    for (int extremes = 0; extremes < 8 && lo < hi; ++extremes) {
      const std::optional<double> r = first_root(up ? rate : fall, lo, hi, at_root);
      if (!r || !(*r > lo)) break;
      if (up) top = std::max(top, y.value(*r));
      lo = *r, at_root = true, up = !up;
    }
  }
  return top;
}

// Contact forces of the rigid model in the kept window: Newton impulses from the
// events, and the sticking forces between events in closed form (the contact system's
// stuck-foot forces, a constant plus a sinusoid per foot). Also the body's pitch while
// stuck, which those forces drive.
struct RigidForces {
  const ContactSystem& system;

  // Integral (N s) and peak (N) of the forces of the stuck set `mask` from `from` over dt
  // seconds (either may be null: not wanted).
  void stuck_interval(const State& from, unsigned mask, double dt, double integral[], double peak[]) const {
    if (!(dt > 0) || mask == 0) return;
    const StuckForces f = system.stuck_forces(mask);
    const double omega = system.omega, pa = from.time.phase, span = omega * dt;
    const SimTime end = from.time.advanced(dt, omega);
    double sa, ca, sb, cb;
    phase_sincos(pa, sa, ca);
    phase_sincos(end.phase, sb, cb);
    for (int i = 0; i < system.feet; ++i) {
      if (!(mask >> i & 1u)) continue;
      const Harmonic& N = f.force[i];
      if (integral) integral[i] += N.integral(omega, span, sa, ca, sb, cb);
      if (peak) peak[i] = std::max(peak[i], harmonic_max(N, pa, span, sa, ca, sb, cb));
    }
  }

  // The impulses z (per foot) of the floor at a bounce of `foot` whose chatter tail the
  // engine sums: they zero the rates of the stuck set A = S + foot, W_AA z = -g'_A.
  // Heave-only, a free foot that bounces with it for the whole tail (same gap and rate,
  // and the same motion, so that the pair can stick together: feet that touch together)
  // is in A too: W is then singular, the body's motion is the same, and the minimum-norm
  // solution splits the tail evenly, as the Newton impacts of the two feet were.
  std::array<double, max_feet> tail_impulse(const State& from, int foot, unsigned& A) const {
    A = system.stuck_set(from) | (1u << foot);
    double sp, cp;
    phase_sincos(from.time.phase, sp, cp);
    std::array<double, max_feet> rate{}, z{};
    for (int i = 0; i < system.feet; ++i) rate[i] = system.gap_rate(from.body, i, sp, cp);
    if (!system.pitch) {
      const RigidOptions resolution;  // the engine's default resolution of gaps and rates
      const double gap_tol = resolution.gap_tolerance * system.length_scale();
      const double rate_tol = resolution.rate_tolerance * system.speed_scale();
      for (int j = 0; j < system.feet; ++j)
        if (!(A >> j & 1u) && std::fabs(system.gap(from.body, j, sp, cp)) <= gap_tol &&
            std::fabs(rate[j] - rate[foot]) <= rate_tol && system.stuck_forces(A | 1u << j).ok)
          A |= 1u << j;
    }
    for (int i = 0; i < system.feet; ++i)
      if (!(A >> i & 1u)) rate[i] = 0;
    detail::solve_block(system.delassus, rate, A, z);
    return z;
  }

  // A chatter tail of `foot` summed to its accumulation point dt seconds after the bounce
  // `from`: the engine moves the body over the tail as if the foot stuck at the bounce
  // (rigid_engine.cpp), so the floor's impulse is what zeroes the stuck set's rates
  // there, W_AA z = -g'_A (z_foot = -m_eff v+ alone; shared through W with a foot
  // already stuck), then the set's sticking forces. For a constant gap acceleration a
  // this is m_eff v+ (1 + e) / (1 - e), the sum of the tail's Newton impulses; it
  // differs from that sum by at most chatter_tolerance / (1 + e) of it (RigidOptions).
  // The peak is that of the feet stuck before the tail: a tail's own force is a train of
  // impulses, with no finite peak.
  void chatter_tail(const State& from, int foot, double dt, double integral[], double peak[]) const {
    unsigned A = 0;
    const std::array<double, max_feet> z = tail_impulse(from, foot, A);
    for (int i = 0; i < system.feet; ++i) integral[i] += z[i];
    stuck_interval(from, A, dt, integral, nullptr);
    stuck_interval(from, system.stuck_set(from), dt, nullptr, peak);
  }

  // Largest |theta| over dt seconds from body b at time `from` with the feet of `mask`
  // stuck, the interval ending at pitch `end`.
  double stuck_pitch(const BodyState& b, const SimTime& from, unsigned mask, double dt, double end) const {
    const double ends = std::max(std::fabs(b.pitch), std::fabs(end));
    if (!system.pitch || mask == 0 || !(dt > 0)) return ends;
    const double omega = system.omega, pa = from.phase, sa = std::sin(pa), ca = std::cos(pa);
    if (mask == 3u) {
      // Both feet held: g_0 = g_1 = 0 fix theta = (u_1 - u_0) / (r_0 - r_1), a sinusoid.
      const double d = system.lever[0] - system.lever[1];
      if (d == 0) return ends;
      const Harmonic up{0, (system.us[1] - system.us[0]) / d, (system.uc[1] - system.uc[0]) / d};
      const Harmonic down{0, -up.s, -up.c};
      const double pb = from.advanced(dt, omega).phase, sb = std::sin(pb), cb = std::cos(pb), span = omega * dt;
      return std::max({ends, harmonic_max(up, pa, span, sa, ca, sb, cb), harmonic_max(down, pa, span, sa, ca, sb, cb)});
    }
    // One foot i: theta'' = r_i N_i / I_G keeps the sign of r_i (N_i > 0 while it sticks),
    // so theta' is monotone and vanishes at most once, at the one interior extreme.
    const int i = mask == 1u ? 0 : 1;
    const Harmonic N = system.stuck_forces(mask).force[i];
    const double k = system.inv_inertia * system.lever[i], a0 = k * N.c0, as = k * N.s, ac = k * N.c;
    const auto rate = [&](double t) {
      const double ph = pa + omega * t;
      return b.pitch_rate + a0 * t + (as * (ca - std::cos(ph)) + ac * (std::sin(ph) - sa)) / omega;
    };
    const double r0 = b.pitch_rate, r1 = rate(dt);
    if (!((r0 < 0 && r1 > 0) || (r0 > 0 && r1 < 0))) return ends;
    double lo = 0, hi = dt;
    for (int it = 0; it < 64; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (!(mid > lo && mid < hi)) break;
      ((rate(mid) < 0) == (r0 < 0) ? lo : hi) = mid;
    }
    const double t = lo, ph = pa + omega * t;
    const double theta = b.pitch + b.pitch_rate * t + 0.5 * a0 * t * t +
                         (as * (t * ca - (std::sin(ph) - sa) / omega) + ac * ((ca - std::cos(ph)) / omega - t * sa)) /
                             omega;
    return std::max(ends, std::fabs(theta));
  }

  // Highest body position over dt seconds from body b at `from` with the feet of `mask`
  // stuck, the interval ending at height `end`; `above` when it cannot exceed that.
  // Heave-only, or both feet held: the gaps fix Y, a sinusoid. One foot with pitch:
  // Y'' = -g + N_i / m, a quadratic plus a sinusoid. Coupled friction with one foot: its
  // slip pattern changes N_i inside the interval, so the ends only.
  double stuck_height(const BodyState& b, const SimTime& from, unsigned mask, double dt, double end,
                      double above) const {
    const double ends = std::max({above, b.height, end});
    if (mask == 0 || !(dt > 0)) return ends;
    const double omega = system.omega, pa = from.phase, span = omega * dt;
    if (!system.pitch || mask == 3u) {
      // Y = Y(from) + H(Phi) - H(Phi_a): -u_i heave-only, (r_1 u_0 - r_0 u_1) / (r_0 - r_1) on both feet.
      const int i = mask & 1u ? 0 : 1;
      Harmonic H{0, -system.us[i], -system.uc[i]};
      if (system.pitch) {
        const double r0 = system.lever[0], r1 = system.lever[1], d = r0 - r1;
        if (d == 0) return ends;
        H = Harmonic{0, (r1 * system.us[0] - r0 * system.us[1]) / d, (r1 * system.uc[0] - r0 * system.uc[1]) / d};
      }
      if (b.height + 2 * std::hypot(H.s, H.c) <= ends) return ends;
      double sa, ca, sb, cb;
      phase_sincos(pa, sa, ca);
      phase_sincos(from.advanced(dt, omega).phase, sb, cb);
      return std::max(ends, b.height - H.value(sa, ca) + H.max_over(pa, span, sa, ca, sb, cb));
    }
    if (system.coupled) return ends;
    const int i = mask == 1u ? 0 : 1;
    const Harmonic N = system.stuck_forces(mask).force[i];
    const double a0 = N.c0 * system.inv_mass - system.gravity, as = N.s * system.inv_mass, ac = N.c * system.inv_mass;
    // Y = Y0 + V0 tau + a0 tau^2 / 2 + (the sinusoid's double integral from rest at tau = 0)
    const double sa = std::sin(pa), ca = std::cos(pa), w2 = omega * omega;
    Motion y;
    y.c0 = b.height + (as * sa + ac * ca) / w2;
    y.c1 = b.velocity + (as * ca - ac * sa) / omega;
    y.c2 = 0.5 * a0;
    y.amp = -std::hypot(as, ac) / w2;
    y.omega = omega;
    y.phase = pa + std::atan2(ac, as);
    return std::max(ends, largest_value(y, dt, ends));
  }

  // The same over a summed chatter tail (tail_pitch's motion).
  double tail_height(const State& from, int foot, double dt, double end, double above) const {
    unsigned A = 0;
    const std::array<double, max_feet> z = tail_impulse(from, foot, A);
    BodyState b = from.body;
    for (int i = 0; i < system.feet; ++i) {
      b.velocity += system.inv_mass * z[i];
      b.pitch_rate += system.inv_inertia * system.lever[i] * z[i];
    }
    return stuck_height(b, from.time, A, dt, end, above);
  }

  // The same over a summed chatter tail: the body leaves the bounce with the stuck set's
  // rates zeroed (tail_impulse) and moves stuck.
  double tail_pitch(const State& from, int foot, double dt, double end) const {
    unsigned A = 0;
    const std::array<double, max_feet> z = tail_impulse(from, foot, A);
    BodyState b = from.body;
    for (int i = 0; i < system.feet; ++i) b.pitch_rate += system.inv_inertia * system.lever[i] * z[i];
    return stuck_pitch(b, from.time, A, dt, end);
  }
};

// Tracks the window after the transient: section points, apex heights, stuck time,
// contact forces.
struct SummaryObserver {
  const SimulateOptions& options;
  const EventTap& tap;
  const ContactSystem& system;
  SimulationSummary& out;
  State previous;
  const RigidForces* rigid = nullptr;  // null: compliant engine (forces come with the events)
  std::int64_t points_seen = 0;
  bool keeping = false;
  SimTime window_start;
  std::vector<double> stuck_seconds;
  std::vector<double> impulse;  // N s over the window, per foot
  std::vector<double> peak;     // N, per foot
  std::vector<double> sunk;     // m s over the window, per foot (compliant)
  std::vector<double> sliding;  // s over the window, per foot (friction)
  // The surge at the window's start and at the ends of its batches (speed_stderr_m_s).
  std::vector<std::pair<SimTime, double>> batch_marks;
  std::int64_t kept_points = 0;
  std::uint32_t cancel_countdown = 1;  // events to the next look at options.cancel
  // Adaptive window (null: fixed): the controller, the analysis' hook at the window's
  // start and its exponent so far.
  WindowControl* control = nullptr;
  std::function<void()> analysis_start{};
  std::function<LyapunovEstimate()> analysis_lyapunov{};
  std::int64_t transient_points = 0;
  bool started_at_horizon = false;
  SimTime start_time{};  // the run's
  // Permanent contact (compliant runs): the window restarted at a checkpoint, timed by
  // the checkpoints since (their times and surges: a fixed window's speed batches), and
  // the checkpoints since the last section point.
  bool contact_window = false;
  std::vector<std::pair<SimTime, double>> contact_marks{};
  int quiet_checkpoints = 0;

  // Out of line: the event's path keeps one decrement.
  [[gnu::noinline, gnu::cold]] void look_at_cancel() {
    cancel_countdown = 64;
    if (options.cancel && options.cancel->load(std::memory_order_relaxed)) throw Cancelled();
  }

  void start_window(const SimTime& t, double surge) {
    keeping = true;
    window_start = t;
    transient_points = points_seen;
    batch_marks.assign(1, {t, surge});
    if (control) {
      control->start(surge);
      if (analysis_start) analysis_start();
    }
  }

  // Whether the transient ends after this section event.
  bool transient_ends(const Event& ev, bool is_point) {
    if (!control) return points_seen >= options.transient_bound();
    return control->transient_event(section_point(ev), points_seen) && is_point;
  }

  // Whether the run goes on after this kept section event.
  bool window_goes_on(const Event& ev, bool is_point) {
    if (!control) {
      if (!is_point || points_seen < options.transient_bound() + options.impacts_bound()) return true;
      return static_cast<std::int64_t>(count_points()) < options.impacts_bound();
    }
    const double seconds = ev.time.seconds_since(window_start, system.omega);
    return !control->kept_event(out.section, seconds, ev.state.body.surge, kept_points, analysis_lyapunov);
  }

  // The window (re)starts at a checkpoint: the feet have stayed on the floor a whole
  // checkpoint interval without an event, so what went before is the transient and a
  // window waiting for section points would never end.
  void start_contact_window(const Event& ev) {
    out.section.clear();
    for (std::vector<double>* v : {&stuck_seconds, &impulse, &peak, &sunk, &sliding}) std::fill(v->begin(), v->end(), 0.0);
    kept_points = 0;
    contact_marks.clear();
    start_window(ev.time, ev.state.body.surge);
    contact_window = true;
    quiet_checkpoints = 0;
    out.max_height_m = ev.state.body.height;
    out.max_pitch_rad = std::fabs(ev.state.body.pitch);
  }

  // A checkpoint (RunLimits::checkpoint_periods without an event): in the transient, or
  // the second in a row in a window of section points, the window starts over in
  // permanent contact; in a contact window, a mark of its clock.
  bool checkpoint(const Event& ev) {
    const double pitch = interval_pitch(previous, ev);
    out.max_pitch_run_rad = std::max(out.max_pitch_run_rad, pitch);
    const bool restart = !keeping || (!contact_window && ++quiet_checkpoints >= 2);
    if (!restart) {
      out.max_pitch_rad = std::max(out.max_pitch_rad, pitch);
      account_interval(previous, ev);
      account_forces(ev);
    }
    previous = ev.state;
    if (restart) {
      start_contact_window(ev);
      return true;
    }
    if (!contact_window) return true;
    contact_marks.emplace_back(ev.time, ev.state.body.surge);
    return !control || !control->contact_mark(ev.time.seconds_since(window_start, system.omega), ev.state.body.surge);
  }

  bool operator()(const Event& ev) {
    if (--cancel_countdown == 0) [[unlikely]] look_at_cancel();  // the first event, then every 64th
    if (tap) tap(ev);
    if (ev.kind == EventKind::checkpoint) return checkpoint(ev);
    if (ev.kind == EventKind::horizon && !keeping) {
      // The run reached its time bound within the transient (it came to rest, e.g. a
      // body on its compliant feet): the window is the stretch since the last event.
      started_at_horizon = true;
      start_window(previous.time, previous.body.surge);
      // Compliant: the engine's highest point of the interval (of its steady periods when
      // it skipped to the bound), not the landing that began it.
      out.max_height_m = std::isnan(ev.max_height) ? previous.body.height : ev.max_height;
    }
    const double pitch = interval_pitch(previous, ev);
    out.max_pitch_run_rad = std::max(out.max_pitch_run_rad, pitch);
    if (keeping) {
      out.max_pitch_rad = std::max(out.max_pitch_rad, pitch);
      account_interval(previous, ev);
      account_forces(ev);
    }
    previous = ev.state;
    if (ev.kind == EventKind::horizon) return false;
    out.chatter_impacts += ev.chatter_impacts;
    if (is_section_event(ev.kind)) {
      const bool is_point = is_section_point(ev.kind);
      quiet_checkpoints = 0;
      contact_window = false;  // the feet left the floor (or struck it) again
      const bool was_keeping = keeping;
      if (keeping) out.section.push_back(section_point(ev));
      if (keeping && is_point) mark_batch(ev);
      if (is_point) ++points_seen;
      if (!keeping && transient_ends(ev, is_point)) {
        start_window(ev.time, ev.state.body.surge);
        out.max_height_m = ev.state.body.height;
      }
      if (was_keeping) return window_goes_on(ev, is_point);
    }
    return true;
  }

  // The kept window's section points in speed_batches stretches of equal counts: the
  // surge at the end of each (the last ends with the run).
  static constexpr std::int64_t speed_batches = 16;
  void mark_batch(const Event& ev) {
    ++kept_points;
    if (control) return;  // the controller keeps its own marks
    const std::int64_t b = static_cast<std::int64_t>(batch_marks.size());
    if (b < speed_batches && kept_points * speed_batches >= b * options.impacts_bound())
      batch_marks.emplace_back(ev.time, ev.state.body.surge);
  }

  std::size_t count_points() const {
    return std::count_if(out.section.begin(), out.section.end(),
                         [](const SectionPoint& p) { return is_section_point(p.kind); });
  }

  // Largest |theta| between the state s and the next event, whole run (transient too):
  // in flight pitch is linear in time, so at the ends; rigid contact, stuck or over a
  // summed chatter tail: in closed form; compliant contact: at the ends.
  double interval_pitch(const State& s, const Event& next) const {
    if (!system.pitch) return 0;
    const double end = next.state.body.pitch;
    // coupled friction: the engine's own (its modes change inside the interval)
    if (!std::isnan(next.max_pitch)) return std::max({next.max_pitch, std::fabs(s.body.pitch), std::fabs(end)});
    const bool tail = next.kind == EventKind::stick && next.chatter_impacts > 0;
    const unsigned stuck = system.stuck_set(s);
    if (!rigid || (stuck == 0 && !tail)) return std::max(std::fabs(s.body.pitch), std::fabs(end));
    const double dt = next.time.seconds_since(s.time, system.omega);
    return tail ? rigid->tail_pitch(s, next.foot, dt, end) : rigid->stuck_pitch(s.body, s.time, stuck, dt, end);
  }

  // The body between two events: its apex (free flight), stuck time and sticking forces
  // per foot (over a summed chatter tail, the forces the engine's tail applied).
  void account_interval(const State& s, const Event& next) {
    const double dt = next.time.seconds_since(s.time, system.omega), gravity = system.gravity;
    bool free = std::all_of(s.contact.begin(), s.contact.end(), [](FootContact c) { return c == FootContact::free; });
    double h = s.body.height;
    if (!std::isnan(next.max_height)) {
      // Compliant: the engine samples the body between its events.
      out.max_height_m = std::max(out.max_height_m, next.max_height);
      for (size_t i = 0; i < sunk.size(); ++i) sunk[i] += next.indentation_time[i];
    } else {
      out.max_height_m = std::max(out.max_height_m, h);
      // Rigid: the body rides its stuck feet (over a summed chatter tail, as the engine moves it).
      const unsigned stuck = system.stuck_set(s);
      const double end = next.state.body.height;
      if (rigid && next.kind == EventKind::stick && next.chatter_impacts > 0)
        out.max_height_m = rigid->tail_height(s, next.foot, dt, end, out.max_height_m);
      else if (rigid && stuck != 0)
        out.max_height_m = rigid->stuck_height(s.body, s.time, stuck, dt, end, out.max_height_m);
    }
    if (free && s.body.velocity > 0) {
      double t_apex = s.body.velocity / gravity;
      double t = std::min(t_apex, dt);
      out.max_height_m = std::max(out.max_height_m, h + s.body.velocity * t - 0.5 * gravity * t * t);
    }
    for (size_t i = 0; i < stuck_seconds.size(); ++i) {
      if (s.contact[i] == FootContact::stuck) stuck_seconds[i] += dt;
      sliding[i] += next.slip_time[i];
    }
    if (rigid && next.kind == EventKind::stick && next.chatter_impacts > 0) {
      rigid->chatter_tail(s, next.foot, dt, impulse.data(), peak.data());
    } else if (rigid && system.coupled) {
      // coupled friction: the engine's own account (the slip pattern sets the forces)
      for (size_t i = 0; i < impulse.size(); ++i) {
        impulse[i] += next.sustained_impulse[i];
        peak[i] = std::max(peak[i], next.peak_force[i]);
      }
    } else if (rigid) {
      rigid->stuck_interval(s, system.stuck_set(s), dt, impulse.data(), peak.data());
    }
  }

  // The contact impulse an event closes (compliant: the force integrated since the
  // previous event) or carries (rigid: Newton impulses).
  void account_forces(const Event& ev) {
    for (size_t i = 0; i < impulse.size(); ++i) {
      if (!rigid) {
        impulse[i] += ev.impulse[i];
        peak[i] = std::max(peak[i], ev.peak_force[i]);
      } else if (ev.kind == EventKind::impact) {
        impulse[i] += ev.impulse[i];
      }
    }
  }
};

// Speed, its standard error by batch means, and the feet's sliding shares over the
// window (simulate() clears them where friction is not modelled).
void surge_summary(const SummaryObserver& obs, const State& end, double window, SimulationSummary& out) {
  const double omega = obs.system.omega;
  out.speed_m_s = (end.body.surge - obs.batch_marks.front().second) / window;
  std::vector<std::pair<SimTime, double>> marks = obs.batch_marks;
  if (obs.kept_points == 0 && !obs.contact_marks.empty()) {
    // Permanent contact: the checkpoints in WindowControl::speed_batches stretches of
    // equal counts.
    std::vector<std::pair<SimTime, double>> all = obs.contact_marks;
    all.emplace_back(end.time, end.body.surge);
    const std::size_t n = all.size(), b = std::min<std::size_t>(WindowControl::speed_batches, n);
    for (std::size_t k = 1; k < b; ++k) marks.push_back(all[k * n / b - 1]);
  }
  marks.emplace_back(end.time, end.body.surge);
  std::vector<double> speeds;
  for (std::size_t b = 1; b < marks.size(); ++b) {
    const double dt = marks[b].first.seconds_since(marks[b - 1].first, omega);
    if (dt > 0) speeds.push_back((marks[b].second - marks[b - 1].second) / dt);
  }
  if (speeds.size() >= 2) {
    double mean = 0, var = 0;
    for (double v : speeds) mean += v;
    mean /= static_cast<double>(speeds.size());
    for (double v : speeds) var += (v - mean) * (v - mean);
    var /= static_cast<double>(speeds.size() - 1);
    out.speed_stderr_m_s = std::sqrt(var / static_cast<double>(speeds.size()));
  }
  out.slip_fraction.assign(obs.sliding.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < obs.sliding.size(); ++i)
    if (obs.stuck_seconds[i] > 0) out.slip_fraction[i] = std::min(1.0, obs.sliding[i] / obs.stuck_seconds[i]);
}

// The window the run used (SimulationSummary::window).
void window_report(const SummaryObserver& obs, const WindowControl* control, RunEnd end, const State& last,
                   SimulationSummary& out) {
  const double omega = obs.system.omega, to_periods = omega / (2 * 3.14159265358979323846);
  WindowReport& w = out.window;
  w.adaptive = control != nullptr;
  w.transient_points = obs.keeping ? obs.transient_points : obs.points_seen;
  const SimTime start = obs.keeping ? obs.window_start : last.time;
  w.transient_periods = start.seconds_since(obs.start_time, omega) * to_periods;
  w.kept_points = out.kept;
  w.kept_periods = obs.keeping ? last.time.seconds_since(obs.window_start, omega) * to_periods : 0;
  if (obs.contact_window) w.transient_rule = WindowRule::contact;
  if (!control) return;
  if (!obs.contact_window)
    w.transient_rule = obs.keeping && !obs.started_at_horizon ? control->transient_rule() : WindowRule::run_ended;
  w.kept_rule = end == RunEnd::observer ? control->kept_rule() : WindowRule::run_ended;
}

// No analysis beyond the summary (an engine without a linearisation, or stability off).
struct NoAnalysis {
  bool operator()(const Event&) { return true; }
  void finish(SimulationSummary&, const SimulateOptions&) const {}
  void start_window() {}
  LyapunovEstimate lyapunov_so_far() const { return {}; }
};

// The Lyapunov exponents of an engine that carries its own tangent vectors, and the
// split of a non-repeating section by them; for the compliant engine, the Floquet
// multipliers of a periodic motion (and of a steady contact, period one drive period)
// by Newton shooting on the stroboscopic section (stroboscopic_orbit.hpp), from the
// run's last state.
struct CarriedAnalysis {
  CarriedLyapunovObserver lyapunov;
  const CompliantEngine* compliant = nullptr;
  CarriedAnalysis(const ContactSystem& system, const State& start, const SimulateOptions& options, bool springs)
      : lyapunov(system, start, analysis_skip(options), 8, springs) {}
  bool operator()(const Event& ev) { return lyapunov(ev); }
  void start_window() { lyapunov.start_now(); }
  LyapunovEstimate lyapunov_so_far() const { return lyapunov.estimate(); }
  void finish(SimulationSummary& s, const SimulateOptions&) const {
    s.lyapunov = lyapunov.estimate();
    Classification& c = s.classification;
    if (s.lyapunov.computed) c = split_aperiodic(c, s.lyapunov.per_point, s.lyapunov.error);
    if (!compliant) return;
    if (c.motion == MotionClass::periodic && c.cycles >= 1)
      s.floquet = compliant_floquet(*compliant, s.final_state, c.cycles);
    else if (c.motion == MotionClass::permanent_contact || c.motion == MotionClass::resting)
      s.floquet = compliant_floquet(*compliant, s.final_state, 1);
  }
};

template <ContactEngine Engine, class Analysis>
SimulationSummary summarise(const Engine& engine, State state, const SimulateOptions& options, const EventTap& tap,
                            Analysis* analysis, bool has_speed) {
  const ContactSystem& system = engine.system();
  SimulationSummary out;
  const EventTap analysed = [&tap, analysis](const Event& ev) {
    if (tap) tap(ev);
    (*analysis)(ev);
  };
  // Compliant events carry their forces; a rigid run's are accounted from the system.
  std::optional<RigidForces> rigid;
  if constexpr (!Engine::compliant) rigid.emplace(RigidForces{system});
  RunLimits limits;
  const std::int64_t points_bound = options.transient_bound() + options.impacts_bound();
  limits.max_events = options.max_events > 0 ? options.max_events : 8 * points_bound + 1000;
  limits.max_periods =
      options.max_periods > 0 ? options.max_periods : std::max<std::int64_t>(100'000'000, 100'000 * points_bound);
  // A compliant body can stay on the floor for good: checkpoints time its window (a fixed
  // window's up to the period bound, in 256 stretches at least).
  if constexpr (Engine::compliant)
    limits.checkpoint_periods = options.fixed_window()
                                    ? std::max(WindowControl::checkpoint_periods, limits.max_periods / 256)
                                    : WindowControl::checkpoint_periods;

  const std::size_t nf = static_cast<std::size_t>(system.feet);
  SummaryObserver obs{options, analysis ? analysed : tap, system, out, state, rigid ? &*rigid : nullptr, 0, false,
                      state.time, std::vector<double>(nf, 0.0), std::vector<double>(nf, 0.0),
                      std::vector<double>(nf, 0.0), std::vector<double>(nf, 0.0), std::vector<double>(nf, 0.0),
                      {},
                      0};
  obs.start_time = state.time;
  std::optional<WindowControl> control;
  if (!options.fixed_window()) {
    control.emplace(options, has_speed);
    obs.control = &*control;
    if (analysis) {
      obs.analysis_start = [analysis] { analysis->start_window(); };
      obs.analysis_lyapunov = [analysis] { return analysis->lyapunov_so_far(); };
    }
  }
  out.max_pitch_run_rad = system.pitch ? std::fabs(state.body.pitch) : 0.0;
  // The window's section points at once rather than by doublings (each a copy).
  out.section.reserve(static_cast<std::size_t>(
      control ? 1024 : std::clamp<std::int64_t>(options.impacts_bound() + 16, 0, max_kept_points)));
  if (options.fixed_window() && options.transient_bound() == 0) {
    obs.start_window(state.time, state.body.surge);
    out.max_height_m = state.body.height;
    out.max_pitch_rad = out.max_pitch_run_rad;
  }
  RunResult rr = run(engine, state, limits, obs);
  out.events = rr.events;
  out.impacts = rr.impacts;
  out.end = rr.end;
  out.simulated_s = state.time.seconds(system.omega);
  out.kept = static_cast<std::int64_t>(obs.count_points());

  double window = obs.keeping ? state.time.seconds_since(obs.window_start, system.omega) : 0;
  out.contact_fraction.assign(nf, 0.0);
  out.contact_force_mean_n.assign(nf, 0.0);
  out.contact_force_peak_n.assign(nf, 0.0);
  if (!rigid) out.mean_indentation_m.assign(nf, 0.0);
  if (window > 0)
    for (size_t i = 0; i < nf; ++i) {
      out.contact_fraction[i] = obs.stuck_seconds[i] / window;
      out.contact_force_mean_n[i] = obs.impulse[i] / window;
      out.contact_force_peak_n[i] = obs.peak[i];
      if (!rigid) out.mean_indentation_m[i] = obs.sunk[i] / window;
    }
  if (window > 0) surge_summary(obs, state, window, out);
  if (control && window > 0) {
    const BatchMeans v = control->speed();
    out.speed_m_s = v.mean;
    out.speed_stderr_m_s = v.error;
  }
  window_report(obs, control ? &*control : nullptr, rr.end, state, out);

  // Resting: the run reached its time bound with a foot stuck and nothing more happening;
  // or, whatever bound ended it, every foot stayed on the floor through the whole kept
  // window without one section point (plainly at rest, not unsettled).
  const bool on_floor_throughout =
      window > 0 && out.kept == 0 &&
      std::all_of(out.contact_fraction.begin(), out.contact_fraction.end(), [](double f) { return f >= 1 - 1e-12; });
  bool resting = (rr.end == RunEnd::horizon && system.stuck_set(state) != 0) || on_floor_throughout;
  bool complete = control ? rr.end == RunEnd::observer : out.kept >= options.impacts_bound();
  out.classification = classify(out.section, resting, complete, options.classify);
  // On a compliant floor a driven body never rests: it rides its contacts with the feet.
  if (Engine::compliant && resting && system.amplitude_max > 0)
    out.classification.motion = MotionClass::permanent_contact;
  out.final_state = state;
  if (analysis) analysis->finish(out, options);
  if (control && control->slow() && out.classification.motion != MotionClass::periodic &&
      out.classification.motion != MotionClass::resting &&
      out.classification.motion != MotionClass::permanent_contact) {
    out.classification.motion = MotionClass::unsettled;
    out.classification.unsettled = UnsettledReason::slow;
  }
  // The equations' class (refined by the analysis) stays; the run's says whether it is a
  // crawler's motion at all.
  out.equations = out.classification;
  out.classification = small_angle_class(out.equations, system.pitch, out.max_pitch_run_rad);
  out.final_state = state;
  return out;
}

// The summary, with the stability analysis where the engine has a linearisation.
template <ContactEngine Engine>
SimulationSummary summarise(const Engine& engine, const Design& design, const SimulateOptions& options,
                            const EventTap& tap) {
  const State start = options.initial ? *options.initial : initial_state(design, engine.system());
  const bool has_speed = friction_modelled(design);
  if constexpr (LinearisableEngine<Engine>) {
    if (options.stability && linearisable(engine)) {
      StabilityObserver<Engine> stability(engine, start, options);
      PatternReplay replay;
      if (options.replay_periodic) stability.replay_into(&replay);
      const ReplayingEngine<Engine> replaying{&engine, &replay};
      SimulationSummary out = summarise(replaying, start, options, tap, &stability, has_speed);
      out.replayed_events = replay.replayed();
      return out;
    }
  }
  if constexpr (TangentCarryingEngine<Engine>) {
    if (options.stability && carries_tangents(engine)) {
      bool springs = false;  // Mindlin's: X' and the springs are in the exponents' norm
      if constexpr (std::is_same_v<Engine, CompliantEngine>) springs = engine.tangential_stiffness(0) > 0;
      CarriedAnalysis analysis(engine.system(), start, options, springs);
      if constexpr (std::is_same_v<Engine, CompliantEngine>) analysis.compliant = &engine;
      const WithTangent<Engine> carrying{&engine, &analysis.lyapunov.tangent()};
      SimulationSummary out = summarise(carrying, start, options, tap, &analysis, has_speed);
      if (engine.system().coupled && !Engine::compliant)
        out.stability_note = "friction with model.pitch=true on a rigid floor has no linearisation yet: Lyapunov "
                             "exponents from the tangents the engine carries, no Floquet multipliers "
                             "(contact.model=compliant has both)";
      return out;
    }
  }
  return summarise(engine, start, options, tap, static_cast<NoAnalysis*>(nullptr), has_speed);
}

}  // namespace

SimulationSummary simulate(const Design& design, const BeamResponse& beam, const SimulateOptions& options,
                           const EventTap& tap) {
  SimulationSummary out = std::visit([&](const auto& engine) { return summarise(engine, design, options, tap); },
                                     make_engine(design, beam));
  if (!friction_modelled(design)) {
    out.speed_m_s = out.speed_stderr_m_s = std::numeric_limits<double>::quiet_NaN();
    out.slip_fraction.clear();
  }
  // The power the body delivers against the load (docs/load_and_power.md): F times the
  // mean speed, its error |F| times the speed's.
  const double F = design.load.force;
  if (std::isfinite(out.speed_m_s)) out.output_power_w = F * out.speed_m_s;
  if (std::isfinite(out.speed_stderr_m_s)) out.output_power_stderr_w = std::fabs(F) * out.speed_stderr_m_s;
  if (design.model.kind == ModelKind::crawler)
    out.input_power_w = design.power.input == InputPower::circuit
                            ? circuit_input_power_w(design, beam.drive_frequency_hz)
                            : stator_loading(design, beam.drive_frequency_hz).drive_power_w;
  if (std::isfinite(out.output_power_w) && out.input_power_w > 0) out.efficiency = out.output_power_w / out.input_power_w;
  return out;
}

std::string unsettled_reason(const SimulationSummary& s) {
  if (s.classification.motion != MotionClass::unsettled) return "";
  if (s.classification.unsettled == UnsettledReason::run_ended) return to_string(s.end);
  return to_string(s.classification.unsettled);
}

}  // namespace gallop
