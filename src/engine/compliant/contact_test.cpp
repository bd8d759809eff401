// The certified test's quintic fit (contact_test.hpp). What is searched is the engine's
// own solution: on a step [t0, t1], odeint's Dormand-Prince continuous extension
// x(t0 + s dt) = x0 + dt sum_j b_j(s) k_j has quintic weights b_j
// (runge_kutta_dopri5::calc_state), so q_i = Y + r_i P is a quintic in s. It is fitted
// from its values and rates at both ends (where the extension meets the stage
// derivatives k_1 and k_7, whose height components are the state's velocities) and its
// values at s = a and 1 - a: exact for a quintic up to rounding.
#include "contact_test.hpp"

#include <limits>

namespace gallop::compliant {

void fit_step(const K& k, StepPoly& sp, double t0, double t1, const Vec& x0, const Vec& xa, const Vec& xb,
              const Vec& x1) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const double dt = t1 - t0;
  sp.t0 = t0;
  sp.dt = dt;
  for (int i = 0; i < k.feet; ++i) {
    const double l = k.lever[i];
    const double y0 = x0[iY] + l * x0[iP];
    const double d0 = dt * (x0[iV] + l * x0[iQ]), d1 = dt * (x1[iV] + l * x1[iQ]);
    const double y1 = x1[iY] + l * x1[iP] - y0, ya = xa[iY] + l * xa[iP] - y0, yb = xb[iY] + l * xb[iP] - y0;
    double* c = sp.c[i];
    c[0] = y0;
    c[1] = d0;
    for (int n = 2; n < 6; ++n) {
      const double* fw = k.fit_weight[n - 2];
      c[n] = fw[0] * d0 + fw[1] * d1 + fw[2] * y1 + fw[3] * ya + fw[4] * yb;
    }
    sp.m2[i] = (2 * std::fabs(c[2]) + 6 * std::fabs(c[3]) + 12 * std::fabs(c[4]) + 20 * std::fabs(c[5])) / (dt * dt);
    // Rounding: the fit and Horner's evaluation (the weights sum to under 500 in
    // magnitude, which |c| carries), and the nodes' times rounded to eps (|t0| + dt)
    // (t0 up to reanchor_periods from the local origin): the rate times that in the
    // fitted values, amplified by the weights.
    double sum = 0, rate = 0;
    for (int n = 0; n < 6; ++n) sum += std::fabs(c[n]), rate += n * std::fabs(c[n]);
    sp.round[i] = eps * (64 * (sum + k.amplitude[i]) + 1024 * (std::fabs(t0) / dt + 1) * rate);
  }
}

}  // namespace gallop::compliant
