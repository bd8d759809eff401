#include "gallop/analysis/attractor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace gallop {
namespace {


bool periodic_match(const AttractorSignature& a, const AttractorSignature& b, const AttractorOptions& o) {
  const std::size_t n = a.pattern.size();
  if (n == 0 || b.pattern.size() != n) return false;
  double speed = 0;
  for (const auto& p : a.pattern) speed = std::max(speed, std::fabs(p.velocity));
  for (const auto& p : b.pattern) speed = std::max(speed, std::fabs(p.velocity));
  const double vtol = o.velocity_tolerance * std::max(speed, 1e-300);
  for (std::size_t shift = 0; shift < n; ++shift) {
    bool ok = true;
    for (std::size_t j = 0; j < n && ok; ++j) {
      const SectionPoint& p = a.pattern[j];
      const SectionPoint& q = b.pattern[(j + shift) % n];
      ok = p.foot == q.foot && p.kind == q.kind &&
           std::fabs(std::remainder(p.time.phase - q.time.phase, (2 * std::numbers::pi))) <= o.phase_tolerance &&
           std::fabs(p.velocity - q.velocity) <= vtol;
    }
    if (ok) return true;
  }
  return false;
}

bool has_occupancy(MotionClass m) {
  return m == MotionClass::chaotic || m == MotionClass::quasiperiodic || m == MotionClass::aperiodic;
}

}  // namespace

AttractorSignature attractor_signature(const Classification& c, const std::vector<SectionPoint>& section,
                                       double speed_scale, const AttractorOptions& o) {
  AttractorSignature s;
  s.motion = c.motion;
  if (c.motion == MotionClass::periodic) {
    s.period = c.period;
    s.cycles = c.cycles;
    s.sticks = c.sticks;
    s.sticks_per_pattern = c.sticks_per_pattern;
    s.resolved_impacts = c.resolved_impacts;
    const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(std::max(c.points, 0)), section.size());
    s.pattern.assign(section.end() - static_cast<std::ptrdiff_t>(n), section.end());
  } else if (has_occupancy(c.motion)) {
    int feet = 1;
    for (const auto& p : section) feet = std::max(feet, p.foot + 1);
    const int cells = feet * o.phase_cells * o.speed_cells;
    s.occupancy.assign(static_cast<std::size_t>(cells), 0.0);
    std::int64_t n = 0;
    for (const auto& p : section) {
      if (!is_section_point(p.kind)) continue;
      const int ph = std::clamp(static_cast<int>(p.time.phase / (2 * std::numbers::pi) * o.phase_cells), 0, o.phase_cells - 1);
      const double u = std::fabs(p.velocity) / std::max(speed_scale, 1e-300) / o.max_speed;
      const int sp = std::clamp(static_cast<int>(u * o.speed_cells), 0, o.speed_cells - 1);
      s.occupancy[static_cast<std::size_t>((std::max(p.foot, 0) * o.phase_cells + ph) * o.speed_cells + sp)] += 1;
      ++n;
    }
    if (n > 0)
      for (double& x : s.occupancy) x /= static_cast<double>(n);
  }
  return s;
}

bool same_attractor(const AttractorSignature& a, const AttractorSignature& b, const AttractorOptions& o) {
  if (a.motion != b.motion) return false;
  if (a.motion == MotionClass::periodic)
    return a.period == b.period && a.cycles == b.cycles && a.sticks == b.sticks && periodic_match(a, b, o);
  if (has_occupancy(a.motion)) {
    const std::size_t n = std::min(a.occupancy.size(), b.occupancy.size());
    double shared = 0;
    for (std::size_t i = 0; i < n; ++i) shared += std::min(a.occupancy[i], b.occupancy[i]);
    return shared >= o.overlap;
  }
  return true;  // resting, unsettled, out_of_model: one group per class
}

