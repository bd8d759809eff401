// The replay of a confirmed stable periodic orbit (pattern_replay.hpp) against the run
// that integrates every event (SimulateOptions::replay_periodic = false): the same class
// and pattern, the window's averages to 1e-6, the multipliers to 1e-6; the exponent of
// the bouncing ball's period-1 orbit equal to ln of its closed-form multiplier modulus; a
// run that does not repeat the same bits with and without; and an unstable orbit, which
// the section repeats to 1e-9 while the run leaves it, never replayed.
#include "catch_compat.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

SimulationSummary run(const Design& d, bool replay, std::int64_t transient, std::int64_t impacts,
                      const State* initial = nullptr) {
  SimulateOptions o;
  o.transient = transient;
  o.impacts = impacts;
  o.replay_periodic = replay;
  if (initial) o.initial = *initial;
  return simulate(d, analyze(d), o);
}

bool same_bits(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }
double relative(double a, double b) { return a == b ? 0.0 : std::fabs(a - b) / std::max(std::fabs(a), std::fabs(b)); }

void check_same_motion(const SimulationSummary& r, const SimulationSummary& i) {
  REQUIRE(to_string(r.classification.motion) == std::string(to_string(i.classification.motion)));
  CHECK(r.classification.period == i.classification.period);
  CHECK(r.classification.cycles == i.classification.cycles);
  CHECK(r.events == i.events);
  CHECK(r.kept == i.kept);
  CHECK(relative(r.max_height_m, i.max_height_m) < 1e-6);
  for (std::size_t f = 0; f < i.contact_fraction.size(); ++f) {
    CHECK(std::fabs(r.contact_fraction[f] - i.contact_fraction[f]) < 1e-6);
    CHECK(relative(r.contact_force_mean_n[f], i.contact_force_mean_n[f]) < 1e-6);
  }
  if (i.floquet.computed) {
    REQUIRE(r.floquet.computed);
    CHECK(std::fabs(r.floquet.max_modulus - i.floquet.max_modulus) < 1e-6);
  }
}

}  // namespace

TEST_CASE("a replayed period-1 orbit of the bouncing ball: the integrated run's motion, ln of the closed-form "
          "multiplier as its exponent",
          "[replay][table]") {
  const double e = 0.5, gamma = 1.3;  // complex pair of modulus e inside (Gamma_1, Gamma_1,PD)
  const Design d = table_design(gamma, e);
  const Plant p = analyze(d).plant;
  State s;  // near the orbit: just after an impact at the closed-form phase, 5 % too fast
  const double phi = std::acos(gamma_n(1, e) / gamma);
  s.time.phase = phi;
  s.body.height = p.feet[0].amplitude_m * std::sin(phi);
  s.body.velocity = 1.05 * std::numbers::pi * p.gravity / p.omega_rad_s;
  const SimulationSummary replayed = run(d, true, 1000, 1000, &s), integrated = run(d, false, 1000, 1000, &s);
  REQUIRE(replayed.classification.motion == MotionClass::periodic);
  CHECK(replayed.classification.period == 1);
  // Most of the run is replayed, none of the integrated one.
  CHECK(replayed.replayed_events > 1500);
  CHECK(integrated.replayed_events == 0);
  check_same_motion(replayed, integrated);
  // Benettin's window estimate approaches ln e; the replayed window grows at it exactly.
  REQUIRE(replayed.lyapunov.computed);
  CHECK(std::fabs(replayed.lyapunov.per_point - std::log(e)) < 1e-9);
  CHECK(std::fabs(integrated.lyapunov.per_point - std::log(e)) < 2e-2);
}

TEST_CASE("replayed and integrated runs agree over the table limit: every class, and the same bits where nothing "
          "repeats",
          "[replay][table]") {
  int periodic = 0, other = 0;
  for (double gamma : {0.8, 1.2, 1.45, 2.0, 3.3, 4.1, 6.5, 9.0})
    for (double e : {0.0, 0.2, 0.5, 0.7, 0.85}) {
      const Design d = table_design(gamma, e);
      const SimulationSummary r = run(d, true, 300, 300), i = run(d, false, 300, 300);
      INFO("Gamma " << gamma << " e " << e);
      check_same_motion(r, i);
      if (r.replayed_events == 0) {
        // Nothing replayed: the same run to the bit.
        ++other;
        CHECK(same_bits(r.lyapunov.per_point, i.lyapunov.per_point));
        CHECK(same_bits(r.max_height_m, i.max_height_m));
      } else {
        ++periodic;
        CHECK(i.classification.motion == MotionClass::periodic);
        if (std::isfinite(i.lyapunov.per_point))
          CHECK(std::fabs(r.lyapunov.per_point - i.lyapunov.per_point) < std::max(5e-2, 3 * i.lyapunov.error));
        else
          CHECK(same_bits(r.lyapunov.per_point, i.lyapunov.per_point));
      }
    }
  // The grid has both kinds.
  CHECK(periodic >= 10);
  CHECK(other >= 5);
}

TEST_CASE("an unstable period-1 orbit is not replayed although the section repeats on it", "[replay][table]") {
  // Above Gamma_1,PD the period-1 orbit flips (a multiplier below -1): released exactly on
  // it, the section repeats to rounding for tens of impacts before the run leaves for the
  // period-2 orbit. Without the multipliers' test the replay would keep period 1.
  const double e = 0.5, gamma = 1.6;
  REQUIRE(gamma > gamma_pd(1, e));
  const Design d = table_design(gamma, e);
  const Plant p = analyze(d).plant;
  State s;  // just after an impact of the closed-form orbit: phase phi*, rebound pi g / omega
  const double phi = std::acos(gamma_n(1, e) / gamma);
  s.time.phase = phi;
  s.body.height = p.feet[0].amplitude_m * std::sin(phi);
  s.body.velocity = std::numbers::pi * p.gravity / p.omega_rad_s;
  const SimulationSummary r = run(d, true, 1000, 200, &s), i = run(d, false, 1000, 200, &s);
  REQUIRE(i.classification.motion == MotionClass::periodic);
  CHECK(i.classification.period == 2);
  check_same_motion(r, i);
  CHECK(r.floquet.max_modulus < 1);
}

TEST_CASE("a fixed window's exponent does not depend on how much of a long transient the frame was carried over",
          "[replay][lyapunov][table]") {
  // The frame is mapped over the transient's last LyapunovObserver::alignment_points only:
  // with a transient of 300 it is mapped over 256 of them, with 3000 over 256 of 3000. A
  // chaotic orbit's largest exponent over the same window length agrees within its errors.
  const Design d = table_design(5.35, 0.91);
  const SimulationSummary short_transient = run(d, true, 300, 4000), long_transient = run(d, true, 3000, 4000);
  REQUIRE(short_transient.lyapunov.computed);
  REQUIRE(long_transient.lyapunov.computed);
  CHECK(short_transient.lyapunov.points == 4000);
  CHECK(long_transient.lyapunov.points == 4000);
  CHECK(long_transient.lyapunov.per_point > 1);  // chaotic
  const double both = std::hypot(short_transient.lyapunov.error, long_transient.lyapunov.error);
  CHECK(std::fabs(short_transient.lyapunov.per_point - long_transient.lyapunov.per_point) < 4 * both);
}
