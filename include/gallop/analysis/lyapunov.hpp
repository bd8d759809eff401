#pragma once
// Lyapunov exponents of the impact map (model.md s.5) from the linearised dynamics
// (tangent_map.hpp): an observer that propagates an orthonormal frame of tangent
// vectors through every flight (closed form) and every event (saltation matrices,
// constraint projections) and re-orthonormalises it by QR at every section point
// (Benettin; the QR gives the whole spectrum, its first column is the largest
// exponent's vector). Exponents are per section point (a Newton impact or a
// chatter-to-stick event: the P of the classifier) and, the largest, per drive period.
//
// The tangent norm weighs every component as a speed (omega Y, Y', omega rho theta,
// rho theta'); the exponents do not depend on it, finite-window estimates barely.
// The error is the standard error of the mean over `batches` equal blocks of the window.
// A heave-only sticking phase maps every perturbation to zero (tangent_map.hpp): the
// exponent is then -infinity (`superstable`). With pitch one stuck foot removes two
// directions (the constraint and its rate): the two smallest exponents are then
// -infinity, exactly (the rank of the projection is known; QR of the rank-deficient map
// would only give rounding-sized diagonals).
#include <cstdint>
#include <limits>
#include <vector>

#include "gallop/engine/event.hpp"
#include "gallop/engine/tangent_map.hpp"

namespace gallop {

struct LyapunovEstimate {
  static constexpr double none = std::numeric_limits<double>::quiet_NaN();
  bool computed = false;       // false: too few points in the window (or not a rigid run)
  double per_point = none;     // largest exponent, per section point (impact or chatter-to-stick)
  double per_period = none;    // the same per drive period
  double error = none;         // standard error of per_point (batch means; NaN with < 2 batches)
  std::vector<double> spectrum;  // every exponent per section point, largest first
  std::int64_t points = 0;     // section points in the window
  double periods = 0;          // drive periods the window spans
  bool superstable = false;    // a step mapped the whole tangent space to 0 (exponent -inf)
};

class LyapunovObserver {
 public:
  // `skip`: section points used only to align the frame before the exponents are
  // accumulated (the transient). `initial`: the state the run starts from.
  LyapunovObserver(const TangentModel& model, const State& initial, std::int64_t skip, int batches = 8);

  // Feed every event of the run, in order (bool: usable as a run() observer).
  bool operator()(const Event& ev);

  LyapunovEstimate estimate() const;

 private:
  void renormalise();

  const TangentModel* model_;
  int batches_;
  std::int64_t skip_;
  State previous_;
  TangentMatrix frame_;    // orthonormal columns (scaled coordinates)
  TangentMatrix pending_;  // product of the maps since the last renormalisation (physical coordinates)
  std::int64_t seen_ = 0;  // section points seen
  bool accumulating_ = false;
  SimTime start_, last_;
  std::vector<double> sums_;
  std::vector<double> largest_;  // log growth of the first vector at each point of the window
  bool superstable_ = false;
  int step_rank_ = 0;  // exact rank bound of pending_ (a sticking projection since the last point lowers it)
};

}  // namespace gallop
