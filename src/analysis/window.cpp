#include "gallop/analysis/window.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace gallop {

Truncation mser5(std::span<const double> x) {
  constexpr std::size_t batch = 5;
  const std::size_t k = x.size() / batch;
  Truncation out;
  if (k < 10) return out;
  // Batch means, centred on their overall mean (the suffix sums then lose no digits).
  std::vector<double> z(k);
  double centre = 0;
  for (std::size_t j = 0; j < k; ++j) {
    double s = 0;
    for (std::size_t i = 0; i < batch; ++i) s += x[j * batch + i];
    z[j] = s / batch;
    centre += z[j];
  }
  centre /= static_cast<double>(k);
  for (double& v : z) v -= centre;
  // Suffix sums from the end; MSER(d) for d = k / 2 down to 0, the first minimum kept
  // (ties go to the shorter deletion).
  const std::size_t half = k / 2;
  double s1 = 0, s2 = 0;
  for (std::size_t j = half + 1; j < k; ++j) s1 += z[j], s2 += z[j] * z[j];
  std::size_t best = half;
  double best_value = std::numeric_limits<double>::infinity();
  for (std::size_t d = half + 1; d-- > 0;) {
    s1 += z[d], s2 += z[d] * z[d];
    const double m = static_cast<double>(k - d);
    const double value = std::max(0.0, s2 - s1 * s1 / m) / (m * m);
    if (value <= best_value) best_value = value, best = d;
  }
  out.points = static_cast<std::int64_t>(best * batch);
  out.accepted = best < half;
  return out;
}

namespace {

BatchMeans of_batch_values(double mean, const std::vector<double>& values) {
  BatchMeans out;
  out.mean = mean;
  const std::size_t b = values.size();
  if (b < 2) return out;
  double mu = 0;
  for (double v : values) mu += v;
  mu /= static_cast<double>(b);
  double var = 0;
  for (double v : values) var += (v - mu) * (v - mu);
  double lag = 0;
  for (std::size_t k = 1; k < b; ++k) lag += (values[k] - mu) * (values[k - 1] - mu);
  out.lag1 = var > 0 ? lag / var : 0.0;
  var /= static_cast<double>(b - 1);
  out.error = std::sqrt(var / static_cast<double>(b));
  return out;
}

}  // namespace

BatchMeans batch_means(std::span<const double> x, int batches) {
  const std::size_t n = x.size();
  const std::size_t b = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, batches)), n);
  if (n == 0) return {};
  double total = 0;
  for (double v : x) total += v;
  std::vector<double> means;
  for (std::size_t k = 0; k < b; ++k) {
    const std::size_t lo = k * n / b, hi = (k + 1) * n / b;
    double s = 0;
    for (std::size_t j = lo; j < hi; ++j) s += x[j];
    means.push_back(s / static_cast<double>(hi - lo));
  }
  return of_batch_values(total / static_cast<double>(n), means);
}

BatchMeans batch_rate(std::span<const double> t, std::span<const double> s, int batches) {
  const std::size_t marks = std::min(t.size(), s.size());
  if (marks < 2 || !(t[marks - 1] > t[0])) return {};
  const std::size_t n = marks - 1;  // stretches between marks
  const std::size_t b = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, batches)), n);
  std::vector<double> rates;
  for (std::size_t k = 0; k < b; ++k) {
    const std::size_t lo = k * n / b, hi = (k + 1) * n / b;
    const double dt = t[hi] - t[lo];
    if (dt > 0) rates.push_back((s[hi] - s[lo]) / dt);
  }
  return of_batch_values((s[n] - s[0]) / (t[n] - t[0]), rates);
}

Decay geometric_decay(std::span<const double> d) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  double first_x = -1, last_x = -1;
  for (std::size_t j = 0; j < d.size(); ++j) {
    if (!(d[j] > 0) || !std::isfinite(d[j])) continue;
    const double x = static_cast<double>(j), y = std::log(d[j]);
    if (first_x < 0) first_x = x;
    last_x = x;
    n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y, syy += y * y;
  }
  Decay out;
  if (n < 8) return out;
  const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n, cxy = sxy - sx * sy / n;
  if (!(vx > 0)) return out;
  out.computed = true;
  out.rate = cxy / vx;
  out.r2 = vy > 0 ? cxy * cxy / (vx * vy) : 1.0;
  const double intercept = (sy - out.rate * sx) / n;
  out.first = intercept + out.rate * first_x;
  out.last = intercept + out.rate * last_x;
  return out;
}

}  // namespace gallop
