// The adaptive window (window.hpp, window_control.hpp, docs/windows.md): its statistics
// on series whose answer is known, and simulate() with it against longer runs, against
// the fixed window of earlier versions, and on a slowly contracting orbit.
#include "catch_compat.hpp"
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "gallop/design/device.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/analysis/window.hpp"
#include "gallop/analysis/window_control.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "gallop/engine/run.hpp"
#include "table_limit.hpp"

using namespace gallop;

namespace {

// x_i = A exp(-i / tau) + N(0, 1).
std::vector<double> decaying(int n, double amplitude, double tau, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, 1);
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = amplitude * std::exp(-i / tau) + noise(rng);
  return x;
}

// The default (adaptive) run against one with a fixed window ten times as long, both parts.
void check_ten_times_longer(const Design& d) {
  const BeamResponse beam = analyze(d);
  const SimulationSummary s = simulate(d, beam, SimulateOptions{});
  REQUIRE(s.window.adaptive);
  REQUIRE(std::isfinite(s.speed_m_s));
  REQUIRE(std::isfinite(s.speed_stderr_m_s));
  SimulateOptions longer;
  longer.transient = 10 * std::max<std::int64_t>(1, s.window.transient_points);
  longer.impacts = std::min<std::int64_t>(10 * s.window.kept_points, max_kept_points);
  const SimulationSummary l = simulate(d, beam, longer);
  REQUIRE(l.kept == longer.impacts);
  const double both = std::hypot(s.speed_stderr_m_s, l.speed_stderr_m_s);
  INFO("default " << s.speed_m_s << " +/- " << s.speed_stderr_m_s << " (" << s.window.transient_points << " + "
                  << s.window.kept_points << " points, " << to_string(s.window.kept_rule) << "), ten times "
                  << l.speed_m_s << " +/- " << l.speed_stderr_m_s);
  CHECK(std::fabs(s.speed_m_s - l.speed_m_s) <= 3 * both);
  // The error reported is the one asked for, or the window ran to its bound.
  const double target = std::max(SimulateOptions{}.speed_tolerance * std::fabs(s.speed_m_s), 1e-6);
  CHECK((s.speed_stderr_m_s <= target || s.window.kept_rule == WindowRule::max_impacts));
  CHECK(s.classification.motion == l.classification.motion);
}

}  // namespace

TEST_CASE("MSER-5 ends an exponential transient within a few batches of where it falls into the noise",
          "[window]") {
  // A = 10, tau = 50, unit noise: the decay is 1 sd at i = tau ln 10 = 115 and 0.1 sd at 230.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const std::vector<double> x = decaying(4000, 10, 50, seed);
    const Truncation t = mser5(x);
    INFO("seed " << seed << ": truncation " << t.points);
    CHECK(t.accepted);
    CHECK(t.points >= 115 - 15);
    CHECK(t.points <= 230 + 15);
  }
  // A series still trending over its whole length: the minimum sits on the half and is refused.
  std::vector<double> trend(2000);
  for (std::size_t i = 0; i < trend.size(); ++i) trend[i] = 10 * std::exp(-static_cast<double>(i) / 2000.0);
  CHECK_FALSE(mser5(trend).accepted);
  // Stationary noise: nothing to delete beyond a few batches.
  const Truncation flat = mser5(decaying(2000, 0, 1, 9));
  CHECK(flat.accepted);
  CHECK(flat.points <= 1000);
}

TEST_CASE("batch means give the standard error of the mean of an AR(1) series, where the iid formula does not",
          "[window]") {
  // x_t = phi x_{t-1} + e_t: var(mean) -> sigma_e^2 / (1 - phi)^2 / n for n >> 1 / (1 - phi).
  const double phi = 0.9;
  const int n = 160'000, replicas = 40;
  const double exact = 1.0 / (1 - phi) / std::sqrt(static_cast<double>(n));
  double batch_sum = 0, iid_sum = 0, lag_sum = 0;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 1);
  for (int r = 0; r < replicas; ++r) {
    std::vector<double> x(static_cast<std::size_t>(n));
    double v = noise(rng) / std::sqrt(1 - phi * phi);
    for (double& xi : x) xi = v = phi * v + noise(rng);
    const BatchMeans b = batch_means(x, 16);
    batch_sum += b.error;
    lag_sum += b.lag1;
    const BatchMeans iid = batch_means(x, n);  // batches of one point: the iid formula
    iid_sum += iid.error;
  }
  const double batch = batch_sum / replicas, iid = iid_sum / replicas;
  INFO("exact " << exact << ", batch means " << batch << ", iid " << iid);
  CHECK(batch == Approx(exact).epsilon(0.1));
  CHECK(iid < 0.4 * exact);  // sqrt((1 - phi) / (1 + phi)) = 0.23 of it
  CHECK(std::fabs(lag_sum / replicas) < 0.15);
  // The rate form on the same series (unit time steps, positions the running sums).
  std::vector<double> x(static_cast<std::size_t>(n)), t(static_cast<std::size_t>(n) + 1), s(t.size());
  double v = 0;
  for (double& xi : x) xi = v = phi * v + noise(rng);
  for (std::size_t i = 0; i < x.size(); ++i) t[i + 1] = static_cast<double>(i + 1), s[i + 1] = s[i] + x[i];
  const BatchMeans a = batch_means(x, 16), b = batch_rate(t, s, 16);
  CHECK(b.mean == Approx(a.mean).margin(1e-12));
  CHECK(b.error == Approx(a.error).epsilon(1e-9));
}

