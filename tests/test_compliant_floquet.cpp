// Floquet multipliers of compliant periodic orbits (stroboscopic_orbit.hpp) against
// physics: the table's period-1 orbit tends to the rigid bouncing ball's closed-form
// multipliers (model.md s.4) as the floor stiffens; the monodromy from the carried
// tangents against central differences of the engine's own stroboscopic map (in flight,
// inside a contact with the approach speed a coordinate, and with pitch; with pitch and
// Mindlin friction, X' and the holding springs coordinates too); a body resting on a
// Hertz floor has the damped linear oscillator's multipliers in closed form; a perturbed
// pitch + friction orbit decays at its largest multiplier's rate.
#include "catch_compat.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "gallop/analysis/simulate.hpp"
#include "gallop/analysis/stroboscopic_orbit.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/engine/compliant_engine.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

constexpr double pi = std::numbers::pi;

// The bouncing-ball table at 50 Hz on a Hertz floor of stiffness K, released near its
// period-1 orbit (the take-off speed g pi / omega).
Design compliant_table(double gamma, double e, double stiffness) {
  Design d;
  d.model.kind = ModelKind::table;
  d.table.frequency = 50;
  d.table.gamma = gamma;
  d.contact.restitution = e;
  d.contact.model = ContactModel::compliant;
  d.contact.stiffness = stiffness;
  d.init.height = 1e-6;
  d.init.velocity = 0.0981;
  return d;
}

CompliantEngine engine_of(const Design& d, double tolerance = 0) {
  CompliantOptions o = compliant_options(d);
  if (tolerance > 0) o.abs_tolerance = o.rel_tolerance = tolerance;
  o.steady_skip = false;
  return CompliantEngine(contact_system(d, analyze(d)), o);
}

// Central differences of the stroboscopic map at `start`, in the weighted coordinates
// (every component a speed over the speed scale), and the carried monodromy in the same.
struct Comparison {
  Eigen::MatrixXd fd, carried;
  double worst = 0, size = 0;
};
Comparison compare_with_differences(const CompliantEngine& eng, const StroboscopicSection& sec, const State& start,
                                    std::int64_t cycles, double relative_step) {
  const StroboscopicMap base = stroboscopic_map(eng, sec, start, cycles, true);
  INFO(base.failure);
  REQUIRE(base.ok);
  const Eigen::VectorXd w = section_weights(sec, eng.system()), x0 = section_coordinates(sec, start);
  const int n = sec.dim();
  Comparison c;
  c.fd.resize(n, n);
  for (int j = 0; j < n; ++j) {
    const double h = relative_step / w(j);  // a perturbation of relative_step x the speed scale
    Eigen::VectorXd up = x0, down = x0;
    up(j) += h;
    down(j) -= h;
    const StroboscopicMap a = stroboscopic_map(eng, sec, section_state(sec, start, up), cycles, false);
    const StroboscopicMap b = stroboscopic_map(eng, sec, section_state(sec, start, down), cycles, false);
    REQUIRE(a.ok);
    REQUIRE(b.ok);
    REQUIRE(a.events == base.events);
    REQUIRE(b.events == base.events);
    c.fd.col(j) = w.cwiseProduct(a.x - b.x) / (2 * h * w(j));
  }
  c.carried = w.asDiagonal() * base.monodromy * w.cwiseInverse().asDiagonal();
  c.size = c.fd.cwiseAbs().maxCoeff();
  c.worst = (c.fd - c.carried).cwiseAbs().maxCoeff() / c.size;
  return c;
}

}  // namespace

