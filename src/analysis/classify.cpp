#include "gallop/analysis/classify.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gallop {

const char* to_string(MotionClass c) {
  switch (c) {
    case MotionClass::periodic: return "periodic";
    case MotionClass::resting: return "resting";
    case MotionClass::aperiodic: return "aperiodic";
    case MotionClass::unsettled: return "unsettled";
    case MotionClass::chaotic: return "chaotic";
    case MotionClass::quasiperiodic: return "quasiperiodic";
    case MotionClass::out_of_model: return "out_of_model";
    case MotionClass::permanent_contact: return "permanent_contact";
  }
  return "?";
}

namespace {

// The pattern (the last p section events) named by its sticks and its resolved impacts:
// walking back cyclically from each stick, the impacts of its foot that approach ever
// faster going back (each slower than the one before it going forward) are its chatter
// run; a lift-off or another foot's event ends the run.
void name_sticking(const std::vector<SectionPoint>& pts, int p, Classification& out) {
  const std::size_t n = pts.size(), first = n - static_cast<std::size_t>(p);
  std::vector<bool> chatter(static_cast<std::size_t>(p), false);
  int sticks = 0;
  for (int i = 0; i < p; ++i) {
    const SectionPoint& stick = pts[first + static_cast<std::size_t>(i)];
    if (stick.kind != EventKind::stick) continue;
    ++sticks;
    double slower = 0;  // |approach rate| of the impact after the one examined
    for (int back = 1; back < p; ++back) {
      const int j = ((i - back) % p + p) % p;
      const SectionPoint& q = pts[first + static_cast<std::size_t>(j)];
      if (q.kind != EventKind::impact || q.foot != stick.foot) break;
      const double rate = std::fabs(q.velocity);
      if (back > 1 && !(rate > slower)) break;
      chatter[static_cast<std::size_t>(j)] = true;
      slower = rate;
    }
  }
  int resolved = 0;
  for (int i = 0; i < p; ++i)
    if (pts[first + static_cast<std::size_t>(i)].kind == EventKind::impact && !chatter[static_cast<std::size_t>(i)])
      ++resolved;
  out.sticks_per_pattern = sticks;
  out.resolved_impacts = resolved;
}

}  // namespace

Classification classify(const std::vector<SectionPoint>& pts, bool resting, bool complete,
                        const ClassifyOptions& opt) {
  Classification out;
  out.options = opt;
  if (resting) {
    out.motion = MotionClass::resting;
    return out;
  }
  double vscale = 0;
  double sscale = 0;
  for (const auto& p : pts) vscale = std::max(vscale, std::fabs(p.velocity));
  for (const auto& p : pts) sscale = std::max(sscale, std::fabs(p.surge_velocity));
  const double vtol = opt.velocity_tolerance * std::max(vscale, 1e-300);
  // The gait (surge velocity) repeats to the same relative tolerance, on the larger scale.
  const double stol = opt.velocity_tolerance * std::max({vscale, sscale, 1e-300});
  const int n = static_cast<int>(pts.size());
  const int max_p = std::min(opt.max_period, n / (opt.repeats + 1));
  for (int p = 1; p <= max_p; ++p) {
    // The last repeats * p points must each match the point p before them, with the
    // same whole number of periods between them.
    const int first = n - opt.repeats * p;
    std::int64_t k = -1;
    bool ok = true;
    for (int j = first; j < n && ok; ++j) {
      const SectionPoint& a = pts[j];
      const SectionPoint& b = pts[j - p];
      if (a.foot != b.foot || a.kind != b.kind) { ok = false; break; }
      if (phase_distance(a.time.phase, b.time.phase) > opt.phase_tolerance) { ok = false; break; }
      if (std::fabs(a.velocity - b.velocity) > vtol) { ok = false; break; }
      // Whole cycles between the two: phases match, so round the cycle difference.
      std::int64_t dk = a.time.cycle - b.time.cycle;
      if (a.time.phase - b.time.phase > std::numbers::pi) dk += 1;
      if (a.time.phase - b.time.phase < -std::numbers::pi) dk -= 1;
      if (k < 0) k = dk;
      else if (dk != k) ok = false;
    }
    if (!ok || k <= 0) continue;
    out.motion = MotionClass::periodic;
    out.points = p;
    out.cycles = k;
    out.period = static_cast<int>(std::count_if(pts.end() - p, pts.end(),
                                                [](const SectionPoint& s) { return is_section_point(s.kind); }));
    out.sticks = std::any_of(pts.end() - p, pts.end(), [](const SectionPoint& s) { return s.kind == EventKind::stick; });
    name_sticking(pts, p, out);
    out.gait_repeats = true;
    for (int j = first; j < n; ++j)
      if (std::fabs(pts[j].surge_velocity - pts[j - p].surge_velocity) > stol) out.gait_repeats = false;
    return out;
  }
  out.motion = complete && n > opt.repeats ? MotionClass::aperiodic : MotionClass::unsettled;
  if (out.motion == MotionClass::unsettled) out.unsettled = complete ? UnsettledReason::few_points : UnsettledReason::run_ended;
  return out;
}

Classification split_aperiodic(const Classification& c, double lyapunov, double error) {
  if (c.motion != MotionClass::aperiodic) return c;
  Classification out = c;
  out.motion = split_aperiodic(lyapunov, error, c.options);
  if (out.motion == MotionClass::unsettled)
    out.unsettled = std::isinf(lyapunov) ? UnsettledReason::superstable : UnsettledReason::contracting;
  return out;
}

const char* to_string(UnsettledReason r) {
  switch (r) {
    case UnsettledReason::none: return "";
    case UnsettledReason::run_ended: return "run_ended";
    case UnsettledReason::few_points: return "few_points";
    case UnsettledReason::contracting: return "contracting";
    case UnsettledReason::superstable: return "superstable";
    case UnsettledReason::slow: return "slow";
  }
  return "?";
}

MotionClass split_aperiodic(double lyapunov, double error, const ClassifyOptions& opt) {
  if (std::isnan(lyapunov)) return MotionClass::aperiodic;
  const double band = opt.lyapunov_sigmas * (std::isnan(error) ? 0.0 : error);
  if (lyapunov - band > opt.lyapunov_zero) return MotionClass::chaotic;
  if (lyapunov + band < -opt.lyapunov_zero) return MotionClass::unsettled;
  return MotionClass::quasiperiodic;
}

Classification small_angle_class(const Classification& equations, bool pitch, double max_pitch_run_rad) {
  if (!pitch || !(max_pitch_run_rad > equations.options.small_angle_limit_rad)) return equations;
  Classification out;
  out.motion = MotionClass::out_of_model;
  out.options = equations.options;
  return out;
}

}  // namespace gallop
