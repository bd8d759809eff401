// Documented ranges work at both ends and are refused one past, and input that cannot
// mean what it says is refused: one line naming the key, option or file, exit code 2,
// no output file (issue 30's input items).
#include "catch_compat.hpp"

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/design_toml.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/sweep/basins.hpp"
#include "gallop/sweep/study.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

// A refusal: exit 2, one line, starting "gallop: " + `culprit` and saying `says`.
void refused(const CliResult& r, const std::string& culprit, const std::string& says) {
  INFO(r.err);
  CHECK(r.exit_code == 2);
  CHECK(count_lines(r.err) == 1);
  CHECK(r.err.rfind("gallop: " + culprit, 0) == 0);
  CHECK(r.err.find(says) != std::string::npos);
}

// A crawler orbit that is periodic at rest release (results/known_stable_points.csv), so
// continue starts without --orbit.
const std::string periodic = " --set contact.restitution=0.3 --set drive.voltage=0.006 --transient 300 --impacts 100";

BasinSpec census_of(std::int64_t samples) {
  BasinSpec s;
  s.random = true;
  s.samples = samples;
  return s;
}

std::string culprit_of_study(const std::string& text) {
  try {
    check_grid(parse_study(text, "s.toml"), 1);
  } catch (const InputError& e) {
    return e.culprit() + ": " + e.reason();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("drive.frequency and table.frequency run at both ends of [1, 1e8] Hz and are refused past them",
          "[cli][input][limits]") {
  const std::string quick = " --transient 20 --impacts 20";
  // The nominal crawler has friction: its stick-slip resolution holds at 1 Hz too.
  for (const std::string f : {"1", "1e8"}) {
    INFO(f);
    CHECK(run_cli("simulate --set drive.frequency=" + f + quick).exit_code == 0);
    CHECK(run_cli("simulate --set model.pitch=true --set friction.coefficient=0.3 --set drive.frequency=" + f + quick)
              .exit_code == 0);
    CHECK(run_cli("simulate --set model.kind=table --set table.frequency=" + f + quick).exit_code == 0);
  }
  // 1e-3 Hz: a friction failure (exit 1); 1e-300: non-finite motion; 1e-20 on the table:
  // heights of 3e40 m.
  for (const std::string f : {"0.999", "1e-3", "1e-300", "1.0000001e8"}) {
    refused(run_cli("simulate --set drive.frequency=" + f), "drive.frequency: ", "must be in [1, 1e8] Hz");
    refused(run_cli("simulate --set model.kind=table --set table.frequency=" + f), "table.frequency: ",
            "must be in [1, 1e8] Hz");
  }
  refused(run_cli("simulate --set model.kind=table --set table.frequency=1e-20"), "table.frequency: ", "[1, 1e8] Hz");
  // A derived drive frequency is held to the same range.
  refused(run_cli("modes --set stator.thickness=1e-300"), "stator.thickness: ", "must be in [1, 1e8] Hz");
  // orbit and basins over it refuse before any work (they exited 1 and wrote nothing);
  // a study's grid point is refused instead of becoming a failed row.
  const std::string dir = scratch_dir() + "/limits";
  std::filesystem::create_directories(dir);
  refused(run_cli("orbit --vary drive.frequency=30507:1e-3:3 --out " + dir + "/o.csv"), "drive.frequency: ",
          "value 0.001 (step 3 of 3) is rejected");
  CHECK_FALSE(std::filesystem::exists(dir + "/o.csv"));
  write_file(dir + "/f.toml", "axes = [{key = \"drive.frequency\", values = [30507, 1e-3]}]\n[run]\ntransient = 10\n"
                              "impacts = 10\n[output]\ncsv = \"f.csv\"\n");
  refused(run_cli("sweep " + dir + "/f.toml --quiet"), dir + "/f.toml:1: drive.frequency: ", "[1, 1e8] Hz");
  CHECK_FALSE(std::filesystem::exists(dir + "/f.csv"));
}

TEST_CASE("continue checks both ends of --vary like orbit and basins, and refuses release keys",
          "[cli][input][limits][continuation]") {
  const std::string dir = scratch_dir() + "/limits_continue";
  std::filesystem::create_directories(dir);
  const std::string out = " --max-steps 5 --out " + dir + "/c.csv";
  // The far end's derived quantities: an amplitude beyond the stator, a drive beyond 1e8 Hz.
  // The message names the end, not a step: continue's --vary has none.
  auto r = run_cli("continue" + periodic + " --vary damping.zeta=1e-3:1e-12" + out);
  refused(r, "damping.zeta: ", "TO 1e-12 is rejected: damping.zeta=1e-12 gives foot 0 an amplitude");
  CHECK(r.err.find("step") == std::string::npos);
  refused(run_cli("continue" + periodic + " --vary stator.density=7850:1e-300" + out), "stator.density: ",
          "TO 1e-300 is rejected");
  refused(run_cli("continue" + periodic + " --vary drive.voltage=20000:0.006" + out), "drive.voltage: ",
          "FROM 20000 is rejected");
  // A release key moves only the start simulation's release (basins refuses them too).
  refused(run_cli("continue" + periodic + " --vary init.height=1.375e-5:0" + out), "--vary init.height: ",
          "release-state key");
  refused(run_cli("continue" + periodic + " --vary drive.voltage=0.006:0.007 --vary2 init.phase=0:1 --follow fold" + out),
          "--vary2 init.phase: ", "release-state key");
  CHECK_FALSE(std::filesystem::exists(dir + "/c.csv"));
}

TEST_CASE("integer options are read strictly: no clamping, no wrapping, no octal", "[cli][input][limits]") {
  const std::string dir = scratch_dir() + "/limits_integers";
  std::filesystem::create_directories(dir);
  const std::string table = "basins --set model.kind=table --set table.frequency=50 --set init.height=1e-3"
                            " --transient 10 --impacts 10 --range init.height=1e-3:2e-3 --samples 2 --out " + dir + "/b.csv";
  // A seed is what a study's seed is: 0 .. 2^63 - 1, both ends taken.
  for (const std::string seed : {"0", "9223372036854775807"}) {
    const auto r = run_cli(table + " --seed " + seed);
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(slurp(dir + "/b.csv").find("seed=" + seed + " ") != std::string::npos);
  }
  // -1 became 18446744073709551615, 99999999999999999999999 too.
  for (const std::string seed : {"-1", "9223372036854775808", "99999999999999999999999"})
    refused(run_cli(table + " --seed " + seed), "--seed: ", seed + " is out of range: must be in [0, 9223372036854775807]");
  refused(run_cli(table + " --seed 1.5"), "--seed: ", "'1.5' is not an integer");
  // A count beyond 64 bits was reported as 9223372036854775807.
  auto r = run_cli("simulate --transient 99999999999999999999");
  refused(r, "--transient: ", "99999999999999999999 is out of range: must be in [0, 1000000000]");
  refused(run_cli("simulate --max-events -99999999999999999999"), "--max-events: ", "-99999999999999999999 is out of range");
  refused(run_cli("simulate --impacts 1e3"), "--impacts: ", "'1e3' is not an integer");
  refused(run_cli("continue --vary drive.voltage=1:2 --max-steps 99999999999999999999 --out " + dir + "/c.csv"),
          "--max-steps: ", "must be in [2, 10000000]");
  refused(run_cli("continue --vary drive.voltage=1:2 --switch 13 --out " + dir + "/c.csv"), "--switch: ",
          "must be in [0, 12]");
  // 010 is ten (CLI11 read it as octal 8).
  r = run_cli("simulate --set model.kind=table --transient 010 --impacts 010 --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["provenance"]["run"]["transient"] == 10);
  CHECK(j["provenance"]["run"]["impacts"] == 10);
}

TEST_CASE("basins: the states of a --vary walk and a census's memory are limited, each limit one message",
          "[cli][input][limits][basins]") {
  const std::string dir = scratch_dir() + "/limits_basins";
  std::filesystem::create_directories(dir);
  const std::string out = " --out " + dir + "/b.csv";
  // 1e7 samples at each of 1e6 steps: 1e13 states (accepted before).
  refused(run_cli("basins --samples 10000000 --range init.height=2e-5:3e-5 --vary drive.voltage=1:2:1000000" + out),
          "--vary drive.voltage: ", "10000000000000 states, more than the limit 10000000000");
  // One state past the limit (1e6 steps x 10001 states).
  refused(run_cli("basins --samples 10001 --range init.height=2e-5:3e-5 --vary drive.voltage=1:2:1000000" + out),
          "--vary drive.voltage: ", "more than the limit 10000000000");
  // Every limit says its range the same way (STEPS and --samples said it two ways).
  refused(run_cli("basins --samples 10000001 --range init.height=2e-5:3e-5" + out), "--samples: ",
          "10000001 is out of range: must be in [1, 10000000]");
  refused(run_cli("basins --samples 10 --range init.height=2e-5:3e-5 --vary drive.voltage=1:2:10000000" + out),
          "--vary drive.voltage: ", "STEPS 10000000 is out of range: must be in [1, 1000000]");
  // A census's signatures (about 0.9 kB a state) must fit in what the process may use.
  CHECK(basin_census_bytes(census_of(10'000'000)) > 5e9);
  CHECK(basin_census_bytes(census_of(10'000'000)) < 2e10);
#if !defined(__SANITIZE_ADDRESS__)  // AddressSanitizer's shadow memory cannot start under ulimit -v
  const std::string limited = "ulimit -v 4000000 && " + gallop_binary() +
                              " basins --samples 10000000 --range init.height=2e-5:3e-5" + out + " 2>" + dir + "/err";
  const int status = std::system(limited.c_str());
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 2);
  const std::string err = slurp(dir + "/err");
  CHECK(err.rfind("gallop: --samples: 10000000 states hold about", 0) == 0);
  CHECK(err.find("more than half of the") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/b.csv"));
#endif
  // The table's one foot has no pitch: not "needs model.pitch=true", which may well be set.
  auto r = run_cli("basins --set model.kind=table --samples 2 --range init.pitch=0:0.01" + out);
  refused(r, "--range init.pitch: ", "the table's one foot has no pitch (model.kind=table)");
  refused(run_cli("basins --set model.kind=table --set model.pitch=true --samples 2 --range init.pitch=0:0.01" + out),
          "model.pitch: ", "needs model.kind=crawler");
}

TEST_CASE("model.pitch=true on the table is refused on every command, as a sweep refuses the axis",
          "[cli][input][limits]") {
  refused(run_cli("simulate --set model.kind=table --set model.pitch=true"), "model.pitch: ",
          "true needs model.kind=crawler");
  refused(run_cli("simulate --set model.pitch=true --set model.kind=table"), "model.pitch: ",
          "true needs model.kind=crawler");
  CHECK(run_cli("simulate --set model.kind=table --set model.pitch=false --transient 10 --impacts 10").exit_code == 0);
  CHECK(culprit_of_study("axes = [{key = \"table.gamma\", values = [1, 2]}]\n[fixed]\nmodel.kind = \"table\"\n"
                         "model.pitch = true\n")
            .rfind("s.toml:4: model.pitch: ", 0) == 0);
}

TEST_CASE("an axis over feet.height or table.tangential_gamma without friction is refused as dead",
          "[cli][input][limits][study]") {
  const std::string fixed_mu0 = "[fixed]\nfriction.coefficient = 0\n";
  CHECK(culprit_of_study("axes = [{key = \"feet.height\", values = [0, 1e-3]}]\n" + fixed_mu0)
            .rfind("s.toml:1: feet.height: this axis cannot change anything: feet.height enters only the friction", 0) == 0);
  CHECK(culprit_of_study("axes = [{key = \"table.tangential_gamma\", values = [0, 1]}]\n[fixed]\nmodel.kind = \"table\"\n"
                         "friction.coefficient = 0\n")
            .find("this axis cannot change anything") != std::string::npos);
  // Kept when friction.coefficient is an axis too, or mu > 0.
  CHECK(culprit_of_study("axes = [{key = \"feet.height\", values = [0, 1e-3]}, "
                         "{key = \"friction.coefficient\", values = [0, 0.3]}]\n") == "(accepted)");
  CHECK(culprit_of_study("axes = [{key = \"feet.height\", values = [0, 1e-3]}]\n[fixed]\nfriction.coefficient = 0.3\n") ==
        "(accepted)");
  refused(run_cli("orbit --set friction.coefficient=0 --vary feet.height=0:1e-3:2 --out " + scratch_dir() + "/fh.csv"),
          "feet.height: ", "varying it cannot change anything");
}

TEST_CASE("unknown tables are refused in --config and a study's [fixed], empty or deep", "[cli][input][limits]") {
  const std::string dir = scratch_dir() + "/limits_tables";
  std::filesystem::create_directories(dir);
  std::string deep = "[";
  for (int i = 0; i < 10000; ++i) deep += "a.";
  deep += "b]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[bogus]\n", "c.toml:1: bogus: unknown table"},
      {"[drive.bogus]\n", "c.toml:1: drive.bogus: unknown table"},
      {"bogus = {}\n", "c.toml:1: bogus: unknown table"},
      {"[drive]\nmode = 1\n[drive.voltage]\nx = 1\n", "c.toml:3: drive.voltage: is a key, not a table"},
      {"[drive.voltage]\n", "c.toml:1: drive.voltage: is a key, not a table"},
      {deep, "c.toml:1: a: unknown table"},
  };
  for (const auto& [text, says] : cases) {
    INFO(text.substr(0, 40));
    write_file(dir + "/c.toml", text);
    const auto r = run_cli("simulate --config " + dir + "/c.toml");
    refused(r, dir + "/", says);
  }
  // ... and in a study's [fixed] (the same parser).
  const std::string axis = "axes = [{key = \"drive.voltage\", values = [1, 2]}]\n";
  for (const std::string& fixed : {std::string("[fixed.bogus]\n"), std::string("[fixed.drive.bogus]\n"),
                                   std::string("[fixed]\nbogus = {}\n"), "[fixed." + deep.substr(1)}) {
    INFO(fixed.substr(0, 40));
    CHECK(culprit_of_study(axis + fixed).find(": unknown table") != std::string::npos);
  }
  // A known table, empty, sets nothing and is fine.
  write_file(dir + "/c.toml", "[drive]\n[contact]\nrestitution = 0.5\n");
  CHECK(run_cli("simulate --config " + dir + "/c.toml --transient 10 --impacts 10").exit_code == 0);
}

TEST_CASE("messages: a table defined twice is named as written, a study's [basins] names its fields",
          "[cli][input][limits]") {
  const std::string dir = scratch_dir() + "/limits_messages";
  std::filesystem::create_directories(dir);
  // toml++ says '"drdrive"' for ["drive"].
  for (const std::string header : {"[\"drive\"]", "[drive]", "[ 'drive' ]  # again"}) {
    write_file(dir + "/c.toml", "[drive]\nvoltage = 1\n" + header + "\nmode = 1\n");
    auto r = run_cli("simulate --config " + dir + "/c.toml");
    std::string name = header.substr(header.find_first_not_of("[ "));
    name = name.substr(0, name.find(']'));
    while (name.back() == ' ') name.pop_back();
    refused(r, dir + "/c.toml:3: ", "cannot redefine existing table '" + name + "'");
    CHECK(r.err.find("drdrive") == std::string::npos);
  }
  CHECK(toml_error_description("cannot redefine existing table 'drdrive'", "a = 1\n[\"drive\"]\n", 2) ==
        "cannot redefine existing table '\"drive\"'");
  CHECK(toml_error_description("expected ']'", "[drive\n", 1) == "expected ']'");
  // A study's [basins] is not the basins command: its errors name basins.ranges, not --range.
  const std::string head = "axes = [{key = \"drive.voltage\", values = [1, 2]}]\n[fixed]\nmodel.pitch = false\n";
  const std::string pitch = culprit_of_study(head + "[basins]\nsamples = 2\nranges = [{key = \"init.pitch\", from = 0, "
                                                    "to = 0.01}]\n");
  CHECK(pitch.find("basins.ranges init.pitch: ") != std::string::npos);
  CHECK(pitch.find("--range") == std::string::npos);
  const std::string buried = culprit_of_study(head + "[basins]\nsamples = 2\nranges = [{key = \"init.height\", from = 0, "
                                                     "to = 1e-9}]\n");
  CHECK(buried.find("basins.ranges: ") != std::string::npos);
  CHECK(buried.find("--range") == std::string::npos);
}

TEST_CASE("simulate's summary: no nan sliding share, no peak 0 N below a positive mean", "[cli][limits]") {
  // The nominal crawler bounces without ever sticking: a rigid impact is an impulse, so the
  // mean force is positive and there is no finite peak, and no persistent contact to slide in.
  auto r = run_cli("simulate");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("nan") == std::string::npos);
  CHECK(r.out.find("peak 0 N") == std::string::npos);
  CHECK(r.out.find(" N, impacts only  foot 1: mean ") != std::string::npos);
  CHECK(std::stod(r.out.substr(r.out.find("foot 0: mean ") + 13)) > 0);
  CHECK(r.out.find("sliding        foot 0: no persistent contact") != std::string::npos);
  // Frictionless feet: no sliding share to give.
  r = run_cli("simulate --set friction.coefficient=0");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("nan") == std::string::npos);
  CHECK(r.out.find("sliding        no friction (mu = 0)") != std::string::npos);
  // A sticking orbit has its peak: the weight it carries, at least its mean.
  r = run_cli("simulate --set drive.voltage=0.0005");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("impacts only") == std::string::npos);
  const std::size_t mean = r.out.find("foot 0: mean "), peak = r.out.find(", peak ", mean);
  REQUIRE(peak != std::string::npos);
  CHECK(std::stod(r.out.substr(peak + 7)) >= std::stod(r.out.substr(mean + 13)));
}
