#pragma once
// The statistics that end an adaptive window (docs/windows.md): where the initial
// transient of a series ends (MSER-5), the standard error of a mean by batch means, and
// whether a sequence of distances decays geometrically (a slowly contracting orbit).
#include <cstdint>
#include <limits>
#include <span>

namespace gallop {

// MSER-5 (White 1997, Simulation 69:323; White, Cobb and Spratt 2000, Proc. Winter
// Simulation Conference; Franklin and White 2008, ibid.): the series in batch means
// Z_1..Z_k of 5 points; d* minimises the marginal standard error
// MSER(d) = sum_{j>d} (Z_j - mean_{>d} Z)^2 / (k - d)^2 over the first half, d in
// [0, k / 2] (White's restriction: the statistic falls towards 0 as d nears k, and a
// strongly correlated series lets it pick the run's end). Accepted when d* < k / 2: a
// minimum on the boundary says the second half still trends, so the run is too short.
struct Truncation {
  std::int64_t points = 0;  // 5 d*: the points to delete
  bool accepted = false;    // d* < k / 2 (and k >= 10: fewer batches say nothing)
};
Truncation mser5(std::span<const double> x);

// The mean of x and its standard error from `batches` contiguous batches of (near-)equal
// counts (batch k holds [k n / b, (k + 1) n / b)): s_b / sqrt(b) with s_b the batch
// means' sample deviation. NaN error with fewer than 2 batches.
struct BatchMeans {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN();
  // Lag-1 autocorrelation of the batch values (sum of lagged products / sum of squares):
  // near 0 when the batches are long against the series' correlation, as the error's
  // formula assumes (Law and Carson 1979).
  double lag1 = std::numeric_limits<double>::quiet_NaN();
};
BatchMeans batch_means(std::span<const double> x, int batches);

// The same for a rate: positions s at times t (n + 1 marks, t increasing), each batch's
// rate (s_end - s_start) / (t_end - t_start) over `batches` stretches of equal mark
// counts; mean = the whole span's rate.
BatchMeans batch_rate(std::span<const double> t, std::span<const double> s, int batches);

// A least-squares line through log d_j against j (every d_j > 0 and finite; others are
// skipped): `rate` per index (negative: decaying), and r2, the share of the variance of
// log d it explains. A slowly contracting orbit's distance to its own repeat decays as
// |mu|^j (mu its largest multiplier), a straight line; a chaotic or quasiperiodic
// section's does not (r2 near 0).
struct Decay {
  bool computed = false;  // at least 8 usable points
  double rate = std::numeric_limits<double>::quiet_NaN();
  double r2 = 0;
  double first = 0, last = 0;  // the line's log d at the first and the last index
};
Decay geometric_decay(std::span<const double> d);

}  // namespace gallop
