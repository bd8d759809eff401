#include "gallop/analysis/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <type_traits>

#include "gallop/engine/compliant_engine.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/engine/hertz_contact.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "gallop/analysis/stability.hpp"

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

constexpr double two_pi = 6.283185307179586476925286766559;

// Contact forces of the rigid model in the kept window: Newton impulses from the
// events, and the sticking forces between events in closed form. A stuck set S of feet
// carries N = W_SS^-1 (g - u_S''), u_i'' = -A_i omega^2 sin(phi + psi_i) (model.md s.3),
// i.e. per foot N_i(phi) = c_i + P_i sin(phi) + Q_i cos(phi).
struct RigidForces {
  int feet = 0;
  double omega = 0, gravity = 0, restitution = 0;
  double w[max_feet][max_feet] = {};  // Delassus matrix (heave-only: every entry 1/m)
  double amp[max_feet] = {}, psi[max_feet] = {};

  RigidForces(const Plant& plant, bool pitch, double e) {
    feet = static_cast<int>(plant.feet.size());
    omega = plant.omega_rad_s;
    gravity = plant.gravity;
    restitution = e;
    const double m = plant.body.mass_kg, I = plant.body.pitch_inertia_kgm2;
    for (int i = 0; i < feet; ++i) {
      amp[i] = plant.feet[i].amplitude_m;
      psi[i] = plant.feet[i].phase_rad;
      for (int j = 0; j < feet; ++j)
        w[i][j] = 1.0 / m + (pitch && I > 0 ? plant.feet[i].lever_m * plant.feet[j].lever_m / I : 0.0);
    }
  }
  double effective_mass(int i) const { return 1.0 / w[i][i]; }

  // Coefficients of N_i for the stuck set `mask`; false when the set carries no force law.
  bool coefficients(unsigned mask, double c[], double P[], double Q[]) const {
    double M[max_feet][max_feet] = {};  // W_SS^-1, zero off the set
    if (mask == 1u || mask == 2u) {
      const int i = mask == 1u ? 0 : 1;
      M[i][i] = 1.0 / w[i][i];
    } else if (mask == 3u) {
      const double det = w[0][0] * w[1][1] - w[0][1] * w[1][0];
      if (std::fabs(det) > 1e-12 * w[0][0] * w[1][1]) {
        M[0][0] = w[1][1] / det, M[0][1] = -w[0][1] / det;
        M[1][0] = -w[1][0] / det, M[1][1] = w[0][0] / det;
      } else {  // heave-only, both feet held: the minimum-norm split of the load
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) M[i][j] = 0.25 / w[0][0];
      }
    } else {
      return false;
    }
    for (int i = 0; i < feet; ++i) {
      c[i] = P[i] = Q[i] = 0;
      for (int j = 0; j < feet; ++j) {
        c[i] += M[i][j] * gravity;
        P[i] += M[i][j] * amp[j] * omega * omega * std::cos(psi[j]);
        Q[i] += M[i][j] * amp[j] * omega * omega * std::sin(psi[j]);
      }
    }
    return true;
  }

  // Integral (N s) and peak (N) of each stuck foot's force from `from` over dt seconds.
  void stuck_interval(const State& from, double dt, double integral[], double peak[]) const {
    unsigned mask = 0;
    for (int i = 0; i < feet; ++i)
      if (from.contact[i] == FootContact::stuck) mask |= 1u << i;
    double c[max_feet], P[max_feet], Q[max_feet];
    if (!(dt > 0) || !coefficients(mask, c, P, Q)) return;
    const double pa = from.time.phase, span = omega * dt;
    const SimTime end = from.time.advanced(dt, omega);
    const double sa = std::sin(pa), ca = std::cos(pa), sb = std::sin(end.phase), cb = std::cos(end.phase);
    for (int i = 0; i < feet; ++i) {
      if (!(mask >> i & 1u)) continue;
      integral[i] += (c[i] * span - P[i] * (cb - ca) + Q[i] * (sb - sa)) / omega;
      const double R = std::hypot(P[i], Q[i]), beta = std::atan2(Q[i], P[i]);
      double top = std::max(c[i] + P[i] * sa + Q[i] * ca, c[i] + P[i] * sb + Q[i] * cb);
      // The maximum of c + R sin(phi + beta) is at phi = pi/2 - beta (mod 2 pi).
      double star = std::fmod(0.5 * 3.14159265358979323846 - beta - pa, two_pi);
      if (star < 0) star += two_pi;
      if (span >= two_pi || star <= span) top = c[i] + R;
      peak[i] = std::max(peak[i], top);
    }
  }
};

