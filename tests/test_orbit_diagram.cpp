// Orbit diagrams with continuation (orbit_diagram.hpp) against the bouncing ball's
// closed forms (model.md s.4): varying table.gamma across Gamma_1,PD the classifier reads
// period 1 below, 2 above (the first period-2 step within 0.5 % of the closed form, in
// either walking direction), then 4 further up the cascade; the period-1 rows sit on
// the closed-form impact phase. Also the step values, the checks made before work, and
// the continuation state.
#include "catch_compat.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "gallop/design/errors.hpp"
#include "gallop/analysis/orbit_diagram.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

constexpr double pi = std::numbers::pi;

// e = 0.5, starting just above the table with the period-1 orbit's lab velocity.
Design cascade_design() {
  Design d = table_design(1.3, 0.5);
  set_key(d, "init.height", "1e-10");
  set_key(d, "init.velocity", "1.6e-4");
  validate(d);
  return d;
}

struct Walk {
  std::vector<OrbitStep> steps;
};
Walk walk(const Design& d, const OrbitVary& v, std::int64_t transient = 1000, std::int64_t impacts = 64) {
  SimulateOptions o;
  o.transient = transient;
  o.impacts = impacts;
  Walk w;
  orbit_diagram(d, v, o, [&w](const OrbitStep& s) {
    w.steps.push_back(s);
    return true;
  });
  return w;
}

}  // namespace

TEST_CASE("orbit diagram step values have exact ends and short decimals and --down reverses them", "[orbit_diagram]") {
  OrbitVary v{"table.gamma", 0.3, 0.9, 7, false};
  const std::vector<std::string> up = {"0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9"};
  for (std::int64_t i = 0; i < 7; ++i) CHECK(orbit_value_text(v, i) == up[static_cast<std::size_t>(i)]);
  v.down = true;
  for (std::int64_t i = 0; i < 7; ++i) CHECK(orbit_value_text(v, i) == up[static_cast<std::size_t>(6 - i)]);
  OrbitVary one{"table.gamma", 1.25, 7, 1, false};
  CHECK(orbit_value_text(one, 0) == "1.25");
  one.down = true;
  CHECK(orbit_value_text(one, 0) == "1.25");
}

TEST_CASE("orbit diagram numeric keys", "[orbit_diagram]") {
  for (const char* k : {"table.gamma", "contact.restitution", "stator.length", "drive.mode", "pzt.start", "init.velocity"})
    CHECK(is_numeric_key(k));
  for (const char* k : {"model.kind", "model.pitch", "model.beam", "contact.model", "floor.material", "feet.positions",
                        "feet.fractions", "no.such.key"})
    CHECK_FALSE(is_numeric_key(k));
}

TEST_CASE("orbit diagram input is checked before any work", "[orbit_diagram][input]") {
  const Design d = cascade_design();
  struct Case {
    OrbitVary v;
    std::string culprit;
  };
  auto vary = [](const char* key, double from, double to, std::int64_t steps, bool down) {
    OrbitVary v;
    v.key = key;
    v.from = from;
    v.to = to;
    v.steps = steps;
    v.down = down;
    return v;
  };
  const std::vector<Case> cases = {
      {vary("table.gama", 1, 2, 10, false), "table.gama"},
      {vary("model.kind", 1, 2, 10, false), "model.kind"},
      {vary("model.pitch", 0, 1, 2, false), "model.pitch"},
      {vary("feet.positions", 0.001, 0.002, 2, false), "feet.positions"},
      {vary("table.gamma", 1, 2, 0, false), "table.gamma"},
      {vary("table.gamma", 1, 2, -3, false), "table.gamma"},
      {vary("table.gamma", 1, 2, max_orbit_steps + 1, false), "table.gamma"},
      {vary("table.gamma", 1, std::nan(""), 4, false), "table.gamma"},
      {vary("contact.restitution", 0.5, 1.2, 8, false), "contact.restitution"},  // out of range at the last steps
      {vary("table.gamma", -1, 2, 4, true), "table.gamma"},                      // out of range at the far end
      {vary("drive.mode", 1, 2, 3, false), "drive.mode"},                        // 1.5 is not an integer
  };
  for (const auto& c : cases) {
    CAPTURE(c.v.key, c.v.from, c.v.to, c.v.steps);
    bool called = false;
    try {
      orbit_diagram(d, c.v, SimulateOptions{}, [&called](const OrbitStep&) {
        called = true;
        return true;
      });
      FAIL("no error");
    } catch (const InputError& e) {
      CHECK(e.culprit() == c.culprit);
    }
    CHECK_FALSE(called);
  }
  // The last value of a range is checked too: the error names it.
  try {
    check_orbit_vary(d, {"contact.restitution", 0.5, 1.0, 6, false});
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("value 1 ") != std::string::npos);
    // The varied key is the culprit once, not again in front of validate()'s reason.
    CHECK(std::string(e.what()).find("contact.restitution", 1) == std::string::npos);
  }
  // A step that makes another key invalid names that key in the reason.
  try {
    Design base;  // the crawler (on cascade_design(), the table, stator.length is refused as changing nothing)
    base.pzt.length = 20e-3;
    check_orbit_vary(base, {"stator.length", 28e-3, 10e-3, 3, false});
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(e.culprit() == "stator.length");
    CHECK(e.reason().find("pzt.length") != std::string::npos);
  }
}