TEST_CASE("a geometric decay is seen as one, noise is not", "[window]") {
  std::vector<double> d(200), noise(200);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.5, 2.0);
  for (std::size_t j = 0; j < d.size(); ++j) d[j] = 1e3 * std::pow(0.9953, static_cast<double>(j)) * u(rng), noise[j] = u(rng);
  const Decay a = geometric_decay(d), b = geometric_decay(noise);
  CHECK(a.rate == Approx(std::log(0.9953)).margin(0.0015));
  CHECK(b.r2 < 0.2);
}

TEST_CASE("the default window gives the speed of a run ten times longer: rigid Paper I model", "[window]") {
  check_ten_times_longer(thesis_paper1_design());
}

TEST_CASE("the default window gives the speed of a run ten times longer: the device (the tool's default)", "[window]") {
  check_ten_times_longer(device_design());
}

TEST_CASE("a body in permanent contact is timed by checkpoints and gives the speed of a run thirty times longer",
          "[window][compliant]") {
  // The device at 10 V, e = 0.5: the feet settle into the floor within a few hundred
  // periods and slide there, moving the body (the quickstart map's permanent_contact).
  Design d = device_design();
  set_key(d, "drive.voltage", "10");
  set_key(d, "contact.restitution", "0.5");
  validate(d);
  const BeamResponse beam = analyze(d);
  const SimulationSummary s = simulate(d, beam, SimulateOptions{});
  CHECK(s.classification.motion == MotionClass::permanent_contact);
  CHECK(s.kept == 0);
  CHECK(s.contact_fraction[0] == Approx(1.0).margin(1e-12));
  CHECK(s.contact_fraction[1] == Approx(1.0).margin(1e-12));
  // The window ended on its own (it used to run to the step budget), inside its bounds.
  CHECK(s.end == RunEnd::observer);
  CHECK(s.window.transient_rule == WindowRule::contact);
  CHECK(s.window.kept_rule == WindowRule::converged);
  const double checkpoint = static_cast<double>(WindowControl::checkpoint_periods);
  CHECK(s.window.kept_periods >= WindowControl::min_contact_marks * checkpoint - 1e-6);
  CHECK(s.window.kept_periods <= WindowControl::max_contact_marks * checkpoint + 1e-6);
  // Vertically periodic at the drive period: the one-period orbit is stable.
  REQUIRE(s.floquet.computed);
  CHECK(s.floquet.max_modulus < 1);
  REQUIRE(std::isfinite(s.speed_stderr_m_s));
  CHECK(s.speed_stderr_m_s <= 0.01 * std::fabs(s.speed_m_s));
  CHECK(s.speed_m_s > 10 * s.speed_stderr_m_s);  // it moves: not at rest
  // A fixed window over 30 times as many periods: its speed error from its checkpoints.
  SimulateOptions longer;
  longer.transient = 5000;
  longer.impacts = 1000;
  longer.max_periods = static_cast<std::int64_t>(30 * (s.window.transient_periods + s.window.kept_periods));
  const SimulationSummary l = simulate(d, beam, longer);
  CHECK(l.classification.motion == MotionClass::permanent_contact);
  CHECK(l.window.transient_rule == WindowRule::contact);
  REQUIRE(std::isfinite(l.speed_stderr_m_s));
  const double both = std::hypot(s.speed_stderr_m_s, l.speed_stderr_m_s);
  INFO("default " << s.speed_m_s << " +/- " << s.speed_stderr_m_s << " over " << s.window.kept_periods
                  << " periods, longer " << l.speed_m_s << " +/- " << l.speed_stderr_m_s << " over "
                  << l.window.kept_periods);
  CHECK(std::fabs(s.speed_m_s - l.speed_m_s) <= 3 * both);

  // Undriven, the same body on the same floor is at rest on its contacts.
  Design still = d;
  set_key(still, "drive.voltage", "0");
  validate(still);
  CHECK(simulate(still, analyze(still), SimulateOptions{}).classification.motion == MotionClass::resting);
}