// Tracks the window after the transient: section points, apex heights, stuck time,
// contact forces.
struct SummaryObserver {
  const SimulateOptions& options;
  const EventTap& tap;
  double omega;
  double gravity;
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
      account_interval(previous, ev.time);
      account_forces(ev);
    }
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
    if (rigid) rigid->stuck_interval(s, dt, impulse.data(), peak.data());
  }

  // The contact impulse an event closes (compliant: the force integrated since the
  // previous event) or carries (rigid: Newton impulses; a chatter tail summed into a
  // stick event took m_eff v (1 + e)/(1 - e) for a tail started at rate v).
  void account_forces(const Event& ev) {
    for (size_t i = 0; i < impulse.size(); ++i) {
      if (!rigid) {
        impulse[i] += ev.impulse[i];
        peak[i] = std::max(peak[i], ev.peak_force[i]);
      } else if (ev.kind == EventKind::impact) {
        impulse[i] += ev.impulse[i];
      }
    }
    if (rigid && ev.kind == EventKind::stick && ev.foot >= 0 && ev.chatter_impacts > 0) {
      const double e = rigid->restitution;
      impulse[ev.foot] += rigid->effective_mass(ev.foot) * std::fabs(ev.velocity_before) * (1 + e) / (1 - e);
    }
  }
};

template <class Engine>
SimulationSummary summarise(const Engine& engine, const Design& design, const Plant& plant,
                            const SimulateOptions& options, const EventTap& tap, const RigidForces* rigid) {
  SimulationSummary out;
  State state = options.initial ? *options.initial : initial_state(design, plant);
  std::optional<StabilityObserver> stability;
  if constexpr (std::is_same_v<Engine, RigidEngine>)
    if (options.stability) stability.emplace(engine, state, options);
  const EventTap analysed = [&tap, &stability](const Event& ev) {
    if (tap) tap(ev);
    (*stability)(ev);
  };
  RunLimits limits;
  limits.max_events = options.max_events > 0 ? options.max_events : 8 * (options.transient + options.impacts) + 1000;
  limits.max_periods = options.max_periods > 0
                           ? options.max_periods
                           : std::max<std::int64_t>(100'000'000, 100'000 * (options.transient + options.impacts));

  const std::size_t nf = plant.feet.size();
  SummaryObserver obs{options, stability ? analysed : tap, plant.omega_rad_s, plant.gravity, out, state, rigid, 0, false, state.time,
                      std::vector<double>(nf, 0.0), std::vector<double>(nf, 0.0), std::vector<double>(nf, 0.0)};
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
  bool resting = rr.end == RunEnd::horizon &&
                 std::any_of(state.contact.begin(), state.contact.begin() + nf,
                             [](FootContact c) { return c == FootContact::stuck; });
  bool complete = out.kept >= options.impacts;
  out.classification = classify(out.section, resting, complete, options.classify);
  if (stability) stability->finish(out, options);
  out.final_state = state;
  return out;
}

}  // namespace

SimulationSummary simulate(const Design& design, const BeamResponse& beam, const SimulateOptions& options,
                           const EventTap& tap) {
  Plant plant = beam.plant;
  if (design.model.kind == ModelKind::table) plant.body.mass_kg = design.table.mass;
  const bool pitch = design.model.pitch && design.model.kind == ModelKind::crawler;
  if (design.contact.model == ContactModel::compliant) {
    CompliantOptions co;
    co.restitution = design.contact.restitution;
    co.pitch = pitch;
    co.stiffness = contact_stiffness(design);
    const CompliantEngine engine(plant, co);
    return summarise(engine, design, plant, options, tap, nullptr);
  }
  RigidOptions ro;
  ro.restitution = design.contact.restitution;
  ro.pitch = pitch;
  const RigidEngine engine(plant, ro);
  const RigidForces forces(plant, pitch, ro.restitution);
  return summarise(engine, design, plant, options, tap, &forces);
}

}  // namespace gallop
