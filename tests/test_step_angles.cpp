// The compliant engine's sin and cos inside a step by angle addition from its start
// (src/engine/compliant/angles.hpp) against the library's, over the offsets a step takes.
#include "catch_compat.hpp"
#include <cmath>

#include "../src/engine/compliant/angles.hpp"

using gallop::compliant::AngleFrom;

TEST_CASE("sin and cos by angle addition from a step's start agree with the library's to a few ulp", "[compliant][angles]") {
  double worst = 0;
  for (int a = 0; a < 400; ++a) {
    const double t0 = 0.37 * a - 3.0;  // local times up to 64 drive periods, and below 0
    const AngleFrom from{t0, std::sin(t0), std::cos(t0)};
    for (int j = -40; j <= 40; ++j) {
      const double t = t0 + 0.4 * j / 40.0;
      double sn, cs;
      from.at(t, sn, cs);
      worst = std::max({worst, std::fabs(sn - std::sin(t)), std::fabs(cs - std::cos(t))});
    }
  }
  CHECK(worst < 8 * 2.3e-16);  // 4 ulp of 1 (the values are used as |u| <= amplitude)
  CHECK(worst > 0);            // the polynomial path was taken
  // Farther than a step: the library's, exactly.
  const AngleFrom from{1.0, std::sin(1.0), std::cos(1.0)};
  double sn, cs;
  from.at(2.0, sn, cs);
  CHECK(sn == std::sin(2.0));
  CHECK(cs == std::cos(2.0));
}
