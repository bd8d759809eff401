// The first periodicity classifier on synthetic impact maps whose answer is known.
#include "catch_compat.hpp"
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "gallop/analysis/classify.hpp"

using namespace gallop;

namespace {
SectionPoint impact(std::int64_t cycle, double phase, double v, int foot = 0) {
  return {SimTime{cycle, phase}, foot, EventKind::impact, v};
}
}  // namespace

TEST_CASE("a period-1 orbit with one impact every n periods reads P=1, K=n", "[classify]") {
  for (int n : {1, 2, 3}) {
    std::vector<SectionPoint> pts;
    for (int i = 0; i < 20; ++i) pts.push_back(impact(100 + n * i, 1.234, -0.5));
    auto c = classify(pts, false, true);
    CHECK(c.motion == MotionClass::periodic);
    CHECK(c.period == 1);
    CHECK(c.cycles == n);
  }
}

TEST_CASE("a period-2 orbit is not mistaken for period 1", "[classify]") {
  std::vector<SectionPoint> pts;
  std::int64_t cycle = 0;
  for (int i = 0; i < 20; ++i) {
    pts.push_back(impact(cycle, 0.5, -0.4));
    cycle += 1;
    pts.push_back(impact(cycle, 1.5, -0.6));
    cycle += 2;
  }
  auto c = classify(pts, false, true);
  CHECK(c.motion == MotionClass::periodic);
  CHECK(c.period == 2);
  CHECK(c.cycles == 3);
}

TEST_CASE("phases either side of 2 pi still match, with the whole cycles counted right", "[classify]") {
  std::vector<SectionPoint> pts;
  const double two_pi = 2 * std::numbers::pi;
  for (int i = 0; i < 12; ++i) {
    // Alternating representations of the same instant near phase 0.
    if (i % 2) pts.push_back(impact(5 * i, 1e-9, -1.0));
    else pts.push_back(impact(5 * i - 1, two_pi - 1e-9, -1.0));
  }
  auto c = classify(pts, false, true);
  CHECK(c.motion == MotionClass::periodic);
  CHECK(c.cycles == 5);
}

TEST_CASE("a drifting or random section is aperiodic, a short one unsettled", "[classify]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 2 * std::numbers::pi);
  std::vector<SectionPoint> pts;
  for (int i = 0; i < 400; ++i) pts.push_back(impact(3 * i + (i % 7), u(rng), -0.5 - 0.1 * std::sin(i)));
  CHECK(classify(pts, false, true).motion == MotionClass::aperiodic);
  CHECK(classify(pts, false, false).motion == MotionClass::unsettled);
  // Beyond the tolerance: the phase drifts by 1e-5 rad per impact.
  std::vector<SectionPoint> drift;
  for (int i = 0; i < 50; ++i) drift.push_back(impact(i, 1.0 + 1e-5 * i, -0.5));
  CHECK(classify(drift, false, true).motion == MotionClass::aperiodic);
}

TEST_CASE("a body at rest is resting whatever the section says", "[classify]") {
  CHECK(classify({}, true, false).motion == MotionClass::resting);
}

TEST_CASE("a chatter-stick-liftoff cycle is periodic, counting impacts and sticks", "[classify]") {
  std::vector<SectionPoint> pts;
  for (int i = 0; i < 10; ++i) {
    pts.push_back(impact(2 * i, 0.3, -0.2));
    pts.push_back({SimTime{2 * i, 0.9}, 0, EventKind::stick, -0.01});
    pts.push_back({SimTime{2 * i + 1, 0.1}, 0, EventKind::liftoff, 0.0});
  }
  auto c = classify(pts, false, true);
  CHECK(c.motion == MotionClass::periodic);
  CHECK(c.period == 2);
  CHECK(c.points == 3);
  CHECK(c.cycles == 2);
}