double attractor_distance(const AttractorSignature& a, const AttractorSignature& b) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (a.motion != b.motion) return inf;
  if (a.motion == MotionClass::periodic && a.sticks && b.sticks && a.cycles == b.cycles) {
    // Orbits that stick once per pattern: the number of chatter impacts before the
    // stick (P) changes with the parameter while the orbit does not, so they follow by
    // where their stick and lift-off events are.
    auto phase_of = [](const AttractorSignature& s, EventKind k) {
      for (const auto& p : s.pattern)
        if (p.kind == k) return p.time.phase;
      return -1.0;
    };
    double d = 0;
    for (EventKind k : {EventKind::stick, EventKind::liftoff}) {
      const double pa = phase_of(a, k), pb = phase_of(b, k);
      if ((pa < 0) != (pb < 0)) return inf;
      if (pa >= 0) d += std::fabs(std::remainder(pa - pb, (2 * std::numbers::pi)));
    }
    return d;
  }
  if (a.motion == MotionClass::periodic) {
    const std::size_t n = a.pattern.size();
    if (a.period != b.period || a.cycles != b.cycles || a.sticks != b.sticks || b.pattern.size() != n) return inf;
    double speed = 1e-300;
    for (const auto& p : a.pattern) speed = std::max(speed, std::fabs(p.velocity));
    for (const auto& p : b.pattern) speed = std::max(speed, std::fabs(p.velocity));
    double best = inf;
    for (std::size_t shift = 0; shift < n; ++shift) {
      double d = 0;
      for (std::size_t j = 0; j < n && d < inf; ++j) {
        const SectionPoint& p = a.pattern[j];
        const SectionPoint& q = b.pattern[(j + shift) % n];
        if (p.foot != q.foot || p.kind != q.kind) d = inf;
        else d = std::max(d, std::fabs(std::remainder(p.time.phase - q.time.phase, (2 * std::numbers::pi))) +
                                 std::fabs(p.velocity - q.velocity) / speed);
      }
      best = std::min(best, d);
    }
    return best;
  }
  if (has_occupancy(a.motion)) {
    double shared = 0;
    for (std::size_t i = 0; i < std::min(a.occupancy.size(), b.occupancy.size()); ++i)
      shared += std::min(a.occupancy[i], b.occupancy[i]);
    return 1 - shared;
  }
  return 0;
}

std::vector<int> follow_attractors(const std::vector<AttractorSignature>& previous, const std::vector<int>& previous_branch,
                                   const std::vector<AttractorSignature>& current, int& next_branch) {
  struct Pair {
    double d;
    std::size_t cur, prev;
  };
  std::vector<Pair> pairs;
  for (std::size_t c = 0; c < current.size(); ++c)
    for (std::size_t p = 0; p < previous.size(); ++p) {
      const double d = attractor_distance(previous[p], current[c]);
      if (d < std::numeric_limits<double>::infinity()) pairs.push_back({d, c, p});
    }
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return x.d < y.d; });
  std::vector<int> branch(current.size(), -1);
  std::vector<bool> taken(previous.size(), false);
  for (const Pair& q : pairs)
    if (branch[q.cur] < 0 && !taken[q.prev]) {
      branch[q.cur] = previous_branch[q.prev];
      taken[q.prev] = true;
    }
  for (int& b : branch)
    if (b < 0) b = next_branch++;
  return branch;
}

std::vector<int> group_attractors(const std::vector<AttractorSignature>& signatures, const AttractorOptions& o) {
  std::vector<int> id(signatures.size(), -1);
  std::vector<std::size_t> representative;
  for (std::size_t i = 0; i < signatures.size(); ++i) {
    for (std::size_t g = 0; g < representative.size() && id[i] < 0; ++g)
      if (same_attractor(signatures[representative[g]], signatures[i], o)) id[i] = static_cast<int>(g);
    if (id[i] < 0) {
      id[i] = static_cast<int>(representative.size());
      representative.push_back(i);
    }
  }
  return id;
}

}  // namespace gallop
