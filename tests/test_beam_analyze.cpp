// analyze() (beam.hpp): the plant the engines get, for the analytic beam, the FE frame
// and the table limit; input errors.
#include "catch_compat.hpp"

#include <chrono>
#include <cmath>
#include <complex>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/beam/euler_bernoulli.hpp"

using namespace gallop;

namespace {
double phase_gap(double a, double b) {  // |a - b| folded into [0, pi]
  return std::abs(std::remainder(a - b, 2 * M_PI));
}
std::string culprit_of(const Design& d) {
  try {
    analyze(d);
  } catch (const InputError& e) {
    return e.culprit();
  }
  return "";
}
}  // namespace

TEST_CASE("analytic nominal crawler: drive at f1, feet in antiphase, Gamma ~ 1e4", "[beam][analyze]") {
  const Design d;
  const auto r = analyze(d);
  REQUIRE(r.modes.size() == 5);
  CHECK(r.drive_frequency_hz == Approx(30507).margin(1));
  CHECK(r.plant.omega_rad_s == Approx(2 * M_PI * r.drive_frequency_hz).epsilon(1e-15));
  CHECK(r.plant.gravity == standard_gravity);
  for (const auto& m : r.modes) CHECK(m.kind == ModeKind::bending);
  REQUIRE(r.plant.feet.size() == 2);
  const auto& trailing = r.plant.feet[0];
  const auto& leading = r.plant.feet[1];
  CHECK(trailing.x_m == 8.0e-3);
  CHECK(trailing.amplitude_m == Approx(2.71e-6).epsilon(0.005));
  CHECK(leading.amplitude_m == Approx(2.44e-6).epsilon(0.005));
  CHECK(phase_gap(trailing.phase_rad, leading.phase_rad) == Approx(M_PI).margin(1e-3));
  // At resonance the response lags the drive by a quarter period (+/- pi/2).
  CHECK(std::abs(std::cos(trailing.phase_rad)) < 1e-3);
  const double w2 = r.plant.omega_rad_s * r.plant.omega_rad_s;
  for (const auto& f : r.plant.feet) {
    CHECK(f.gamma == Approx(f.amplitude_m * w2 / standard_gravity).epsilon(1e-14));
    CHECK(f.gamma > 0.85e4);
    CHECK(f.gamma < 1.1e4);
    CHECK(f.lever_m == Approx(f.x_m - r.plant.body.com_x_m).epsilon(1e-14));
  }
  CHECK(r.plant.body.com_x_m == Approx(14e-3).epsilon(1e-14));
}

TEST_CASE("a foot's own height moves its tip by (h/2 + height) times the slope, analytic and FE",
          "[beam][analyze]") {
  // Plane sections: a point at depth c below the neutral axis moves by c w' (analytic) or
  // u0 + c theta (FE frame): the tip's horizontal phasor is affine in c, and for the analytic
  // beam proportional to it; the vertical motion does not change.
  for (const BeamKind beam : {BeamKind::analytic, BeamKind::fe}) {
    INFO((beam == BeamKind::fe ? "fe" : "analytic"));
    Design d;
    d.model.beam = beam;
    const double half = 0.5 * d.stator.thickness;
    std::complex<double> z[3];
    double vertical[3];
    for (int k = 0; k < 3; ++k) {
      d.feet.height = k * half;  // c = h/2, h, 3h/2
      const FootMotion f = analyze(d).plant.feet[0];
      z[k] = std::polar(f.tangential_amplitude_m, f.tangential_phase_rad);
      vertical[k] = f.amplitude_m;
    }
    CHECK(std::abs(z[2] - 2.0 * z[1] + z[0]) <= 1e-9 * std::abs(z[0]));  // affine in c
    CHECK(vertical[1] == vertical[0]);
    CHECK(vertical[2] == vertical[0]);
    if (beam == BeamKind::analytic) CHECK(std::abs(z[1] - 2.0 * z[0]) <= 1e-12 * std::abs(z[0]));  // c w'
  }
}

TEST_CASE("analytic: end amplitude ~12 um and tangential motion (h/2) u'", "[beam][analyze]") {
  Design d;
  d.feet.positions = {0.0, d.stator.length};
  const auto r = analyze(d);
  CHECK(r.plant.feet[0].amplitude_m == Approx(12.0e-6).epsilon(0.01));
  CHECK(r.plant.feet[1].amplitude_m == Approx(r.plant.feet[0].amplitude_m).epsilon(1e-9));  // symmetric
  // Near resonance mode 1 dominates: tangential / vertical = (h/2) U1'(x) / U1(x).
  const FreeFreeMode mode(1, d.stator.length);
  d.feet.positions = {5e-3};  // a third probe: the crawler has at most two feet
  d.feet.count = 1;
  const auto r1 = analyze(d);
  const auto& f = r1.plant.feet[0];
  const double ratio = 0.5 * d.stator.thickness * mode.slope(5e-3) / mode.shape(5e-3);
  CHECK(f.tangential_amplitude_m / f.amplitude_m == Approx(std::abs(ratio)).epsilon(0.01));
  CHECK(phase_gap(f.tangential_phase_rad, f.phase_rad) == Approx(ratio > 0 ? 0.0 : M_PI).margin(0.01));
}