TEST_CASE("a pitching run past the small-angle bound is out_of_model whatever its equations did", "[classify][pitch]") {
  std::vector<SectionPoint> pts;
  for (int i = 0; i < 20; ++i) pts.push_back(impact(100 + 2 * i, 1.234, -0.5));
  const Classification periodic = classify(pts, false, true);
  REQUIRE(periodic.motion == MotionClass::periodic);
  REQUIRE(periodic.options.small_angle_limit_rad == 0.1);  // the documented default
  CHECK(std::string(to_string(MotionClass::out_of_model)) == "out_of_model");

  // Past the bound: out_of_model, P = K = 0, the options kept for the output.
  const Classification out = small_angle_class(periodic, true, 0.1000001);
  CHECK(out.motion == MotionClass::out_of_model);
  CHECK(out.period == 0);
  CHECK(out.cycles == 0);
  CHECK(out.points == 0);
  CHECK(out.options.small_angle_limit_rad == 0.1);
  // Whatever the equations' class: periodic, resting, chaotic alike.
  for (MotionClass m : {MotionClass::resting, MotionClass::chaotic, MotionClass::unsettled}) {
    Classification c;
    c.motion = m;
    CHECK(small_angle_class(c, true, 3.0).motion == MotionClass::out_of_model);
  }
  // At or within the bound the class is the equations' own.
  const Classification at = small_angle_class(periodic, true, 0.1);
  CHECK(at.motion == MotionClass::periodic);
  CHECK(at.period == 1);
  CHECK(at.cycles == 2);
  // Heave-only never, whatever pitch number it is handed.
  CHECK(small_angle_class(periodic, false, 5.0).motion == MotionClass::periodic);
  // The bound is the option's: lower it and the same pitch is out of the model.
  ClassifyOptions tight;
  tight.small_angle_limit_rad = 1e-3;
  const Classification strict = classify(pts, false, true, tight);
  CHECK(small_angle_class(strict, true, 2e-3).motion == MotionClass::out_of_model);
  CHECK(small_angle_class(periodic, true, 2e-3).motion == MotionClass::periodic);
}

TEST_CASE("an unsettled result says why: run ended, few points, contracting, superstable", "[classify]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 6);
  std::vector<SectionPoint> random;
  for (int i = 0; i < 50; ++i) random.push_back(impact(i, u(rng), -0.5 - 0.1 * u(rng)));
  // A bound ended the run before the window filled.
  CHECK(classify(random, false, false).unsettled == UnsettledReason::run_ended);
  // A complete window of 3 points cannot show 3 repeats.
  const std::vector<SectionPoint> three(random.begin(), random.begin() + 3);
  const Classification few = classify(three, false, true);
  CHECK(few.motion == MotionClass::unsettled);
  CHECK(few.unsettled == UnsettledReason::few_points);
  // Aperiodic, split by the exponent: contracting (finite and negative beyond its error),
  // superstable (-inf); chaotic and quasiperiodic carry no reason.
  const Classification aperiodic = classify(random, false, true);
  REQUIRE(aperiodic.motion == MotionClass::aperiodic);
  CHECK(aperiodic.unsettled == UnsettledReason::none);
  const Classification contracting = split_aperiodic(aperiodic, -0.5, 0.01);
  CHECK(contracting.motion == MotionClass::unsettled);
  CHECK(contracting.unsettled == UnsettledReason::contracting);
  const Classification superstable = split_aperiodic(aperiodic, -INFINITY, NAN);
  CHECK(superstable.motion == MotionClass::unsettled);
  CHECK(superstable.unsettled == UnsettledReason::superstable);
  CHECK(split_aperiodic(aperiodic, 0.5, 0.01).unsettled == UnsettledReason::none);
  CHECK(split_aperiodic(aperiodic, 0.0, 0.01).motion == MotionClass::quasiperiodic);
  CHECK(std::string(to_string(UnsettledReason::superstable)) == "superstable");
  // Periodic and resting results are never given a reason.
  CHECK(classify(random, true, true).unsettled == UnsettledReason::none);
}

TEST_CASE("the class is the vertical motion's, gait_repeats says whether the surge repeats with it", "[classify]") {
  // The same vertical period-2 orbit, its surge velocity X' at the section events either
  // repeating with it (a gait) or drifting by much more than the velocity tolerance.
  for (const bool drifting : {false, true}) {
    std::vector<SectionPoint> pts;
    for (int i = 0; i < 40; ++i) {
      SectionPoint p = impact(3 * i, i % 2 ? 1.5 : 0.5, i % 2 ? -0.6 : -0.4);
      p.surge_velocity = (i % 2 ? 0.03 : 0.05) + (drifting ? 1e-3 * i : 0.0);
      pts.push_back(p);
    }
    const Classification c = classify(pts, false, true);
    CHECK(c.motion == MotionClass::periodic);
    CHECK(c.period == 2);
    CHECK(c.gait_repeats == !drifting);
  }
  // Without friction X' stays 0: every periodic orbit's gait repeats.
  std::vector<SectionPoint> pts;
  for (int i = 0; i < 20; ++i) pts.push_back(impact(i, 1.0, -0.5));
  CHECK(classify(pts, false, true).gait_repeats);
}
