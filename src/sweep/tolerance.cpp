#include "gallop/sweep/tolerance.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <stdexcept>

#include "gallop/beam/beam.hpp"
#include "gallop/design/decimal_text.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"

namespace gallop {
namespace {

bool same_class(const Classification& a, const Classification& b) {
  if (a.motion != b.motion) return false;
  return a.motion != MotionClass::periodic || (a.period == b.period && a.cycles == b.cycles);
}

// "feet.positions[0]=0.0085 contact.restitution=0.55": design j's values, for messages.
std::string design_text(const Design& nominal, const ToleranceSpec& spec, std::int64_t j) {
  Design d;
  std::string s;
  try {
    perturbed_design(nominal, spec, j, d);
    for (const ToleranceKey& k : spec.keys) s += (s.empty() ? "" : " ") + k.key + "=" + get_key(d, k.key);
  } catch (const InputError&) {
  }
  return s;
}

}  // namespace

PointTolerance evaluate_tolerance(const Design& design, const SimulationSummary& nominal, const RunOptions& run) {
  PointTolerance t;
  t.designs = tolerance_designs(run.tolerance);
  std::int64_t kept = 0;
  double lo = nominal.speed_m_s, hi = nominal.speed_m_s;  // NaN unless friction: min/max skip NaN below
  Design d;
  for (std::int64_t j = 0; j < t.designs; ++j) {
    SimulationSummary s;
    try {
      perturbed_design(design, run.tolerance, j, d);
      s = simulate(d, analyze(d), run.simulate);
    } catch (const Cancelled&) {
      throw;
    } catch (const InputError& e) {
      throw InputError(e.culprit(), "tolerance design " + std::to_string(j) + " (" +
                                        design_text(design, run.tolerance, j) + "): " + e.reason());
    } catch (const std::exception& e) {
      throw std::runtime_error("tolerance design " + std::to_string(j) + " (" + design_text(design, run.tolerance, j) +
                               "): " + e.what());
    }
    kept += same_class(s.classification, nominal.classification) ? 1 : 0;
    const double v = s.speed_m_s;
    if (!std::isnan(v)) {
      lo = std::isnan(lo) ? v : std::min(lo, v);
      hi = std::isnan(hi) ? v : std::max(hi, v);
    }
  }
  t.class_kept = t.designs > 0 ? static_cast<double>(kept) / static_cast<double>(t.designs) : t.class_kept;
  t.speed_min_m_s = lo;
  t.speed_max_m_s = hi;
  return t;
}

namespace {

// The line a tolerance key is written on (0 when unknown).
int key_line(const Study& study, const std::string& key) {
  auto it = study.tolerance_lines.find(key);
  return it == study.tolerance_lines.end() ? 0 : it->second;
}

// The first perturbed-design problem at grid point `index` (`d`, `p` scratch designs):
// the key it is blamed on and why, or an empty key.
std::pair<std::string, std::string> problem_at(const Study& study, std::int64_t index, Design& d, Design& p,
                                               bool starts) {
  const ToleranceSpec& spec = study.run.tolerance;
  point_design(study, index, d);
  const std::int64_t n = tolerance_designs(spec);
  for (std::int64_t j = 0; j < n; ++j) {
    const std::vector<double> u = tolerance_offsets(spec, j);
    try {
      perturbed_design(d, spec, j, p);
      validate(p);
      if (starts) check_point_starts(p, RunOptions{study.run.simulate, {}, {}});
    } catch (const InputError& e) {
      // Blame the key moved furthest (one at a time and corners: the one that moved; else
      // the largest offset), unless the refusal names one of the keys.
      std::size_t blamed = 0;
      for (std::size_t k = 0; k < u.size(); ++k) {
        if (e.culprit() == spec.keys[k].key) return {spec.keys[k].key, e.reason()};
        if (std::fabs(u[k]) > std::fabs(u[blamed])) blamed = k;
      }
      return {spec.keys[blamed].key, e.culprit() + ": " + e.reason()};
    }
  }
  return {};
}

}  // namespace

void check_tolerance(const Study& study, int threads) {
  if (!study.run.has_tolerance()) return;
  const ToleranceSpec& spec = study.run.tolerance;
  const std::int64_t designs = tolerance_designs(spec);
  // The grid points checked: all of them, or point 0 and the axes through it.
  std::vector<std::int64_t> sample;
  const bool all = study.points <= max_tolerance_checks / std::max<std::int64_t>(designs, 1);
  if (!all) {
    std::int64_t stride = 1;
    sample.push_back(0);
    for (std::size_t a = study.axes.size(); a-- > 0;) {
      const std::int64_t n = study.axes[a].size(), checks = std::min<std::int64_t>(n, 256);
      for (std::int64_t k = 1; k < checks; ++k) sample.push_back((checks == n ? k : k * (n - 1) / (checks - 1)) * stride);
      stride *= n;
    }
    std::sort(sample.begin(), sample.end());
  }
  const std::int64_t count = all ? study.points : static_cast<std::int64_t>(sample.size());
  std::atomic<std::int64_t> first{count};
  auto scan = [&] {
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, count, 256), [&](const tbb::blocked_range<std::int64_t>& r) {
      Design d, p;
      for (std::int64_t i = r.begin(); i != r.end() && i < first.load(std::memory_order_relaxed); ++i) {
        if (problem_at(study, all ? i : sample[static_cast<std::size_t>(i)], d, p, false).first.empty()) continue;
        std::int64_t cur = first.load();
        while (i < cur && !first.compare_exchange_weak(cur, i)) {
        }
        break;
      }
    });
  };
  if (threads > 0) tbb::task_arena(threads).execute(scan);
  else scan();
  const bool bad = first.load() < count;
  const std::int64_t index = !bad ? 0 : all ? first.load() : sample[static_cast<std::size_t>(first.load())];
  Design d, p;
  const auto [key, why] = problem_at(study, index, d, p, !bad);  // no range problem: do the starts at point 0
  if (key.empty()) return;
  const std::vector<std::int64_t> c = point_coordinates(study, index);
  std::string at;
  for (std::size_t a = 0; a < study.axes.size(); ++a) at += (a ? ", " : "") + study.axes[a].key + "=" + study.axes[a].value(c[a]);
  const int line = key_line(study, key);
  double delta = 0;
  for (const ToleranceKey& k : spec.keys) delta = k.key == key ? k.delta : delta;
  throw InputError(study.source + (line ? ":" + std::to_string(line) : "") + ": " + key,
                   "its tolerance +/- " + shortest_decimal(delta) + " leaves the valid designs at grid point " + std::to_string(index + 1) + " of " +
                       std::to_string(study.points) + " (index " + std::to_string(index) + ": " + at + "): " + why);
}

}  // namespace gallop
