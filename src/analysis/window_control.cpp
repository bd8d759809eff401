#include "gallop/analysis/window_control.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gallop/analysis/simulate.hpp"

namespace gallop {

const char* to_string(WindowRule r) {
  switch (r) {
    case WindowRule::fixed: return "fixed";
    case WindowRule::mser5: return "mser5";
    case WindowRule::periodic: return "periodic";
    case WindowRule::converged: return "converged";
    case WindowRule::max_transient: return "max_transient";
    case WindowRule::max_impacts: return "max_impacts";
    case WindowRule::run_ended: return "run_ended";
    case WindowRule::contact: return "contact";
    case WindowRule::max_contact: return "max_contact";
  }
  return "?";
}

namespace {

double periods_between(const SimTime& a, const SimTime& b) {
  return static_cast<double>(a.cycle - b.cycle) + (a.phase - b.phase) / (2 * std::numbers::pi);
}

// Each check is O(n): at geometrically spaced counts they cost O(n) in all.
std::int64_t next_check(std::int64_t n) { return n + std::max<std::int64_t>(1, n / 4); }

}  // namespace

Contraction section_contraction(const std::vector<SectionPoint>& all, const ClassifyOptions& o) {
  Contraction out;
  // The last 4096 events at most: the decay rate needs the trend, not the whole run.
  const std::size_t n_all = all.size(), from = n_all > 4096 ? n_all - 4096 : 0;
  const std::vector<SectionPoint> s(all.begin() + static_cast<std::ptrdiff_t>(from), all.end());
  const int n = static_cast<int>(s.size());
  double vscale = 0;
  for (const SectionPoint& q : s) vscale = std::max(vscale, std::fabs(q.velocity));
  const double vtol = o.velocity_tolerance * std::max(vscale, 1e-300);
  const int half = n / 2, max_p = std::min(o.max_period, half / 8);
  std::vector<double> best;
  for (int p = 1; p <= max_p; ++p) {
    std::vector<double> d;
    d.reserve(static_cast<std::size_t>(n - half));
    bool ok = true;
    for (int j = half; j < n && ok; ++j) {
      const SectionPoint &a = s[static_cast<std::size_t>(j)], &b = s[static_cast<std::size_t>(j - p)];
      ok = a.foot == b.foot && a.kind == b.kind;
      d.push_back(std::max(phase_distance(a.time.phase, b.time.phase) / o.phase_tolerance,
                           std::fabs(a.velocity - b.velocity) / vtol));
    }
    if (!ok) continue;
    // The p whose last eighth is closest to repeating.
    const auto tail = static_cast<std::ptrdiff_t>(d.size() - d.size() / 8);
    const double end = *std::max_element(d.begin() + tail, d.end());
    if (end < out.last_distance) out.last_distance = end, out.p = p, best = std::move(d);
  }
  if (out.p == 0) return out;
  out.decay = geometric_decay(best);
  out.slowly_contracting = out.decay.computed && out.decay.rate < 0 && out.decay.r2 >= 0.8 &&
                           out.decay.first - out.decay.last >= std::log(2.0) && out.last_distance > 1;
  return out;
}

WindowControl::WindowControl(const SimulateOptions& options, bool has_speed)
    : options_(options), has_speed_(has_speed) {}

bool WindowControl::transient_event(const SectionPoint& p, std::int64_t points_seen) {
  const std::size_t tail = static_cast<std::size_t>(2 * (options_.classify.repeats + 1) * options_.classify.max_period);
  transient_tail_.push_back(p);
  if (transient_tail_.size() > 2 * tail) transient_tail_.erase(transient_tail_.begin(), transient_tail_.end() - tail);
  if (!is_section_point(p.kind)) return false;
  velocity_.push_back(p.velocity);
  interval_.push_back(have_last_ ? periods_between(p.time, last_point_.time) : 0.0);
  surge_velocity_.push_back(p.surge_velocity);
  last_point_ = p, have_last_ = true;
  if (points_seen >= options_.max_transient) {
    transient_rule_ = WindowRule::max_transient;
    return true;
  }
  if (points_seen < next_transient_check_) return false;
  next_transient_check_ = next_check(points_seen);
  // A periodic orbit already repeating at the transient's end: nothing left to delete.
  const std::vector<SectionPoint> last(transient_tail_.end() - static_cast<std::ptrdiff_t>(
                                                                   std::min(tail, transient_tail_.size())),
                                       transient_tail_.end());
  if (classify(last, false, true, options_.classify).motion == MotionClass::periodic) {
    transient_rule_ = WindowRule::periodic;
    return true;
  }
  // MSER-5 on the velocity before each point, the drive periods since the one before
  // (the impact map's state, its phase unwrapped) and, with a speed, the surge velocity
  // after it; the transient is over when each one's truncation lies in its first half.
  // The first point's interval counts from the release, not from a point: left out.
  const auto accepted = [](std::span<const double> x) { return mser5(x).accepted; };
  const bool stationary = accepted(velocity_) && accepted(std::span<const double>(interval_).subspan(1)) &&
                          (!has_speed_ || accepted(surge_velocity_));
  if (!stationary) return false;
  transient_rule_ = WindowRule::mser5;
  return true;
}

void WindowControl::start(double surge) {
  mark_t_.assign(1, 0.0);
  mark_s_.assign(1, surge);
}

bool WindowControl::kept_event(const std::vector<SectionPoint>& section, double seconds, double surge,
                               std::int64_t kept_points, const std::function<LyapunovEstimate()>& lyapunov) {
  mark_t_.push_back(seconds);
  mark_s_.push_back(surge);
  if (kept_points >= options_.max_impacts) {
    kept_rule_ = WindowRule::max_impacts;
    slow_ = section_contraction(section, options_.classify).slowly_contracting &&
            classify(section, false, true, options_.classify).motion != MotionClass::periodic;
    return true;
  }
  if (kept_points < next_kept_check_ || !is_section_point(section.back().kind)) return false;
  next_kept_check_ = next_check(kept_points);
  Classification c = classify(section, false, true, options_.classify);
  if (c.motion == MotionClass::periodic && (c.gait_repeats || !has_speed_)) {
    kept_rule_ = WindowRule::periodic;
    periodic_repeats_ = options_.classify.repeats;
    periodic_events_ = c.points * periodic_repeats_;
    slow_ = false;
    return true;
  }
  if (c.motion == MotionClass::aperiodic) {
    const LyapunovEstimate l = lyapunov();
    if (l.computed) c = split_aperiodic(c, l.per_point, l.error);
  }
  slow_ = c.motion != MotionClass::periodic && section_contraction(section, options_.classify).slowly_contracting;
  const bool same = have_previous_ && previous_.motion == c.motion && previous_.period == c.period &&
                    previous_.cycles == c.cycles && previous_.unsettled == c.unsettled;
  previous_ = c, have_previous_ = true;
  // Still converging: a slow contraction, or an exponent negative beyond its error.
  const bool settling = slow_ || (c.motion == MotionClass::unsettled && c.unsettled == UnsettledReason::contracting);
  if (!same || settling || kept_points < min_converged_points) return false;
  if (has_speed_ && !speed_converged(false)) return false;
  kept_rule_ = WindowRule::converged;
  return true;
}

bool WindowControl::speed_converged(bool steady_contact) const {
  const BatchMeans v = speed();
  // 1 um/s: below it a speed's relative error means nothing (a motion without thrust).
  const double target = std::max(options_.speed_tolerance * std::fabs(v.mean), 1e-6);
  // The error holds only for batches longer than the speed's correlation (lag1 small). A
  // steady contact's batches agree to rounding, whose correlation means nothing: there an
  // error a thousandth of the target holds even if correlation hid a factor of 30.
  const bool independent = v.lag1 <= max_batch_correlation || (steady_contact && v.error <= 1e-3 * target);
  return v.error <= target && independent;
}

bool WindowControl::contact_mark(double seconds, double surge) {
  mark_t_.push_back(seconds);
  mark_s_.push_back(surge);
  const auto marks = static_cast<int>(mark_t_.size()) - 1;
  if (marks >= max_contact_marks) {
    kept_rule_ = WindowRule::max_contact;
    return true;
  }
  if (marks < min_contact_marks) return false;
  if (has_speed_ && !speed_converged(true)) return false;
  kept_rule_ = WindowRule::converged;
  return true;
}

BatchMeans WindowControl::speed() const {
  if (kept_rule_ == WindowRule::periodic && periodic_events_ > 0 &&
      mark_t_.size() > static_cast<std::size_t>(periodic_events_)) {
    const std::size_t from = mark_t_.size() - 1 - static_cast<std::size_t>(periodic_events_);
    return batch_rate(std::span<const double>(mark_t_).subspan(from), std::span<const double>(mark_s_).subspan(from),
                      periodic_repeats_);
  }
  return batch_rate(mark_t_, mark_s_, speed_batches);
}

}  // namespace gallop
