#pragma once
// One trajectory of a design, summarised: run the contact engine from the initial
// state, discard a transient, keep a window of section points and classify them.
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "gallop/analysis/classify.hpp"
#include "gallop/analysis/lyapunov.hpp"
#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/analysis/window_control.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/engine/run.hpp"

namespace gallop {

// The kept window (SimulateOptions::impacts) is held in memory: the classifier reads
// the whole section, --section and orbit write it. A kept point is at most two section
// entries (a stick and its lift-off) of 40 B, doubled by vector growth: 160 B, so this
// bound keeps one run's window under 1 GiB. Callers refuse more (exit 2).
inline constexpr std::int64_t kept_window_bytes_per_point = 160;
inline constexpr std::int64_t max_kept_points = (std::int64_t{1} << 30) / kept_window_bytes_per_point;  // 6710886
static_assert(sizeof(SectionPoint) <= kept_window_bytes_per_point / 4);

struct SimulateOptions {
  // The window (docs/windows.md). `automatic` in both: adaptive, the transient ends when
  // MSER-5 finds the section stationary (window.hpp) and the kept window when the class
  // has converged and the speed's standard error is within speed_tolerance (or a periodic
  // orbit repeats), bounded by max_transient and max_impacts. Either one set (>= 0): the
  // fixed window of earlier versions, the other at fixed_default (200).
  static constexpr std::int64_t automatic = -1;
  static constexpr std::int64_t fixed_default = 200;
  std::int64_t transient = automatic;  // section points (impacts, sticks) discarded first
  std::int64_t impacts = automatic;    // section points kept and classified
  std::int64_t max_transient = 20'000;  // adaptive: bound on the transient, section points
  std::int64_t max_impacts = 20'000;    // adaptive: bound on the kept window, section points
  double speed_tolerance = 0.01;        // adaptive: speed stderr / |speed| that ends the window
  // A fixed window's kept points when only the transient is given (orbit keeps 64).
  std::int64_t fixed_impacts = fixed_default;
  std::int64_t max_events = 0;   // 0: 8 (transient + impacts) + 1000 (adaptive: of the bounds)
  // Simulated-time bound, drive periods; 0: 1e5 per requested point, at least 1e8
  // (a nominal-crawler flight lasts ~1e4 periods, so the bound binds only on a stall).
  std::int64_t max_periods = 0;

