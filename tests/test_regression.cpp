// Known stable points (regression.hpp) and `gallop regress`: the parser rejects bad rows
// naming FILE:LINE and the field; a deliberately wrong row FAILS with exit code 1; the
// shipped file's table-limit rows agree with the closed form of the bouncing ball's
// period-1 orbit (recomputed here from Gamma, e and K alone, not from gallop).
#include "catch_compat.hpp"

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <complex>
#include <numbers>
#include <string>

#include "cli_runner.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/analysis/regression.hpp"
#include "gallop/analysis/simulate.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

const std::string header = "keys,transient,impacts,class,period,cycles,multipliers,tolerance\n";
// e = 0.5, n = 1, Gamma = 1.45: real multipliers, closed form (tools/plot stable-points).
const std::string good_row =
    "# closed form e=0.5 n=1 Gamma=1.45\n"
    "model.kind=table table.gamma=1.45 contact.restitution=0.5 init.height=8.58603e-10 "
    "init.velocity=-0.000123706,200,30,periodic,1,1,-0.445750900667 -0.560851362557,1e-7\n";

// The InputError message of parsing `text`, or "" if it parses.
std::string parse_error(const std::string& text) {
  try {
    parse_regression(text, "f.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Closed-form multipliers of the stable period-1 orbit (K drive periods per impact).
std::vector<std::complex<double>> table_multipliers(double gamma, double e, int k) {
  const double gn = k * std::numbers::pi * (1 - e) / (1 + e);
  const double s = std::sqrt(1 - (gn / gamma) * (gn / gamma));
  const double tr = 1 + e * e - (1 + e) * (1 + e) * gamma * s;
  const std::complex<double> d = std::sqrt(std::complex<double>(tr * tr - 4 * e * e));
  return {(tr + d) / 2.0, (tr - d) / 2.0};
}

}  // namespace

TEST_CASE("regression rows parse with comments anywhere and quoted keys", "[regression]") {
  const std::string text = "# leading comment\n\n" + header + good_row +
                           "# found by: a command\n"
                           "\"contact.restitution=0.6 feet.fractions=0.25,0.75 drive.voltage=0.008\",300,100,periodic,16,1,"
                           "0 0.5:-0.25,1e-6\n"
                           "# a resting point\n"
                           "drive.voltage=0.001,10,10,resting,0,0,,1e-6\n# trailing comment\n";
  const auto rows = parse_regression(text, "f.csv");
  REQUIRE(rows.size() == 3);
  CHECK(rows[0].line == 5);
  CHECK(rows[0].assignments.size() == 5);
  CHECK(rows[0].motion == MotionClass::periodic);
  CHECK(rows[0].multipliers.size() == 2);
  CHECK(rows[0].tolerance == 1e-7);
  CHECK(rows[1].assignments[1] == "feet.fractions=0.25,0.75");
  CHECK(rows[1].period == 16);
  CHECK(rows[1].multipliers[1] == std::complex<double>(0.5, -0.25));
  CHECK(rows[1].provenance == "found by: a command");
  CHECK(rows[2].motion == MotionClass::resting);
  CHECK(rows[2].multipliers.empty());
}

TEST_CASE("malformed regression rows are rejected naming the line and the field", "[regression][input]") {
  struct Case {
    std::string row, expected;
  };
  const std::string c = "# source\n";
  const std::vector<Case> cases = {
      {c + "model.kind=table,200,30,periodic,1,1,-0.4\n", "f.csv:3: row has 7 fields"},
      {c + "model.kind=table,2x,30,periodic,1,1,-0.4 -0.5,1e-7\n", "f.csv:3: field 'transient'"},
      {c + "model.kind=table,200,0,periodic,1,1,-0.4 -0.5,1e-7\n", "f.csv:3: field 'impacts'"},
      {c + "model.kind=table,200,30,bouncy,1,1,-0.4 -0.5,1e-7\n", "f.csv:3: field 'class'"},
      {c + "model.kind=table,200,30,periodic,0,1,-0.4 -0.5,1e-7\n", "f.csv:3: field 'period'"},
      {c + "model.kind=table,200,30,periodic,1,-1,-0.4 -0.5,1e-7\n", "f.csv:3: field 'cycles'"},
      {c + "model.kind=table,200,30,chaotic,1,1,,1e-7\n", "f.csv:3: field 'period'"},
      {c + "model.kind=table,200,30,periodic,1,1,-0.4 abc,1e-7\n", "f.csv:3: field 'multipliers'"},
      {c + "model.kind=table,200,30,periodic,1,1,-0.4:,1e-7\n", "f.csv:3: field 'multipliers'"},
      {c + "model.kind=table,200,30,periodic,1,1,,1e-7\n", "f.csv:3: field 'multipliers'"},
      {c + "model.kind=table,200,30,periodic,1,1,-0.4 -0.5,0\n", "f.csv:3: field 'tolerance'"},
      {c + "model.kind=table,200,30,periodic,1,1,-0.4 -0.5,nan\n", "f.csv:3: field 'tolerance'"},
      {c + "stator.lenght=0.03,200,30,periodic,1,1,-0.4 -0.5,1e-7\n", "f.csv:3: field 'keys': stator.lenght"},
      {c + "contact.restitution=1.5,200,30,periodic,1,1,-0.4 -0.5,1e-7\n", "f.csv:3: field 'keys': contact.restitution"},
      {c + "model.kind,200,30,periodic,1,1,-0.4 -0.5,1e-7\n", "f.csv:3: field 'keys'"},
      {c + ",200,30,periodic,1,1,-0.4 -0.5,1e-7\n", "f.csv:3: field 'keys'"},
      {c + "\"model.kind=table,200,30,periodic,1,1,-0.4 -0.5,1e-7\n", "f.csv:3: unterminated"},
      {"model.kind=table,200,30,periodic,1,1,-0.4 -0.5,1e-7\n", "f.csv:2: row has no comment"},
  };
  for (const auto& k : cases) {
    CAPTURE(k.row);
    const std::string msg = parse_error(header + k.row);
    CAPTURE(msg);
    CHECK(msg.rfind(k.expected, 0) == 0);
  }
  CHECK(parse_error("keys,transient,impacts,class,period,cycles,multipliers,tol\n").rfind("f.csv:1: header", 0) == 0);
  CHECK(parse_error("keys,transient\n").rfind("f.csv:1: header", 0) == 0);
  CHECK(parse_error("# only comments\n").rfind("f.csv: no header", 0) == 0);
  CHECK(parse_error(header).rfind("f.csv: no data rows", 0) == 0);
  // A row after a row needs its own comment.
  CHECK(parse_error(header + good_row + good_row.substr(good_row.find('\n') + 1)).rfind("f.csv:4: row has no comment", 0) == 0);
}

TEST_CASE("multiplier distance pairs the lists optimally", "[regression]") {
  using C = std::complex<double>;
  CHECK(multiplier_distance({C(0.1, 0.2), C(0.1, -0.2)}, {C(0.1, -0.2), C(0.1, 0.2)}) == 0);
  CHECK(multiplier_distance({C(-0.5), C(-0.4)}, {C(-0.41), C(-0.5)}) == Approx(0.01));
  CHECK(std::isinf(multiplier_distance({C(0.5)}, {C(0.5), C(0.1)})));
  CHECK(multiplier_distance({}, {}) == 0);
}

TEST_CASE("check_row passes a closed-form table orbit and fails a wrong one", "[regression]") {
  auto rows = parse_regression(header + good_row, "f.csv");
  RegressionRow row = rows.at(0);
  const Design d = regression_design(row, "f.csv");
  const SimulationSummary s = simulate(d, analyze(d), regression_options(row));
  const RowCheck ok = check_row(row, s);
  CHECK(ok.pass);
  CHECK(ok.multiplier_difference < 1e-9);
  RegressionRow wrong = row;
  wrong.multipliers = {-0.44, -0.56};
  const RowCheck bad = check_row(wrong, s);
  CHECK_FALSE(bad.pass);
  CHECK(bad.multiplier_difference == Approx(0.00575).margin(1e-4));
  wrong = row;
  wrong.cycles = 2;
  CHECK_FALSE(check_row(wrong, s).pass);
  wrong = row;
  wrong.multipliers = {-0.445750900667};
  CHECK_FALSE(check_row(wrong, s).pass);
}

TEST_CASE("shipped table-limit rows match the closed-form multipliers", "[regression]") {
  const std::string path = std::string(GALLOP_SOURCE_DIR) + "/results/known_stable_points.csv";
  const auto rows = parse_regression(slurp(path), path);
  int table_rows = 0;
  for (const auto& row : rows) {
    const Design d = regression_design(row, path);
    if (d.model.kind != ModelKind::table) continue;
    ++table_rows;
    CAPTURE(row.line);
    REQUIRE(row.motion == MotionClass::periodic);
    REQUIRE(row.period == 1);
    const double e = d.contact.restitution, gamma = d.table.gamma;
    const double gn = row.cycles * std::numbers::pi * (1 - e) / (1 + e);
    const double gpd = std::hypot(gn, 2 * (1 + e * e) / ((1 + e) * (1 + e)));
    CHECK(gn < gamma);  // inside the stable window of the period-1 orbit
    CHECK(gamma < gpd);
    CHECK(multiplier_distance(row.multipliers, table_multipliers(gamma, e, static_cast<int>(row.cycles))) < 1e-10);
    // det J = e^2.
    CHECK(std::abs(row.multipliers.at(0) * row.multipliers.at(1) - e * e) < 1e-10);
  }
  CHECK(table_rows >= 9);
}

TEST_CASE("gallop regress passes a good file and fails a deliberately wrong row", "[regression][cli]") {
  const std::string dir = scratch_dir();
  write_file(dir + "/good.csv", header + good_row);
  auto r = run_cli("regress " + dir + "/good.csv");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("PASS " + dir + "/good.csv:3") != std::string::npos);
  // The same orbit with a multiplier off by 0.01: FAIL, exit code 1, the difference printed.
  std::string wrong = good_row;
  wrong.replace(wrong.find("-0.445750900667"), 15, "-0.435750900667");
  write_file(dir + "/wrong.csv", header + good_row + "# deliberately wrong\n" + wrong.substr(wrong.find('\n') + 1));
  r = run_cli("regress " + dir + "/wrong.csv");
  CHECK(r.exit_code == 1);
  CHECK(r.out.find("PASS " + dir + "/wrong.csv:3") != std::string::npos);
  CHECK(r.out.find("FAIL " + dir + "/wrong.csv:5") != std::string::npos);
  CHECK(r.out.find("multipliers differ by 0.01") != std::string::npos);
  CHECK(r.out.find("1 failed") != std::string::npos);
  // Wrong class: FAIL.
  write_file(dir + "/class.csv", header + "# wrong class\nmodel.kind=table table.gamma=1.45 contact.restitution=0.5,200,30,chaotic,0,0,,1e-7\n");
  CHECK(run_cli("regress " + dir + "/class.csv").exit_code == 1);
  // Malformed: exit 2, one line naming file:line and the field.
  write_file(dir + "/bad.csv", header + "# x\nmodel.kind=table,200,30,periodic,1,1,-0.4 oops,1e-7\n");
  r = run_cli("regress " + dir + "/bad.csv");
  CHECK(r.exit_code == 2);
  CHECK(count_lines(r.err) == 1);
  CHECK(r.err.find(dir + "/bad.csv:3: field 'multipliers'") != std::string::npos);
  r = run_cli("regress " + dir + "/missing.csv");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find(dir + "/missing.csv") != std::string::npos);
}