TEST_CASE("a slowly contracting table orbit is followed to its repeat, or named slow at the bound", "[window]") {
  // e = 0.7, Gamma = 1.17: the n = 1 orbit is stable, its multipliers' modulus near 1
  // (the flip is at 1.17073); a 200-point transient saw it as quasiperiodic.
  Design d = test::table_design(1.17, 0.7);
  set_key(d, "init.height", "1e-4");
  validate(d);
  const BeamResponse beam = analyze(d);
  SimulateOptions fixed;
  fixed.transient = fixed.impacts = 200;
  const SimulationSummary old = simulate(d, beam, fixed);
  CHECK(old.classification.motion == MotionClass::quasiperiodic);
  CHECK(old.window.transient_rule == WindowRule::fixed);

  const SimulationSummary s = simulate(d, beam, SimulateOptions{});
  CHECK(s.classification.motion == MotionClass::periodic);
  CHECK(s.classification.period == 1);
  CHECK(s.classification.cycles == 1);
  CHECK(s.window.kept_rule == WindowRule::periodic);
  CHECK(s.classification.sticks_per_pattern == 0);
  CHECK(s.classification.resolved_impacts == 1);  // pure flight: every impact resolved
  REQUIRE(s.floquet.computed);
  CHECK(s.floquet.max_modulus > 0.99);
  CHECK(s.floquet.max_modulus < 1);

  SimulateOptions bounded;
  bounded.max_impacts = 300;
  const SimulationSummary b = simulate(d, beam, bounded);
  CHECK(b.classification.motion == MotionClass::unsettled);
  CHECK(b.classification.unsettled == UnsettledReason::slow);
  CHECK(unsettled_reason(b) == "slow");
  CHECK(b.window.kept_rule == WindowRule::max_impacts);
}

TEST_CASE("a sticking orbit's name does not change with the chatter tail's tolerance where P does", "[window]") {
  // The table at e = 0.7, Gamma = 1.17 released at rest: a complete-chatter orbit that
  // sticks once a period; P counts the chatter impacts resolved before the tail's sum.
  Design d = test::table_design(1.17, 0.7);
  set_key(d, "init.height", "0");
  validate(d);
  const ContactSystem system = contact_system(d, analyze(d));
  std::vector<Classification> names;
  for (double tolerance : {1e-3, 1e-6}) {
    RigidOptions o;
    o.chatter_tolerance = o.chatter_tail_phase = tolerance;
    const RigidEngine engine(system, o);
    State state = initial_state(d, system);
    std::vector<SectionPoint> section;
    std::int64_t points = 0;
    RunLimits limits;
    limits.max_events = 1'000'000;
    run(engine, state, limits, [&](const Event& ev) {
      if (!is_section_event(ev.kind)) return true;
      if (points >= 2000) section.push_back(section_point(ev));
      points += is_section_point(ev.kind);
      return points < 2400;
    });
    names.push_back(classify(section, false, true));
  }
  const Classification &a = names[0], &b = names[1];
  REQUIRE(a.motion == MotionClass::periodic);
  REQUIRE(b.motion == MotionClass::periodic);
  INFO("P = " << a.period << " at 1e-3, " << b.period << " at 1e-6");
  CHECK(a.period != b.period);  // the solver's count
  CHECK(a.cycles == b.cycles);
  CHECK(a.sticks_per_pattern == 1);
  CHECK(a.sticks_per_pattern == b.sticks_per_pattern);
  CHECK(a.resolved_impacts == b.resolved_impacts);
}

TEST_CASE("explicit --transient and --impacts give the fixed window of the main binary exactly", "[window][cli]") {
  const std::string main_binary = "/work/base/gallop_main_de5c3a1";
  if (!std::filesystem::exists(main_binary)) {
    WARN("no " << main_binary << ": the comparison with the main binary is skipped");
    return;
  }
  const std::string compliant =
      "--set contact.model=compliant --set floor.material=delrin --set drive.amplitude_scale=0.17454867847972394";
  for (const std::string& args :
       {std::string("--transient 200 --impacts 200"), std::string("--transient 500"), std::string("--impacts 300"),
        "--transient 200 --impacts 200 " + compliant,
        std::string("--transient 200 --impacts 200 --set model.kind=table --set table.gamma=1.17 "
                    "--set contact.restitution=0.7 --set init.height=1e-4")}) {
    INFO(args);
    const test::CliResult now = test::run_cli("simulate --json " + args);
    const std::string before_path = test::scratch_dir() + "/main_window.json";
    REQUIRE(std::system((main_binary + " simulate --json " + args + " >" + before_path).c_str()) == 0);
    REQUIRE(now.exit_code == 0);
    const nlohmann::json a = nlohmann::json::parse(now.out), b = nlohmann::json::parse(test::slurp(before_path));
    // The rigid runs here are chaotic: since issue 29 the rigid roots' last bits are free
    // (they moved), so there the window itself is compared; the compliant run, every key.
    const bool every_key = args.find("compliant") != std::string::npos;
    for (const auto& [key, value] : b.items()) {
      if (key == "provenance") continue;
      if (!every_key && key.rfind("window_", 0) != 0 && key != "impacts" && key != "kept") continue;
      INFO(key);
      CHECK(a.at(key) == value);
    }
    CHECK(a.at("window_transient_rule") == "fixed");
  }
}