TEST_CASE("compliant Floquet multipliers of the table's period-1 orbit tend to the rigid closed form as K grows",
          "[compliant][floquet]") {
  // Gamma = 1.3, e = 0.5: the rigid orbit's linearised impact map has the closed form of
  // table_limit.hpp (det e^2, a complex pair of modulus e). The stroboscopic map of the
  // same orbit is conjugate to the impact map, so its multipliers are the same; on a
  // Hertz floor they differ by the contact's finite duration, which shrinks as K^(-2/5).
  // simulate's report (production tolerances, 1e-10) reaches a floor of a few 1e-3: the
  // carried tangents' RK4 error through the contact's d^(1/2) force gradient (about
  // (steps per contact)^(-3/2), docs/compliant_engine.md); at 1e-12 the steps are finer
  // and the convergence goes on.
  const double gamma = 1.3, e = 0.5;
  std::vector<double> K, deviation;
  for (double k : {1e8, 1e9, 1e10, 1e11, 1e12}) {
    const Design d = compliant_table(gamma, e, k);
    SimulateOptions so;
    so.transient = 200;
    so.impacts = 100;
    const SimulationSummary s = simulate(d, analyze(d), so);
    CAPTURE(k, s.floquet.note);
    REQUIRE(s.classification.motion == MotionClass::periodic);
    REQUIRE(s.classification.cycles == 1);
    REQUIRE(s.floquet.computed);
    CHECK(s.floquet.method == "newton");
    REQUIRE(s.floquet.multipliers.size() == 2);  // (Y, Y'): the section is in flight, no approach speed
    const ContactSystem sys = contact_system(d, analyze(d));
    const Map2 J = period1_jacobian(1, e, gamma, sys.omega, sys.gravity);
    const auto distance = [&](const std::vector<std::complex<double>>& m) {
      return pair_distance(m[0], m[1], J.eig_large(), J.eig_small());
    };
    CHECK(s.floquet.residual < 1e-7);
    CHECK(distance(s.floquet.multipliers) < 1e-2 + 0.3 * std::pow(k / 1e7, -0.4));
    // The determinant, the contact's phase-space contraction, is e^2 per impact in the limit.
    CHECK(std::abs(s.floquet.multipliers[0] * s.floquet.multipliers[1]) == Approx(e * e).epsilon(2e-3));
    const FloquetResult fine = compliant_floquet(engine_of(d, 1e-12), s.final_state, 1);
    REQUIRE(fine.computed);
    CHECK(fine.method == "newton");
    K.push_back(k);
    deviation.push_back(distance(fine.multipliers));
    INFO("K " << k << ": " << fine.multipliers[0] << " against " << J.eig_large() << ", " << fine.iterations
              << " Newton steps to a residual " << fine.residual);
    CHECK(std::abs(fine.multipliers[0] * fine.multipliers[1]) == Approx(e * e).epsilon(3 * deviation.back()));
  }
  for (std::size_t i = 1; i < K.size(); ++i) CHECK(deviation[i] < deviation[i - 1]);
  CHECK(deviation.back() < 1e-3);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < K.size(); ++i) {
    const double x = std::log(K[i]), y = std::log(deviation[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double n = static_cast<double>(K.size()), slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  INFO("distance to the rigid multipliers falls as K^" << slope);
  CHECK(slope < -0.25);
  CHECK(slope > -0.6);
}

TEST_CASE("the monodromy from the carried tangents matches central differences of the stroboscopic map",
          "[compliant][floquet]") {
  // At the production tolerances the numerical map's own derivative departs from the exact
  // flow's (its step sequence moves with the onsets): 1e-12 makes that small.
  SECTION("table, section in flight and inside the contact (approach speed a coordinate)") {
    const Design d = compliant_table(1.3, 0.5, 1e8);
    const CompliantEngine eng = engine_of(d, 1e-12);
    SimulateOptions so;
    so.transient = 200;
    so.impacts = 50;
    const SimulationSummary s = simulate(d, analyze(d), so);
    REQUIRE(s.classification.motion == MotionClass::periodic);
    const SectionGuess flight = stroboscopic_guess(eng, s.final_state, 1);
    REQUIRE(flight.ok);
    CHECK(flight.state.contact[0] == FootContact::free);
    const StroboscopicSection fs = stroboscopic_section(eng, flight.state, 1);
    CHECK(fs.dim() == 2);
    const Comparison a = compare_with_differences(eng, fs, flight.state, 1, 1e-6);
    INFO("flight: finite differences\n" << a.fd << "\ncarried\n" << a.carried);
    CHECK(a.worst < 1e-4);
    // Inside the contact: from the onset (the run's last event), a third of the way to
    // the release.
    State s0 = s.final_state;
    const SimTime far{s0.time.cycle + 1, s0.time.phase};
    State probe = s0;
    const Event release = eng.advance(probe, far, nullptr);
    REQUIRE(release.kind == EventKind::liftoff);
    const SimTime inside = s0.time.shifted(release.time.phase_since(s0.time) / 3);
    REQUIRE(eng.advance(s0, inside, nullptr).kind == EventKind::horizon);
    REQUIRE(s0.contact[0] == FootContact::stuck);
    const StroboscopicSection cs = stroboscopic_section(eng, s0, 1);
    REQUIRE(cs.approach_feet.size() == 1);  // the contact ends within the period: v0 is state
    CHECK(cs.held_feet.empty());
    const Comparison b = compare_with_differences(eng, cs, s0, 1, 1e-6);
    INFO("contact: finite differences\n" << b.fd << "\ncarried\n" << b.carried);
    CHECK(b.worst < 1e-4);
    // The same orbit seen from two sections: the same multipliers.
    const std::vector<std::complex<double>> m1 = eigenvalues_by_modulus(a.carried), m2 = eigenvalues_by_modulus(b.carried);
    REQUIRE(m2.size() == 3);
    CHECK(pair_distance(m1[0], m1[1], m2[0], m2[1]) < 1e-4);
    CHECK(std::abs(m2[2]) < 1e-6);  // v0 at the section is set by the state at the onset: a zero multiplier
  }
  SECTION("crawler with pitch on Nylon, over many contacts of both feet") {
    Design d;
    d.contact.model = ContactModel::compliant;
    d.floor.material = "nylon";
    d.model.pitch = true;
    d.init.height = 3e-6;
    const CompliantEngine eng = engine_of(d, 1e-12);
    State start = initial_state(d, eng.system());
    REQUIRE(eng.advance(start, SimTime{start.time.cycle, 0.3}, nullptr).kind == EventKind::horizon);
    // The first horizon from 40 periods on where the feet are free again, as at the start.
    std::int64_t cycles = 40;
    StroboscopicSection sec = stroboscopic_section(eng, start, cycles);
    while (cycles < 80 && !stroboscopic_map(eng, sec, start, cycles, false).ok) sec = stroboscopic_section(eng, start, ++cycles);
    CHECK(sec.dim() == 4);
    CHECK(stroboscopic_map(eng, sec, start, cycles, false).events > 10);
    const Comparison c = compare_with_differences(eng, sec, start, cycles, 1e-6);
    INFO("finite differences\n" << c.fd << "\ncarried\n" << c.carried);
    CHECK(c.size > 1);
    CHECK(c.worst < 1e-4);
  }
}

TEST_CASE("a body resting on a Hertz floor has the damped oscillator's Floquet multipliers", "[compliant][floquet]") {
  // Gamma = 0: the body rests at the static sink d_s = (m g / K)^(2/3). Linearised,
  // F = K d^1.5 (1 + chi d' / v0) is a spring k_n = 1.5 K d_s^0.5 and a damper
  // c = K d_s^1.5 chi / v0 = m g chi / v0, so over K drive periods of T the multipliers are
  // exp((-c / 2m +- i omega_d) K T), omega_d = sqrt(k_n / m - (c / 2m)^2): modulus
  // exp(-zeta omega_n K T). v0 is the approach speed of the contact, which never ends: a
  // parameter (multiplier 1, not listed).
  for (double stiffness : {1e8, 1e10}) {
    for (std::int64_t cycles : {1, 3}) {
      const Design d = compliant_table(0.0, 0.5, stiffness);
      const CompliantEngine eng = engine_of(d);
      const ContactSystem& sys = eng.system();
      const double m = sys.mass, g = sys.gravity, T = 2 * pi / sys.omega, chi = eng.chi();
      const double ds = std::cbrt(std::pow(m * g / stiffness, 2.0));
      // v0 so that the contact decays by e^-1 per drive period (chi > 0 for e < 1).
      const double v0 = g * chi * T / 2;
      State s;
      s.contact[0] = FootContact::stuck;
      s.approach_speed[0] = v0;
      s.body.height = -ds * (1 + 1e-3);  // off the equilibrium: Newton finds it
      s.body.velocity = 1e-3 * ds * sys.omega;
      const double kn = 1.5 * stiffness * std::sqrt(ds), c = m * g * chi / v0;
      const double sigma = c / (2 * m), wd = std::sqrt(kn / m - sigma * sigma);
      REQUIRE(wd > 0);
      const double KT = static_cast<double>(cycles) * T;
      const std::complex<double> l0 = std::exp(std::complex<double>(-sigma * KT, wd * KT));
      const StroboscopicOrbit orbit = solve_stroboscopic_orbit(eng, s, cycles);
      CAPTURE(stiffness, cycles, orbit.failure, orbit.iterations, orbit.residual);
      REQUIRE(orbit.converged);
      CHECK(orbit.section.held_feet.size() == 1);
      CHECK(orbit.state.body.height == Approx(-ds).epsilon(1e-8));
      CHECK(std::fabs(orbit.state.body.velocity) < 1e-8 * ds * sys.omega);
      REQUIRE(orbit.multipliers.size() == 2);
      INFO(orbit.multipliers[0] << " " << orbit.multipliers[1] << " against " << l0);
      CHECK(std::abs(orbit.multipliers[0]) == Approx(std::exp(-sigma * KT)).epsilon(1e-6));
      CHECK(pair_distance(orbit.multipliers[0], orbit.multipliers[1], l0, std::conj(l0)) < 1e-6);
      // And the same through compliant_floquet, as simulate reports it.
      const FloquetResult f = compliant_floquet(eng, s, cycles);
      REQUIRE(f.computed);
      CHECK(f.method == "newton");
      CHECK(f.note.find("multiplier 1") != std::string::npos);
      CHECK(f.max_modulus == Approx(std::exp(-sigma * KT)).epsilon(1e-6));
    }
  }
}

TEST_CASE("simulate reports the Floquet multipliers of a compliant resting body",
          "[compliant][floquet]") {
  // A body dropped on a Hertz floor with no drive comes to rest: its steady contact is a
  // period-1 orbit of the stroboscopic map, of multipliers of modulus exp(-c T / 2m),
  // c = m g chi / v0 with v0 the landing's approach speed (final_state).
  const Design d = compliant_table(0.0, 0.5, 1e9);
  SimulateOptions so;
  so.transient = 0;
  so.impacts = 10;
  const SimulationSummary s = simulate(d, analyze(d), so);
  REQUIRE(s.classification.motion == MotionClass::resting);
  CAPTURE(s.floquet.note);
  REQUIRE(s.floquet.computed);
  const CompliantEngine eng = engine_of(d);
  const ContactSystem& sys = eng.system();
  const double m = sys.mass, g = sys.gravity, K = eng.stiffness(), T = 2 * pi / sys.omega;
  const double v0 = std::max(s.final_state.approach_speed[0], 1e-3 * g / sys.omega);
  const double ds = std::cbrt(std::pow(m * g / K, 2.0)), wn2 = 1.5 * K * std::sqrt(ds) / m;
  const double sigma = g * eng.chi() / (2 * v0);
  // The slower root of r^2 + 2 sigma r + omega_n^2 (under- or overdamped).
  const std::complex<double> r = -sigma + std::sqrt(std::complex<double>(sigma * sigma - wn2));
  INFO("v0 " << v0 << " sigma " << sigma << " omega_n " << std::sqrt(wn2) << ": " << s.floquet.multipliers[0]);
  // ln |lambda| (the modulus itself is 1e-29 here: 66 e-foldings per period).
  CHECK(std::log(s.floquet.max_modulus) == Approx(r.real() * T).epsilon(1e-3));
}

namespace {

// The crawler with pitch on Delrin at 0.6 V (amplitude_scale 1): both feet stay in the
// floor, and with mu = 0.25 each holds elastically and slides in turn every period (foot 0
// also sheds its load to the Hertz force's clamp at 0 and takes it back while down),
// crawling at 2.07 mm/s; at 0.3 V neither ever slides.
Design delrin_crawler(double mu, double voltage = 0.6) {
  Design d;
  d.contact.model = ContactModel::compliant;
  d.floor.material = "delrin";
  d.drive.voltage = voltage;
  d.drive.amplitude_scale = 1;
  d.init.height = 1e-7;
  d.model.pitch = true;
  d.friction.coefficient = mu;
  return d;
}

// The state `periods` drive periods after the release.
State settled(const CompliantEngine& eng, const Design& d, std::int64_t periods) {
  State s = initial_state(d, eng.system());
  const SimTime end{s.time.cycle + periods, s.time.phase};
  for (;;)
    if (eng.advance(s, end, nullptr).kind == EventKind::horizon) break;
  return s;
}

}  // namespace

TEST_CASE("compliant Floquet with pitch and friction: X' and the holding springs are coordinates, the monodromy "
          "matches central differences", "[compliant][floquet][mindlin]") {
  SECTION("stick and slip within the period") {
    const Design d = delrin_crawler(0.25);
    const CompliantEngine eng = engine_of(d, 1e-12);
    const SectionGuess g = stroboscopic_guess(eng, settled(engine_of(d), d, 3000), 1);
    REQUIRE(g.ok);
    const StroboscopicSection sec = stroboscopic_section(eng, g.state, 1);
    CHECK(sec.surge);
    CHECK(sec.held_feet.size() == 2);     // the normal contacts last the whole orbit
    CHECK(sec.spring_feet.size() == 2);   // both hold at the section (the guess keeps it off stick and slip)
    CHECK(sec.dim() == 7);
    // A perturbation of a holding spring or of X' moves the stick and slip times; the body
    // rows feel it through the friction moment.
    const Comparison c = compare_with_differences(eng, sec, g.state, 1, 1e-5);
    INFO("finite differences\n" << c.fd << "\ncarried\n" << c.carried);
    CHECK(c.worst < 1e-4);  // 1.4e-6 measured; 2e-2 without the saltation where foot 0 holds at N = 0
    CHECK(c.fd.block(0, 4, 4, 3).cwiseAbs().maxCoeff() > 1e-4);  // the surge and springs act on the body
    const StroboscopicOrbit orbit = solve_stroboscopic_orbit(eng, g.state, 1);
    CAPTURE(orbit.failure, orbit.residual);
    REQUIRE(orbit.converged);
    CHECK_FALSE(orbit.prestress_conserved);  // the slides reset the springs' difference
    REQUIRE(orbit.multipliers.size() == 7);
    CHECK(orbit.max_modulus < 1);
    // Both springs' delta at the section are set at their last hold: zero multipliers.
    CHECK(std::abs(orbit.multipliers[5]) < 1e-6);
    CHECK(std::abs(orbit.multipliers[6]) < 1e-6);
    const FloquetResult f = compliant_floquet(engine_of(d), g.state, 1);
    REQUIRE(f.computed);
    CHECK(f.method == "newton");
    REQUIRE(f.multipliers.size() == 7);
    for (std::size_t i = 0; i < 5; ++i) CHECK(std::abs(f.multipliers[i] - orbit.multipliers[i]) < 1e-5);
  }
  SECTION("both feet holding all the time: their springs' difference is a parameter") {
    const Design d = delrin_crawler(0.25, 0.3);
    const CompliantEngine eng = engine_of(d, 1e-12);
    const SectionGuess g = stroboscopic_guess(eng, settled(engine_of(d), d, 3000), 1);
    REQUIRE(g.ok);
    const StroboscopicSection sec = stroboscopic_section(eng, g.state, 1);
    REQUIRE(sec.dim() == 7);
    const Comparison c = compare_with_differences(eng, sec, g.state, 1, 1e-5);
    INFO("finite differences\n" << c.fd << "\ncarried\n" << c.carried);
    CHECK(c.worst < 1e-4);
    // delta_0 - delta_1 - (d_0 - d_1) theta is conserved by the differences too: a left
    // eigenvector of multiplier 1.
    const ContactSystem& sys = eng.system();
    const Eigen::VectorXd w = section_weights(sec, sys);
    Eigen::VectorXd cons = Eigen::VectorXd::Zero(7);
    cons(5) = 1, cons(6) = -1, cons(2) = -(sys.depth[0] - sys.depth[1]);
    const Eigen::VectorXd cw = cons.cwiseQuotient(w);
    CHECK((c.fd.transpose() * cw - cw).cwiseAbs().maxCoeff() < 1e-6 * cw.cwiseAbs().maxCoeff() * c.size);
    const StroboscopicOrbit orbit = solve_stroboscopic_orbit(eng, g.state, 1);
    REQUIRE(orbit.converged);
    CHECK(orbit.prestress_conserved);
    REQUIRE(orbit.multipliers.size() == 6);  // the 1 left out; the others are the monodromy's
    std::vector<std::complex<double>> all = eigenvalues_by_modulus(orbit.monodromy);
    REQUIRE(all.size() == 7);
    CHECK(std::abs(all[0] - 1.0) < 1e-8);
    for (std::size_t i = 0; i < 6; ++i) CHECK(std::abs(orbit.multipliers[i] - all[i + 1]) < 1e-8);
    const FloquetResult f = compliant_floquet(engine_of(d), g.state, 1);
    REQUIRE(f.computed);
    CHECK(f.note.find("difference of their springs") != std::string::npos);
  }
}

TEST_CASE("compliant pitch + friction: a perturbed orbit decays at the rate of its largest Floquet multiplier",
          "[compliant][floquet][mindlin]") {
  // The section state of the Newton orbit, pushed off it by 1e-3 of the speed scale in
  // every coordinate, run on for 600 and 1200 periods: the distance from the orbit is
  // |M^n dx| of the monodromy M (the nonlinear run against its linearisation), and it
  // falls at the largest multiplier's rate once the other modes (|lambda| <= 0.987
  // against 0.9937 here) have died out. At 1e-10 the orbit Newton finds is the numerical
  // map's, 1e-8 from the exact one (1 / (1 - lambda) x its error): 1e-12 here.
  const Design d = delrin_crawler(0.25);
  const CompliantEngine eng = engine_of(d, 1e-12);
  const SectionGuess g = stroboscopic_guess(eng, settled(engine_of(d), d, 3000), 1);
  REQUIRE(g.ok);
  const StroboscopicOrbit orbit = solve_stroboscopic_orbit(eng, g.state, 1);
  REQUIRE(orbit.converged);
  const StroboscopicSection& sec = orbit.section;
  const Eigen::VectorXd w = section_weights(sec, eng.system()), xs = section_coordinates(sec, orbit.state);
  const Eigen::VectorXd dx = 1e-3 * w.cwiseInverse();
  State s = section_state(sec, orbit.state, xs + dx);
  const auto distance = [&](const State& st) { return w.cwiseProduct(section_coordinates(sec, st) - xs).norm(); };
  const auto run = [&](std::int64_t n) {
    const StroboscopicMap m = stroboscopic_map(eng, sec, s, n, false);
    REQUIRE(m.ok);
    s = m.end;
  };
  Eigen::MatrixXd M600 = Eigen::MatrixXd::Identity(sec.dim(), sec.dim());
  for (int i = 0; i < 600; ++i) M600 = orbit.monodromy * M600;
  const Eigen::VectorXd lin600 = M600 * dx, lin1200 = M600 * lin600;
  run(600);
  const double d600 = distance(s);
  run(600);
  const double d1200 = distance(s);
  const double rate = std::log(d1200 / d600) / 600, predicted = std::log(orbit.max_modulus);
  INFO("distance " << d600 << " -> " << d1200 << " against " << w.cwiseProduct(lin600).norm() << " -> "
                   << w.cwiseProduct(lin1200).norm() << "; " << rate << " per period against log|lambda_max| "
                   << predicted);
  CHECK(d1200 > 1e3 * 1e-10);  // above the integrator's noise
  CHECK(d600 == Approx(w.cwiseProduct(lin600).norm()).epsilon(0.01));   // 1.3e-3 measured
  CHECK(d1200 == Approx(w.cwiseProduct(lin1200).norm()).epsilon(0.01));  // 1.6e-3
  CHECK(rate == Approx(predicted).epsilon(0.01));                        // 5e-4
  // The largest multiplier is real here: the decay is monotone, not a beat.
  CHECK(std::fabs(orbit.multipliers[0].imag()) < 1e-12);
}

TEST_CASE("compliant pitch without friction: the section has no surge, and mu -> 0 tends to it",
          "[compliant][floquet][mindlin]") {
  // mu = 0: X' is constant and decoupled, not a coordinate; the multipliers are the body's.
  // A small mu couples the surge weakly: the body's four multipliers move by O(mu), and the
  // surge's own tends to 1 (X' relaxes by friction at a rate of order mu).
  const auto floquet_at = [](double mu, std::int64_t periods) {
    const Design d = delrin_crawler(mu);
    const CompliantEngine eng = engine_of(d);
    const SectionGuess g = stroboscopic_guess(eng, settled(eng, d, periods), 1);
    REQUIRE(g.ok);
    return solve_stroboscopic_orbit(eng, g.state, 1);
  };
  const StroboscopicOrbit frictionless = floquet_at(0, 3000);
  REQUIRE(frictionless.converged);
  CHECK_FALSE(frictionless.section.surge);
  REQUIRE(frictionless.multipliers.size() == 4);
  double previous = 1;
  for (double mu : {1e-2, 1e-3}) {
    const StroboscopicOrbit o = floquet_at(mu, 3000);
    CAPTURE(mu, o.failure);
    REQUIRE(o.converged);
    CHECK(o.section.surge);
    REQUIRE(o.multipliers.size() >= 5);
    CHECK(std::abs(o.multipliers[0] - 1.0) < 10 * mu);  // the surge's
    CHECK(std::abs(o.multipliers[0] - 1.0) > 0);
    double gap = 0;
    for (std::size_t i = 0; i < 4; ++i) gap = std::max(gap, std::abs(o.multipliers[i + 1] - frictionless.multipliers[i]));
    INFO("body multipliers " << gap << " from the frictionless ones");
    CHECK(gap < 0.01 * mu);
    CHECK(gap < previous);
    previous = gap;
  }
}