TEST_CASE("a regression row may expect out_of_model, with P = K = 0 and no multipliers", "[regression][pitch]") {
  const std::string text = header +
                           "# the nominal crawler with pitch spins past the small-angle model\n"
                           "model.pitch=true contact.restitution=0.6 init.height=13.75e-6,50,50,out_of_model,0,0,,1e-6\n";
  const auto rows = parse_regression(text, "f.csv");
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].motion == MotionClass::out_of_model);
  MotionClass m = MotionClass::periodic;
  CHECK(parse_motion_class("out_of_model", m));
  CHECK(m == MotionClass::out_of_model);
  const Design d = regression_design(rows[0], "f.csv");
  const SimulationSummary s = simulate(d, analyze(d), regression_options(rows[0]));
  CHECK(check_row(rows[0], s).pass);
  // And it must say P = K = 0, as every non-periodic row.
  CHECK(parse_error(header + "# source\nmodel.pitch=true,50,50,out_of_model,1,1,,1e-6\n").rfind("f.csv:3: field 'period'", 0) ==
        0);
}

TEST_CASE("gallop regress finds its default file from any folder, or under --root", "[regression][cli]") {
  const std::string dir = scratch_dir();
  // From a folder that has no results/: the repository's file, found from the binary.
  const std::string elsewhere = dir + "/elsewhere";
  std::filesystem::create_directories(elsewhere);
  const std::string base = dir + "/regress_elsewhere";
  const std::string cmd = "cd " + elsewhere + " && " + GALLOP_BINARY + " regress >" + base + ".out 2>" + base + ".err";
  const int status = std::system(cmd.c_str());
  INFO(slurp(base + ".err"));
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  const std::string out = slurp(base + ".out");
  CHECK(out.find("results/known_stable_points.csv:") != std::string::npos);
  CHECK(out.find(" 0 failed") != std::string::npos);
  // --root DIR: DIR/results/known_stable_points.csv, whatever the working folder.
  const std::string root = dir + "/a_root";
  std::filesystem::create_directories(root + "/results");
  write_file(root + "/results/known_stable_points.csv",
             header + good_row);
  auto r = run_cli("regress --root " + root);
  CHECK(r.out.find(root + "/results/known_stable_points.csv:") != std::string::npos);
  CHECK(r.out.find("regress: 1 rows") != std::string::npos);
  // A --root without the file: exit 2 naming it.
  r = run_cli("regress --root " + elsewhere);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--root " + elsewhere) != std::string::npos);
}
