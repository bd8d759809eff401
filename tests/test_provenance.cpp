// Every output says what made it: the gallop version, the command, the non-default
// design keys and the run options (a `provenance` object in JSON, `#` lines in CSV).
#include "catch_compat.hpp"
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

using namespace gallop::test;

namespace {

std::string version_of_binary() {
  auto r = run_cli("--version");
  REQUIRE(r.exit_code == 0);
  std::string v = r.out;
  REQUIRE(v.rfind("gallop ", 0) == 0);
  v = v.substr(7);
  while (!v.empty() && (v.back() == '\n' || v.back() == '\r')) v.pop_back();
  REQUIRE(!v.empty());
  return v;
}

void check_provenance(const nlohmann::json& p, const std::string& subcommand) {
  INFO(p.dump());
  REQUIRE(p.is_object());
  CHECK(p["version"] == version_of_binary());
  REQUIRE(p["command"].is_array());
  REQUIRE(p["command"].size() >= 2);
  CHECK(p["command"][1] == subcommand);
  CHECK(p["non_default"].is_object());
  CHECK(p["run"].is_object());
}

}  // namespace

TEST_CASE("provenance: the version is git describe at build time, else the project version", "[provenance]") {
  const std::string v = version_of_binary();
  CHECK(v.find(' ') == std::string::npos);
  // Without git (a tarball: no .git), the build stamps the project version.
  const std::string dir = scratch_dir() + "/no_git";
  std::filesystem::create_directories(dir);
  const std::string out = dir + "/version.cpp";
  const std::string cmd = std::string(GALLOP_CMAKE_COMMAND) + " -DSOURCE_DIR=" + dir + " -DOUT=" + out +
                          " -DPROJECT_VERSION=9.8.7 -DTEMPLATE=" + GALLOP_SOURCE_DIR +
                          "/src/cli/version.cpp.in -P " + GALLOP_SOURCE_DIR + "/cmake/gallop_version.cmake >/dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  CHECK(slurp(out).find("return \"9.8.7\";") != std::string::npos);
}

TEST_CASE("provenance: simulate --json, modes --json and params --json carry a provenance object", "[provenance][cli]") {
  auto sim = run_cli_device("simulate --set model.kind=table --set table.gamma=1.4 --set contact.restitution=0.5 "
                     "--transient 20 --impacts 20 --json");
  INFO(sim.err);
  REQUIRE(sim.exit_code == 0);
  const auto j = nlohmann::json::parse(sim.out);
  check_provenance(j["provenance"], "simulate");
  CHECK(j["provenance"]["non_default"] ==
        nlohmann::json({{"model.kind", "table"}, {"table.gamma", "1.4"}, {"contact.restitution", "0.5"}}));
  CHECK(j["provenance"]["run"]["transient"] == 20);
  CHECK(j["provenance"]["run"]["impacts"] == 20);
  CHECK(j["provenance"]["run"]["small_angle_limit"] == 0.1);
  CHECK(j["provenance"]["command"].back() == "--json");
  CHECK(j.contains("class"));  // the existing fields stay

  auto modes = run_cli_device("modes --set drive.voltage=10 --json");
  REQUIRE(modes.exit_code == 0);
  const auto m = nlohmann::json::parse(modes.out);
  check_provenance(m["provenance"], "modes");
  CHECK(m["provenance"]["non_default"] == nlohmann::json({{"drive.voltage", "10"}}));
  CHECK(m.contains("modes"));

  auto params = run_cli("params --json");
  REQUIRE(params.exit_code == 0);
  const auto p = nlohmann::json::parse(params.out);
  check_provenance(p["provenance"], "params");
  CHECK(p["provenance"]["non_default"].empty());
}

TEST_CASE("provenance: simulate's section and events CSVs start with # lines saying what made them",
          "[provenance][cli]") {
  const std::string dir = scratch_dir();
  const std::string section = dir + "/prov_section.csv", events = dir + "/prov_events.csv";
  auto r = run_cli_device("simulate --set model.kind=table --set table.gamma=1.4 --set contact.restitution=0.5 "
                   "--transient 20 --impacts 20 --section " + section + " --events " + events);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string v = version_of_binary();
  for (const auto& [path, what, header] :
       {std::tuple<std::string, std::string, std::string>{section, "section", "cycle,phase,velocity,foot,kind\n"},
        {events, "events", "time_s,cycle,phase,foot,kind,"}}) {
    const std::string text = slurp(path);
    INFO(text.substr(0, 600));
    CHECK(text.rfind("# gallop simulate " + what + " version=" + v + "\n", 0) == 0);
    CHECK(text.find("\n# command: ") != std::string::npos);
    CHECK(text.find(" simulate --set model.kind=table --set table.gamma=1.4") != std::string::npos);
    CHECK(text.find("\n# non_default: model.kind=table table.gamma=1.4 contact.restitution=0.5\n") != std::string::npos);
    CHECK(text.find("\n# run: impacts=20 max_events=0 max_periods=0 small_angle_limit=0.1 transient=20\n") !=
          std::string::npos);
    CHECK(without_comments(text).rfind(header, 0) == 0);
  }
}