TEST_CASE("orbit diagram across the period doubling of the table limit", "[orbit_diagram][table]") {
  const double e = 0.5, pd = gamma_pd(1, e);  // 1.5275
  const Design d = cascade_design();
  // 0.1 % steps over [1.45, 1.60].
  const OrbitVary up{"table.gamma", 1.45, 1.60, 101, false};
  for (bool down : {false, true}) {
    CAPTURE(down);
    OrbitVary v = up;
    v.down = down;
    const Walk w = walk(d, v);
    REQUIRE(w.steps.size() == 101);
    // Where the period changes in walking order, and that it changes once, 1 <-> 2.
    double first_two = std::nan(""), last_one = std::nan("");
    for (const OrbitStep& s : w.steps) {
      const Classification& c = s.summary.classification;
      CAPTURE(s.value, to_string(c.motion), c.period);
      // Right at the flip the multiplier is -1 and the orbit converges too slowly to
      // repeat within the tolerance (the classifier may read it quasiperiodic): allowed
      // within 0.5 % of Gamma_PD only.
      if (c.motion != MotionClass::periodic) {
        CHECK(std::fabs(s.value - pd) / pd < 0.005);
        continue;
      }
      REQUIRE((c.period == 1 || c.period == 2));
      CHECK(c.cycles == c.period);
      if (c.period == 2 && (std::isnan(first_two) || s.value < first_two)) first_two = s.value;
      if (c.period == 1 && (std::isnan(last_one) || s.value > last_one)) last_one = s.value;
      if (c.period == 1) {
        // The kept points sit on the closed-form orbit: cos(phi) = Gamma_1 / Gamma, before-rate
        // -2 pi g / (omega (1 + e)).
        // (Close to the flip the orbit is still converging, slowly: a looser tolerance.)
        const double tol = std::fabs(s.value - pd) / pd < 0.005 ? 1e-4 : 1e-6;
        const Plant p = analyze(table_design(s.value, e)).plant;
        for (const SectionPoint& pt : s.summary.section) {
          CHECK(std::cos(pt.time.phase) == Approx(gamma_n(1, e) / s.value).epsilon(tol));
          CHECK(pt.velocity == Approx(-2 * pi * p.gravity / (p.omega_rad_s * (1 + e))).epsilon(tol));
        }
      }
    }
    // Period 1 strictly below period 2: a single transition.
    CHECK(last_one < first_two);
    CHECK(std::fabs(first_two - pd) / pd < 0.005);
    CHECK(first_two >= pd);  // supercritical: no period 2 below the flip
  }
}

TEST_CASE("orbit diagram follows the cascade to period 4", "[orbit_diagram][table]") {
  // Further up (e = 0.5): period 2 up to about 1.665, then period 4, then 8 and chaos above 1.7.
  const Design d = cascade_design();
  const Walk w = walk(d, {"table.gamma", 1.40, 1.68, 29, false});
  REQUIRE(w.steps.size() == 29);
  std::vector<int> periods;
  for (const OrbitStep& s : w.steps) {
    CAPTURE(s.value, to_string(s.summary.classification.motion));
    REQUIRE(s.summary.classification.motion == MotionClass::periodic);
    periods.push_back(s.summary.classification.period);
  }
  // Non-decreasing 1 -> 2 -> 4 along the walk, each present.
  for (std::size_t i = 1; i < periods.size(); ++i) CHECK(periods[i] >= periods[i - 1]);
  CHECK(periods.front() == 1);
  CHECK(periods.back() == 4);
  CHECK(std::count(periods.begin(), periods.end(), 2) > 5);
  // Kept points per step: one per section point, four distinct phases at period 4.
  CHECK(w.steps.back().summary.section.size() == 64);
}

TEST_CASE("orbit diagram continuation starts each step where the last ended", "[orbit_diagram]") {
  // Step 0 from design.init, later steps from the previous final state: a single-step
  // rerun from that state gives the same section as the walk.
  const Design d = cascade_design();
  const Walk w = walk(d, {"table.gamma", 1.5, 1.56, 3, false}, 300, 16);
  REQUIRE(w.steps.size() == 3);
  Design d2 = d;
  set_key(d2, "table.gamma", "1.53");
  SimulateOptions o;
  o.transient = 300;
  o.impacts = 16;
  o.initial = continuation_state(w.steps[0].summary.final_state, contact_system(d2, analyze(d2)));
  const SimulationSummary again = simulate(d2, analyze(d2), o);
  REQUIRE(again.section.size() == w.steps[1].summary.section.size());
  for (std::size_t i = 0; i < again.section.size(); ++i) {
    CHECK(again.section[i].time.phase == w.steps[1].summary.section[i].time.phase);
    CHECK(again.section[i].velocity == w.steps[1].summary.section[i].velocity);
  }
}

TEST_CASE("orbit diagram continuation lifts a foot the new design puts below the floor", "[orbit_diagram]") {
  // Just after an impact at phase 1 on a table of amplitude A (gap 0), moved to a
  // table twice as large: the ball would be inside the table; it is lifted to its surface.
  const ContactSystem small = system_of(table_design(1.0, 0.5)), large = system_of(table_design(2.0, 0.5));
  State s;
  s.time = SimTime{12345, 1.0};
  s.body.height = small.amplitude[0] * std::sin(1.0);
  s.body.velocity = 1e-4;
  s.contact[0] = FootContact::stuck;
  const State t = continuation_state(s, large);
  CHECK(t.time.cycle == 0);
  CHECK(t.time.phase == 1.0);
  CHECK(t.contact[0] == FootContact::free);
  CHECK(t.body.velocity == 1e-4);
  CHECK(t.body.height == Approx(large.amplitude[0] * std::sin(1.0)).epsilon(1e-12));
  // A smaller table leaves the ball where it was (above it).
  const State u = continuation_state(s, system_of(table_design(0.5, 0.5)));
  CHECK(u.body.height == s.body.height);
}
