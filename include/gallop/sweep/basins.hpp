#pragma once
// A basin census (model.md s.8): many release states of one design, each simulated and
// named by the attractor it settles on (analysis/attractor.hpp), then grouped. The
// release states are a grid over some of the release-state keys (init.height,
// init.velocity, init.pitch, init.pitch_rate, init.phase) or uniform random samples in a
// box over them; every other key is the design's. The fraction of the states that
// reach each attractor estimates the relative volume of its basin in the box, with
// standard error sqrt(f (1 - f) / N) (exact for random samples; for a grid, the same
// number as a guide). On a grid the share of states with a grid neighbour on another
// attractor measures how interleaved the basins are (1: every state sits on a
// boundary at this resolution).
//
// Determinism: a state's values come from its index alone (random samples from a
// counter-based generator keyed by the seed), its simulation from its design, and the
// grouping runs in index order: the census is the same for any thread count.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "gallop/analysis/attractor.hpp"
#include "gallop/analysis/orbit_diagram.hpp"
#include "gallop/sweep/basin_spec.hpp"
#include "gallop/design/design.hpp"
#include "gallop/sweep/sweep_point.hpp"

namespace gallop {

// Largest number of release states a census runs.
inline constexpr std::int64_t max_basin_states = 10'000'000;
// Largest number of states a census at every step of a --vary runs in all.
inline constexpr std::int64_t max_basin_walk_states = 10'000'000'000LL;

// What the refusals call the spec's parts: the basins command's options, or a study's
// [basins] fields.
struct BasinNames {
  std::string grid = "--grid", range = "--range", samples = "--samples";
  static BasinNames study() { return {"basins.ranges", "basins.ranges", "basins.samples"}; }
};

// Checks the spec against `base` (a validated design): release keys only, each at most
// once, finite ranges inside the key's own range (FROM < TO unless one grid value),
// counts >= 1, a total within max_basin_states, and every state above the floor at its
// release. Throws InputError naming the key or option (as `names` calls them).
void validate_basin_spec(const Design& base, const BasinSpec& spec, const BasinNames& names = {});

std::int64_t basin_states(const BasinSpec& spec);
// The memory a census of `spec` holds besides its runs, bytes: every state's attractor
// signature (a chaotic state's occupancy cells, the usual largest), Floquet modulus,
// Lyapunov exponent and attractor id. About 0.9 kB a state; a long periodic pattern holds more.
double basin_census_bytes(const BasinSpec& spec);
// The axis values of state `index`, in spec.axes order.
std::vector<double> release_values(const BasinSpec& spec, std::int64_t index);
// `base` with those values set.
Design release_design(const Design& base, const BasinSpec& spec, const std::vector<double>& values);

struct BasinAttractor {
  int id = 0;
  AttractorSignature signature;         // its representative's (the first state on it)
  std::int64_t representative = 0;     // that state's index
  std::int64_t count = 0;
  double fraction = 0, fraction_stderr = 0;
  double floquet_modulus_max = std::numeric_limits<double>::quiet_NaN();  // representative's (NaN: none)
  double lyapunov = std::numeric_limits<double>::quiet_NaN();             // representative's, per point
  // Friction: the mean forward speed (m/s) of the releases that reach it, the standard
  // error of that mean (over the releases when two or more, else the one run's batch-means
  // error), and its range over the releases; NaN where speed is not modelled.
  double speed_m_s = std::numeric_limits<double>::quiet_NaN();
  double speed_stderr_m_s = std::numeric_limits<double>::quiet_NaN();
  double speed_min_m_s = std::numeric_limits<double>::quiet_NaN();
  double speed_max_m_s = std::numeric_limits<double>::quiet_NaN();
};

struct BasinCensus {
  std::int64_t states = 0;
  std::vector<int> attractor;          // per state: its attractor id
  std::vector<BasinAttractor> attractors;
  double boundary_share = std::numeric_limits<double>::quiet_NaN();  // grid only
  std::vector<double> speed_m_s;       // per state: its run's mean speed (NaN: not modelled)
  std::vector<WindowReport> window;    // per state: the window its run used
  // Over every release: the speed's mean, least and greatest (NaN: not modelled).
  double speed_mean_m_s = std::numeric_limits<double>::quiet_NaN();
  double speed_min_m_s = std::numeric_limits<double>::quiet_NaN();
  double speed_max_m_s = std::numeric_limits<double>::quiet_NaN();
};

struct BasinProgress {
  std::int64_t done = 0, total = 0;
};

// Run the census on `threads` worker threads (0: all available). `progress` is called
// on the calling thread between blocks of states.
BasinCensus run_basins(const Design& base, const RunOptions& run, const BasinSpec& spec, int threads,
                       const std::function<void(const BasinProgress&)>& progress = {});

// Attractors followed over one design key (basin continuation, after Datseris, Luiz
// and Parlitz 2023): a census at every step of `vary` (the same release states at
// every step), each attractor continuing the nearest one of its kind at the step
// before (follow_attractors), so a branch id names one attractor along the parameter.
struct BasinStep {
  std::int64_t index = 0;
  std::string value_text;
  BasinCensus census;
  std::vector<int> branch;  // per attractor of census: its branch id
};
// `vary.key` must be a numeric design key other than the release keys (check_orbit_vary
// and this: InputError naming --vary), the states of all steps within max_basin_walk_states.
void check_basin_vary(const Design& base, const BasinSpec& spec, const OrbitVary& vary);
void follow_basins(const Design& base, const RunOptions& run, const BasinSpec& spec, const OrbitVary& vary, int threads,
                   const std::function<void(const BasinStep&)>& on_step);

}  // namespace gallop
