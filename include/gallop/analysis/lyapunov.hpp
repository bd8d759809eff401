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
// rho theta'); the error is the standard error of the mean over `batches` equal blocks
// of the window. A heave-only sticking phase gives -infinity (`superstable`); with pitch
// one stuck foot makes the two smallest exponents -infinity, exactly (docs/methods.md,
// "Lyapunov exponents").
//
// The compliant engine's flow between events is an ODE's: it carries the frame through
// its own integration (carried_tangent.hpp), and CarriedLyapunovObserver renormalises it
// at the section points (its impacts are the contact onsets) the same way.
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "gallop/engine/carried_tangent.hpp"
#include "gallop/engine/engine_concept.hpp"
#include "gallop/engine/event.hpp"
#include "gallop/engine/tangent_map.hpp"

namespace gallop {

struct LyapunovEstimate {
  static constexpr double none = std::numeric_limits<double>::quiet_NaN();
  bool computed = false;       // false: too few points in the window (or the tangent was lost)
  double per_point = none;     // largest exponent, per section point (impact or chatter-to-stick)
  double per_period = none;    // the same per drive period
  double error = none;         // standard error of per_point (batch means; NaN with < 2 batches)
  std::vector<double> spectrum;  // every exponent per section point, largest first
  std::int64_t points = 0;     // section points in the window
  double periods = 0;          // drive periods the window spans
  bool superstable = false;    // a step mapped the whole tangent space to 0 (exponent -inf)
};

namespace detail {

// Benettin's bookkeeping, common to both observers below: the section points seen, the
// transient skipped, and the log growth of every direction at every point of the window.
class LyapunovSums {
 public:
  LyapunovEstimate estimate() const;
  // Start accumulating now, after the last point seen (an adaptive window's transient
  // ended there); no effect once accumulating.
  void start_now() {
    if (accumulating_) return;
    accumulating_ = true;
    start_ = last_;
  }
  // A replayed periodic orbit (pattern_replay.hpp) with Floquet multipliers lambda_i over
  // its P section points: every later point grows direction i by log|lambda_i| / P, the
  // limit Benettin's frame reaches on the orbit (a single round's R would not do: with a
  // complex pair the frame turns from round to round). `growth` largest first, dim() long.
  void repeat_growth(std::vector<double> growth) { repeat_growth_ = std::move(growth); }
  bool repeating() const { return !repeat_growth_.empty(); }

 protected:
  LyapunovSums(int dim, const State& initial, double omega, std::int64_t skip, int batches);
  // A section point at `time`: R is the upper-triangular factor (positive diagonal) of
  // the map since the last point applied to the orthonormal frame, `rank` an exact bound
  // on that map's rank (directions past it grew by exactly 0: log -inf).
  void point(const SimTime& time, const TangentMatrix& R, int rank);
  // A section point of a replayed orbit (repeating()).
  void repeat_point(const SimTime& time) {
    add_growth(time, repeat_growth_.data(), repeat_growth_[0] == -std::numeric_limits<double>::infinity());
  }

  int dim_;
  double omega_;
  int batches_;
  std::int64_t skip_;
  std::int64_t seen_ = 0;  // section points seen
  bool accumulating_ = false;
  SimTime start_, last_;
  std::vector<double> sums_;
  std::vector<double> largest_;  // log growth of the first vector at each point of the window
  bool superstable_ = false;
  // Every sum is -inf (a sticking projection removed all directions while accumulating):
  // no later point can change the estimate but by counting, so the tangents may stop.
  bool all_minus_infinity_ = false;

