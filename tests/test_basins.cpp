// Attractor identity (attractor.hpp) and the basin census (basins.hpp): the table
// limit's overlapping period-1 windows (model.md s.4, s.8) found by a census with their
// closed-form multipliers, matching up to a cyclic shift, a chaotic set matched across
// releases, determinism across threads, the random box, and the census' bad input.
#include "catch_compat.hpp"
#include <cmath>
#include <algorithm>
#include <complex>
#include <filesystem>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "gallop/analysis/attractor.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/sweep/basins.hpp"

using namespace gallop;
using gallop::test::run_cli;
using gallop::test::slurp;

namespace {

// The bouncing-ball table at 50 Hz (amplitude 113 um at Gamma 1.14), released above
// the table's highest point.
Design table(double gamma, double e) {
  Design d;
  d.model.kind = ModelKind::table;
  d.table.frequency = 50;
  d.table.gamma = gamma;
  d.contact.restitution = e;
  d.init.height = 1.2e-4;
  return d;
}

BasinSpec velocity_phase_grid(std::int64_t n) {
  BasinSpec spec;
  spec.axes = {{"init.velocity", 0.02, 0.3, n}, {"init.phase", 0.0, 6.2, n}};
  return spec;
}

const BasinAttractor* find_orbit(const BasinCensus& c, int period, std::int64_t cycles) {
  for (const BasinAttractor& a : c.attractors)
    if (a.signature.motion == MotionClass::periodic && a.signature.period == period && a.signature.cycles == cycles)
      return &a;
  return nullptr;
}

}  // namespace

TEST_CASE("a census at e = 0.7, Gamma = 1.14 finds both stable period-1 orbits, n = 1 and n = 2", "[basins]") {
  // model.md s.4: at e = 0.7 the one-impact-per-n-periods orbit is stable for
  // 0.554 < Gamma < 1.171 (n = 1) and 1.109 < Gamma < 1.514 (n = 2): both at 1.14, each
  // with a complex pair of multipliers of modulus e (their product is e^2).
  const double e = 0.7;
  const Design d = table(1.14, e);
  const BasinSpec spec = velocity_phase_grid(16);
  validate_basin_spec(d, spec);
  RunOptions run;
  const BasinCensus c = run_basins(d, run, spec, 2);
  REQUIRE(c.states == 256);
  REQUIRE(c.attractor.size() == 256);
  for (int n : {1, 2}) {
    const BasinAttractor* a = find_orbit(c, 1, n);
    INFO("n = " << n);
    REQUIRE(a != nullptr);
    CHECK_FALSE(a->signature.sticks);
    CHECK(a->fraction > 0.01);
    CHECK(a->floquet_modulus_max == Approx(e).epsilon(1e-9));
    // The representative's multipliers: a complex pair, both of modulus e.
    const SimulationSummary s =
        simulate(release_design(d, spec, release_values(spec, a->representative)), analyze(d), run.simulate);
    REQUIRE(s.floquet.multipliers.size() == 2);
    CHECK(std::fabs(s.floquet.multipliers[0].imag()) > 1e-3);
    for (const auto& mu : s.floquet.multipliers) CHECK(std::abs(mu) == Approx(e).epsilon(1e-9));
  }
  // Every state is on exactly one attractor: the fractions add to 1, each with its
  // binomial error.
  double total = 0;
  std::int64_t states = 0;
  for (const BasinAttractor& a : c.attractors) {
    total += a.fraction;
    states += a.count;
    CHECK(a.fraction_stderr == Approx(std::sqrt(a.fraction * (1 - a.fraction) / 256.0)));
  }
  CHECK(states == 256);
  CHECK(total == Approx(1.0).epsilon(1e-12));
  // The basins interleave finely at this resolution; the boundary share is a share.
  CHECK(c.boundary_share > 0);
  CHECK(c.boundary_share <= 1);
  // Deterministic: one thread gives the same attractor of every state.
  const BasinCensus one = run_basins(d, run, spec, 1);
  CHECK(one.attractor == c.attractor);
}