TEST_CASE("amplitude is exactly linear in voltage and in the calibration scale", "[beam][analyze]") {
  for (BeamKind kind : {BeamKind::analytic, BeamKind::fe}) {
    Design d;
    d.model.beam = kind;
    const auto base = analyze(d);
    Design twice = d;
    twice.drive.voltage = 2 * d.drive.voltage;
    const auto r2 = analyze(twice);
    Design flipped = d;
    flipped.pzt.d31 = -d.pzt.d31;  // the drive's sign (drive.voltage is refused below 0)
    const auto rf = analyze(flipped);
    Design scaled = d;
    scaled.drive.amplitude_scale = 0.25;
    const auto rs = analyze(scaled);
    for (std::size_t i = 0; i < base.plant.feet.size(); ++i) {
      const auto& f = base.plant.feet[i];
      CHECK(r2.plant.feet[i].amplitude_m == Approx(2 * f.amplitude_m).epsilon(1e-12));
      CHECK(r2.plant.feet[i].phase_rad == Approx(f.phase_rad).margin(1e-12));
      CHECK(r2.plant.feet[i].tangential_amplitude_m == Approx(2 * f.tangential_amplitude_m).epsilon(1e-12));
      CHECK(rf.plant.feet[i].amplitude_m == Approx(f.amplitude_m).epsilon(1e-12));
      CHECK(phase_gap(rf.plant.feet[i].phase_rad, f.phase_rad) == Approx(M_PI).margin(1e-12));
      CHECK(rs.plant.feet[i].amplitude_m == Approx(0.25 * f.amplitude_m).epsilon(1e-12));
      CHECK(rs.plant.feet[i].gamma == Approx(0.25 * f.gamma).epsilon(1e-12));
    }
  }
}

TEST_CASE("response peaks at resonance with the half-power width set by zeta", "[beam][analyze]") {
  for (double zeta : {0.001, 0.0012, 0.000466}) {
    Design d;
    d.damping.zeta = zeta;
    const auto peak = analyze(d);
    const double f1 = peak.drive_frequency_hz, a1 = peak.plant.feet[0].amplitude_m;
    auto amplitude_at = [&](double f) {
      Design e = d;
      e.drive.frequency = f;
      return analyze(e).plant.feet[0].amplitude_m;
    };
    CHECK(amplitude_at(f1) == Approx(a1).epsilon(1e-12));  // drive.frequency overrides drive.mode
    // |A(omega_1 (1 +/- zeta))| = |A(omega_1)| / sqrt(2) up to O(zeta) and the other modes' background.
    CHECK(amplitude_at(f1 * (1 + zeta)) == Approx(a1 / std::sqrt(2.0)).epsilon(0.01));
    CHECK(amplitude_at(f1 * (1 - zeta)) == Approx(a1 / std::sqrt(2.0)).epsilon(0.01));
    for (double off : {0.1 * zeta, 3 * zeta, 0.01}) {
      CHECK(amplitude_at(f1 * (1 + off)) < a1);
      CHECK(amplitude_at(f1 * (1 - off)) < a1);
    }
  }
}

TEST_CASE("drive.mode picks the natural frequency in frequency order", "[beam][analyze]") {
  Design d;
  d.drive.mode = 3;
  CHECK(analyze(d).drive_frequency_hz == Approx(164858.6).margin(1));
  d.model.beam = BeamKind::fe;
  const auto r = analyze(d);
  CHECK(r.modes[2].kind == ModeKind::axial);
  CHECK(r.drive_frequency_hz == Approx(r.modes[2].frequency_hz).epsilon(1e-15));
  // Driving the first extensional mode moves the feet mostly along the floor.
  for (const auto& f : r.plant.feet) CHECK(f.tangential_amplitude_m > 10 * f.amplitude_m);
}

