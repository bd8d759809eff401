// The vibratory-conveyor reference (conveyor_reference.hpp) against itself: the
// permanent-sliding closed form, a direct Odeint integration with stick-slip switching,
// and the exact stick-slip orbit of closed-form slides. No gallop code is used: these
// are the numbers an engine with Coulomb friction and a surge coordinate must reproduce.
// Units: phase phi = w t, velocities in g / w.
#include "catch_compat.hpp"

#include <cmath>
#include <vector>

#include "conveyor_reference.hpp"

using namespace gallop::test::conveyor;

namespace {

double rel_diff(double x, double ref) { return std::abs(x - ref) / std::abs(ref); }

// Composite Simpson of the closed-form velocity over one period, piece by piece (it is
// smooth on (a, b) and on (b, a + 2 pi)): an independent check of the exact integrals.
double simpson_mean_velocity(const SlidingClosedForm& cf) {
  auto piece = [&](double lo, double hi) {
    constexpr int n = 2000;  // even
    const double h = (hi - lo) / n;
    // the ends by one-sided limits: evaluate just inside
    auto v = [&](double p) { return cf.velocity(std::clamp(p, lo + 1e-13, hi - 1e-13)); };
    double sum = v(lo) + v(hi);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * v(lo + i * h);
    return sum * h / 3;
  };
  return (piece(cf.a, cf.b) + piece(cf.b, cf.a + two_pi)) / two_pi;
}

struct Point {
  double gamma_v, gamma_h, mu;
};

}  // namespace

TEST_CASE("conveyor: the sliding closed form solves its reversal equations and its own ODE", "[conveyor]") {
  for (const Point p : {Point{0.5, 2.0, 0.4}, Point{0.2, 2.4, 0.3}, Point{0.8, 6.0, 0.5}, Point{0.5, -2.0, 0.4},
                        Point{-0.5, 2.0, 0.4}}) {
    CAPTURE(p.gamma_v, p.gamma_h, p.mu);
    const SlidingClosedForm cf = conveyor_sliding_closed_form(p.gamma_v, p.gamma_h, p.mu);
    REQUIRE(cf.exists);
    REQUIRE(cf.valid);
    const double K = p.gamma_h / p.mu;
    // cos a - cos b = pi / K, b - a = pi (1 + gamma_v / K)
    CHECK(std::cos(cf.a) - std::cos(cf.b) == Approx(pi / K).epsilon(1e-13));
    CHECK(cf.b - cf.a == Approx(pi * (1 + p.gamma_v / K)).epsilon(1e-13));
    // s = 0 at both reversals; X' continuous there and periodic
    CHECK(std::abs(cf.slip(cf.a + 1e-12)) < 1e-10);
    CHECK(std::abs(cf.slip(cf.b - 1e-12)) < 1e-10);
    CHECK(std::abs(cf.slip(cf.b + 1e-12)) < 1e-10);
    CHECK(std::abs(cf.slip(cf.a + two_pi - 1e-12)) < 1e-10);
    // dX'/dphi = -sign(s) mu (1 - gamma_v sin phi), and s has the claimed sign
    for (int i = 1; i < 64; ++i) {
      const double phi = cf.a + two_pi * i / 64, h = 1e-5;
      const double s = cf.slip(phi);
      if (std::abs(phi - cf.b) < 1e-3) continue;
      CHECK((s > 0) == (phi < cf.b));
      const double dv = (cf.velocity(phi + h) - cf.velocity(phi - h)) / (2 * h);
      CHECK(dv == Approx(-(s > 0 ? 1 : -1) * p.mu * (1 - p.gamma_v * std::sin(phi))).margin(1e-8));
    }
    // the grip condition fails at both reversals
    CHECK(cf.margin_a > 0);
    CHECK(cf.margin_b > 0);
    // V: the compact formula, the exact piecewise integrals and Simpson's rule agree
    CHECK(cf.mean_speed_piecewise() == Approx(cf.mean_speed).epsilon(1e-13));
    CHECK(simpson_mean_velocity(cf) == Approx(cf.mean_speed).epsilon(1e-10));
  }
}

