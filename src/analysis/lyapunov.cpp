#include "gallop/analysis/lyapunov.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gallop/analysis/section_point.hpp"

namespace gallop {
namespace detail {

// Fixed-capacity matrices (at most 4 x 4): no heap allocation at every section point.
TangentMatrix initial_frame(int d) {
  TangentMatrix start = TangentMatrix::Identity(d, d);
  for (int i = 0; i < d; ++i) start(i, 0) = 1.0 / (1.0 + i);
  Eigen::HouseholderQR<TangentMatrix> qr(start);
  return qr.householderQ() * TangentMatrix::Identity(d, d);
}

namespace {
// A 2 x 2 Householder QR, the operations of Eigen's householder_qr_inplace_unblocked and
// householderQ() in their order (so the same bits), without their generic blocks: heave-only
// runs renormalise at every section point, and this was a fifth of simulate()'s time.
void householder_qr_2x2(const TangentMatrix& A, TangentMatrix& Q, TangentMatrix& R) {
  const double a = A(0, 0), b = A(0, 1), c = A(1, 0), e = A(1, 1);
  double beta = a, tau = 0, v = 0, r01 = b, r11 = e;
  const double tail = c * c;
  if (!(tail <= std::numeric_limits<double>::min())) {  // else H = I (Eigen's tolerance)
    beta = std::sqrt(a * a + tail);
    if (a >= 0) beta = -beta;
    v = c / (a - beta);
    tau = (beta - a) / beta;
    const double t = v * e + b;  // H applied to the second column
    r01 = b - tau * t;
    r11 = e - (tau * v) * t;
  }
  R.resize(2, 2);
  R << beta, r01, 0, r11;
  Q.resize(2, 2);
  if (tau != 0) Q << 1 - tau, -(tau * v), -(tau * v), 1 - (tau * v) * v;
  else Q.setIdentity();
}
// A 4 x 4 Householder QR on plain arrays (heave + pitch renormalises at every section
// point, and Eigen's generic blocks were a fifth of simulate()'s time there). Column k's
// reflector H = I - tau v v^T, v = (1, x_{k+1..3} / (x_k - beta)), tau = (beta - x_k) / beta
// as Eigen's makeHouseholder (beta = -sign(x_k) |x|; none when the tail is below DBL_MIN);
// Q = H_0 H_1 H_2 applied to the identity.
void householder_qr_4x4(const TangentMatrix& A, TangentMatrix& Q, TangentMatrix& R) {
  double a[4][4], v[3][4] = {}, tau[3] = {};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) a[i][j] = A(i, j);
  for (int k = 0; k < 3; ++k) {
    double tail = 0;
    for (int i = k + 1; i < 4; ++i) tail += a[i][k] * a[i][k];
    if (tail <= std::numeric_limits<double>::min()) continue;  // H = I
    const double x = a[k][k];
    double beta = std::sqrt(x * x + tail);
    if (x >= 0) beta = -beta;
    v[k][k] = 1;
    for (int i = k + 1; i < 4; ++i) v[k][i] = a[i][k] / (x - beta);
    tau[k] = (beta - x) / beta;
    a[k][k] = beta;
    for (int i = k + 1; i < 4; ++i) a[i][k] = 0;
    for (int j = k + 1; j < 4; ++j) {
      double t = 0;
      for (int i = k; i < 4; ++i) t += v[k][i] * a[i][j];
      t *= tau[k];
      for (int i = k; i < 4; ++i) a[i][j] -= t * v[k][i];
    }
  }
  double q[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  for (int k = 2; k >= 0; --k) {
    if (tau[k] == 0) continue;
    for (int j = 0; j < 4; ++j) {
      double t = 0;
      for (int i = k; i < 4; ++i) t += v[k][i] * q[i][j];
      t *= tau[k];
      for (int i = k; i < 4; ++i) q[i][j] -= t * v[k][i];
    }
  }
  Q.resize(4, 4);
  R.resize(4, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      Q(i, j) = q[i][j];
      R(i, j) = j >= i ? a[i][j] : 0.0;
    }
}

}  // namespace

void positive_qr(const TangentMatrix& A, TangentMatrix& Q, TangentMatrix& R) {
  const auto d = A.cols();
  if (A.rows() == 2 && d == 2) {
    householder_qr_2x2(A, Q, R);
    for (Eigen::Index i = 0; i < d; ++i)
      if (R(i, i) < 0) {
        Q.col(i) = -Q.col(i);
        R.row(i) = -R.row(i);
      }
    return;
  }
  if (A.rows() == 4 && d == 4) {
    householder_qr_4x4(A, Q, R);
  } else {
    Eigen::HouseholderQR<TangentMatrix> qr(A);
    R = qr.matrixQR().topRows(d).triangularView<Eigen::Upper>();
    Q = qr.householderQ() * TangentMatrix::Identity(A.rows(), d);
  }
  for (Eigen::Index i = 0; i < d; ++i)
    if (R(i, i) < 0) {
      Q.col(i) = -Q.col(i);
      R.row(i) = -R.row(i);
    }
}

LyapunovSums::LyapunovSums(int dim, const State& initial, double omega, std::int64_t skip, int batches)
    : dim_(dim),
      omega_(omega),
      batches_(std::max(1, batches)),
      skip_(std::max<std::int64_t>(0, skip)),
      start_(initial.time),
      last_(initial.time),
      sums_(static_cast<std::size_t>(dim), 0.0) {
  if (skip_ == 0) accumulating_ = true;
}

void LyapunovSums::point(const SimTime& time, const TangentMatrix& R, int rank) {
  double growth[8];  // dim_ <= TangentMatrix's capacity
  for (int i = 0; i < dim_; ++i)
    // Directions a sticking projection removed: exactly zero growth (log -inf).
    growth[i] = i >= rank ? -std::numeric_limits<double>::infinity() : std::log(std::fabs(R(i, i)));
  // The first direction mapped to 0 (or every direction removed): superstable.
  const bool superstable = !(R(0, 0) != 0) || rank == 0;
  add_growth(time, growth, superstable);
}

void LyapunovSums::add_growth(const SimTime& time, const double* growth, bool superstable) {
  ++seen_;
  if (accumulating_) {
    for (int i = 0; i < dim_; ++i) sums_[static_cast<std::size_t>(i)] += growth[i];
    largest_.push_back(growth[0]);
    if (superstable) superstable_ = true;
    all_minus_infinity_ = std::all_of(sums_.begin(), sums_.end(),
                                      [](double x) { return x == -std::numeric_limits<double>::infinity(); });
  }
  last_ = time;
  if (!accumulating_ && seen_ >= skip_) {
    accumulating_ = true;
    start_ = time;
  }
}

LyapunovEstimate LyapunovSums::estimate() const {
  LyapunovEstimate out;
  const auto n = static_cast<std::int64_t>(largest_.size());
  out.points = n;
  out.periods = last_.seconds_since(start_, omega_) * omega_ / (2 * 3.14159265358979323846);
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

}  // namespace detail

LyapunovObserver::LyapunovObserver(const TangentModel& model, const State& initial, std::int64_t skip, int batches)
    : LyapunovSums(model.dim(), initial, model.omega(), skip, batches), model_(&model), previous_(initial) {
  const int d = model.dim();
  frame_ = detail::initial_frame(d);
  pending_ = TangentMatrix::Identity(d, d);
  step_rank_ = d;
  // An adaptive window's skip is unbounded (its start comes from start_now()): mapped throughout.
  if (skip < std::numeric_limits<std::int64_t>::max()) idle_until_ = std::max<std::int64_t>(0, skip - alignment_points);
}

bool LyapunovObserver::operator()(const Event& ev) {
  if (all_minus_infinity_) {
    // -inf plus any finite log growth is -inf: the spectrum is settled, only the points are
    // counted (the tangent products and QR, the bulk of a sticking run's analysis, stop).
    // The same bits as mapping on, unless a later growth overflowed to +inf (-inf + inf:
    // NaN there, -inf here); the batch means are not formed for a -inf exponent.
    if (is_section_point(ev.kind)) {
      ++seen_;
      largest_.push_back(-std::numeric_limits<double>::infinity());
      last_ = ev.time;
    }
    return true;
  }
  if (repeating()) {
    if (is_section_point(ev.kind)) repeat_point(ev.time);
    previous_ = ev.state;
    return true;
  }
  if (seen_ < idle_until_) {
    if (is_section_point(ev.kind)) ++seen_, last_ = ev.time;
    previous_ = ev.state;
    return true;
  }
  const TangentModel& m = *model_;
  const double dt = ev.time.seconds_since(previous_.time, m.omega());
  // The flight's map in closed form (positions gain dt times the rates: the same sums
  // as the product with flight(dt), without its multiplications by 1 and 0).
  pending_.row(0) += dt * pending_.row(1);
  if (m.dim() == 4) pending_.row(2) += dt * pending_.row(3);
  // pending = J pending, written out (d <= 4; heave-only sums of two terms: Eigen's bits)
  const TangentMatrix J = m.jump(previous_, ev);
  const int d = m.dim();
  double P[4][4];
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) P[i][j] = pending_(i, j);
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) {
      double sum = J(i, 0) * P[0][j];
      for (int k = 1; k < d; ++k) sum += J(i, k) * P[k][j];
      pending_(i, j) = sum;
    }
  if (ev.kind != EventKind::horizon)
    step_rank_ = std::min(step_rank_, m.projector_rank(m.stuck_set(ev.state)));
  previous_ = ev.state;
  if (is_section_point(ev.kind)) renormalise(ev.time);
  return true;
}