TEST_CASE("FE crawler: first mode drive, feet in antiphase, same sign convention as the analytic beam",
          "[beam][analyze][fe]") {
  Design d;
  d.model.beam = BeamKind::fe;
  const auto fe = analyze(d);
  REQUIRE(fe.modes.size() == 5);
  CHECK(fe.modes[0].kind == ModeKind::bending);
  CHECK(fe.drive_frequency_hz == Approx(fe.modes[0].frequency_hz).epsilon(1e-15));
  CHECK(fe.drive_frequency_hz == Approx(28.44e3).epsilon(0.002));
  REQUIRE(fe.plant.feet.size() == 2);
  CHECK(phase_gap(fe.plant.feet[0].phase_rad, fe.plant.feet[1].phase_rad) == Approx(M_PI).margin(1e-2));
  const auto eb = analyze(Design{});
  for (int i = 0; i < 2; ++i) {
    const auto& f = fe.plant.feet[i];
    CHECK(phase_gap(f.phase_rad, eb.plant.feet[i].phase_rad) < 1e-2);  // both derivations agree in sign
    CHECK(f.amplitude_m > 1e-6);
    CHECK(f.amplitude_m < 4e-6);
    CHECK(f.gamma == Approx(f.amplitude_m * fe.plant.omega_rad_s * fe.plant.omega_rad_s / standard_gravity));
  }
  CHECK(fe.plant.body.mass_kg == eb.plant.body.mass_kg);
}

TEST_CASE("table limit: one foot, the table's Gamma back, phase pi", "[beam][analyze][table]") {
  Design d;
  d.model.kind = ModelKind::table;
  d.table.gamma = 3.7;
  d.table.frequency = 60.0;
  d.table.mass = 2e-3;
  const auto r = analyze(d);
  CHECK(r.modes.empty());
  CHECK(r.drive_frequency_hz == 60.0);
  CHECK(r.plant.omega_rad_s == Approx(2 * M_PI * 60.0).epsilon(1e-15));
  CHECK(r.plant.body.mass_kg == 2e-3);
  REQUIRE(r.plant.feet.size() == 1);
  const auto& f = r.plant.feet[0];
  CHECK(f.lever_m == 0.0);
  CHECK(f.phase_rad == Approx(M_PI).epsilon(1e-15));
  CHECK(f.gamma == 3.7);
  CHECK(f.amplitude_m * r.plant.omega_rad_s * r.plant.omega_rad_s / standard_gravity == Approx(3.7).epsilon(1e-14));
  // The foot moves as u = A sin(wt + pi) = -s(t): the gap Y + u is Y - s.
  const double t = 1.234e-3, w = r.plant.omega_rad_s;
  CHECK(f.amplitude_m * std::sin(w * t + f.phase_rad) == Approx(-f.amplitude_m * std::sin(w * t)).margin(1e-15));
}

TEST_CASE("un-analysable designs throw InputError naming the key", "[beam][analyze]") {
  Design d;
  d.drive.mode = 6;  // beyond the default 5 modes
  CHECK(culprit_of(d) == "drive.mode");
  d.model.modes = 6;
  CHECK(culprit_of(d).empty());
  d.model.beam = BeamKind::fe;
  d.drive.mode = 7;
  CHECK(culprit_of(d) == "drive.mode");

  Design e;
  e.model.modes = 0;
  CHECK(culprit_of(e) == "model.modes");
  Design f;
  f.pzt.start = 20e-3;  // 20 + 15.45 mm > 28 mm
  CHECK(culprit_of(f) == "pzt.start");
  Design g;
  g.feet.positions = {8e-3, 30e-3};
  CHECK(culprit_of(g) == "feet.positions");
  g.feet.fractions = {0.3, 1.2};
  CHECK(culprit_of(g) == "feet.fractions");
  Design h;
  h.stator.thickness = -1;
  CHECK(culprit_of(h) == "stator.thickness");
  Design k;
  k.damping.zeta = std::nan("");
  CHECK(culprit_of(k) == "damping.zeta");
  Design m;
  m.drive.frequency = -5;
  CHECK(culprit_of(m) == "drive.frequency");
  Design n;
  n.model.beam = BeamKind::fe;
  n.model.fe_elements = 0;
  CHECK(culprit_of(n) == "model.fe_elements");
  Design t;
  t.model.kind = ModelKind::table;
  t.table.frequency = 0;
  CHECK(culprit_of(t) == "table.frequency");
}

TEST_CASE("analyze() refuses what validate() refuses, with the same error", "[beam][analyze][input]") {
  // validate() is the one validation: a design reaching the beam layer is valid.
  auto message = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  std::vector<Design> bad(8);
  bad[0].damping.zeta = 0;  // undamped at resonance: infinite amplitude
  bad[1].model.beam = BeamKind::fe;
  bad[1].model.fe_elements = 2;
  bad[2].feet.positions = {4e-3, 12e-3, 20e-3};
  bad[3].drive.voltage = -10;
  bad[4].contact.model = ContactModel::compliant;
  bad[4].contact.restitution = 0;
  bad[5].stator.poisson = 0.49999;
  bad[6].model.kind = ModelKind::table;
  bad[6].table.gamma = -1;
  bad[7].model.kind = ModelKind::table;
  bad[7].table.mass = 0;
  for (const Design& d : bad) {
    const std::string expected = message([&] { validate(d); });
    INFO(expected);
    REQUIRE(expected != "(no error)");
    CHECK(message([&] { analyze(d); }) == expected);
  }
  CHECK(culprit_of(bad[0]) == "damping.zeta");
  CHECK(culprit_of(bad[1]) == "model.fe_elements");
  CHECK(culprit_of(bad[4]) == "contact.restitution");
}