TEST_CASE("a periodic orbit is named whatever point of it a run entered at", "[basins]") {
  // Two releases on the n = 1 orbit's basin that reach it at different points of the
  // pattern: the same attractor, by a cyclic shift of the section events. A shift of
  // the pattern, or a point moved beyond the tolerance, is tested directly.
  AttractorSignature a;
  a.motion = MotionClass::periodic;
  a.period = 3;
  a.cycles = 2;
  for (int j = 0; j < 3; ++j) {
    SectionPoint p;
    p.time.phase = 1.0 + j;
    p.velocity = -0.1 * (j + 1);
    a.pattern.push_back(p);
  }
  AttractorSignature b = a;
  std::rotate(b.pattern.begin(), b.pattern.begin() + 1, b.pattern.end());
  CHECK(same_attractor(a, b));
  b.pattern[0].time.phase += 1e-3;  // beyond 1e-4 rad
  CHECK_FALSE(same_attractor(a, b));
  AttractorSignature c = a;
  c.cycles = 3;
  CHECK_FALSE(same_attractor(a, c));
  AttractorSignature sticking = a;
  sticking.sticks = true;
  CHECK_FALSE(same_attractor(a, sticking));
  // A phase near 2 pi matches one near 0.
  AttractorSignature w = a, v = a;
  w.pattern[0].time.phase = 6.2831852;
  v.pattern[0].time.phase = 1e-8;
  CHECK(same_attractor(w, v));
  const std::vector<int> ids = group_attractors({a, c, b, a, sticking});
  CHECK(ids == std::vector<int>{0, 1, 2, 0, 3});
}

TEST_CASE("runs on one chaotic set from different releases are one attractor", "[basins]") {
  // Gamma = 4, e = 0.9: the rigid table is chaotic (no sticking). Two releases far
  // apart settle on the same chaotic set: their impact-map occupancies overlap.
  Design d = table(4, 0.9);
  d.init.height = 1e-6;
  SimulateOptions so;
  so.transient = 500;
  so.impacts = 2000;
  const BeamResponse beam = analyze(d);
  const double speed = contact_system(d, beam).speed_scale();
  std::vector<AttractorSignature> sig;
  for (double v : {0.0981, 1.0}) {
    d.init.velocity = v;
    const SimulationSummary s = simulate(d, beam, so);
    REQUIRE(s.classification.motion == MotionClass::chaotic);
    sig.push_back(attractor_signature(s.classification, s.section, speed));
  }
  CHECK(same_attractor(sig[0], sig[1]));
  // ...and not a set that lives in the cell this one visits least, nor another class.
  AttractorSignature other = sig[0];
  const auto least = std::min_element(sig[0].occupancy.begin(), sig[0].occupancy.end()) - sig[0].occupancy.begin();
  std::fill(other.occupancy.begin(), other.occupancy.end(), 0.0);
  other.occupancy[static_cast<std::size_t>(least)] = 1.0;
  CHECK_FALSE(same_attractor(sig[0], other));
  AttractorSignature quasi = sig[0];
  quasi.motion = MotionClass::quasiperiodic;
  CHECK_FALSE(same_attractor(sig[0], quasi));
}

TEST_CASE("random release states come from their index and the seed alone", "[basins]") {
  BasinSpec spec;
  spec.random = true;
  spec.samples = 1000;
  spec.seed = 7;
  spec.axes = {{"init.velocity", 0.02, 0.3, 1}, {"init.phase", 0.0, 6.28, 1}};
  std::set<double> seen;
  for (std::int64_t i = 0; i < spec.samples; ++i) {
    const std::vector<double> v = release_values(spec, i);
    CHECK(v == release_values(spec, i));
    CHECK(v[0] >= 0.02);
    CHECK(v[0] < 0.3);
    CHECK(v[1] >= 0);
    CHECK(v[1] < 6.28);
    seen.insert(v[0]);
  }
  CHECK(seen.size() == 1000);
  BasinSpec other = spec;
  other.seed = 8;
  CHECK(release_values(other, 0) != release_values(spec, 0));
  // Uniform: the mean of the first coordinate within 4 standard errors of the middle.
  double mean = 0;
  for (double x : seen) mean += x;
  mean /= 1000;
  CHECK(std::fabs(mean - 0.16) < 4 * 0.28 / std::sqrt(12.0 * 1000));
}