TEST_CASE("conveyor: closed form and Odeint agree in the permanent-sliding regime", "[conveyor]") {
  double worst = 0;
  for (double mu : {0.3, 0.6})
    for (double K : {4.0, 8.0, 12.0, 20.0})
      for (double gv : {0.2, 0.5, 0.8}) {
        const double gh = K * mu;
        CAPTURE(mu, K, gv);
        const SlidingClosedForm cf = conveyor_sliding_closed_form(gv, gh, mu);
        REQUIRE(cf.valid);
        const ConveyorRun run = conveyor_run_odeint(gv, gh, mu, 200, 10);
        CHECK(run.sticks == 0);
        CHECK(run.reversals == 20);  // two per period
        CHECK(run.stuck_fraction == 0);
        const double d = rel_diff(run.mean_speed, cf.mean_speed);
        CHECK(d < 1e-6);
        worst = std::max(worst, d);
      }
  CHECK(worst < 1e-8);  // measured: about 2e-10 (largest at K = 20, slowest transient)
}

TEST_CASE("conveyor: the sliding transient decays by the reversal map's slope per period", "[conveyor]") {
  const double gv = 0.2, mu = 0.3, gh = 20 * mu;
  const SlidingClosedForm cf = conveyor_sliding_closed_form(gv, gh, mu);
  REQUIRE(cf.contraction == Approx(0.818).margin(1e-3));
  const double e30 = conveyor_mean_speed_odeint(gv, gh, mu, 30, 1) - cf.mean_speed;
  const double e40 = conveyor_mean_speed_odeint(gv, gh, mu, 40, 1) - cf.mean_speed;
  CHECK(e40 / e30 == Approx(std::pow(cf.contraction, 10)).epsilon(1e-3));
}

TEST_CASE("conveyor: the mean speed is odd in gamma_h (and in gamma_v), zero at gamma_v = 0", "[conveyor]") {
  // closed form: exactly
  for (const Point p : {Point{0.5, 2.0, 0.4}, Point{0.3, 6.0, 0.5}, Point{0.8, 3.0, 0.3}}) {
    const double v = conveyor_sliding_closed_form(p.gamma_v, p.gamma_h, p.mu).mean_speed;
    CHECK(conveyor_sliding_closed_form(p.gamma_v, -p.gamma_h, p.mu).mean_speed == -v);
    CHECK(conveyor_sliding_closed_form(-p.gamma_v, p.gamma_h, p.mu).mean_speed == -v);
    CHECK(conveyor_sliding_closed_form(-p.gamma_v, -p.gamma_h, p.mu).mean_speed == v);
    CHECK(conveyor_sliding_closed_form(0.0, p.gamma_h, p.mu).mean_speed == 0.0);
  }
  // Odeint, sliding and stick-slip: to its accuracy
  for (const Point p : {Point{0.5, 2.0, 0.4}, Point{0.5, 0.6, 0.5}, Point{0.3, 0.6, 0.4}, Point{0.5, 1.0, 0.5}}) {
    CAPTURE(p.gamma_v, p.gamma_h, p.mu);
    const double v = conveyor_mean_speed_odeint(p.gamma_v, p.gamma_h, p.mu, 100, 4);
    REQUIRE(std::abs(v) > 0.05);
    CHECK(rel_diff(-conveyor_mean_speed_odeint(p.gamma_v, -p.gamma_h, p.mu, 100, 4), v) < 1e-9);
    CHECK(rel_diff(-conveyor_mean_speed_odeint(-p.gamma_v, p.gamma_h, p.mu, 100, 4), v) < 1e-9);
    CHECK(std::abs(conveyor_mean_speed_odeint(0.0, p.gamma_h, p.mu, 100, 4)) < 1e-11);
    const StickSlipOrbit ss = conveyor_stick_slip_reference(p.gamma_v, p.gamma_h, p.mu);
    if (ss.valid) {
      CHECK(conveyor_stick_slip_reference(p.gamma_v, -p.gamma_h, p.mu).mean_speed == Approx(-ss.mean_speed).epsilon(1e-13));
      CHECK(std::abs(conveyor_stick_slip_reference(0.0, p.gamma_h, p.mu).mean_speed) < 1e-15);
    }
  }
}

