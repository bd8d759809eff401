#include "gallop/analysis/stability.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>

#include "gallop/analysis/section_point.hpp"

namespace gallop {
template <LinearisableEngine Engine>
StabilityObserver<Engine>::StabilityObserver(const Engine& engine, const State& initial, const SimulateOptions& options)
    : engine_(&engine),
      model_(engine.linearisation()),
      lyapunov_(model_, initial, analysis_skip(options)),
      before_recent_(initial),
      keep_(static_cast<std::size_t>(std::max(1, options.classify.max_period)) + 2),
      replay_options_(options.classify),
      tail_keep_(static_cast<std::size_t>(2 * (std::max(1, options.classify.repeats) + 1) *
                                          std::max(1, options.classify.max_period))) {
  recent_.reserve(keep_);
  replay_options_.phase_tolerance = std::min(replay_options_.phase_tolerance, replay_tolerance);
  replay_options_.velocity_tolerance = std::min(replay_options_.velocity_tolerance, replay_tolerance);
}

template <LinearisableEngine Engine>
bool StabilityObserver<Engine>::operator()(const Event& ev) {
  lyapunov_(ev);
  if (is_section_event(ev.kind)) {
    if (recent_.size() < keep_) {
      recent_.push_back(ev);
    } else {
      before_recent_ = recent_[oldest_].state;
      recent_[oldest_] = ev;
      oldest_ = (oldest_ + 1) % keep_;
    }
    if (replay_ && !replay_->active()) {
      tail_.push_back(section_point(ev));
      if (tail_.size() > 2 * tail_keep_) {  // memory stays bounded between checks
        tail_.erase(tail_.begin(), tail_.end() - static_cast<std::ptrdiff_t>(tail_keep_));
        tail_trimmed_ = true;
      }
      if (is_section_point(ev.kind) && ++points_ >= next_check_) {
        next_check_ = points_ + std::max<std::int64_t>(1, points_ / 4);
        consider_replay();
      }
    }
  }
  return true;
}

namespace {
// a and b (the states a pattern apart) agree in their contacts and, to replay_tolerance of
// each coordinate's largest magnitude over `events`, in every coordinate but the surge X.
bool state_repeats(const State& a, const State& b, const std::vector<Event>& events, double tolerance) {
  if (a.contact != b.contact || a.slip != b.slip) return false;
  const auto coordinates = [](const BodyState& s) {
    return std::array<double, 5>{s.height, s.velocity, s.pitch, s.pitch_rate, s.surge_velocity};
  };
  std::array<double, 5> scale{};
  for (const Event& ev : events) {
    const std::array<double, 5> x = coordinates(ev.state.body);
    for (std::size_t i = 0; i < x.size(); ++i) scale[i] = std::max(scale[i], std::fabs(x[i]));
  }
  const std::array<double, 5> xa = coordinates(a.body), xb = coordinates(b.body);
  for (std::size_t i = 0; i < xa.size(); ++i)
    if (std::fabs(xa[i] - xb[i]) > tolerance * scale[i]) return false;
  return true;
}
}  // namespace

// The tail repeats to replay_tolerance with a whole pattern in the ring, and the
// pattern's multipliers (Newton, or the monodromy of a sticking pattern) are all inside
// the unit circle: replay it from here.
template <LinearisableEngine Engine>
void StabilityObserver<Engine>::consider_replay() {
  // The last tail_keep_ events once more than twice as many came since the last check.
  if (tail_trimmed_ || tail_.size() > 2 * tail_keep_)
    tail_.erase(tail_.begin(), tail_.end() - static_cast<std::ptrdiff_t>(std::min(tail_keep_, tail_.size())));
  tail_trimmed_ = false;
  const Classification c = classify(tail_, false, true, replay_options_);
  if (c.motion != MotionClass::periodic || !c.gait_repeats) return;
  const std::size_t pattern = static_cast<std::size_t>(c.points);
  if (pattern >= recent_.size()) return;  // the state before the pattern is in the ring too
  const std::vector<Event> events = recent_in_order();
  // The whole state repeats, not only the section's phase and velocity (with pitch, a
  // sticking pattern can repeat those while the pitch drifts along a neutral direction).
  const State& before = events[events.size() - pattern - 1].state;
  if (!state_repeats(before, events.back().state, events, replay_tolerance)) return;
  // Strictly contracting: a neutral multiplier (1) would let the replay freeze a drift.
  const FloquetResult f = floquet_of_pattern(*engine_, model_, before_recent_, events, c.points, c.cycles);
  if (!f.computed || !(f.max_modulus < 1 - 1e-6)) return;
  const double surge_step = events.back().state.body.surge - before.body.surge;
  replay_->start(std::vector<Event>(events.end() - static_cast<std::ptrdiff_t>(pattern), events.end()), c.cycles,
                 surge_step);
  // The exponents then grow at the orbit's own rates, log|lambda| per pattern (a pattern
  // with a stick keeps mapping: its projections remove directions exactly, -inf).
  if (f.method == "newton" && !c.sticks && c.period > 0 && static_cast<int>(f.multipliers.size()) == model_.dim()) {
    std::vector<double> growth;
    for (const auto& m : f.multipliers) growth.push_back(std::log(std::abs(m)) / c.period);
    std::sort(growth.begin(), growth.end(), std::greater<>());
    lyapunov_.repeat_growth(std::move(growth));
  }
  tail_.clear();
  tail_.shrink_to_fit();
}

template <LinearisableEngine Engine>
std::vector<Event> StabilityObserver<Engine>::recent_in_order() const {
  std::vector<Event> out;
  out.reserve(recent_.size());
  for (std::size_t i = 0; i < recent_.size(); ++i) out.push_back(recent_[(oldest_ + i) % recent_.size()]);
  return out;
}

template <LinearisableEngine Engine>
FloquetResult floquet_of_pattern(const Engine& engine, const TangentModel& model, const State& start,
                                 const std::vector<Event>& events, int pattern, std::int64_t cycles) {
  FloquetResult out;
  const int n = static_cast<int>(events.size());
  if (pattern < 1 || pattern > n || cycles < 1) return out;
  const int first = n - pattern;
  int impacts = 0, section = -1;
  for (int j = first; j < n; ++j) {
    const Event& ev = events[static_cast<std::size_t>(j)];
    if (ev.kind != EventKind::impact) continue;
    ++impacts;
    bool newton_impact = ev.velocity_before < 0 && ev.foot >= 0 && ev.impulse[static_cast<std::size_t>(ev.foot)] > 0;
    if (newton_impact && model.stuck_set(ev.state) == 0) section = j;
  }
  if (section >= 0) {
    const Event& ev = events[static_cast<std::size_t>(section)];
    const SectionState guess{ev.time.phase, ev.state.body.velocity, ev.state.body.pitch, ev.state.body.pitch_rate};
    const NewtonOptions newton;
    PeriodicOrbit orbit = solve_periodic_orbit(engine, model, ev.foot, guess, impacts, cycles, newton);
    // The orbit Newton found must be the simulated one (it started within the classifier's tolerance).
    const double dphi = std::remainder(orbit.z.phase - guess.phase, 2 * std::numbers::pi);
    const double vs = std::max(std::fabs(guess.velocity), model.gravity() / model.omega());
    const bool same =
        std::fabs(dphi) < newton.same_orbit && std::fabs(orbit.z.velocity - guess.velocity) < newton.same_orbit * vs;
    if (orbit.converged && same) {
      out.computed = true;
      out.method = "newton";
      out.multipliers = orbit.multipliers;
      out.max_modulus = orbit.max_modulus;
      out.iterations = orbit.iterations;
      out.residual = orbit.residual;
      return out;
    }
    out.note = orbit.converged ? "Newton converged to another orbit" : "Newton: " + orbit.failure;
  } else {
    out.note = impacts ? "every impact of the pattern has a foot stuck" : "the pattern has no Newton impact";
  }
  const State& from = first > 0 ? events[static_cast<std::size_t>(first - 1)].state : start;
  const std::vector<Event> period(events.begin() + first, events.end());
  out.computed = true;
  out.method = "monodromy";
  out.multipliers = multipliers_of(monodromy(model, from, period));
  out.max_modulus = out.multipliers.empty() ? 0.0 : std::abs(out.multipliers.front());
  return out;
}

template <LinearisableEngine Engine>
void StabilityObserver<Engine>::finish(SimulationSummary& s, const SimulateOptions&) const {
  s.lyapunov = lyapunov_.estimate();
  Classification& c = s.classification;
  if (s.lyapunov.computed) c = split_aperiodic(c, s.lyapunov.per_point, s.lyapunov.error);
  if (c.motion == MotionClass::periodic) {
    const std::vector<Event> events = recent_in_order();
    s.floquet = floquet_of_pattern(*engine_, model_, before_recent_, events, c.points, c.cycles);
    // Near a flip (a multiplier close to -1) a stable orbit of q points converges so
    // slowly that the section repeats after 2q points within the tolerance while
    // consecutive points still alternate: the classifier reads the doubled period. If
    // Newton finds a STABLE orbit of a divisor q of the pattern (same whole-cycle ratio)
    // right where the run is, that is the attractor: report it instead.
    if (s.floquet.method == "newton" && c.points == c.period && c.period > 1) {
      for (int q = 1; q < c.period; ++q) {
        if (c.period % q != 0 || (c.cycles * q) % c.period != 0) continue;
        const std::int64_t kq = c.cycles * q / c.period;
        FloquetResult fq = floquet_of_pattern(*engine_, model_, before_recent_, events, q, kq);
        if (fq.computed && fq.method == "newton" && fq.max_modulus < 1) {
          // The names rescaled with the pattern (all impacts: points == period).
          c.sticks_per_pattern = c.sticks_per_pattern * q / c.period;
          c.resolved_impacts = c.resolved_impacts * q / c.period;
          c.period = c.points = q;
          c.cycles = kq;
          s.floquet = fq;
          break;
        }
      }
    }
  }
}

template class StabilityObserver<RigidEngine>;
template FloquetResult floquet_of_pattern(const RigidEngine&, const TangentModel&, const State&,
                                          const std::vector<Event>&, int, std::int64_t);

}  // namespace gallop