  bool fixed_window() const { return transient >= 0 || impacts >= 0; }
  // The transient and kept counts of a fixed window; of an adaptive one, their bounds.
  std::int64_t transient_bound() const {
    return fixed_window() ? (transient >= 0 ? transient : fixed_default) : max_transient;
  }
  std::int64_t impacts_bound() const {
    return fixed_window() ? (impacts >= 0 ? impacts : fixed_impacts) : max_impacts;
  }
  ClassifyOptions classify;
  // The Lyapunov exponents of the kept window and the split of a non-repeating section
  // into chaotic / quasiperiodic / unsettled (every engine: the rigid one's
  // linearisation, the compliant one's carried tangent vectors), and the Floquet
  // multipliers of a periodic motion (rigid: stability.hpp, on the impact map;
  // compliant: stroboscopic_orbit.hpp, also of a resting run's steady contact).
  bool stability = true;
  // With the rigid engine's stability analysis: once the section repeats to 1e-9 and the
  // pattern's multipliers are inside the unit circle, the rest of the run replays the
  // pattern instead of integrating it (pattern_replay.hpp; docs/methods.md). false: integrate
  // every event (the replay's own test compares the two).
  bool replay_periodic = true;
  // Start from this state instead of design.init (orbit continuation); nullopt: design.init.
  std::optional<State> initial;
  // Set asynchronously (a sweep's stop signal) to abandon the run: simulate reads it at
  // the run's first event and every 64th after (a relaxed load) and throws Cancelled.
  const std::atomic<bool>* cancel = nullptr;
};

// The points a stability analysis skips before it accumulates: a fixed window's
// transient; an adaptive one's starts when simulate() says (start_now()).
inline std::int64_t analysis_skip(const SimulateOptions& o) {
  return o.fixed_window() ? o.transient_bound() : std::numeric_limits<std::int64_t>::max();
}

struct SimulationSummary {
  // The class of the run: `equations` unless a heave + pitch run left the small-angle
  // model (max_pitch_run_rad > classify.small_angle_limit_rad), then out_of_model with
  // P = K = 0 (small_angle_class, classify.hpp).
  Classification classification;
  // What the small-angle equations' motion is (periodic, chaotic, ...), whatever its
  // pitch: the classification itself unless out_of_model. The Lyapunov exponents and
  // Floquet multipliers below are of this motion; for an out_of_model run they describe
  // the equations only, not a crawler (computed all the same, and reported as such).
  Classification equations;
  std::int64_t events = 0;         // every event of the run
  std::int64_t impacts = 0;        // Newton impacts of the run (chatter tails not counted)
  std::int64_t chatter_impacts = 0;  // impacts summed analytically into stick events
  // Of `events`, those replayed from a confirmed stable periodic orbit, not integrated
  // (SimulateOptions::replay_periodic).
  std::int64_t replayed_events = 0;
  std::int64_t kept = 0;           // section points kept after the transient
  RunEnd end = RunEnd::horizon;
  double simulated_s = 0;          // simulated time of the whole run
  // The body's highest point in the kept window, above its resting height on a rigid
  // floor (the undeflected feet touching it; init.height's reference). On a compliant
  // floor a body that sinks in by more than its feet lift it stays below that: then
  // negative (mean_indentation_m says by how much the floor gives).
  double max_height_m = 0;
  // Largest |theta| in the kept window, and over the whole run from the initial state
  // (heave + pitch; 0 heave-only). The gaps are linear in theta (model.md s.3), a
  // small-angle model: the run's largest one decides out_of_model. Rigid contact: exact
  // (pitch is linear in time in flight, and its interior extreme while stuck is found in
  // closed form); compliant contact: the largest at events.
  double max_pitch_rad = 0;
  double max_pitch_run_rad = 0;
  std::vector<double> contact_fraction;  // per foot: time stuck / time of the kept window
                                         // (compliant contact: time indenting the floor)
  // Per foot, over the kept window: the mean contact force (total impulse / window; rigid:
  // Newton impulses + sticking force) and the peak force (rigid: of the sticking force
  // only, impacts being impulsive), N.
  std::vector<double> contact_force_mean_n;
  std::vector<double> contact_force_peak_n;
  // Compliant contact, per foot: the floor's indentation averaged over the kept window
  // (m; resting, the static sink (m g / K)^(2/3) for one foot). Empty with rigid contact.
  std::vector<double> mean_indentation_m;
  // Friction (a heave-only body, friction_modelled): the body's mean forward
  // speed over the kept window (its surge travelled / the window's time, m/s, along the
  // stator's +x) and its standard error (batch means over 16 stretches of the window's
  // section points; an adaptive window ended by a periodic orbit: over its last
  // `repeats` whole patterns, one batch each); per foot the share of its persistent-contact time spent sliding
  // (NaN for a foot never in persistent contact). NaN and empty where friction is not
  // modelled.
  double speed_m_s = std::numeric_limits<double>::quiet_NaN();
  double speed_stderr_m_s = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> slip_fraction;
  // Under a load F (load.force, toward -X): the power delivered against it, F speed_m_s
  // (W; 0 at zero load, negative where the load drives the body back), and its standard
  // error |F| speed_stderr_m_s. NaN where the speed is.
  double output_power_w = std::numeric_limits<double>::quiet_NaN();
  double output_power_stderr_w = std::numeric_limits<double>::quiet_NaN();
  // The input power (power.input: the patch's work on the modes, or the thesis' circuit;
  // stator_loading.hpp), W, and output_power_w / it. NaN where not computed.
  double input_power_w = std::numeric_limits<double>::quiet_NaN();
  double efficiency = std::numeric_limits<double>::quiet_NaN();
  // The window used: transient and kept, in section points and drive periods, and the
  // rule that ended each (fixed, or the adaptive window's; window_control.hpp).
  WindowReport window;
  std::vector<SectionPoint> section;     // the kept impact map
  LyapunovEstimate lyapunov;       // with options.stability (rigid and compliant contact)
  FloquetResult floquet;           // when `equations` is periodic (compliant: or resting), with options.stability
  // Why no stability analysis ran although options.stability asked for it (empty
  // otherwise): friction with pitch on a rigid floor has no linearisation yet.
  std::string stability_note;
  State final_state;               // where the run ended
};

// Optional tap that sees every event as it happens (the CLI's event log).
using EventTap = std::function<void(const Event&)>;

SimulationSummary simulate(const Design& design, const BeamResponse& beam, const SimulateOptions& options,
                           const EventTap& tap = {});

// Why an unsettled run is unsettled, as the CSV and JSON say it: the bound that ended it
// (max_events, max_periods, step_limit), few_points, contracting, superstable or slow
// (UnsettledReason); "" for every other class.
std::string unsettled_reason(const SimulationSummary& summary);

}  // namespace gallop
