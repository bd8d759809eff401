#pragma once
// Orbit (bifurcation) diagrams with state continuation (model.md s.5): one numeric
// design key stepped over a range; at every step simulate() classifies the motion and
// keeps its impact map, the run starting from the state the previous step ended in, so
// the diagram follows one branch of attractors (walk up and down to see hysteresis).
// The first step starts from design.init.
//
// Continuation across a change of the design: the body state (Y, Y', theta, theta')
// and the drive phase carry over, the cycle count restarts at 0 (the dynamics is
// periodic in time), every foot starts free, and if the new feet motion puts a foot
// below the floor the body is raised until the lowest foot touches it (a formerly
// stuck foot then lands again at its own rate: the engine resolves it, impact or stick,
// at that same time).
//
// Numerics only: no I/O; the caller gets each step through a callback.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gallop/design/design.hpp"
#include "gallop/beam/plant.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/engine/contact_system.hpp"

namespace gallop {

inline constexpr std::int64_t max_orbit_steps = 1'000'000;

struct OrbitVary {
  std::string key;         // a numeric design key (design_keys.hpp)
  double from = 0, to = 0;
  std::int64_t steps = 1;  // values from..to inclusive, equally spaced (1: `from` only)
  bool down = false;       // walk to -> from
};

// The value of step i (walking order) as set_key text: both ends exactly `from` and
// `to`, between them the shortest decimal within rounding of the equally spaced value.
std::string orbit_value_text(const OrbitVary& vary, std::int64_t i);

// True for a design key that takes one number (not a name, a boolean or a list) in the
// design `on` (a list element must exist there).
bool is_numeric_key(const std::string& key, const Design& on = Design{});

// Everything that can be checked before work starts: a numeric key that can change
// something in `base` (key_without_effect), steps in [1, max_orbit_steps], finite
// bounds, every step's design (base with the key set) passing validate(), and at the
// first and last step the derived quantities analyze() checks. Throws InputError naming
// the key (and the step's value).
void check_orbit_vary(const Design& base, const OrbitVary& vary);
// The same for an interval KEY=FROM:TO without steps (continue): the key, finite bounds,
// and both ends' designs validated and analysed (the refusal names FROM or TO).
void check_vary_interval(const Design& base, const std::string& key, double from, double to);

struct OrbitStep {
  std::int64_t index = 0;  // 0-based, walking order
  std::string value_text;  // as set on the key
  double value = 0;
  SimulationSummary summary;
};

// Return false to stop the walk early.
using OrbitStepCallback = std::function<bool(const OrbitStep&)>;
// Optional: every event of every step as it happens, with the step's index, value text
// and drive frequency (varying a key may change it).
using OrbitEventTap =
    std::function<void(std::int64_t step, const std::string& value_text, double omega_rad_s, const Event&)>;

// The state a continuation step starts from: `s` (the previous step's final state)
// moved onto the contact system of the next step as described at the top.
State continuation_state(const State& s, const ContactSystem& system);

// Walk the steps (check_orbit_vary() first). `options.initial` is ignored: step 0
// starts from base's init, the others from the previous step's final state.
// Returns the number of steps completed.
std::int64_t orbit_diagram(const Design& base, const OrbitVary& vary, const SimulateOptions& options,
                           const OrbitStepCallback& on_step, const OrbitEventTap& tap = {});

}  // namespace gallop
