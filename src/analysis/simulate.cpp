#include "gallop/simulate.hpp"

#include <algorithm>
#include <cmath>

#include "gallop/errors.hpp"
#include "gallop/rigid_engine.hpp"

namespace gallop {

State initial_state(const Design& design, const Plant& plant) {
  State s;
  s.body.height = design.init.height;
  s.body.velocity = design.init.velocity;
  if (design.model.pitch && design.model.kind == ModelKind::crawler) {
    s.body.pitch = design.init.pitch;
    s.body.pitch_rate = design.init.pitch_rate;
  }
  for (size_t i = 0; i < plant.feet.size(); ++i) {
    const FootMotion& f = plant.feet[i];
    double gap = s.body.height + f.lever_m * s.body.pitch + f.amplitude_m * std::sin(f.phase_rad);
    if (gap < 0)
      throw InputError("init.height", "puts foot " + std::to_string(i) + " " + std::to_string(-gap * 1e6) +
                                          " um below the floor at t = 0 (foot amplitude " +
                                          std::to_string(f.amplitude_m * 1e6) + " um)");
  }
  return s;
}

namespace {

// Tracks the window after the transient: section points, apex heights, stuck time.
struct SummaryObserver {
  const SimulateOptions& options;
  const EventTap& tap;
  double omega;
  double gravity;
  SimulationSummary& out;
  State previous;
  std::int64_t points_seen = 0;
  bool keeping = false;
  SimTime window_start;
  std::vector<double> stuck_seconds;

  bool operator()(const Event& ev) {
    if (tap) tap(ev);
    if (keeping) account_interval(previous, ev.time);
    previous = ev.state;
    if (ev.kind == EventKind::horizon) return false;
    out.chatter_impacts += ev.chatter_impacts;
    if (ev.kind == EventKind::impact || ev.kind == EventKind::stick || ev.kind == EventKind::liftoff) {
      bool is_point = ev.kind != EventKind::liftoff;
      if (keeping) out.section.push_back({ev.time, ev.foot, ev.kind, ev.velocity_before});
      if (is_point) ++points_seen;
      if (!keeping && points_seen >= options.transient) {
        keeping = true;
        window_start = ev.time;
        out.max_height_m = ev.state.body.height;
      }
      if (keeping && is_point && points_seen >= options.transient + options.impacts) {
        if (ev.kind == EventKind::liftoff) return false;
        return static_cast<std::int64_t>(count_points()) < options.impacts;
      }
    }
    return true;
  }

  std::size_t count_points() const {
    return std::count_if(out.section.begin(), out.section.end(),
                         [](const SectionPoint& p) { return p.kind != EventKind::liftoff; });
  }

  // The body between two events: its apex (free flight) and stuck time per foot.
  void account_interval(const State& s, const SimTime& end) {
    double dt = end.seconds_since(s.time, omega);
    bool free = std::all_of(s.contact.begin(), s.contact.end(), [](FootContact c) { return c == FootContact::free; });
    double h = s.body.height;
    out.max_height_m = std::max(out.max_height_m, h);
    if (free && s.body.velocity > 0) {
      double t_apex = s.body.velocity / gravity;
      double t = std::min(t_apex, dt);
      out.max_height_m = std::max(out.max_height_m, h + s.body.velocity * t - 0.5 * gravity * t * t);
    }
    for (size_t i = 0; i < stuck_seconds.size(); ++i)
      if (s.contact[i] == FootContact::stuck) stuck_seconds[i] += dt;
  }
};

}  // namespace

SimulationSummary simulate(const Design& design, const BeamResponse& beam, const SimulateOptions& options,
                           const EventTap& tap) {
  if (design.contact.model != ContactModel::rigid)
    throw InputError("contact.model", "compliant contact is not implemented yet");
  const Plant& plant = beam.plant;
  RigidOptions ro;
  ro.restitution = design.contact.restitution;
  ro.pitch = design.model.pitch && design.model.kind == ModelKind::crawler;
  RigidEngine engine(plant, ro);

  SimulationSummary out;
  State state = initial_state(design, plant);
  RunLimits limits;
  limits.max_events = options.max_events > 0 ? options.max_events : 8 * (options.transient + options.impacts) + 1000;
  limits.max_periods = options.max_periods;

  SummaryObserver obs{options, tap, plant.omega_rad_s, plant.gravity, out, state, 0, false, state.time,
                      std::vector<double>(plant.feet.size(), 0.0)};
  if (options.transient == 0) {
    obs.keeping = true;
    obs.window_start = state.time;
    out.max_height_m = state.body.height;
  }
  RunResult rr = run(engine, state, limits, obs);
  out.events = rr.events;
  out.impacts = rr.impacts;
  out.end = rr.end;
  out.simulated_s = state.time.seconds(plant.omega_rad_s);
  out.kept = static_cast<std::int64_t>(obs.count_points());

  double window = obs.keeping ? state.time.seconds_since(obs.window_start, plant.omega_rad_s) : 0;
  out.contact_fraction.assign(plant.feet.size(), 0.0);
  if (window > 0)
    for (size_t i = 0; i < plant.feet.size(); ++i) out.contact_fraction[i] = obs.stuck_seconds[i] / window;

  // Resting: the run reached its time bound with a foot stuck and nothing more happening.
  bool resting = rr.end == RunEnd::horizon &&
                 std::any_of(state.contact.begin(), state.contact.begin() + plant.feet.size(),
                             [](FootContact c) { return c == FootContact::stuck; });
  bool complete = out.kept >= options.impacts;
  out.classification = classify(out.section, resting, complete, options.classify);
  return out;
}

}  // namespace gallop
