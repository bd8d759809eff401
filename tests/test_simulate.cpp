// simulate(): the summary's kinematic extremes against the event stream itself.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/analysis/simulate.hpp"

using namespace gallop;

TEST_CASE("max_pitch_rad is the largest pitch of the run, and 0 heave-only", "[simulate]") {
  // Between events the pitch is linear in time (flight) or carried by contacts that end
  // at events, so its largest magnitude over the window is reached at the window's
  // start or at an event: with no transient, at the initial state or an event state.
  for (const char* pitch : {"false", "true"}) {
    CAPTURE(pitch);
    Design d;
    set_key(d, "model.pitch", pitch);
    set_key(d, "init.height", "13.75e-6");
    set_key(d, "init.pitch", "1e-4");
    validate(d);
    const BeamResponse beam = analyze(d);
    SimulateOptions o;
    o.transient = 0;
    o.impacts = 40;
    o.stability = false;
    double largest = std::string(pitch) == "true" ? std::fabs(d.init.pitch) : 0.0;
    const SimulationSummary s = simulate(d, beam, o, [&largest](const Event& ev) {
      largest = std::max(largest, std::fabs(ev.state.body.pitch));
    });
    REQUIRE(s.kept == 40);
    if (std::string(pitch) == "false") {
      CHECK(s.max_pitch_rad == 0.0);
    } else {
      CHECK(s.max_pitch_rad > 1e-4);  // impacts off the centre of mass spin the body
      CHECK(s.max_pitch_rad == Approx(largest).epsilon(1e-12));
    }
  }
}
