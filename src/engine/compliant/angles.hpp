#pragma once
// sin and cos of local times inside one step from those of its start (the RHS stages and
// the samples of a step share them): angle addition with the Taylor polynomials of the
// offset's sin and cos, whose truncation is below 1e-18 for |offset| <= 0.4 rad (a step
// is at most 1/16 of a drive period, 0.39 rad); farther, the library's.
#include <cmath>

namespace gallop::compliant {

struct AngleFrom {
  double t0 = 0, sn0 = 0, cs0 = 1;  // the base time and its sin, cos
  void at(double t, double& sn, double& cs) const {
    const double h = t - t0;  // exact where it matters (Sterbenz: t within a factor 2 of t0, or t0 = 0)
    if (h == 0) {
      sn = sn0, cs = cs0;
      return;
    }
    if (!(std::fabs(h) <= 0.4)) {
      sn = std::sin(t), cs = std::cos(t);
      return;
    }
    const double h2 = h * h;
    const double s =
        h * (1 + h2 * (-1.0 / 6 + h2 * (1.0 / 120 + h2 * (-1.0 / 5040 + h2 * (1.0 / 362880 +
             h2 * (-1.0 / 39916800 + h2 * (1.0 / 6227020800.0)))))));
    const double c =
        1 + h2 * (-0.5 + h2 * (1.0 / 24 + h2 * (-1.0 / 720 + h2 * (1.0 / 40320 + h2 * (-1.0 / 3628800 +
            h2 * (1.0 / 479001600 + h2 * (-1.0 / 87178291200.0)))))));
    sn = sn0 * c + cs0 * s;
    cs = cs0 * c - sn0 * s;
  }
};

}  // namespace gallop::compliant
