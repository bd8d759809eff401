// The Benettin Lyapunov observer against closed forms: on a stable period-1 orbit of the
// table limit the exponents per impact are ln|lambda| of the closed-form multipliers
// (model.md s.4); in chaotic bouncing the largest is positive; and for one-foot Newton
// impacts the sum of the spectrum per impact is exactly 2 ln e (det of every impact's
// saltation matrix is e^2, of every flight 1).
#include "catch_compat.hpp"

#include <cmath>
#include <cstring>
#include <random>
#include <vector>
#include <limits>
#include <string>
#include <numbers>

#include "gallop/analysis/lyapunov.hpp"
#include "gallop/analysis/simulate.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

constexpr double pi = std::numbers::pi;

double spectrum_sum(const LyapunovEstimate& l) {
  double s = 0;
  for (double x : l.spectrum) s += x;
  return s;
}

// Just after an impact of the period-1 orbit (n = 1), its velocity off by `dv` (relative).
State near_period1(const Design& d, double dv) {
  const Plant p = analyze(d).plant;
  const double e = d.contact.restitution, gamma = d.table.gamma;
  const double phi = std::acos(gamma_n(1, e) / gamma);
  State s;
  s.time.phase = phi;
  s.body.height = p.feet[0].amplitude_m * std::sin(phi);
  s.body.velocity = (1 + dv) * pi * p.gravity / p.omega_rad_s;
  return s;
}

SimulationSummary run(const Design& d, std::int64_t transient, std::int64_t impacts, const State* initial = nullptr) {
  SimulateOptions o;
  o.transient = transient;
  o.impacts = impacts;
  if (initial) o.initial = *initial;
  return simulate(d, analyze(d), o);
}

}  // namespace

TEST_CASE("Lyapunov exponents on a stable period-1 orbit are ln of the closed-form multipliers", "[lyapunov][table]") {
  struct Case {
    double e, gamma;
  };
  // (0.5, 1.3): complex pair, both exponents ln e. (0.5, 1.49) and (0.3, 2.0): real
  // multipliers below the flip, exponents ln|lambda_1| > ln|lambda_2|.
  for (Case c : {Case{0.5, 1.3}, Case{0.5, 1.49}, Case{0.3, 2.0}, Case{0.8, 0.7}}) {
    CAPTURE(c.e, c.gamma);
    REQUIRE(c.gamma > gamma_n(1, c.e));
    REQUIRE(c.gamma < gamma_pd(1, c.e));
    const Design d = table_design(c.gamma, c.e);
    const State s0 = near_period1(d, 0.03);
    const SimulationSummary s = run(d, 300, 400, &s0);
    REQUIRE(s.classification.motion == MotionClass::periodic);
    REQUIRE(s.classification.period == 1);
    REQUIRE(s.lyapunov.computed);
    CHECK_FALSE(s.lyapunov.superstable);
    const Plant p = analyze(d).plant;
    const Map2 J = period1_jacobian(1, c.e, c.gamma, p.omega_rad_s, p.gravity);
    const double l1 = std::log(std::abs(J.eig_large())), l2 = std::log(std::abs(J.eig_small()));
    CAPTURE(l1, l2, s.lyapunov.per_point, s.lyapunov.spectrum);
    REQUIRE(s.lyapunov.spectrum.size() == 2);
    // A complex pair rotates the frame: the finite window carries an O(1/N) wobble.
    const double tol = std::abs(J.eig_large().imag()) > 0 ? 0.01 : 1e-6;
    CHECK(s.lyapunov.per_point == Approx(l1).margin(tol));
    CHECK(s.lyapunov.spectrum[0] == Approx(l1).margin(tol));
    CHECK(s.lyapunov.spectrum[1] == Approx(l2).margin(tol));
    CHECK(s.lyapunov.per_point < 0);
    CHECK(spectrum_sum(s.lyapunov) == Approx(2 * std::log(c.e)).margin(1e-9));
    // One impact per drive period: per period equals per point.
    CHECK(s.lyapunov.per_period == Approx(s.lyapunov.per_point).epsilon(1e-6));
  }
}

TEST_CASE("Lyapunov exponent is positive in chaotic bouncing and the spectrum sums to 2 ln e per impact", "[lyapunov][table]") {
  struct Case {
    double e, gamma;
  };
  // Far above the period-doubling cascade (Gamma_1,PD = 1.17 for e = 0.7, 1.07 for 0.8).
  for (Case c : {Case{0.7, 2.5}, Case{0.8, 9.0}}) {
    CAPTURE(c.e, c.gamma);
    // A run with Newton impacts only (the det argument applies); a chaotic run may land
    // softly enough to chatter somewhere, so the first of a few releases without that.
    SimulationSummary s;
    bool newton_only = false;
    for (const char* release : {"3e-4", "5e-4", "7e-4", "1e-3", "2e-3", "3e-3"}) {
      Design d = table_design(c.gamma, c.e);
      set_key(d, "init.height", "1e-9");
      set_key(d, "init.velocity", release);
      s = run(d, 200, 1000);
      if ((newton_only = s.chatter_impacts == 0)) break;
    }
    REQUIRE(newton_only);
    REQUIRE(s.lyapunov.computed);
    CAPTURE(s.lyapunov.per_point, s.lyapunov.error, s.lyapunov.spectrum);
    CHECK(s.lyapunov.per_point > 0.3);
    CHECK(s.lyapunov.per_point > 5 * s.lyapunov.error);
    CHECK(s.classification.motion == MotionClass::chaotic);
    CHECK(spectrum_sum(s.lyapunov) == Approx(2 * std::log(c.e)).margin(1e-9));
    CHECK(s.lyapunov.per_period > 0);
  }
}