TEST_CASE("conveyor: stick-slip, Odeint against the exact orbit of closed-form slides", "[conveyor]") {
  struct Case {
    Point p;
    int sticks, reversals;  // per period
  };
  // one forward slide; forward slide, stick, backward slide, stick; forward slide
  // reversing into a backward slide that sticks
  for (const Case c : {Case{{0.5, 0.6, 0.5}, 1, 0}, Case{{0.3, 0.5, 0.4}, 1, 0}, Case{{0.3, 0.6, 0.4}, 2, 0},
                       Case{{0.5, 1.0, 0.5}, 1, 1}, Case{{0.8, 1.0, 0.5}, 1, 1}, Case{{0.6, 1.2, 0.6}, 1, 1}}) {
    const Point p = c.p;
    CAPTURE(p.gamma_v, p.gamma_h, p.mu);
    // where the permanent-sliding closed form does not apply
    CHECK_FALSE(conveyor_sliding_valid(p.gamma_v, p.gamma_h, p.mu));
    const StickSlipOrbit ss = conveyor_stick_slip_reference(p.gamma_v, p.gamma_h, p.mu);
    REQUIRE(ss.valid);
    CHECK(ss.cycle_periods == 1);
    CHECK(ss.sticks_per_cycle == c.sticks);
    CHECK(ss.reversals_per_cycle == c.reversals);
    const ConveyorRun run = conveyor_run_odeint(p.gamma_v, p.gamma_h, p.mu, 5, 10);
    CHECK(run.sticks == 10 * c.sticks);
    CHECK(run.reversals == 10 * c.reversals);
    CHECK(run.cone_exits == 10 * c.sticks);
    CHECK(rel_diff(run.mean_speed, ss.mean_speed) < 1e-10);  // measured: <= 2e-12
    CHECK(std::abs(run.stuck_fraction - ss.stuck_fraction) < 1e-10);
    // convergence: a 10x tighter tolerance moves the speed by ~1e-12, a 100x looser one by ~1e-10
    ConveyorOdeintOptions tight, loose;
    tight.abs_tol = tight.rel_tol = 1e-13;
    loose.abs_tol = loose.rel_tol = 1e-10;
    const double v_tight = conveyor_run_odeint(p.gamma_v, p.gamma_h, p.mu, 5, 10, tight).mean_speed;
    const double v_loose = conveyor_run_odeint(p.gamma_v, p.gamma_h, p.mu, 5, 10, loose).mean_speed;
    CHECK(rel_diff(run.mean_speed, v_tight) < 1e-10);
    CHECK(rel_diff(v_tight, ss.mean_speed) < 1e-11);
    CHECK(rel_diff(v_loose, ss.mean_speed) < 1e-8);
  }
  // where the closed form is wrongly applied it is visibly off: 0.2916 against 0.3152
  const double cf = conveyor_sliding_closed_form(0.5, 1.0, 0.5).mean_speed;
  CHECK(rel_diff(cf, conveyor_stick_slip_reference(0.5, 1.0, 0.5).mean_speed) > 0.05);
}