TEST_CASE("analyze() still refuses a mesh with fewer elastic modes than model.modes", "[beam][analyze][input]") {
  // Needs the computed modes, so validate() cannot see it.
  Design d;
  d.model.beam = BeamKind::fe;
  d.model.fe_elements = 4;
  d.model.modes = 50;
  REQUIRE_NOTHROW(validate(d));
  CHECK(culprit_of(d) == "model.modes");
}

TEST_CASE("feet.fractions follow the stator length", "[beam][analyze]") {
  Design d;
  d.stator.length = 2 * 28e-3;
  d.feet.fractions = {8.0 / 28, 23.1 / 28};
  const auto r = analyze(d);
  CHECK(r.plant.feet[0].x_m == Approx(16e-3).epsilon(1e-14));
  // Twice the length: a quarter of the frequency (omega ~ 1/L^2).
  CHECK(r.drive_frequency_hz == Approx(30507.2 / 4).epsilon(1e-5));
}

TEST_CASE("timing of one analyze() call", "[.][timing]") {
  for (BeamKind kind : {BeamKind::analytic, BeamKind::fe}) {
    Design d;
    d.model.beam = kind;
    analyze(d);
    const int runs = 20;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < runs; ++i) analyze(d);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / runs;
    WARN((kind == BeamKind::fe ? "fe" : "analytic") << " analyze(): " << ms << " ms");
  }
}

// Derived quantities are range-checked like keys, blaming the key that moved them.
TEST_CASE("analyze refuses a derived drive frequency outside drive.frequency's range, naming the key", "[beam][analyze][input]") {
  struct Case {
    std::vector<std::string> sets;
    std::string culprit;
  };
  const std::vector<Case> cases = {
      {{"stator.density=1e-300"}, "stator.density"},      // 2.7e156 Hz
      {{"stator.thickness=1e-300"}, "stator.thickness"},  // 0 Hz
      {{"stator.length=1e-9", "pzt.length=1e-10", "feet.fractions=0.2,0.8"}, "stator.length"},  // 2.4e19 Hz
      {{"stator.youngs_modulus=1e13", "stator.density=1e-3", "stator.length=1e-4", "pzt.length=1e-5",
        "feet.fractions=0.2,0.8"},
       "stator.length"},
  };
  for (const Case& c : cases) for (const char* beam : {"analytic", "fe"}) {
    Design d;
    for (const std::string& s : c.sets) set_assignment(d, s);
    set_assignment(d, std::string("model.beam=") + beam);  // the FE frame fails to solve: the same key
    INFO(c.sets.front() << " " << beam);
    try {
      (void)analyze(d);
      FAIL("accepted");
    } catch (const InputError& e) {
      CHECK(e.culprit() == c.culprit);
      CHECK(e.reason().find("drive.frequency") != std::string::npos);
      CHECK(e.reason().find(c.culprit + "=") != std::string::npos);
    }
  }
  // An explicit drive.frequency in range is the user's and stays accepted, whatever the modes.
  Design d;
  set_assignment(d, "stator.density=1e-300");
  set_assignment(d, "drive.frequency=30000");
  CHECK_NOTHROW(analyze(d));
  // And the nominal design, the FE frame too, passes.
  CHECK_NOTHROW(analyze(Design{}));
  Design fe;
  set_assignment(fe, "model.beam=fe");
  CHECK_NOTHROW(analyze(fe));
}

TEST_CASE("analyze refuses a foot amplitude beyond the stator's length, naming the key that made it", "[beam][analyze][input]") {
  // E = 1e3 Pa keeps Gamma (the drive follows the mode, at 2 Hz, inside drive.frequency's
  // range) but makes the beam so soft that a foot would swing 461 m: linear beam theory's
  // small deflection is long gone. (E = 1e-300 Pa, 1e305 m, was blamed on init.height, the
  // foot "below the floor at release"; its drive at 7e-152 Hz is now refused first.)
  Design d;
  set_assignment(d, "stator.youngs_modulus=1e3");
  try {
    (void)analyze(d);
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(e.culprit() == "stator.youngs_modulus");
    CHECK_THAT(e.reason(), gallop::test::contains_text("below the stator's length"));
  }
  // The largest drive the keys allow on the nominal beam stays within it.
  Design loud;
  set_assignment(loud, "drive.voltage=1e4");
  CHECK_NOTHROW(analyze(loud));
}