TEST_CASE("gallop basins: the CSV is the same bytes for 1 and 2 threads", "[basins][cli]") {
  const std::string dir = gallop::test::scratch_dir();
  const std::string args =
      "basins --set model.kind=table --set table.frequency=50 --set table.gamma=1.14 --set contact.restitution=0.7 "
      "--set init.height=1.2e-4 --grid init.velocity=0.02:0.3:8 --grid init.phase=0:6.2:8 --quiet";
  const auto r1 = run_cli(args + " --threads 1 --out " + dir + "/b1.csv");
  const auto r2 = run_cli(args + " --threads 2 --out " + dir + "/b2.csv --json");
  REQUIRE(r1.exit_code == 0);
  REQUIRE(r2.exit_code == 0);
  const std::string a = slurp(dir + "/b1.csv"), b = slurp(dir + "/b2.csv");
  CHECK(a == b);
  CHECK(gallop::test::count_data_lines(a) == 65);  // header + 64 states
  CHECK(a.find("index,init.velocity,init.phase,attractor,class,period,cycles,sticks\n") != std::string::npos);
  // What made it, as every output says (architecture.md): the command, without the
  // options that cannot change these bytes.
  CHECK(a.rfind("# gallop basins version=", 0) == 0);
  CHECK(a.find("\n# command: ") != std::string::npos);
  CHECK(a.find("--grid init.velocity=0.02:0.3:8") != std::string::npos);
  CHECK(a.find("--threads") == std::string::npos);
  CHECK(a.find("--quiet") == std::string::npos);
  const auto j = nlohmann::json::parse(r2.out);
  CHECK(j["states"] == 64);
  double total = 0;
  for (const auto& at : j["attractors"]) total += at["fraction"].get<double>();
  CHECK(total == Approx(1.0));
  CHECK(r1.out.find("attractors") != std::string::npos);
}