void LyapunovObserver::renormalise(const SimTime& time) {
  const TangentModel& m = *model_;
  const int d = m.dim();
  const TangentVector& w = m.weights();
  // The map in scaled coordinates, applied to the frame.
  // written out (heave-only in Eigen's order of operations: the same bits)
  TangentMatrix A(d, d);
  double B[4][4];
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) B[i][j] = w(i) * pending_(i, j) * (1 / w(j));
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) {
      double sum = B[i][0] * frame_(0, j);
      for (int k = 1; k < d; ++k) sum += B[i][k] * frame_(k, j);
      A(i, j) = sum;
    }
  pending_.setIdentity(d, d);
  const int rank = step_rank_;
  step_rank_ = d;
  TangentMatrix Q, R;
  detail::positive_qr(A, Q, R);
  frame_ = Q;
  point(time, R, rank);
}

CarriedLyapunovObserver::CarriedLyapunovObserver(const ContactSystem& system, const State& initial,
                                                 std::int64_t skip, int batches, bool springs)
    : LyapunovSums(system.pitch ? 4 : 2, initial, system.omega, skip, batches),
      weights_(tangent_weights(system)),
      tangent_(dim_, system.feet, dim_),
      surge_in_norm_(system.coupled),
      springs_in_norm_(springs) {
  omega_weight_ = system.omega;
  // The frame in physical coordinates: orthonormal in the weighted norm.
  tangent_.body = weights_.cwiseInverse().asDiagonal() * detail::initial_frame(dim_);
}

