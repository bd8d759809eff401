// A study's [tolerance] table: the perturbed designs, the columns against closed forms
// (mu = 0: no surge; the rigid heave model is invariant under the stator's width), the
// class-kept share on a robust and on a knife-edge point (the bouncing ball's period
// doubling, model.md s.4), determinism over threads and shards, and the refusals.
#include "catch_compat.hpp"
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/sweep/study.hpp"
#include "gallop/sweep/sweep.hpp"
#include "gallop/sweep/tolerance.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

// The CSV rows of a study (header first), split at commas (no quoted fields here).
std::vector<std::vector<std::string>> rows_of(const Study& s, int threads = 1) {
  std::string text = csv_preamble(s, Shard{});
  SweepOptions o;
  o.threads = threads;
  run_sweep(s, o, [&text](std::string_view chunk) { text.append(chunk); });
  std::vector<std::vector<std::string>> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#", 0) == 0) continue;
    std::vector<std::string> f(1);
    for (char c : line) {
      if (c == ',') f.emplace_back();
      else f.back() += c;
    }
    out.push_back(f);
  }
  return out;
}

std::size_t col(const std::vector<std::string>& header, const std::string& name) {
  const auto at = static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  REQUIRE(at < header.size());
  return at;
}

// The calibrated crawler on Delrin at 0.014 V, e = 0.6: a stable period-2 gait (Floquet
// modulus 0.36) whose every impact's friction stops the feet's slip.
const std::string low_drive = R"(
[fixed]
drive.amplitude_scale = 0.17454867847972394
drive.voltage = 0.0139598275156599
contact.restitution = 0.6
floor.material = "delrin"
[run]
transient = 1000
impacts = 400
)";

bool same_class(const Classification& a, const Classification& b) {
  return a.motion == b.motion && (a.motion != MotionClass::periodic || (a.period == b.period && a.cycles == b.cycles));
}

}  // namespace