TEST_CASE("conveyor: the two references tile the parameter plane and Odeint finds each regime", "[conveyor]") {
  // Each point is either permanent sliding (closed form valid) or grips once per cycle
  // (stick-slip orbit valid), never both; the integration's events say which.
  int sliding = 0, stick_slip = 0;
  for (double gv : {0.0, 0.25, 0.5, 0.75, 0.95})
    for (double K : {0.8, 1.3, 1.7, 2.1, 2.6, 3.3, 4.5, 7.0}) {
      const double mu = 0.45, gh = K * mu;
      CAPTURE(gv, K);
      const bool cf_valid = conveyor_sliding_valid(gv, gh, mu);
      const StickSlipOrbit ss = conveyor_stick_slip_reference(gv, gh, mu);
      CHECK(cf_valid != ss.valid);
      const ConveyorRun run = conveyor_run_odeint(gv, gh, mu, 60, 2);
      CHECK((run.sticks == 0 && run.reversals == 4) == cf_valid);
      const double ref = cf_valid ? conveyor_sliding_closed_form(gv, gh, mu).mean_speed : ss.mean_speed;
      CHECK(std::abs(run.mean_speed - ref) < 1e-9 * std::max(1.0, std::abs(ref)));
      (cf_valid ? sliding : stick_slip)++;
    }
  CHECK(sliding >= 10);
  CHECK(stick_slip >= 10);
}

TEST_CASE("conveyor: a stroke rising toward +x carries the block toward +x", "[conveyor]") {
  // gamma_h > 0, gamma_v > 0: the plate accelerates forward (sin phi < 0) while it
  // accelerates upward, when N = m g (1 - gamma_v sin phi) is largest, so forward grip is
  // strongest; backward it pulls while N is smallest. Sliding: V = mu sqrt(1 - sigma0^2)
  // [(K + gv^2/K) sin theta + (2 gv/pi) cos theta] > 0 as theta = pi gv / (2K) > 0.
  for (double mu : {0.2, 0.5, 0.9})
    for (double gv : {0.1, 0.4, 0.7, 0.95})
      for (double K : {1.2, 1.6, 2.0, 3.0, 5.0, 10.0}) {
        const double gh = K * mu;
        CAPTURE(mu, gv, K);
        const SlidingClosedForm cf = conveyor_sliding_closed_form(gv, gh, mu);
        const StickSlipOrbit ss = conveyor_stick_slip_reference(gv, gh, mu);
        const double v = cf.valid ? cf.mean_speed : ss.mean_speed;
        REQUIRE((cf.valid || ss.valid));
        CHECK(v > 0);
      }
  // one direct run each side: the sign flips with gamma_h
  CHECK(conveyor_mean_speed_odeint(0.5, 1.0, 0.5, 5, 5) > 0.3);
  CHECK(conveyor_mean_speed_odeint(0.5, -1.0, 0.5, 5, 5) < -0.3);
}

TEST_CASE("conveyor: limits: the sliding threshold at gamma_v = 0, large K, permanent stick", "[conveyor]") {
  // gamma_v = 0: permanent sliding iff K > sqrt(1 + pi^2/4)
  const double k_star = std::sqrt(1 + pi * pi / 4);
  CHECK(conveyor_sliding_valid(0.0, (k_star + 1e-6) * 0.5, 0.5));
  CHECK_FALSE(conveyor_sliding_valid(0.0, (k_star - 1e-6) * 0.5, 0.5));
  // K -> infinity: V -> mu gamma_v (pi/2 + 2/pi), with an O(1/K^2) correction
  const double mu = 0.4, gv = 0.6;
  const double v_inf = mu * gv * (pi / 2 + 2 / pi);
  CHECK(conveyor_sliding_closed_form(gv, 1e4 * mu, mu).mean_speed == Approx(v_inf).epsilon(1e-7));
  // |gamma_h| + mu |gamma_v| <= mu: the needed force never leaves the cone
  double stuck = 0;
  CHECK(conveyor_mean_speed_odeint(0.3, 0.3, 0.5, 2, 3, &stuck) == 0);
  CHECK(stuck == 1);
  const StickSlipOrbit ss = conveyor_stick_slip_reference(0.3, 0.3, 0.5);
  CHECK(ss.valid);
  CHECK(ss.cycle_periods == 0);
  CHECK(ss.mean_speed == 0);
  CHECK_THROWS(conveyor_sliding_closed_form(1.0, 1.0, 0.5));
  CHECK_THROWS(conveyor_run_odeint(0.5, 1.0, 0.0, 1, 1));
}