 private:
  void add_growth(const SimTime& time, const double* growth, bool superstable);
  std::vector<double> repeat_growth_;  // a replayed orbit's growths per point (empty: none)
};

// A generic orthonormal frame of dimension d (its first vector along no coordinate).
TangentMatrix initial_frame(int d);
// A = Q R with R's diagonal made positive (the frame keeps its orientation).
void positive_qr(const TangentMatrix& A, TangentMatrix& Q, TangentMatrix& R);

}  // namespace detail

// The rigid engine's exponents, from its linearisation (tangent_map.hpp).
class LyapunovObserver : public detail::LyapunovSums {
 public:
  // `skip`: section points used only to align the frame before the exponents are
  // accumulated (the transient). `initial`: the state the run starts from.
  LyapunovObserver(const TangentModel& model, const State& initial, std::int64_t skip, int batches = 8);

  // Feed every event of the run, in order (bool: usable as a run() observer).
  bool operator()(const Event& ev);

  // Section points the frame is carried before the window (a fixed window's transient is
  // mapped only over its last ones): its columns settle onto the leading directions as
  // exp(-(lambda_1 - lambda_2) n), and a transient of thousands of points need not pay
  // for tangents it discards.
  static constexpr std::int64_t alignment_points = 256;

 private:
  void renormalise(const SimTime& time);

  const TangentModel* model_;
  State previous_;
  TangentMatrix frame_;    // orthonormal columns (scaled coordinates)
  TangentMatrix pending_;  // product of the maps since the last renormalisation (physical coordinates)
  int step_rank_ = 0;  // exact rank bound of pending_ (a sticking projection since the last point lowers it)
  std::int64_t idle_until_ = 0;  // section points before the frame is carried (skip - alignment_points)
};

// The exponents of an engine that carries the tangent vectors itself (engine_concept.hpp,
// TangentCarryingEngine: the compliant engine): this observer owns the frame, hands it
// to the engine (tangent(); with_tangent() below wraps the engine so that run() does
// that), and re-orthonormalises it at every section point in the same norm as the rigid
// one. The approach-speed rows of the frame (carried_tangent.hpp) are not in the norm:
// they are recombined with their columns. If the engine could not carry the frame
// (CarriedTangent::valid false), no exponent is computed.
class CarriedLyapunovObserver : public detail::LyapunovSums {
 public:
  // springs: the engine carries X' and Mindlin springs (CompliantEngine::tangential_stiffness > 0).
  CarriedLyapunovObserver(const ContactSystem& system, const State& initial, std::int64_t skip, int batches = 8,
                          bool springs = false);
  CarriedLyapunovObserver(const CarriedLyapunovObserver&) = delete;
  CarriedLyapunovObserver& operator=(const CarriedLyapunovObserver&) = delete;

  bool operator()(const Event& ev);
  LyapunovEstimate estimate() const;
  CarriedTangent& tangent() { return tangent_; }

 private:
  TangentVector weights_;
  CarriedTangent tangent_;
  bool lost_ = false;
  // Coupled friction (the rigid engine with pitch): X' is a coordinate of the hybrid
  // state (the surge row), so it is in the norm and the QR too (a speed: weight 1); the
  // columns follow the leading exponents of the 5-dimensional state.
  bool surge_in_norm_ = false;
  // The compliant engine with Mindlin's springs: X' and each spring's displacement are
  // coordinates of the hybrid state with a long memory (outside the norm, recombined by
  // R^-1 at every renormalisation, a contracting direction would amplify them without
  // bound), so they are in the norm too, as speeds (X', omega delta).
  bool springs_in_norm_ = false;
  double omega_weight_ = 1;  // rad/s: a spring's displacement as a speed
};

// An engine that carries tangent vectors, seen as a plain ContactEngine that always
// carries `tangent` (for run() and simulate(); both must outlive it).
template <TangentCarryingEngine Engine>
struct WithTangent {
  static constexpr bool compliant = Engine::compliant;
  const Engine* engine;
  CarriedTangent* tangent;
  Event advance(State& state, const SimTime& horizon) const { return engine->advance(state, horizon, tangent); }
  const ContactSystem& system() const { return engine->system(); }
};

}  // namespace gallop
