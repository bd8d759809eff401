#include "gallop/sweep/basins.hpp"
#include "gallop/sweep/counter_random.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/decimal_text.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/sweep/sweep.hpp"

namespace gallop {
namespace {

double* release_field(Design& d, std::string_view key) {
  if (key == "init.height") return &d.init.height;
  if (key == "init.velocity") return &d.init.velocity;
  if (key == "init.pitch") return &d.init.pitch;
  if (key == "init.pitch_rate") return &d.init.pitch_rate;
  if (key == "init.phase") return &d.init.phase;
  return nullptr;
}

// The random release states, uniform in [0, 1) from (seed, state, axis).
double release_uniform(std::uint64_t seed, std::int64_t index, std::size_t axis) {
  return counter_uniform(seed, static_cast<std::uint64_t>(index) * 8 + axis + 1);
}

}  // namespace

bool ReleaseAxis::periodic() const {
  constexpr double two_pi = 2 * std::numbers::pi;
  return key == "init.phase" && std::fabs((to - from) - two_pi) <= 1e-12 * two_pi;
}

const std::vector<std::string>& release_keys() {
  static const std::vector<std::string> keys = {"init.height", "init.velocity", "init.pitch", "init.pitch_rate",
                                                "init.phase"};
  return keys;
}

bool is_release_key(std::string_view key) {
  return std::find(release_keys().begin(), release_keys().end(), key) != release_keys().end();
}

std::int64_t basin_states(const BasinSpec& spec) {
  if (spec.random) return spec.samples;
  std::int64_t n = 1;
  for (const ReleaseAxis& a : spec.axes) n *= a.count;
  return n;
}

std::vector<double> release_values(const BasinSpec& spec, std::int64_t index) {
  std::vector<double> v(spec.axes.size());
  if (spec.random) {
    for (std::size_t j = 0; j < spec.axes.size(); ++j) {
      const ReleaseAxis& a = spec.axes[j];
      v[j] = a.from + (a.to - a.from) * release_uniform(spec.seed, index, j);
    }
    return v;
  }
  for (std::size_t j = spec.axes.size(); j-- > 0;) {  // the last axis varies fastest
    const ReleaseAxis& a = spec.axes[j];
    const std::int64_t i = index % a.count;
    index /= a.count;
    if (a.periodic()) {
      v[j] = a.from + (a.to - a.from) * static_cast<double>(i) / static_cast<double>(a.count);
      continue;
    }
    v[j] = a.count == 1 ? a.from
                        : (i == a.count - 1 ? a.to
                                            : a.from + (a.to - a.from) * static_cast<double>(i) /
                                                           static_cast<double>(a.count - 1));
  }
  return v;
}

Design release_design(const Design& base, const BasinSpec& spec, const std::vector<double>& values) {
  Design d = base;
  for (std::size_t j = 0; j < spec.axes.size(); ++j) *release_field(d, spec.axes[j].key) = values[j];
  return d;
}

double basin_census_bytes(const BasinSpec& spec) {
  const AttractorOptions& o = spec.attractor;
  const double cells = static_cast<double>(max_feet) * o.phase_cells * o.speed_cells;
  constexpr double heap_block = 16;  // the allocator's header of the occupancy vector
  const double per_state = sizeof(AttractorSignature) + cells * sizeof(double) + heap_block + 2 * sizeof(double) +
                           sizeof(int);
  return per_state * static_cast<double>(basin_states(spec));
}

void validate_basin_spec(const Design& base, const BasinSpec& spec, const BasinNames& names) {
  const std::string where = spec.random ? names.range : names.grid;
  if (spec.axes.empty()) throw InputError(where, "no release-state key to vary");
  for (std::size_t j = 0; j < spec.axes.size(); ++j) {
    const ReleaseAxis& a = spec.axes[j];
    const std::string name = where + " " + a.key;
    if (!is_release_key(a.key))
      throw InputError(name, "is not a release-state key (init.height, init.velocity, init.pitch, init.pitch_rate, "
                             "init.phase)");
    for (std::size_t k = 0; k < j; ++k)
      if (spec.axes[k].key == a.key) throw InputError(name, "is given twice");
    if (!std::isfinite(a.from) || !std::isfinite(a.to)) throw InputError(name, "FROM and TO must be finite");
    if (!spec.random && a.count < 1) throw InputError(name, "N = " + std::to_string(a.count) + " must be at least 1");
    const bool single = !spec.random && a.count == 1;
    if (!single && !(a.from < a.to)) throw InputError(name, "FROM must be below TO");
    if (a.key == "init.pitch" || a.key == "init.pitch_rate") {
      if (base.model.kind == ModelKind::table)
        throw InputError(name, "the table's one foot has no pitch (model.kind=table)");
      if (!pitch_of(base)) throw InputError(name, "needs model.pitch=true (a heave-only body has no pitch)");
    }
    // Both ends must be valid values of the key (the key's own range, in validate()); a
    // random box's upper end is open; a whole period of the drive phase ends a step short.
    const double last = spec.random ? std::nextafter(a.to, a.from)
                        : a.periodic() ? a.from + (a.to - a.from) * static_cast<double>(a.count - 1) /
                                                  static_cast<double>(a.count)
                                       : a.to;
    for (double x : {a.from, last}) {
      Design d = base;
      *release_field(d, a.key) = x;
      try {
        validate(d);
      } catch (const InputError& e) {
        throw InputError(name, "value " + shortest_decimal(x) + ": " + e.reason());
      }
    }
  }
  if (spec.random && (spec.samples < 1 || spec.samples > max_basin_states))
    throw InputError(names.samples, std::to_string(spec.samples) + " is out of range: must be in [1, " +
                                        std::to_string(max_basin_states) + "]");
  if (!spec.random) {
    double n = 1;
    for (const ReleaseAxis& a : spec.axes) n *= static_cast<double>(a.count);
    if (n > static_cast<double>(max_basin_states))
      throw InputError(names.grid, "the grid has " + shortest_decimal(n) + " states, more than the limit " +
                                       std::to_string(max_basin_states));
  }
  // Every state above the floor at release (a state below it has no motion to name).
  const BeamResponse beam = analyze(base);
  const ContactSystem system = contact_system(base, beam);
  const std::int64_t n = basin_states(spec);
  for (std::int64_t i = 0; i < n; ++i) {
    const std::vector<double> v = release_values(spec, i);
    try {
      initial_state(release_design(base, spec, v), system);
    } catch (const InputError& e) {
      std::string state;
      for (std::size_t j = 0; j < v.size(); ++j) state += (j ? ", " : "") + spec.axes[j].key + " = " + shortest_decimal(v[j]);
      throw InputError(where, "release state " + std::to_string(i) + " (" + state + "): " + e.reason() +
                                  "; raise the init.height range");
    }
  }
}

namespace {

// Each attractor's speed from its releases' runs, in state order (the same sums on any
// thread count): the mean, its standard error (the releases' spread over sqrt(count);
// one release: its own batch-means error) and the range; and the census's over all.
void add_speeds(BasinCensus& out, const std::vector<double>& speed, const std::vector<double>& speed_error) {
  out.speed_m_s = speed;
  struct Sums {
    double sum = 0, sum2 = 0, lo = INFINITY, hi = -INFINITY;
    std::int64_t n = 0;
    void add(double v) { sum += v, sum2 += v * v, lo = std::fmin(lo, v), hi = std::fmax(hi, v), ++n; }
  };
  std::vector<Sums> per(out.attractors.size());
  Sums all;
  for (std::size_t i = 0; i < speed.size(); ++i) {
    if (std::isnan(speed[i])) continue;
    per[static_cast<std::size_t>(out.attractor[i])].add(speed[i]);
    all.add(speed[i]);
  }
  for (BasinAttractor& a : out.attractors) {
    const Sums& t = per[static_cast<std::size_t>(a.id)];
    if (t.n == 0) continue;
    a.speed_m_s = t.sum / static_cast<double>(t.n);
    a.speed_min_m_s = t.lo;
    a.speed_max_m_s = t.hi;
    if (t.n == 1) {
      a.speed_stderr_m_s = speed_error[static_cast<std::size_t>(a.representative)];
    } else {
      const double var = std::fmax(0.0, (t.sum2 - t.sum * a.speed_m_s) / static_cast<double>(t.n - 1));
      a.speed_stderr_m_s = std::sqrt(var / static_cast<double>(t.n));
    }
  }
  if (all.n > 0) {
    out.speed_mean_m_s = all.sum / static_cast<double>(all.n);
    out.speed_min_m_s = all.lo;
    out.speed_max_m_s = all.hi;
  }
}

}  // namespace

BasinCensus run_basins(const Design& base, const RunOptions& run, const BasinSpec& spec, int threads,
                       const std::function<void(const BasinProgress&)>& progress) {
  const BeamResponse beam = analyze(base);
  const double speed_scale = contact_system(base, beam).speed_scale();
  const std::int64_t n = basin_states(spec);
  std::vector<AttractorSignature> signatures(static_cast<std::size_t>(n));
  std::vector<double> floquet(static_cast<std::size_t>(n)), lyapunov(static_cast<std::size_t>(n));
  std::vector<double> speed(static_cast<std::size_t>(n)), speed_error(static_cast<std::size_t>(n));
  std::vector<WindowReport> window(static_cast<std::size_t>(n));
  auto simulate_state = [&](std::int64_t i) {
    const Design d = release_design(base, spec, release_values(spec, i));
    const SimulationSummary s = simulate(d, beam, run.simulate);
    const auto k = static_cast<std::size_t>(i);
    signatures[k] = attractor_signature(s.classification, s.section, speed_scale, spec.attractor);
    floquet[k] = s.floquet.computed ? s.floquet.max_modulus : std::numeric_limits<double>::quiet_NaN();
    lyapunov[k] = s.lyapunov.computed ? s.lyapunov.per_point : std::numeric_limits<double>::quiet_NaN();
    speed[k] = s.speed_m_s;
    speed_error[k] = s.speed_stderr_m_s;
    window[k] = s.window;
  };
  constexpr std::int64_t block = 256;
  if (threads == 1) {  // on the caller's thread (a sweep point's census runs inside the sweep's workers)
    for (std::int64_t i = 0; i < n; ++i) {
      simulate_state(i);
      if (progress && ((i + 1) % block == 0 || i + 1 == n)) progress(BasinProgress{i + 1, n});
    }
  } else {
    tbb::task_arena arena(sweep_threads(threads));
    for (std::int64_t first = 0; first < n; first += block) {
      const std::int64_t last = std::min(n, first + block);
      arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::int64_t>(first, last, 1),
                          [&](const tbb::blocked_range<std::int64_t>& r) {
                            for (std::int64_t i = r.begin(); i != r.end(); ++i) simulate_state(i);
                          });
      });
      if (progress) progress(BasinProgress{last, n});
    }
  }

  BasinCensus out;
  out.states = n;
  out.attractor = group_attractors(signatures, spec.attractor);
  for (std::int64_t i = 0; i < n; ++i) {
    const int id = out.attractor[static_cast<std::size_t>(i)];
    if (id == static_cast<int>(out.attractors.size())) {
      BasinAttractor a;
      a.id = id;
      a.signature = signatures[static_cast<std::size_t>(i)];
      a.representative = i;
      a.floquet_modulus_max = floquet[static_cast<std::size_t>(i)];
      a.lyapunov = lyapunov[static_cast<std::size_t>(i)];
      out.attractors.push_back(a);
    }
    ++out.attractors[static_cast<std::size_t>(id)].count;
  }
  for (BasinAttractor& a : out.attractors) {
    a.fraction = static_cast<double>(a.count) / static_cast<double>(n);
    a.fraction_stderr = std::sqrt(a.fraction * (1 - a.fraction) / static_cast<double>(n));
  }
  add_speeds(out, speed, speed_error);
  out.window = std::move(window);
  if (!spec.random) {
    // Share of states with a grid neighbour (one step along one axis) on another attractor.
    std::vector<std::int64_t> stride(spec.axes.size(), 1);
    for (std::size_t j = spec.axes.size() - 1; j-- > 0;) stride[j] = stride[j + 1] * spec.axes[j + 1].count;
    std::int64_t boundary = 0;
    for (std::int64_t i = 0; i < n; ++i) {
      const int id = out.attractor[static_cast<std::size_t>(i)];
      bool edge = false;
      for (std::size_t j = 0; j < spec.axes.size() && !edge; ++j) {
        const std::int64_t c = (i / stride[j]) % spec.axes[j].count;
        if (c > 0 && out.attractor[static_cast<std::size_t>(i - stride[j])] != id) edge = true;
        if (c + 1 < spec.axes[j].count && out.attractor[static_cast<std::size_t>(i + stride[j])] != id) edge = true;
      }
      boundary += edge;
    }
    out.boundary_share = static_cast<double>(boundary) / static_cast<double>(n);
  }
  return out;
}