TEST_CASE("provenance: a sweep CSV records version, study, fixed keys and run options, the same for any split",
          "[provenance][sweep]") {
  const std::string dir = scratch_dir();
  write_file(dir + "/prov_study.toml", R"(
description = "provenance probe"
base = "thesis_paper1"
axes = [ {key = "table.gamma", from = 1.2, to = 1.8, steps = 4},
         {key = "contact.restitution", values = [0.3, 0.5]} ]
[fixed]
model.kind = "table"
table.frequency = 30000
init.height = 1e-9
[run]
transient = 30
impacts = 20
)");
  const std::string whole = dir + "/prov_whole.csv";
  auto r = run_cli("sweep " + dir + "/prov_study.toml --threads 1 --out " + whole);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string text = slurp(whole);
  INFO(text.substr(0, 800));
  CHECK(text.rfind("# gallop sweep format=8 points=8 shard=1/1 fingerprint=", 0) == 0);
  CHECK(text.find("\n# version=" + version_of_binary() + "\n") != std::string::npos);
  CHECK(text.find("\n# study=prov_study.toml fingerprint=") != std::string::npos);
  CHECK(text.find("\n# description: provenance probe\n") != std::string::npos);
  // Every [fixed] key, table.frequency too although 30000 is its default, and the Paper I
  // base's keys that differ from the tool's default design.
  CHECK(text.find("\n# fixed: model.kind=table table.frequency=30000 damping.zeta=0.001 damping.added_zeta=0 "
                  "contact.model=rigid init.height=1e-09\n") != std::string::npos);
  CHECK(text.find("\n# run: transient=30 impacts=20 max_events=0 max_periods=0 max_period=64 repeats=3 "
                  "phase_tolerance=1e-06 velocity_tolerance=1e-06 small_angle_limit=0.1\n") != std::string::npos);
  CHECK(text.find("--threads") == std::string::npos);  // nothing that differs between runs of one study
  CHECK(text.find("shard=", text.find('\n')) == std::string::npos);  // only the first line names the shard
  // Two shards on two threads, merged: the same bytes, provenance included.
  std::string merge = "merge";
  for (int k = 1; k <= 2; ++k) {
    const std::string part = dir + "/prov_part" + std::to_string(k) + ".csv";
    REQUIRE(run_cli("sweep " + dir + "/prov_study.toml --threads 2 --shard " + std::to_string(k) + "/2 --out " + part)
                .exit_code == 0);
    merge += " " + part;
  }
  REQUIRE(run_cli(merge + " --out " + dir + "/prov_merged.csv").exit_code == 0);
  CHECK(slurp(dir + "/prov_merged.csv") == text);
}

TEST_CASE("provenance: a partial written before provenance lines existed still resumes", "[provenance][sweep]") {
  const std::string dir = scratch_dir();
  write_file(dir + "/old_study.toml", R"(
base = "thesis_paper1"
axes = [ {key = "table.gamma", from = 1.2, to = 1.8, steps = 4} ]
[fixed]
model.kind = "table"
[run]
transient = 30
impacts = 20
)");
  const std::string whole = dir + "/old_whole.csv";
  REQUIRE(run_cli("sweep " + dir + "/old_study.toml --out " + whole).exit_code == 0);
  const std::string text = slurp(whole);
  // The old layout: the first line, the header, then rows (here two of four).
  const std::string first = text.substr(0, text.find('\n') + 1);
  const std::string body = without_comments(text);
  std::string old_partial = first;
  std::size_t at = 0;
  for (int line = 0; line < 3; ++line) at = body.find('\n', at) + 1;
  old_partial += body.substr(0, at);
  const std::string out = dir + "/old_resumed.csv";
  write_file(out + ".partial", old_partial);
  auto r = run_cli("sweep " + dir + "/old_study.toml --resume --out " + out);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(slurp(out) == first + body);  // the rows of an uninterrupted run, the old preamble kept
}
