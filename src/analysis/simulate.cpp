#include "gallop/analysis/simulate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <variant>

#include "gallop/analysis/stability.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/engine/impact_law.hpp"

namespace gallop {

namespace {

constexpr double two_pi = 6.283185307179586476925286766559;

// Contact forces of the rigid model in the kept window: Newton impulses from the
// events, and the sticking forces between events in closed form (the contact system's
// stuck-foot forces, a constant plus a sinusoid per foot).
struct RigidForces {
  const ContactSystem& system;

  // Integral (N s) and peak (N) of the forces of the stuck set `mask` from `from` over dt
  // seconds (either may be null: not wanted).
  void stuck_interval(const State& from, unsigned mask, double dt, double integral[], double peak[]) const {
    if (!(dt > 0) || mask == 0) return;
    const StuckForces f = system.stuck_forces(mask);
    const double omega = system.omega, pa = from.time.phase, span = omega * dt;
    const SimTime end = from.time.advanced(dt, omega);
    const double sa = std::sin(pa), ca = std::cos(pa), sb = std::sin(end.phase), cb = std::cos(end.phase);
    for (int i = 0; i < system.feet; ++i) {
      if (!(mask >> i & 1u)) continue;
      const Harmonic& N = f.force[i];
      if (integral) integral[i] += N.integral(omega, span, sa, ca, sb, cb);
      if (!peak) continue;
      const double R = std::hypot(N.s, N.c), beta = std::atan2(N.c, N.s);
      double top = std::max(N.value(sa, ca), N.value(sb, cb));
      // The maximum of c0 + R sin(phi + beta) is at phi = pi/2 - beta (mod 2 pi).
      double star = std::fmod(0.5 * 3.14159265358979323846 - beta - pa, two_pi);
      if (star < 0) star += two_pi;
      if (span >= two_pi || star <= span) top = N.c0 + R;
      peak[i] = std::max(peak[i], top);
    }
  }

