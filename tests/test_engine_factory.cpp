// The factory's release state: init.height is above the resting height (the undeflected
// feet on the floor), so a foot whose vibration points down at init.phase is below the
// floor at a small height. The refusal names the lowest height that releases, and that
// height releases with the lowest foot exactly on the floor.
#include "catch_compat.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

#include "gallop/beam/beam.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/engine/engine_factory.hpp"

using namespace gallop;

namespace {
// The lowest height a refusal names ("init.height must be at least X m here").
double lowest_height_named(const Design& d) {
  const BeamResponse beam = analyze(d);
  try {
    (void)initial_state(d, contact_system(d, beam));
  } catch (const InputError& e) {
    REQUIRE(e.culprit() == "init.height");
    const std::string& r = e.reason();
    const auto at = r.find("at least ");
    REQUIRE(at != std::string::npos);
    return std::strtod(r.c_str() + at + 9, nullptr);
  }
  return -1;  // released
}
}  // namespace

TEST_CASE("initial_state: a height that buries a foot names the lowest height that releases", "[engine][input]") {
  for (double phase : {0.0, 1.0, 2.5, 4.0, 5.5}) {
    for (bool pitch : {false, true}) {
      INFO("init.phase " << phase << (pitch ? ", heave + pitch" : ", heave-only"));
      Design d;
      d.init.height = 0;
      d.init.phase = phase;
      d.model.pitch = pitch;
      if (pitch) d.init.pitch = 1e-4;  // the feet sit at -r theta: the lever moves them apart
      const BeamResponse beam = analyze(d);
      const ContactSystem system = contact_system(d, beam);
      // The closed form: the gap is Y + r_i theta + u_i(t) at the release phase (the feet's
      // deflection from their sinusoids), so the lowest height is -min_i (r_i theta + u_i).
      double lowest = 0;
      State at_zero;
      at_zero.time = SimTime::from_phase(phase);
      at_zero.body.pitch = system.pitch ? d.init.pitch : 0;
      for (int i = 0; i < system.feet; ++i) lowest = std::max(lowest, -system.gap(at_zero, i));
      const double named = lowest_height_named(d);
      if (lowest == 0) {
        CHECK(named == -1);  // every foot's deflection points up: 0 releases
        continue;
      }
      CHECK(named >= lowest);
      CHECK(named <= lowest * (1 + 2e-5));  // 6 digits, rounded up
      d.init.height = named;
      State s;
      REQUIRE_NOTHROW(s = initial_state(d, system));
      double min_gap = 1;
      for (int i = 0; i < system.feet; ++i) min_gap = std::min(min_gap, system.gap(s, i));
      CHECK(min_gap >= 0);
      CHECK(min_gap <= 2e-5 * lowest);  // the lowest foot on the floor, to the printed digits
    }
  }
}