bool CarriedLyapunovObserver::operator()(const Event& ev) {
  if (!tangent_.valid) lost_ = true;
  if (lost_ || !is_section_point(ev.kind)) return true;
  if (springs_in_norm_) {
    // [W body; X'; omega delta] = Q R; the approach rows recombined by R^-1 as below.
    const Eigen::Index ns = tangent_.spring.rows();
    Eigen::MatrixXd A(dim_ + 1 + ns, dim_);
    A << weights_.asDiagonal() * tangent_.body, tangent_.surge, omega_weight_ * tangent_.spring;
    if (!A.allFinite() || !tangent_.approach.allFinite()) {
      lost_ = true;
      return true;
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
    Eigen::MatrixXd R = qr.matrixQR().topRows(dim_).triangularView<Eigen::Upper>();
    Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(A.rows(), dim_);
    for (int i = 0; i < dim_; ++i)
      if (R(i, i) < 0) Q.col(i) = -Q.col(i), R.row(i) = -R.row(i);
    tangent_.body = weights_.cwiseInverse().asDiagonal() * Q.topRows(dim_);
    tangent_.surge = Q.middleRows(dim_, 1);
    tangent_.spring = Q.bottomRows(ns) / omega_weight_;
    Eigen::MatrixXd fresh = Eigen::MatrixXd::Zero(tangent_.approach.rows(), dim_);
    const double floor = 64 * std::numeric_limits<double>::epsilon() * std::fabs(R(0, 0));
    for (int i = 0; i < dim_; ++i) {
      if (!(std::fabs(R(i, i)) > floor)) continue;
      Eigen::VectorXd column = tangent_.approach.col(i);
      for (int j = 0; j < i; ++j) column -= R(j, i) * fresh.col(j);
      fresh.col(i) = column / R(i, i);
    }
    tangent_.approach = fresh;
    const TangentMatrix Rt = R;
    point(ev.time, Rt, dim_);
    return true;
  }
  if (surge_in_norm_) {
    // [W body; surge] = Q R over the five coordinates (no approach rows: rigid contact)
    Eigen::MatrixXd A(dim_ + 1, dim_);
    A << weights_.asDiagonal() * tangent_.body, tangent_.surge;
    if (!A.allFinite()) {
      lost_ = true;
      return true;
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
    Eigen::MatrixXd R = qr.matrixQR().topRows(dim_).triangularView<Eigen::Upper>();
    Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(dim_ + 1, dim_);
    for (int i = 0; i < dim_; ++i)
      if (R(i, i) < 0) Q.col(i) = -Q.col(i), R.row(i) = -R.row(i);
    tangent_.body = weights_.cwiseInverse().asDiagonal() * Q.topRows(dim_);
    tangent_.surge = Q.bottomRows(1);
    const TangentMatrix Rt = R;
    point(ev.time, Rt, dim_);
    return true;
  }
  // The frame the engine mapped here, in scaled coordinates: A = Q R. The new frame is
  // Q (W^-1 Q physically); the approach-speed rows are recombined by R^-1 with it.
  const TangentMatrix A = weights_.asDiagonal() * tangent_.body;
  if (!A.allFinite()) {
    lost_ = true;  // the carried vectors overflowed: no exponent
    return true;
  }
  TangentMatrix Q, R;
  detail::positive_qr(A, Q, R);
  tangent_.body = weights_.cwiseInverse().asDiagonal() * Q;
  // Column by column, new_i = (old_i - sum_{j<i} R_ji new_j) / R_ii. A direction that
  // contracted to the rounding level of the largest (a contact so damped that two
  // directions differ by 1e16 within one section interval) has a Q column that is no
  // image of the old ones: its approach-speed memory is dropped. Its growth is then
  // the rounding level's, not its own: the spectrum below the largest exponent is a
  // bound there, the largest is not affected.
  // (so are X' and the Mindlin springs' rows: carried with the columns, outside the norm)
  const Eigen::Index na = tangent_.approach.rows(), ns = tangent_.spring.rows();
  Eigen::MatrixXd old(na + 1 + ns, tangent_.approach.cols());
  old << tangent_.approach, tangent_.surge, tangent_.spring;
  Eigen::MatrixXd fresh = Eigen::MatrixXd::Zero(old.rows(), old.cols());
  const double floor = 64 * std::numeric_limits<double>::epsilon() * std::fabs(R(0, 0));
  for (int i = 0; i < dim_; ++i) {
    if (!(std::fabs(R(i, i)) > floor)) continue;
    Eigen::VectorXd column = old.col(i);
    for (int j = 0; j < i; ++j) column -= R(j, i) * fresh.col(j);
    fresh.col(i) = column / R(i, i);
  }
  tangent_.approach = fresh.topRows(na);
  tangent_.surge = fresh.middleRows(na, 1);
  tangent_.spring = fresh.bottomRows(ns);
  point(ev.time, R, dim_);
  return true;
}

LyapunovEstimate CarriedLyapunovObserver::estimate() const {
  if (!lost_) return LyapunovSums::estimate();
  LyapunovEstimate out;
  out.periods = last_.seconds_since(start_, omega_) * omega_ / (2 * 3.14159265358979323846);
  return out;
}

}  // namespace gallop
