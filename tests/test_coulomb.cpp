// Coulomb's grip decision alone (laws/coulomb.hpp): cones, ties, both feet, Painleve.
// The cones come from a two-foot heave-only body written out here: foot g grips when the
// force it needs, F_g = -m h_g'' + mu sum_(j sliding) sigma_j N_j, is within mu N_g.
#include <cmath>

#include "catch_compat.hpp"
#include "gallop/engine/laws/coulomb.hpp"

using namespace gallop;

namespace {

struct Body {
  double mass = 1, mu = 0.5;
  double N[2] = {5, 5};          // normal forces, N
  double tip_accel[2] = {0, 0};  // h_i'', m/s^2
  bool joint = false;            // the tips move alike: a joint cone
  ConeVerdict operator()(int g, const SlipPattern& p) const {
    double F = -mass * tip_accel[g], cap = mu * N[g];
    for (int j = 0; j < 2; ++j) {
      if (j == g) continue;
      if (joint && p[j] == 0) cap += mu * N[j], F -= mass * tip_accel[j];
      else F += mu * p[j] * N[j];
    }
    return cone_verdict(F, cap);
  }
  ContactSlips at(double s0, double s1) const {
    ContactSlips c;
    c.feet = 2;
    c.stuck = 3u;
    c.slip = {s0, s1};
    c.parting = tip_accel[1] - tip_accel[0];
    c.same_tips = joint;
    return c;
  }
};

}  // namespace

TEST_CASE("coulomb: a clear slip slides its way, a zero slip within tolerance is zero", "[coulomb]") {
  const CoulombLaw law(1e-6);
  CHECK(law.zero_slip(1e-6));
  CHECK(law.zero_slip(-1e-6));
  CHECK_FALSE(law.zero_slip(1.1e-6));
  Body b;
  SlipPattern p{};
  law.decide(b.at(0.3, -0.2), p, b);
  CHECK(p == SlipPattern{1, -1});
  // a foot not in contact is left alone
  ContactSlips one = b.at(0.3, -0.2);
  one.stuck = 1u;
  p = {0, 1};
  law.decide(one, p, b);
  CHECK(p == SlipPattern{1, 1});
}

TEST_CASE("coulomb: one foot grips inside its cone and slides the missing force's way outside", "[coulomb]") {
  const CoulombLaw law(1e-9);
  Body b;
  ContactSlips at = b.at(0, 0);
  at.feet = 1;
  at.stuck = 1u;
  for (double a : {-2.0, 0.0, 2.4}) {  // |m a| <= mu N = 2.5
    b.tip_accel[0] = a;
    SlipPattern p{};
    const CoulombDecision d = law.decide(at, p, b);
    CHECK(d.grip == 0);
    CHECK(p[0] == 0);
  }
  // the tip accelerates backward harder than friction can follow: F = -m h'' > mu N, the
  // body lags the tip (moves backward relative to it): s < 0
  b.tip_accel[0] = -3;
  SlipPattern p{};
  CHECK(law.decide(at, p, b).grip == -1);
  CHECK(p[0] == -1);
  b.tip_accel[0] = 3;
  p = {};
  law.decide(at, p, b);
  CHECK(p[0] == 1);
  // on the cone's edge it still grips (|F| <= mu N)
  b.tip_accel[0] = 2.5;
  p = {};
  CHECK(law.decide(at, p, b).grip == 0);
  // a direction given at zero slip (a breakaway just decided) is kept
  b.tip_accel[0] = 0;
  p = {-1, 0};
  CHECK(law.decide(at, p, b).grip == -1);
  CHECK(p[0] == -1);
}

TEST_CASE("coulomb: both feet at zero slip, the first that holds grips and the other parts", "[coulomb]") {
  const CoulombLaw law(1e-9);
  Body b;
  b.N[1] = 1;
  b.tip_accel[0] = 1, b.tip_accel[1] = -1;  // foot 1's slip falls while foot 0 grips
  SlipPattern p{};  // F_0 = -m h_0'' - mu N_1 = -1.5 N within mu N_0 = 2.5 N
  CoulombDecision d = law.decide(b.at(0, 0), p, b);
  CHECK(d.grip == 0);
  CHECK(p == SlipPattern{0, -1});
  // foot 0's cone fails once foot 1's friction (backward slip pulls the body back:
  // F_0 = -m h_0'' - mu N_1) is counted: foot 1 grips instead, foot 0 parts forward
  b.N[0] = 1, b.N[1] = 10;
  p = {};
  d = law.decide(b.at(0, 0), p, b);
  CHECK(d.grip == 1);
  CHECK(p == SlipPattern{1, 0});
  // neither holds: each slides its own missing force's way
  b.N[0] = 1, b.N[1] = 1, b.tip_accel[0] = 5, b.tip_accel[1] = 5.5;
  p = {};
  d = law.decide(b.at(0, 0), p, b);
  CHECK(d.grip == -1);
  CHECK(p == SlipPattern{1, 1});
  // a tie: tips that do not part at this instant: foot 1 goes forward while 0 grips
  b = Body{};
  b.tip_accel[0] = b.tip_accel[1] = 0.5;
  p = {};
  law.decide(b.at(0, 0), p, b);
  CHECK(p == SlipPattern{0, 1});
  CHECK(CoulombLaw::parting_direction(0.0, 1) == 1);
  CHECK(CoulombLaw::parting_direction(-0.0, 0) == 1);
  CHECK(CoulombLaw::parting_direction(2.0, 0) == -1);
}

TEST_CASE("coulomb: tips that move alike grip together on their joint cone", "[coulomb]") {
  const CoulombLaw law(1e-9);
  Body b;
  b.joint = true;
  b.N[0] = 1, b.N[1] = 9;
  b.tip_accel[0] = b.tip_accel[1] = 2;  // needs 4 N, foot 0 alone carries 0.5, both 5
  SlipPattern p{};
  CoulombDecision d = law.decide(b.at(0, 0), p, b);
  CHECK(d.grip == 0);
  CHECK(p == SlipPattern{0, 0});
  b.tip_accel[0] = b.tip_accel[1] = 3;  // 6 N > 5 N: both slide, forward (h'' > 0)
  p = {};
  d = law.decide(b.at(0, 0), p, b);
  CHECK(d.grip == -1);
  CHECK(p == SlipPattern{1, 1});
}

TEST_CASE("coulomb: a cone that fails both ways (Painleve) never grips and says so", "[coulomb]") {
  // Coupled friction can make the normal force under the assumed sliding negative: then
  // mu N - F and mu N + F are both negative and no grip or slide is consistent.
  const CoulombLaw law(1e-9);
  const auto painleve = [](int, const SlipPattern&) { return cone_verdict(0.1, -1.0); };
  ContactSlips at;
  at.feet = 1;
  at.stuck = 1u;
  SlipPattern p{};
  const CoulombDecision d = law.decide(at, p, painleve);
  CHECK(d.ill_posed);
  CHECK(d.grip == -1);
  CHECK(p[0] == -1);  // one definite answer: the failing mu N - F margin's way
  const auto fine = [](int, const SlipPattern&) { return cone_verdict(0.1, 1.0); };
  p = {};
  CHECK_FALSE(law.decide(at, p, fine).ill_posed);
}