TEST_CASE("Lyapunov exponent of the nominal crawler is positive and its spectrum sums to 2 ln e", "[lyapunov][crawler]") {
  // Gamma ~ 1e4 at both feet: heave-only and heave + pitch. Every impact is a one-foot
  // Newton impact (det e^2 with pitch too), so the sum per impact is 2 ln e.
  for (const char* pitch : {"false", "true"}) {
    CAPTURE(pitch);
    Design d;
    set_key(d, "model.pitch", pitch);
    validate(d);
    const SimulationSummary s = run(d, 100, 300);
    REQUIRE(s.lyapunov.computed);
    CAPTURE(s.lyapunov.per_point, s.lyapunov.error, s.lyapunov.spectrum, s.chatter_impacts);
    CHECK(s.lyapunov.per_point > 1);
    CHECK(s.lyapunov.per_point > 5 * s.lyapunov.error);
    const bool with_pitch = std::string(pitch) == "true";
    // With pitch the body spins past the small-angle model: the exponent is the
    // small-angle equations', whose motion is chaotic.
    CHECK(s.equations.motion == MotionClass::chaotic);
    CHECK(s.classification.motion == (with_pitch ? MotionClass::out_of_model : MotionClass::chaotic));
    REQUIRE(s.lyapunov.spectrum.size() == (with_pitch ? 4u : 2u));
    int sticks = 0;
    for (const SectionPoint& p : s.section) sticks += p.kind == EventKind::stick;
    CAPTURE(sticks);
    if (sticks == 0) {
      // Flights of ~1e4 periods make each step's map ill-conditioned (~1e9): its
      // determinant carries ~1e-7 of rounding, the mean over the window ~1e-8.
      CHECK(spectrum_sum(s.lyapunov) == Approx(2 * std::log(0.6)).margin(1e-6));
    } else {
      // A stuck foot removes the constraint direction and its rate (exactly: two
      // exponents -inf with pitch; heave-only everything, superstable).
      REQUIRE(with_pitch);
      CHECK(std::isfinite(s.lyapunov.spectrum[1]));
      CHECK(s.lyapunov.spectrum[2] == -std::numeric_limits<double>::infinity());
      CHECK(s.lyapunov.spectrum[3] == -std::numeric_limits<double>::infinity());
      CHECK_FALSE(s.lyapunov.superstable);
    }
    if (!with_pitch) CHECK(sticks == 0);
  }
}

