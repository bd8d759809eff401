// `gallop orbit` end to end (architecture.md): the CSV contract, the period doubling of
// the table limit at the closed-form Gamma_1,PD, --down, and bad input (exit code 2, one
// line naming the culprit, nothing created or damaged).
#include "catch_compat.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>
#include <vector>

#include "cli_runner.hpp"

using namespace gallop::test;

namespace {

struct Row {
  double value;
  std::string cls;
  int period;
  long long cycles;
  std::string phase, velocity, foot;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream ss(line);
  while (std::getline(ss, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

std::vector<Row> read_rows(const std::string& text, std::string* header) {
  std::istringstream in(without_comments(text));
  std::string line;
  std::getline(in, line);
  if (header) *header = line;
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    const auto f = split(line);
    REQUIRE(f.size() == 7);
    rows.push_back({std::stod(f[0]), f[1], std::stoi(f[2]), std::stoll(f[3]), f[4], f[5], f[6]});
  }
  return rows;
}

const std::string table = " --set model.kind=table --set contact.restitution=0.5 --set init.height=1e-10"
                          " --set init.velocity=1.6e-4";

}  // namespace

TEST_CASE("orbit writes the bifurcation diagram CSV with the period doubling at the closed-form Gamma_1_PD", "[cli][orbit]") {
  const double e = 0.5, gn = std::numbers::pi * (1 - e) / (1 + e), b = 2 * (1 + e * e) / ((1 + e) * (1 + e));
  const double pd = std::sqrt(gn * gn + b * b);  // 1.5275
  const std::string dir = scratch_dir();
  for (bool down : {false, true}) {
    CAPTURE(down);
    const std::string out = dir + "/orbit" + (down ? "_down" : "_up") + ".csv";
    auto r = run_cli("orbit" + table + " --vary table.gamma=1.45:1.60:61 --transient 1000 --impacts 32 --out " + out +
                     (down ? " --down" : ""));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.err.empty());  // progress only on a terminal
    std::string header;
    const std::vector<Row> rows = read_rows(slurp(out), &header);
    CHECK(header == "value,class,period,cycles,phase,velocity,foot");
    REQUIRE(rows.size() == 61 * 32);
    // Walking order: up or down.
    CHECK(rows.front().value == (down ? 1.60 : 1.45));
    CHECK(rows.back().value == (down ? 1.45 : 1.60));
    double first_two = 1e9;
    for (const Row& row : rows) {
      CAPTURE(row.value, row.cls, row.period);
      if (row.cls != "periodic") {  // at the flip itself convergence is too slow to repeat
        CHECK(std::fabs(row.value - pd) / pd < 0.005);
        continue;
      }
      const double phase = std::stod(row.phase);
      CHECK(phase >= 0);
      CHECK(phase < 2 * std::numbers::pi);
      CHECK(std::stod(row.velocity) < 0);  // relative velocity before the impact: approaching
      CHECK(row.foot == "0");
      CHECK(row.period == (row.value < pd ? 1 : 2));
      if (row.period == 2) first_two = std::min(first_two, row.value);
    }
    CHECK(std::fabs(first_two - pd) / pd < 0.005);
  }
}

TEST_CASE("orbit writes one row with empty fields for a resting step", "[cli][orbit]") {
  // Gamma < 1: a ball dropped gently ends resting on the table.
  const std::string out = scratch_dir() + "/orbit_rest.csv";
  auto r = run_cli("orbit --set model.kind=table --set init.height=1e-9 --vary table.gamma=0.2:0.6:3 --out " + out);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string text = without_comments(slurp(out));
  CHECK(text == "value,class,period,cycles,phase,velocity,foot\n0.2,resting,0,0,,,\n0.4,resting,0,0,,,\n0.6,resting,0,0,,,\n");
}

TEST_CASE("orbit CSV starts with what made it: version, vary=KEY, command, non-default keys, run options",
          "[cli][orbit][provenance]") {
  const std::string dir = scratch_dir();
  const std::string out = dir + "/orbit_prov.csv", section = dir + "/orbit_prov_section.csv";
  auto r = run_cli_device("orbit --set model.kind=table --set init.height=1e-9 --vary table.gamma=0.2:0.6:3 --transient 10 "
                   "--out " + out + " --section " + section);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  for (const std::string& text : {slurp(out), slurp(section)}) {
    CHECK(text.rfind("# gallop orbit", 0) == 0);
    CHECK(text.find(" version=") < text.find('\n'));
    CHECK(text.find("\n# vary=table.gamma from=0.2 to=0.6 steps=3 direction=up\n") != std::string::npos);
    CHECK(text.find("\n# command: ") != std::string::npos);
    CHECK(text.find(" orbit --set model.kind=table --set init.height=1e-9 --vary table.gamma=0.2:0.6:3") != std::string::npos);
    CHECK(text.find("\n# non_default: model.kind=table init.height=1e-09\n") != std::string::npos);
    CHECK(text.find("\n# run: impacts=64 max_events=0 max_periods=0 small_angle_limit=0.1 transient=10\n") != std::string::npos);
  }
}

TEST_CASE("orbit writes out_of_model in the class column where the pitch passed the small-angle bound", "[cli][orbit][pitch]") {
  // From a low-drive orbit with tiny pitch (periodic) up to the nominal 30 V, where the
  // pitching body spins far past the small-angle model.
  const std::string out = scratch_dir() + "/orbit_pitch.csv";
  const std::string args = "orbit --set model.pitch=true --set contact.restitution=0.3 --set drive.voltage=0.004 "
                           "--transient 300 --impacts 100 --vary drive.voltage=0.004:30:2 --out " + out;
  auto r = run_cli(args);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto rows = read_rows(slurp(out), nullptr);
  std::map<double, std::string> cls;
  for (const Row& row : rows) {
    cls[row.value] = row.cls;
    if (row.cls == "out_of_model") {
      CHECK(row.period == 0);
      CHECK(row.cycles == 0);
      CHECK_FALSE(row.phase.empty());  // the small-angle equations' section is still written
    }
  }
  CHECK(cls[0.004] == "periodic");
  CHECK(cls[30] == "out_of_model");
  // --small-angle-limit is the bound: below the low-drive orbit's pitch, both steps are out.
  auto t = run_cli(args + " --small-angle-limit 1e-9");
  REQUIRE(t.exit_code == 0);
  for (const Row& row : read_rows(slurp(out), nullptr)) CHECK(row.cls == "out_of_model");
  auto bad = run_cli(args + " --small-angle-limit -1");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--small-angle-limit") != std::string::npos);
}

TEST_CASE("orbit rejects bad input with exit code 2 naming the culprit", "[cli][orbit][input]") {
  const std::string dir = scratch_dir();
  const std::string keep = dir + "/orbit_keep.csv";
  struct Case {
    std::string args, culprit;
  };
  const std::vector<Case> cases = {
      {"--vary table.gamma", "--vary"},
      {"--vary table.gamma=1:2", "--vary"},
      {"--vary table.gamma=1:2:3:4", "--vary"},
      {"--vary =1:2:3", "--vary"},
      {"--vary table.gamma=a:2:3", "table.gamma"},
      {"--vary table.gamma=1:2:x", "table.gamma"},
      {"--vary table.gamma=1:2:2.5", "table.gamma"},
      {"--vary table.gamma=1:2:0", "table.gamma"},
      {"--vary table.gamma=1:2:-4", "table.gamma"},
      {"--vary table.gamma=1:2:1000001", "table.gamma"},
      {"--vary table.gamma=1:2:99999999999999999999999", "table.gamma"},
      {"--vary table.gama=1:2:3", "table.gama"},
      {"--vary model.kind=1:2:3", "model.kind"},
      {"--vary feet.positions=0.001:0.002:3", "feet.positions"},
      {"--vary contact.restitution=0.5:1.5:3", "contact.restitution"},
      {"--vary table.gamma=-1:2:3", "table.gamma"},
      {"--vary table.gamma=1:2:3 --set contact.restitution=2", "contact.restitution"},
      {"--vary table.gamma=1:2:3 --impacts 0", "--impacts"},
      {"--vary table.gamma=1:2:3 --transient -1", "--transient"},
  };
  for (const auto& c : cases) {
    write_file(keep, "precious\n");
    const std::string args = "orbit --set model.kind=table " + c.args + " --out " + keep;
    INFO(args);
    auto r = run_cli(args);
    CHECK(r.exit_code == 2);
    CHECK(count_lines(r.err) == 1);
    CHECK(r.err.find(c.culprit) != std::string::npos);
    CHECK(r.out.empty());
    CHECK(slurp(keep) == "precious\n");
  }
  // Missing options and unwritable outputs.
  for (const std::string& args : {std::string("orbit --set model.kind=table --out ") + keep,
                                  std::string("orbit --set model.kind=table --vary table.gamma=1:2:3")}) {
    INFO(args);
    auto r = run_cli(args);
    CHECK(r.exit_code == 2);
    CHECK(count_lines(r.err) == 1);
    CHECK(slurp(keep) == "precious\n");
  }
  for (const std::string& path : {dir + "/no/such/dir/o.csv", dir}) {
    INFO(path);
    auto r = run_cli("orbit --set model.kind=table --vary table.gamma=1:2:3 --out " + path);
    CHECK(r.exit_code == 2);
    CHECK(count_lines(r.err) == 1);
    CHECK(r.err.find("--out") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir + "/no"));
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    CHECK(entry.path().string().find(".tmp.") == std::string::npos);
}

TEST_CASE("orbit cli: --events and --section log every step, value first", "[orbit][cli]") {
  const std::string dir = scratch_dir();
  const std::string out = dir + "/orbit_ev.csv", events = dir + "/orbit_ev_events.csv",
                    section = dir + "/orbit_ev_section.csv";
  auto r = run_cli("orbit" + table + " --vary table.gamma=1.45:1.5:3 --transient 50 --impacts 8 --out " + out +
                   " --events " + events + " --section " + section);
  REQUIRE(r.exit_code == 0);
  const std::string ev = without_comments(slurp(events)), sec = without_comments(slurp(section)),
                    diagram = without_comments(slurp(out));
  CHECK(ev.rfind("value,time_s,cycle,phase,foot,kind,velocity_before,velocity_after,height,velocity,pitch,pitch_rate\n", 0) == 0);
  CHECK(sec.rfind("value,cycle,phase,velocity,foot,kind\n", 0) == 0);
  // Period-1 impacts only (no lift-offs): one section row per diagram row, 3 steps x 8.
  CHECK(count_lines(sec) == 1 + 24);
  CHECK(count_lines(diagram) == 1 + 24);
  // Every event of every step, transient included: 3 x (50 + 8) impacts at least.
  CHECK(count_lines(ev) >= 1 + 3 * 58);
  for (const char* v : {"\n1.45,", "\n1.475,", "\n1.5,"}) {
    CHECK(ev.find(v) != std::string::npos);
    CHECK(sec.find(v) != std::string::npos);
  }
}