  // A chatter tail of `foot` summed to its accumulation point dt seconds after the bounce
  // `from`: the engine moves the body over the tail as if the foot stuck at the bounce
  // (rigid_engine.cpp), so the floor's impulse is what zeroes the stuck set's rates
  // there, W_AA z = -g'_A (z_foot = -m_eff v+ alone; shared through W with a foot
  // already stuck), then the set's sticking forces. For a constant gap acceleration a
  // this is m_eff v+ (1 + e) / (1 - e), the sum of the tail's Newton impulses; it
  // differs from that sum by at most chatter_tolerance / (1 + e) of it (RigidOptions).
  // Heave-only, a free foot that bounces with it for the whole tail (same gap and rate,
  // and the same motion, so that the pair can stick together: feet that touch together)
  // takes part too: W is then singular, the body's motion is the same, and the
  // minimum-norm solution splits the tail evenly, as the Newton impacts of the two feet
  // were. The peak is that of the feet stuck before the tail: a tail's own force is
  // a train of impulses, with no finite peak.
  void chatter_tail(const State& from, int foot, double dt, double integral[], double peak[]) const {
    const unsigned S = system.stuck_set(from);
    unsigned A = S | (1u << foot);
    const double sp = std::sin(from.time.phase), cp = std::cos(from.time.phase);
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
    for (int i = 0; i < system.feet; ++i) integral[i] += z[i];
    stuck_interval(from, A, dt, integral, nullptr);
    stuck_interval(from, S, dt, nullptr, peak);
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

  bool operator()(const Event& ev) {
    if (tap) tap(ev);
    if (ev.kind == EventKind::horizon && !keeping) {
      // The run reached its time bound within the transient (it came to rest, e.g. a
      // body on its compliant feet): the window is the stretch since the last event.
      keeping = true;
      window_start = previous.time;
      out.max_height_m = previous.body.height;
    }
    if (keeping) {
      account_interval(previous, ev);
      account_forces(ev);
    }
    previous = ev.state;
    if (ev.kind == EventKind::horizon) return false;
    out.chatter_impacts += ev.chatter_impacts;
    if (is_section_event(ev.kind)) {
      const bool is_point = is_section_point(ev.kind);
      if (keeping) out.section.push_back(section_point(ev));
      if (is_point) ++points_seen;
      if (!keeping && points_seen >= options.transient) {
        keeping = true;
        window_start = ev.time;
        out.max_height_m = ev.state.body.height;
      }
      if (keeping && is_point && points_seen >= options.transient + options.impacts) {
        return static_cast<std::int64_t>(count_points()) < options.impacts;
      }
    }
    return true;
  }

  std::size_t count_points() const {
    return std::count_if(out.section.begin(), out.section.end(),
                         [](const SectionPoint& p) { return is_section_point(p.kind); });
  }

  // The body between two events: its apex (free flight), stuck time and sticking forces
  // per foot (over a summed chatter tail, the forces the engine's tail applied).
  void account_interval(const State& s, const Event& next) {
    const double dt = next.time.seconds_since(s.time, system.omega), gravity = system.gravity;
    bool free = std::all_of(s.contact.begin(), s.contact.end(), [](FootContact c) { return c == FootContact::free; });
    double h = s.body.height;
    out.max_height_m = std::max(out.max_height_m, h);
    // Pitch is linear in time in flight, so its extremes are at the interval's ends (the
    // end is the next interval's start; a stuck interval ends at an event too).
    out.max_pitch_rad = std::max({out.max_pitch_rad, std::fabs(s.body.pitch),
                                  free ? std::fabs(s.body.pitch + s.body.pitch_rate * dt) : 0.0});
    if (free && s.body.velocity > 0) {
      double t_apex = s.body.velocity / gravity;
      double t = std::min(t_apex, dt);
      out.max_height_m = std::max(out.max_height_m, h + s.body.velocity * t - 0.5 * gravity * t * t);
    }
    for (size_t i = 0; i < stuck_seconds.size(); ++i)
      if (s.contact[i] == FootContact::stuck) stuck_seconds[i] += dt;
    if (rigid && next.kind == EventKind::stick && next.chatter_impacts > 0)
      rigid->chatter_tail(s, next.foot, dt, impulse.data(), peak.data());
    else if (rigid)
      rigid->stuck_interval(s, system.stuck_set(s), dt, impulse.data(), peak.data());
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

// No analysis beyond the summary (an engine without a linearisation, or stability off).
struct NoAnalysis {
  bool operator()(const Event&) { return true; }
  void finish(SimulationSummary&, const SimulateOptions&) const {}
};

template <ContactEngine Engine, class Analysis>
SimulationSummary summarise(const Engine& engine, State state, const SimulateOptions& options, const EventTap& tap,
                            Analysis* analysis) {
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
  limits.max_events = options.max_events > 0 ? options.max_events : 8 * (options.transient + options.impacts) + 1000;
  limits.max_periods = options.max_periods > 0
                           ? options.max_periods
                           : std::max<std::int64_t>(100'000'000, 100'000 * (options.transient + options.impacts));

  const std::size_t nf = static_cast<std::size_t>(system.feet);
  SummaryObserver obs{options, analysis ? analysed : tap, system, out, state, rigid ? &*rigid : nullptr, 0, false,
                      state.time, std::vector<double>(nf, 0.0), std::vector<double>(nf, 0.0),
                      std::vector<double>(nf, 0.0)};
  if (options.transient == 0) {
    obs.keeping = true;
    obs.window_start = state.time;
    out.max_height_m = state.body.height;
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
  if (window > 0)
    for (size_t i = 0; i < nf; ++i) {
      out.contact_fraction[i] = obs.stuck_seconds[i] / window;
      out.contact_force_mean_n[i] = obs.impulse[i] / window;
      out.contact_force_peak_n[i] = obs.peak[i];
    }

  // Resting: the run reached its time bound with a foot stuck and nothing more happening.
  bool resting = rr.end == RunEnd::horizon && system.stuck_set(state) != 0;
  bool complete = out.kept >= options.impacts;
  out.classification = classify(out.section, resting, complete, options.classify);
  if (analysis) analysis->finish(out, options);
  out.final_state = state;
  return out;
}

// The summary, with the stability analysis where the engine has a linearisation.
template <ContactEngine Engine>
SimulationSummary summarise(const Engine& engine, const Design& design, const SimulateOptions& options,
                            const EventTap& tap) {
  const State start = options.initial ? *options.initial : initial_state(design, engine.system());
  if constexpr (LinearisableEngine<Engine>) {
    if (options.stability) {
      StabilityObserver<Engine> stability(engine, start, options);
      return summarise(engine, start, options, tap, &stability);
    }
  }
  return summarise(engine, start, options, tap, static_cast<NoAnalysis*>(nullptr));
}

}  // namespace

SimulationSummary simulate(const Design& design, const BeamResponse& beam, const SimulateOptions& options,
                           const EventTap& tap) {
  return std::visit([&](const auto& engine) { return summarise(engine, design, options, tap); },
                    make_engine(design, beam));
}

}  // namespace gallop