TEST_CASE("Lyapunov observer fed directly counts the window after the skip", "[lyapunov]") {
  // The observer on its own, over the events of a period-1 orbit: points counted after
  // the skip, the error of batch means small on a settled orbit.
  const double e = 0.5, gamma = 1.49;
  const Design d = table_design(gamma, e);
  const Plant p = analyze(d).plant;
  const RigidEngine eng = make_rigid_engine(d, analyze(d));
  const TangentModel model = eng.linearisation();
  State s = near_period1(d, 0.01);
  LyapunovObserver obs(model, s, 100, 8);
  const SimTime far{s.time.cycle + 1'000'000'000LL, 0};
  for (int i = 0; i < 500; ++i) {
    const Event ev = eng.advance(s, far);
    REQUIRE(ev.kind == EventKind::impact);
    obs(ev);
  }
  const LyapunovEstimate l = obs.estimate();
  REQUIRE(l.computed);
  CHECK(l.points == 400);
  CHECK(l.periods == Approx(400).margin(1e-6));
  CHECK(l.error < 1e-6);
  const Map2 J = period1_jacobian(1, e, gamma, p.omega_rad_s, p.gravity);
  CHECK(l.per_point == Approx(std::log(std::abs(J.eig_large()))).margin(1e-6));
}

TEST_CASE("the 2 x 2 renormalisation QR gives Eigen's Householder QR bit for bit", "[lyapunov]") {
  // positive_qr's 2 x 2 path repeats Eigen's operations in their order; the heave-only
  // results depend on these bits. Random matrices over many decades and signs, and the
  // cases where Eigen skips the reflection (a zero or subnormal lower-left entry).
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> mantissa(-1, 1);
  std::uniform_int_distribution<int> exponent(-160, 160);
  auto entry = [&] { return mantissa(rng) * std::pow(10.0, exponent(rng) / 10.0); };
  std::vector<TangentMatrix> cases;
  for (int n = 0; n < 20000; ++n) {
    TangentMatrix A(2, 2);
    A << entry(), entry(), entry(), entry();
    if (n % 7 == 0) A(1, 0) = 0;
    if (n % 11 == 0) A(1, 0) = 1e-160;  // squared below DBL_MIN
    if (n % 13 == 0) A.row(0).setZero();
    if (n % 17 == 0) A.setZero();  // a sticking phase's rank-0 map
    cases.push_back(A);
  }
  int mismatches = 0;
  for (const TangentMatrix& A : cases) {
    TangentMatrix Q, R;
    detail::positive_qr(A, Q, R);
    Eigen::HouseholderQR<TangentMatrix> qr(A);
    TangentMatrix Re = qr.matrixQR().topRows(2).triangularView<Eigen::Upper>();
    TangentMatrix Qe = qr.householderQ() * TangentMatrix::Identity(2, 2);
    for (Eigen::Index i = 0; i < 2; ++i)
      if (Re(i, i) < 0) {
        Qe.col(i) = -Qe.col(i);
        Re.row(i) = -Re.row(i);
      }
    for (int k = 0; k < 4; ++k)
      if (std::memcmp(&Q(k % 2, k / 2), &Qe(k % 2, k / 2), sizeof(double)) != 0 ||
          std::memcmp(&R(k % 2, k / 2), &Re(k % 2, k / 2), sizeof(double)) != 0) {
        ++mismatches;
        break;
      }
  }
  CHECK(mismatches == 0);
}

TEST_CASE("the 4 x 4 renormalisation QR is a Householder QR with a positive diagonal", "[lyapunov]") {
  // Heave + pitch renormalises with positive_qr's own 4 x 4 reflections: against Eigen's
  // (the same reflections, summed in another order) and the defining properties, over
  // random matrices across decades, graded ones (columns 1e15 apart, as a strongly
  // contracting contact leaves them) and rank-deficient ones (a sticking projection).
  std::mt19937_64 rng(2027);
  std::uniform_real_distribution<double> mantissa(-1, 1);
  std::uniform_int_distribution<int> exponent(-80, 80);
  for (int n = 0; n < 5000; ++n) {
    TangentMatrix A(4, 4);
    const double scale = std::pow(10.0, exponent(rng) / 10.0);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) A(i, j) = scale * mantissa(rng);
    if (n % 5 == 1)
      for (int j = 0; j < 4; ++j) A.col(j) *= std::pow(1e-5, j);  // graded columns
    if (n % 7 == 2) A.col(3) = A.col(0) * 0.5 + A.col(1) * 0.25;  // rank 3
    if (n % 11 == 3) A.block(1, 0, 3, 1).setZero();               // a column already reduced
    if (n % 13 == 4) A.setZero();
    TangentMatrix Q, R;
    detail::positive_qr(A, Q, R);
    REQUIRE(Q.rows() == 4);
    REQUIRE(R.cols() == 4);
    const double norm = std::max(A.norm(), std::numeric_limits<double>::min());
    CHECK((Q * R - A).norm() <= 1e-14 * norm);
    CHECK((Q.transpose() * Q - TangentMatrix::Identity(4, 4)).norm() <= 1e-14);
    for (int i = 0; i < 4; ++i) {
      CHECK(R(i, i) >= 0);
      for (int j = 0; j < i; ++j) CHECK(R(i, j) == 0);
    }
    Eigen::HouseholderQR<TangentMatrix> qr(A);
    TangentMatrix Re = qr.matrixQR().triangularView<Eigen::Upper>();
    for (int i = 0; i < 4; ++i)
      if (Re(i, i) < 0) Re.row(i) = -Re.row(i);
    // each row of R to the rounding of the columns it combines
    for (int i = 0; i < 4; ++i)
      for (int j = i; j < 4; ++j) CHECK(std::fabs(R(i, j) - Re(i, j)) <= 1e-13 * A.col(j).norm() + 1e-300);
  }
}

TEST_CASE("a sticking run's spectrum is -inf and its window is still counted to the end", "[lyapunov][table]") {
  // e = 0.3 at Gamma = 1.2: chatter to sticking every cycle (model.md s.3), so a sticking
  // projection removes every direction early in the window. The observer stops mapping
  // tangents then (nothing can change a -inf sum), but the window's points and periods
  // are still those of the whole kept section.
  Design d = table_design(1.2, 0.3);
  set_key(d, "init.height", "1e-9");
  set_key(d, "init.velocity", "0.1");
  const SimulationSummary s = run(d, 300, 400);
  REQUIRE(s.chatter_impacts > 0);
  REQUIRE(s.lyapunov.computed);
  CHECK(s.lyapunov.superstable);
  for (double x : s.lyapunov.spectrum) CHECK(x == -std::numeric_limits<double>::infinity());
  CHECK(s.lyapunov.points == s.kept);
  CHECK(s.kept == 400);
  REQUIRE(s.section.size() >= 2);
  const double omega = analyze(d).plant.omega_rad_s;
  const double span = s.section.back().time.seconds_since(s.section.front().time, omega) * omega / (2 * pi);
  // from the last transient point to the last kept one: the kept span plus one interval
  CHECK(s.lyapunov.periods >= span);
  CHECK(s.lyapunov.periods <= span * (1 + 2.0 / static_cast<double>(s.kept)) + 1);
}