void check_basin_vary(const Design& base, const BasinSpec& spec, const OrbitVary& vary) {
  if (is_release_key(vary.key))
    throw InputError("--vary " + vary.key, "is a release-state key: vary a design key, and grid or sample the release");
  check_orbit_vary(base, vary);
  // Before the states are checked one by one (a count beyond max_basin_states is refused there).
  double states = spec.random ? static_cast<double>(spec.samples) : 1;
  if (!spec.random)
    for (const ReleaseAxis& a : spec.axes) states *= static_cast<double>(a.count);
  if (states <= static_cast<double>(max_basin_states) && states * static_cast<double>(vary.steps) > max_basin_walk_states) {
    const auto n = static_cast<std::int64_t>(states);
    throw InputError("--vary " + vary.key, std::to_string(vary.steps) + " steps x " + std::to_string(n) + " states = " +
                                               std::to_string(n * vary.steps) + " states, more than the limit " +
                                               std::to_string(max_basin_walk_states) + " (a census at every step)");
  }
  // Each step's design must admit every release state (heights above the feet, say).
  for (std::int64_t i = 0; i < vary.steps; i += std::max<std::int64_t>(1, vary.steps - 1)) {
    Design d = base;
    set_key(d, vary.key, orbit_value_text(vary, i));
    try {
      validate_basin_spec(d, spec);
    } catch (const InputError& e) {
      throw InputError("--vary " + vary.key + "=" + orbit_value_text(vary, i), e.culprit() + ": " + e.reason());
    }
  }
}

void follow_basins(const Design& base, const RunOptions& run, const BasinSpec& spec, const OrbitVary& vary, int threads,
                   const std::function<void(const BasinStep&)>& on_step) {
  std::vector<AttractorSignature> previous;
  std::vector<int> previous_branch;
  int next_branch = 0;
  for (std::int64_t i = 0; i < vary.steps; ++i) {
    BasinStep step;
    step.index = i;
    step.value_text = orbit_value_text(vary, i);
    Design d = base;
    set_key(d, vary.key, step.value_text);
    validate_basin_spec(d, spec);
    step.census = run_basins(d, run, spec, threads);
    std::vector<AttractorSignature> current;
    for (const BasinAttractor& a : step.census.attractors) current.push_back(a.signature);
    step.branch = follow_attractors(previous, previous_branch, current, next_branch);
    previous = std::move(current);
    previous_branch = step.branch;
    on_step(step);
  }
}

}  // namespace gallop
