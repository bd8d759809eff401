#include "gallop/analysis/lyapunov.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gallop/analysis/section_point.hpp"

namespace gallop {

LyapunovObserver::LyapunovObserver(const TangentModel& model, const State& initial, std::int64_t skip, int batches)
    : model_(&model), batches_(std::max(1, batches)), skip_(std::max<std::int64_t>(0, skip)), previous_(initial) {
  const int d = model.dim();
  frame_ = TangentMatrix::Identity(d, d);
  // A generic first vector (not aligned with any coordinate), then orthonormalised.
  for (int i = 0; i < d; ++i) frame_(i, 0) = 1.0 / (1.0 + i);
  const Eigen::MatrixXd start = frame_;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(start);
  frame_ = qr.householderQ() * Eigen::MatrixXd::Identity(d, d);
  pending_ = TangentMatrix::Identity(d, d);
  step_rank_ = d;
  sums_.assign(static_cast<std::size_t>(d), 0.0);
  start_ = initial.time;
  last_ = initial.time;
  if (skip_ == 0) accumulating_ = true;
}

bool LyapunovObserver::operator()(const Event& ev) {
  const TangentModel& m = *model_;
  const double dt = ev.time.seconds_since(previous_.time, m.omega());
  pending_ = m.jump(previous_, ev) * m.flight(dt) * pending_;
  if (ev.kind != EventKind::horizon)
    step_rank_ = std::min(step_rank_, m.projector_rank(m.stuck_set(ev.state)));
  previous_ = ev.state;
  if (is_section_point(ev.kind)) {
    ++seen_;
    renormalise();
    last_ = ev.time;
    if (!accumulating_ && seen_ >= skip_) {
      accumulating_ = true;
      start_ = ev.time;
    }
  }
  return true;
}

void LyapunovObserver::renormalise() {
  const TangentModel& m = *model_;
  const int d = m.dim();
  const TangentVector& w = m.weights();
  // The map in scaled coordinates, applied to the frame.
  Eigen::MatrixXd A = w.asDiagonal() * Eigen::MatrixXd(pending_) * w.cwiseInverse().asDiagonal() * Eigen::MatrixXd(frame_);
  pending_ = TangentMatrix::Identity(d, d);
  const int rank = step_rank_;
  step_rank_ = d;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  Eigen::MatrixXd R = qr.matrixQR().triangularView<Eigen::Upper>();
  Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(d, d);
  // Keep the frame's orientation (R with a positive diagonal).
  for (int i = 0; i < d; ++i)
    if (R(i, i) < 0) Q.col(i) = -Q.col(i);
  frame_ = Q;
  if (!accumulating_) return;
  for (int i = 0; i < d; ++i) {
    // Directions a sticking projection removed: exactly zero growth (log -inf).
    const double g = i >= rank ? -std::numeric_limits<double>::infinity() : std::log(std::fabs(R(i, i)));
    sums_[static_cast<std::size_t>(i)] += g;
    if (i == 0) {
      largest_.push_back(g);
      if (!(R(0, 0) != 0) || rank == 0) superstable_ = true;
    }
  }
}

LyapunovEstimate LyapunovObserver::estimate() const {
  LyapunovEstimate out;
  const auto n = static_cast<std::int64_t>(largest_.size());
  out.points = n;
  out.periods = last_.seconds_since(start_, model_->omega()) * model_->omega() / (2 * 3.14159265358979323846);
  out.superstable = superstable_;
  if (n < 1) return out;
  out.computed = true;
  for (double s : sums_) out.spectrum.push_back(s / static_cast<double>(n));
  std::sort(out.spectrum.begin(), out.spectrum.end(), [](double a, double b) { return a > b; });
  out.per_point = sums_[0] / static_cast<double>(n);
  out.per_period = out.periods > 0 ? sums_[0] / out.periods : LyapunovEstimate::none;
  // Batch means of the largest exponent.
  const std::int64_t b = std::min<std::int64_t>(batches_, n);
  if (b >= 2 && std::isfinite(out.per_point)) {
    std::vector<double> means;
    for (std::int64_t k = 0; k < b; ++k) {
      const std::int64_t lo = k * n / b, hi = (k + 1) * n / b;
      double s = 0;
      for (std::int64_t j = lo; j < hi; ++j) s += largest_[static_cast<std::size_t>(j)];
      means.push_back(s / static_cast<double>(hi - lo));
    }
    double mu = 0;
    for (double x : means) mu += x;
    mu /= static_cast<double>(b);
    double var = 0;
    for (double x : means) var += (x - mu) * (x - mu);
    var /= static_cast<double>(b - 1);
    out.error = std::sqrt(var / static_cast<double>(b));
  }
  return out;
}

}  // namespace gallop