TEST_CASE("gallop basins refuses bad input with exit 2, naming it, and writes nothing", "[basins][cli]") {
  const std::string dir = gallop::test::scratch_dir();
  const std::string out = dir + "/never.csv";
  const std::string t = "basins --set model.kind=table --set table.frequency=50 --set init.height=1.2e-4 ";
  const std::pair<std::string, std::string> cases[] = {
      {t + "--grid drive.voltage=1:2:3", "--grid drive.voltage"},
      {t + "--grid init.velocity=0:1:0", "--grid init.velocity"},
      {t + "--grid init.velocity=1:0:3", "--grid init.velocity"},
      {t + "--grid init.velocity=0:1", "--grid"},
      {t + "--grid init.velocity=0:x:3", "--grid init.velocity"},
      {t + "--grid init.phase=0:7:3", "--grid init.phase"},
      {t + "--grid init.pitch=0:0.01:3", "--grid init.pitch"},
      {t + "--grid init.velocity=0:1:3 --grid init.velocity=0:1:3", "--grid init.velocity"},
      {t + "--grid init.velocity=0:1:3 --samples 10 --range init.phase=0:1", "--grid"},
      {t + "--samples 0 --range init.phase=0:1", "--samples"},
      {t + "--samples 10", "--range"},
      {t + "--set init.height=1e-5 --samples 10 --range init.phase=1:2", "--range"},  // below the table at release
      {t + "--grid init.velocity=0:1:100000 --grid init.phase=0:6:1000", "--grid"},
      {t + "--grid init.velocity=0:1:3 --impacts 9000000", "--impacts"},  // past the kept window's memory cap
  };
  for (const auto& [args, culprit] : cases) {
    std::filesystem::remove(out);
    const auto r = run_cli(args + " --out " + out);
    INFO(args << "\n-> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(culprit) != std::string::npos);
    CHECK(gallop::test::count_lines(r.err) == 1);
    CHECK_FALSE(std::filesystem::exists(out));
  }
  const auto r = run_cli(t + "--grid init.velocity=0:1:3 --out " + dir + "/no/such/folder/b.csv");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--out") != std::string::npos);
}

TEST_CASE("a periodic motion says whether a foot sticks on the orbit", "[basins]") {
  // The table at e = 0.7, Gamma = 1.10 (model.md s.8): released slowly the ball chatters
  // down to the table and rides it once a period (a stick event in the pattern);
  // released at 0.12 m/s it flies the period-1 orbit, impacts only.
  Design d = table(1.10, 0.7);
  d.init.height = 1e-9;
  const BeamResponse beam = analyze(d);
  d.init.velocity = 0.05;
  const SimulationSummary chatter = simulate(d, beam, SimulateOptions{});
  REQUIRE(chatter.classification.motion == MotionClass::periodic);
  CHECK(chatter.classification.sticks);
  d.init.velocity = 0.12;
  const SimulationSummary flight = simulate(d, beam, SimulateOptions{});
  REQUIRE(flight.classification.motion == MotionClass::periodic);
  CHECK(flight.classification.period == 1);
  CHECK_FALSE(flight.classification.sticks);
}

TEST_CASE("attractors followed over Gamma keep their branch across the closed-form windows", "[basins]") {
  // e = 0.7 (model.md s.4): the n = 1 orbit is stable below Gamma 1.171, the n = 2 one
  // above 1.109. Followed over Gamma = 1.0 .. 1.3, the n = 1 orbit is one branch from
  // 1.0 to its last step below 1.171 and absent above; the n = 2 orbit one branch from
  // its first step above 1.109 on.
  Design d = table(1.0, 0.7);
  d.init.height = 1.4e-4;
  const BasinSpec spec = velocity_phase_grid(12);
  OrbitVary vary;
  vary.key = "table.gamma";
  vary.from = 1.0;
  vary.to = 1.3;
  vary.steps = 7;
  check_basin_vary(d, spec, vary);
  std::set<int> n1_branches, n2_branches;
  std::vector<double> n1_at, n2_at;
  follow_basins(d, RunOptions{}, spec, vary, 2, [&](const BasinStep& step) {
    const double gamma = std::stod(step.value_text);
    for (std::size_t k = 0; k < step.census.attractors.size(); ++k) {
      const AttractorSignature& s = step.census.attractors[k].signature;
      if (s.motion != MotionClass::periodic || s.period != 1) continue;
      if (s.cycles == 1) n1_branches.insert(step.branch[k]), n1_at.push_back(gamma);
      if (s.cycles == 2) n2_branches.insert(step.branch[k]), n2_at.push_back(gamma);
    }
  });
  CHECK(n1_branches.size() == 1);
  CHECK(n2_branches.size() == 1);
  CHECK(n1_at == std::vector<double>{1.0, 1.05, 1.1, 1.15});
  REQUIRE_FALSE(n2_at.empty());
  CHECK(n2_at.front() > 1.109);
  CHECK(n2_at.back() == Approx(1.3));
  // A release key cannot be the parameter.
  OrbitVary bad = vary;
  bad.key = "init.velocity";
  CHECK_THROWS_AS(check_basin_vary(d, spec, bad), InputError);
}

TEST_CASE("a release grid over one whole period of the drive phase has N distinct phases", "[basins][input]") {
  // The phase is periodic: FROM:FROM+2pi:N is N phases 2 pi / N apart (the end is the
  // start again, and 2 pi itself is outside init.phase's [0, 2 pi)). Any other span keeps
  // both ends, and a grid that ends past the range is still refused.
  const Design d = table(1.14, 0.7);
  BasinSpec spec;
  const double two_pi = 2 * std::numbers::pi;
  spec.axes = {{"init.velocity", 0.02, 0.3, 2}, {"init.phase", 0.0, two_pi, 4}};
  REQUIRE(spec.axes[1].periodic());
  REQUIRE_NOTHROW(validate_basin_spec(d, spec));
  REQUIRE(basin_states(spec) == 8);
  for (std::int64_t i = 0; i < 4; ++i) CHECK(release_values(spec, i)[1] == Approx(two_pi * static_cast<double>(i) / 4));
  CHECK(release_values(spec, 3)[1] < two_pi);
  spec.axes[1] = {"init.phase", 0.5, 0.5 + two_pi, 3};  // 0.5, 0.5 + 2 pi / 3, 0.5 + 4 pi / 3: all below 2 pi
  CHECK(spec.axes[1].periodic());
  CHECK_NOTHROW(validate_basin_spec(d, spec));
  spec.axes[1] = {"init.phase", 0.5, 0.5 + two_pi, 100};  // its last phase, 0.5 + 0.99 (2 pi), is past 2 pi
  CHECK_THROWS_AS(validate_basin_spec(d, spec), InputError);
  spec.axes[1] = {"init.phase", 0.0, 6.2, 3};  // not a whole period: both ends, as before
  CHECK_FALSE(spec.axes[1].periodic());
  CHECK(release_values(spec, 2)[1] == 6.2);
}

TEST_CASE("basins: each attractor's speed is its releases' mean, checked run by run, and mu = 0 gives none of it",
          "[basins][friction]") {
  // The heave-only crawler with friction at 3 V (rigid floor), released over phase x height.
  Design d;
  d.drive.voltage = 3;
  d.friction.coefficient = 0.25;
  RunOptions run;
  run.simulate.transient = 100;
  run.simulate.impacts = 100;
  BasinSpec spec;
  spec.axes = {{"init.phase", 0.0, 6.0, 4}, {"init.height", 1e-5, 3e-5, 2}};
  const BasinCensus c = run_basins(d, run, spec, 2);
  REQUIRE(c.speed_m_s.size() == 8);
  // A second method: each release simulated here, grouped by the census' ids.
  const BeamResponse beam = analyze(d);
  std::vector<double> sum(c.attractors.size(), 0.0), lo(c.attractors.size(), INFINITY), hi(c.attractors.size(), -INFINITY);
  std::vector<int> n(c.attractors.size(), 0);
  double all = 0;
  for (std::int64_t i = 0; i < c.states; ++i) {
    const SimulationSummary s = simulate(release_design(d, spec, release_values(spec, i)), beam, run.simulate);
    REQUIRE(std::isfinite(s.speed_m_s));
    CHECK(c.speed_m_s[static_cast<std::size_t>(i)] == s.speed_m_s);  // the same run, bit for bit
    const auto id = static_cast<std::size_t>(c.attractor[static_cast<std::size_t>(i)]);
    sum[id] += s.speed_m_s, ++n[id], lo[id] = std::min(lo[id], s.speed_m_s), hi[id] = std::max(hi[id], s.speed_m_s);
    all += s.speed_m_s;
  }
  for (const BasinAttractor& a : c.attractors) {
    const auto id = static_cast<std::size_t>(a.id);
    CHECK(a.speed_m_s == Approx(sum[id] / n[id]).epsilon(1e-12));
    CHECK(a.speed_min_m_s == lo[id]);
    CHECK(a.speed_max_m_s == hi[id]);
    CHECK(a.speed_stderr_m_s >= 0);
    if (n[id] >= 2) CHECK(a.speed_stderr_m_s <= (hi[id] - lo[id]) / std::sqrt(2.0) + 1e-15);  // spread / sqrt(n) bound
  }
  CHECK(c.speed_mean_m_s == Approx(all / static_cast<double>(c.states)).epsilon(1e-12));
  CHECK(c.speed_min_m_s <= c.speed_mean_m_s);
  CHECK(c.speed_mean_m_s <= c.speed_max_m_s);
  CHECK(c.speed_mean_m_s > 0);  // forward at the first bending mode

  // No friction: no thrust, exactly.
  Design frictionless = d;
  frictionless.friction.coefficient = 0;
  const BasinCensus z = run_basins(frictionless, run, spec, 2);
  for (const BasinAttractor& a : z.attractors) CHECK(a.speed_m_s == 0.0);

  // gallop basins --json carries them per attractor.
  const std::string out = gallop::test::fresh_dir("basins_speed") + "/b.csv";
  const auto r = run_cli("basins --json --grid init.phase=0:6:4 --grid init.height=1e-5:3e-5:2 --set drive.voltage=3 "
                         "--set friction.coefficient=0.25 --transient 100 --impacts 100 --out " + out);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  double weighted = 0;
  for (const nlohmann::json& a : j["attractors"]) {
    REQUIRE(a["speed_m_s"].is_number());
    REQUIRE(a["speed_stderr_m_s"].is_number());
    weighted += a["speed_m_s"].get<double>() * a["states"].get<double>();
  }
  CHECK(weighted / 8 == Approx(c.speed_mean_m_s).epsilon(1e-12));
}