TEST_CASE("tolerance: the perturbed designs are the documented ones, the same at every call", "[tolerance]") {
  ToleranceSpec spec;
  spec.keys = {{"feet.positions[0]", 5e-4}, {"contact.restitution", 0.05}, {"drive.voltage", 1}};
  CHECK(tolerance_designs(spec) == 6);
  for (std::int64_t j = 0; j < 6; ++j) {
    const std::vector<double> u = tolerance_offsets(spec, j);
    for (std::size_t k = 0; k < 3; ++k) CHECK(u[k] == (static_cast<std::size_t>(j / 2) == k ? (j % 2 ? -1.0 : 1.0) : 0.0));
  }
  spec.designs = ToleranceDesigns::corners;
  REQUIRE(tolerance_designs(spec) == 8);
  std::set<std::vector<double>> corners;
  for (std::int64_t j = 0; j < 8; ++j) corners.insert(tolerance_offsets(spec, j));
  CHECK(corners.size() == 8);
  for (const auto& u : corners)
    for (double x : u) CHECK(std::fabs(x) == 1.0);
  spec.designs = ToleranceDesigns::random;
  spec.samples = 2000;
  spec.seed = 7;
  double mean = 0, lo = 1, hi = -1;
  for (std::int64_t j = 0; j < 2000; ++j) {
    const std::vector<double> u = tolerance_offsets(spec, j);
    CHECK(u == tolerance_offsets(spec, j));
    for (double x : u) {
      mean += x / 6000;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  CHECK(lo >= -1);
  CHECK(hi < 1);
  CHECK(lo < -0.99);
  CHECK(hi > 0.99);
  CHECK(std::fabs(mean) < 0.03);  // uniform on [-1, 1): mean 0, sd of the mean 0.0075
  // A perturbed design: the point's value + offset x delta, a list element alone.
  spec.designs = ToleranceDesigns::one_at_a_time;
  Design nominal, d;
  perturbed_design(nominal, spec, 1, d);  // feet.positions[0] - 5e-4
  CHECK(d.feet.positions[0] == nominal.feet.positions[0] - 5e-4);
  CHECK(d.feet.positions[1] == nominal.feet.positions[1]);
  perturbed_design(nominal, spec, 2, d);  // contact.restitution + 0.05
  CHECK(d.contact.restitution == nominal.contact.restitution + 0.05);
}

TEST_CASE("tolerance: at mu = 0 every perturbed design's surge is zero, so the speed range is 0 to 0", "[tolerance]") {
  // Without friction no horizontal force acts: the body released at rest never moves
  // along x, whatever the feet, e or the drive do to the vertical motion.
  const Study s = parse_study("base = \"thesis_paper1\"\naxes = [ {key = \"drive.voltage\", values = [10, 30]} ]\n" + low_drive.substr(0, low_drive.find("drive.voltage")) +
                                  "contact.restitution = 0.6\nfriction.coefficient = 0\n[run]\ntransient = 300\nimpacts = 200\n"
                                  "[tolerance]\n\"feet.positions[0]\" = 5e-4\n\"contact.restitution\" = 0.05\n",
                              "mu0.toml");
  check_grid(s, 1);
  const auto rows = rows_of(s);
  REQUIRE(rows.size() == 3);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    INFO("row " << i);
    CHECK(rows[i][col(rows[0], "speed_m_s")] == "0");
    CHECK(rows[i][col(rows[0], "tolerance_speed_min_m_s")] == "0");
    CHECK(rows[i][col(rows[0], "tolerance_speed_max_m_s")] == "0");
    CHECK(rows[i][col(rows[0], "tolerance_designs")] == "4");
  }
}

TEST_CASE("tolerance: the rigid heave model does not depend on the stator's width, so neither does the speed", "[tolerance]") {
  // Width scales the beam's mass, stiffness and the patch's moment alike (mode shapes,
  // frequency and the feet's amplitude do not change) and the body's mass, which the
  // rigid impact and Coulomb laws divide out: the speed is the nominal one at +/- 40 %.
  const Study s = parse_study("base = \"thesis_paper1\"\naxes = [ {key = \"feet.positions[0]\", values = [0.008]} ]\n" + low_drive +
                                  "[tolerance]\n\"stator.width\" = 4e-3\n",
                              "width.toml");
  check_grid(s, 1);
  const auto rows = rows_of(s);
  REQUIRE(rows.size() == 2);
  const auto& h = rows[0];
  const auto& r = rows[1];
  REQUIRE(r[col(h, "class")] == "periodic");
  const double v = std::stod(r[col(h, "speed_m_s")]);
  REQUIRE(v > 1e-6);
  CHECK(std::fabs(std::stod(r[col(h, "tolerance_speed_min_m_s")]) - v) <= 1e-9 * v);
  CHECK(std::fabs(std::stod(r[col(h, "tolerance_speed_max_m_s")]) - v) <= 1e-9 * v);
  CHECK(r[col(h, "tolerance_class_kept")] == "1");
  CHECK(r[col(h, "tolerance_designs")] == "2");
}

TEST_CASE("tolerance: tiny deltas keep a robust periodic point class but the period doubling edge does not", "[tolerance]") {
  // The bouncing ball at e = 0.5: period 1 (P/K = 1/1) is stable between Gamma_1 = 1.047
  // and its flip Gamma_PD = 1.527 (Holmes 1982), released near it (V = pi g / omega at
  // cos(phase) = Gamma_1 / Gamma); at 1.3 a 1e-4 tolerance keeps it, 0.01 below Gamma_PD
  // a +/- 0.03 tolerance puts the + side on the period-2 orbit (P/K = 2/2).
  const double e = 0.5, pd = gamma_pd(1, e);
  const auto study = [e](double gamma, double delta) {
    return "base = \"thesis_paper1\"\naxes = [ {key = \"table.gamma\", values = [" + text_of(gamma) +
           "]} ]\n[fixed]\nmodel.kind = \"table\"\ntable.frequency = 50\ncontact.restitution = 0.5\n"
           "init.height = 1.5e-4\ninit.velocity = " + text_of(std::numbers::pi * 9.81 / (2 * std::numbers::pi * 50)) +
           "\ninit.phase = " + text_of(std::acos(gamma_n(1, e) / gamma)) +
           "\n[run]\ntransient = 3000\nimpacts = 200\n[tolerance]\n\"table.gamma\" = " + text_of(delta) +
           "\n\"contact.restitution\" = 1e-4\n";
  };
  const Study robust = parse_study(study(1.3, 1e-4), "robust.toml");
  auto rows = rows_of(robust);
  REQUIRE(rows.size() == 2);
  CHECK(rows[1][col(rows[0], "class")] == "periodic");
  CHECK(rows[1][col(rows[0], "period")] == "1");
  CHECK(rows[1][col(rows[0], "tolerance_class_kept")] == "1");

  const Study edge = parse_study(study(pd - 0.01, 0.03), "edge.toml");
  rows = rows_of(edge);
  REQUIRE(rows.size() == 2);
  CHECK(rows[1][col(rows[0], "period")] == "1");
  const double kept = std::stod(rows[1][col(rows[0], "tolerance_class_kept")]);
  CHECK(kept < 1);
  // The share is what separate runs of the perturbed designs say (simulate, one by one).
  const Design nominal = point_design(edge, 0);
  const SimulationSummary n = simulate(nominal, analyze(nominal), edge.run.simulate);
  int same = 0;
  Design d;
  for (std::int64_t j = 0; j < 4; ++j) {
    perturbed_design(nominal, edge.run.tolerance, j, d);
    same += same_class(simulate(d, analyze(d), edge.run.simulate).classification, n.classification) ? 1 : 0;
  }
  CHECK(kept == same / 4.0);
  // Gamma_PD + 0.02 doubles: the design at +delta leaves P/K = 1/1 for 2/2.
  perturbed_design(nominal, edge.run.tolerance, 0, d);
  const Classification up = simulate(d, analyze(d), edge.run.simulate).classification;
  CHECK(up.motion == MotionClass::periodic);
  CHECK(up.period == 2);
  CHECK(up.cycles == 2);
}

TEST_CASE("tolerance: a random box gives the extremes of separate runs, the same bytes on 1 and 2 threads", "[tolerance]") {
  const Study s = parse_study("base = \"thesis_paper1\"\naxes = [ {key = \"feet.positions[0]\", values = [0.007, 0.008]} ]\n" + low_drive +
                                  "[tolerance]\ndesigns = \"random\"\nsamples = 3\nseed = 11\n"
                                  "\"feet.positions[0]\" = 2e-4\ncontact.restitution = 0.02\n",
                              "box.toml");
  check_grid(s, 2);
  const auto one = rows_of(s, 1), two = rows_of(s, 2);
  CHECK(one == two);
  const auto& h = one[0];
  for (std::int64_t i = 0; i < 2; ++i) {
    const Design nominal = point_design(s, i);
    double lo = simulate(nominal, analyze(nominal), s.run.simulate).speed_m_s, hi = lo;
    Design d;
    for (std::int64_t j = 0; j < 3; ++j) {
      perturbed_design(nominal, s.run.tolerance, j, d);
      const double v = simulate(d, analyze(d), s.run.simulate).speed_m_s;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    const auto& r = one[static_cast<std::size_t>(i) + 1];
    CHECK(std::stod(r[col(h, "tolerance_speed_min_m_s")]) == lo);
    CHECK(std::stod(r[col(h, "tolerance_speed_max_m_s")]) == hi);
    CHECK(r[col(h, "tolerance_designs")] == "3");
  }
  // The fingerprint holds the table: another delta, seed or design choice is another study.
  const std::string base = "base = \"thesis_paper1\"\naxes = [ {key = \"feet.positions[0]\", values = [0.007, 0.008]} ]\n" + low_drive + "[tolerance]\n";
  const std::uint64_t f = parse_study(base + "\"feet.positions[0]\" = 2e-4\n", "a.toml").fingerprint;
  CHECK(parse_study(base + "\"feet.positions[0]\" = 3e-4\n", "a.toml").fingerprint != f);
  CHECK(parse_study(base + "designs = \"corners\"\n\"feet.positions[0]\" = 2e-4\n", "a.toml").fingerprint != f);
  CHECK(parse_study(base.substr(0, base.size() - 12), "a.toml").fingerprint != f);  // no [tolerance]
  CHECK(parse_study(base + "\"feet.positions[0]\" = 2e-4\n", "b.toml").fingerprint == f);
}

TEST_CASE("tolerance: bad keys and deltas are refused naming the file, line and key", "[tolerance][input]") {
  const std::string head = "base = \"thesis_paper1\"\naxes = [ {key = \"drive.voltage\", values = [30, 20]} ]\n[fixed]\ncontact.restitution = 0.6\n"
                           "[tolerance]\n";  // the table's first entry is on line 6
  struct Case {
    std::string entry, culprit, reason;
  };
  const std::vector<Case> cases = {
      {"\"contact.stiffness\" = 1e6", "t.toml:6: contact.stiffness", "no effect"},       // rigid contact
      {"\"table.gamma\" = 0.1", "t.toml:6: table.gamma", "no effect"},                   // the crawler
      {"\"floor.material\" = 0.1", "t.toml:6: floor.material", "not numeric"},
      {"\"model.pitch\" = 1", "t.toml:6: model.pitch", "not numeric"},
      {"\"drive.mode\" = 1", "t.toml:6: drive.mode", "whole numbers"},
      {"\"feet.positions\" = 1e-4", "t.toml:6: feet.positions", "feet.positions[0]"},
      {"\"drive.frequency\" = 10", "t.toml:6: drive.frequency", "not set"},
      {"\"drive.voltag\" = 1", "t.toml:6: drive.voltag", "did you mean drive.voltage"},
      {"\"contact.restitution\" = -0.05", "t.toml:6: contact.restitution", "must be positive"},
      {"\"contact.restitution\" = 0", "t.toml:6: contact.restitution", "must be positive"},
      {"\"contact.restitution\" = \"0.05\"", "t.toml:6: contact.restitution", "a number"},
      {"\"contact.restitution\" = 0.5", "t.toml:6: contact.restitution", "1.1 is out of range"},
      {"\"feet.positions[0]\" = 0.01", "t.toml:6: feet.positions[0]", "outside the stator"},
      {"\"init.height\" = 1e-3", "t.toml:6: init.height", "out of range"},
      {"\"drive.voltage\" = 1\ndesigns = \"random\"", "t.toml:5: tolerance.samples", "needs samples"},
      {"\"drive.voltage\" = 1\nsamples = 4", "t.toml:5: tolerance.samples", "designs = \"random\""},
      {"\"drive.voltage\" = 1\ndesigns = \"all\"", "t.toml:7: tolerance.designs", "one_at_a_time|corners|random"},
      {"", "t.toml:5: [tolerance]", "lists no key"},
  };
  for (const Case& c : cases) {
    INFO(c.entry);
    try {
      check_grid(parse_study(head + c.entry + "\n", "t.toml"), 2);
      FAIL("accepted");
    } catch (const InputError& e) {
      CHECK(e.culprit() == c.culprit);
      CHECK_THAT(e.reason(), contains_text(c.reason));
      CHECK(std::string(e.what()).find('\n') == std::string::npos);
    }
  }
  // Dotted keys nest in TOML: both spellings are the same key, in the order written.
  const Study dotted = parse_study(head + "contact.restitution = 0.05\n\"feet.positions[1]\" = 1e-4\n", "t.toml");
  REQUIRE(dotted.run.tolerance.keys.size() == 2);
  CHECK(dotted.run.tolerance.keys[0].key == "contact.restitution");
  CHECK(dotted.run.tolerance.keys[1].key == "feet.positions[1]");
  CHECK(dotted.tolerance_lines.at("feet.positions[1]") == 7);
  // A key with no effect is kept when an axis varies what decides it (as an axis is).
  CHECK_NOTHROW(parse_study("base = \"thesis_paper1\"\naxes = [ {key = \"contact.model\", values = [\"rigid\", \"compliant\"]} ]\n"
                            "[tolerance]\n\"contact.stiffness\" = 1e5\n[fixed]\ncontact.stiffness = 1e6\n", "t.toml"));
}

TEST_CASE("tolerance cli: refusals exit 2 with one line and touch no file and threads and shards give the same bytes", "[tolerance][cli]") {
  const std::string dir = fresh_dir("tolerance_cli");
  const std::string head = "base = \"thesis_paper1\"\naxes = [ {key = \"drive.voltage\", values = [30, 20]} ]\n[fixed]\ncontact.restitution = 0.6\n"
                           "[run]\ntransient = 20\nimpacts = 20\n[tolerance]\n";
  int n = 0;
  for (const char* entry : {"\"contact.stiffness\" = 1e6", "\"contact.restitution\" = 0.5", "\"floor.material\" = 1",
                            "\"contact.restitution\" = -1"}) {
    INFO(entry);
    const std::string study = dir + "/bad" + std::to_string(n) + ".toml", out = dir + "/bad" + std::to_string(n++) + ".csv";
    write_file(study, head + entry + "\n");
    write_file(out, "keep\n");
    const CliResult r = run_cli("sweep " + study + " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK(count_lines(r.err) == 1);
    const std::string key = std::string(entry).substr(1, std::string(entry).find('"', 1) - 1);
    CHECK_THAT(r.err, starts_with_text("gallop: " + study + ":9: " + key + ": "));
    CHECK(slurp(out) == "keep\n");
    CHECK_FALSE(std::filesystem::exists(out + ".partial"));
  }
  // 1 and 2 threads and a 3-way shard split merged: the same bytes.
  const std::string study = dir + "/feet.toml";
  write_file(study, "base = \"thesis_paper1\"\naxes = [ {key = \"feet.positions[0]\", values = [0.006, 0.007, 0.008]},\n"
                    "         {key = \"feet.positions[1]\", values = [0.022, 0.0231]} ]\n" + low_drive +
                        "[tolerance]\n\"feet.positions[0]\" = 5e-4\n\"feet.positions[1]\" = 5e-4\n");
  REQUIRE(run_cli("sweep " + study + " --threads 1 --quiet --out " + dir + "/t1.csv").exit_code == 0);
  REQUIRE(run_cli("sweep " + study + " --threads 2 --quiet --out " + dir + "/t2.csv").exit_code == 0);
  const std::string one = slurp(dir + "/t1.csv");
  CHECK(one.find("# tolerance: designs=one_at_a_time count=4 feet.positions[0]=+/-5e-04 feet.positions[1]=+/-5e-04\n") !=
        std::string::npos);
  CHECK(slurp(dir + "/t2.csv") == one);
  std::string shards;
  for (int k : {3, 1, 2}) {
    const std::string part = dir + "/s" + std::to_string(k) + ".csv";
    REQUIRE(run_cli("sweep " + study + " --threads 2 --quiet --shard " + std::to_string(k) + "/3 --out " + part).exit_code == 0);
    shards += " " + part;
  }
  REQUIRE(run_cli("merge" + shards + " --study " + study + " --out " + dir + "/merged.csv").exit_code == 0);
  CHECK(slurp(dir + "/merged.csv") == one);
}
