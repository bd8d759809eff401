// The run options declared once (analysis/run_option_table.hpp): every simulating
// command registers, checks and documents them from the table, a study's [run] parses
// them from it, docs/usage.md lists them as it says; and the one range parser of --vary,
// --grid and --range says the same thing for the same mistake on every command.
#include "catch_compat.hpp"

#include <cmath>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "cli_runner.hpp"
#include "gallop/analysis/run_option_table.hpp"
#include "gallop/design/decimal_text.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/sweep/study.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

const std::vector<std::string> simulating_commands = {"simulate", "orbit", "basins", "continue"};

// The help line of `flag` in `help` (its description joined when CLI11 wraps it onto
// the next line), with the default value (`=200`) cut out of the name column.
std::string help_line(const std::string& help, const std::string& flag) {
  std::istringstream in(help);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("  " + flag + " ", 0) != 0) continue;
    std::string next;
    const std::size_t name_end = line.find("  ", 2 + flag.size());
    if (name_end == std::string::npos && std::getline(in, next)) line += " " + next;
    line = std::regex_replace(line, std::regex("=\\S+"), "", std::regex_constants::format_first_only);
    return std::regex_replace(line, std::regex("\\s+"), " ");
  }
  return "";
}

std::string one_past(const RunOption& o, bool above) {
  if (o.type == RunOption::Type::count)  // -1 is an automatic count's "auto"
    return std::to_string(above ? o.max_count + 1 : o.min_count - 1 - (o.automatic && o.min_count == 0));
  return above ? (std::isinf(o.max_real) ? "inf" : "1.0000001") : "0";
}

}  // namespace

TEST_CASE("run options: simulate, orbit, basins and continue print the same help line for each", "[cli][run_options]") {
  std::map<std::string, std::string> first;  // flag -> the first command's line
  for (const std::string& cmd : simulating_commands) {
    auto r = run_cli(cmd + " --help");
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("RUN (") != std::string::npos);
    for (const RunOption& o : run_options()) {
      if (!o.flag) continue;
      INFO(cmd << " " << o.flag);
      const std::string line = help_line(r.out, o.flag);
      REQUIRE_FALSE(line.empty());
      CHECK(line.find(std::string(o.flag) + " " + o.value_name) != std::string::npos);
      CHECK(line.find(o.help) != std::string::npos);
      CHECK(line.find(o.limits()) != std::string::npos);
      auto [it, fresh] = first.emplace(o.flag, line);
      if (!fresh) CHECK(line == it->second);
    }
  }
  // The study-only options are not command-line options.
  auto r = run_cli("simulate --help");
  for (const RunOption& o : run_options())
    if (!o.flag) CHECK(r.out.find(std::string("--") + o.name) == std::string::npos);
  // sweep's help lists a study's [run] fields from the same table: default, help, limits.
  r = run_cli("sweep --help");
  REQUIRE(r.exit_code == 0);
  const SimulateOptions defaults;
  for (const RunOption& o : run_options()) {
    INFO(o.name);
    const std::size_t at = r.out.find("\n  " + std::string(o.name) + " = " + o.text(defaults) + " ");
    REQUIRE(at != std::string::npos);
    const std::string line = r.out.substr(at + 1, r.out.find('\n', at + 1) - at - 1);
    CHECK(line.find(std::string(o.help) + "; " + o.limits()) != std::string::npos);
  }
}

TEST_CASE("run options: each limit is taken at both ends and refused one past, on the command line and in [run]",
          "[cli][run_options][input]") {
  const std::string quick = "simulate --set model.kind=table --set table.gamma=2";
  // Bounds that keep an accepted run short whatever the option under test asks for.
  const std::map<std::string, std::string> bounds = {
      {"--transient", "0"}, {"--impacts", "1"}, {"--max-events", "10"}, {"--max-periods", "10"}};
  const std::string one_axis = "axes = [{key = \"drive.voltage\", values = [30]}]\n";
  for (const RunOption& o : run_options()) {
    INFO(o.name);
    // A study's [run]: both ends parse and reach the options, one past each is refused
    // at the field's line with the table's limits.
    for (bool high : {false, true}) {
      std::string end;
      if (o.type == RunOption::Type::count) end = std::to_string(high ? o.max_count : o.min_count);
      else end = high ? (std::isinf(o.max_real) ? "1e300" : "1.0") : "1e-300";
      const Study s = parse_study(one_axis + "[run]\n" + o.name + " = " + end + "\n", "s.toml");
      if (o.type == RunOption::Type::count) CHECK(o.get_count(s.run.simulate) == std::stoll(end));
      else CHECK(o.get_real(s.run.simulate) == std::stod(end));
      try {
        parse_study(one_axis + "[run]\n" + o.name + " = " + one_past(o, high) + "\n", "s.toml");
        FAIL("accepted " << one_past(o, high));
      } catch (const InputError& e) {
        CHECK(e.culprit() == std::string("s.toml:3: run.") + o.name);
        CHECK(e.reason().find(o.limits()) != std::string::npos);
      }
    }
    if (!o.flag) continue;
    // The command line: the same limits, named by the flag.
    for (bool high : {false, true}) {
      std::map<std::string, std::string> args = bounds;
      if (o.type == RunOption::Type::count) args[o.flag] = std::to_string(high ? o.max_count : o.min_count);
      else args[o.flag] = high ? (std::isinf(o.max_real) ? "1e300" : shortest_decimal(o.max_real)) : "1e-300";
      std::string line = quick;
      for (const auto& [flag, value] : args) line += " " + flag + " " + value;
      INFO(line);
      CHECK(run_cli(line).exit_code == 0);
      args[o.flag] = one_past(o, high);
      line = quick;
      for (const auto& [flag, value] : args) line += " " + flag + " " + value;
      auto r = run_cli(line);
      INFO(r.err);
      CHECK(r.exit_code == 2);
      CHECK(count_lines(r.err) == 1);
      CHECK(r.err.rfind(std::string("gallop: ") + o.flag + ": ", 0) == 0);
      CHECK(r.err.find(o.limits()) != std::string::npos);
    }
  }
}

TEST_CASE("ranges: one parser, one message for the same mistake on every command", "[cli][input][range]") {
  const std::string dir = scratch_dir();
  const std::string out = " --out " + dir + "/range.csv";
  const std::string orbit = "orbit --set model.kind=table" + out + " --vary ";
  const std::string basins = "basins --set model.kind=table --grid init.phase=0:1:2" + out + " --vary ";
  const std::string cont = "continue --set model.kind=table" + out + " --vary ";
  auto error = [](const std::string& args) {
    auto r = run_cli(args);
    INFO(args << "\n" << r.err);
    CHECK(r.exit_code == 2);
    CHECK(count_lines(r.err) == 1);
    return r.err;
  };
  // KEY=FROM:TO:STEPS of orbit and basins: the same words, naming STEPS.
  for (std::string steps : {"+0", "0", "-4", "1000001", "99999999999999999999999"}) {
    const std::string e = error(orbit + "table.gamma=1:2:" + steps);
    CHECK(e == "gallop: --vary table.gamma: STEPS " + steps + " is out of range: must be in [1, 1000000]\n");
    CHECK(error(basins + "table.gamma=1:2:" + steps) == e);
  }
  CHECK(error(orbit + "table.gamma=1:2:2.5") == "gallop: --vary table.gamma: STEPS '2.5' is not an integer\n");
  CHECK(error(basins + "table.gamma=1:2:2.5") == error(orbit + "table.gamma=1:2:2.5"));
  // A number that is not finite: the same on all three, naming the part.
  for (std::string from : {"a", "nan", "inf", "+", ""}) {
    const std::string e = error(orbit + "table.gamma=" + from + ":2:3");
    CHECK(e == "gallop: --vary table.gamma: FROM '" + from + "' is not a finite number\n");
    CHECK(error(basins + "table.gamma=" + from + ":2:3") == e);
    CHECK(error(cont + "table.gamma=" + from + ":2") == e);
  }
  CHECK(error(cont + "table.gamma=1:x") == "gallop: --vary table.gamma: TO 'x' is not a finite number\n");
  // --grid names its count N, with its own limit; --range has none.
  CHECK(error("basins --grid init.phase=0:1:+0" + out) ==
        "gallop: --grid init.phase: N +0 is out of range: must be in [1, 10000000]\n");
  CHECK(error("basins --grid init.phase=0:1:x" + out) == "gallop: --grid init.phase: N 'x' is not an integer\n");
  CHECK(error("basins --samples 4 --range init.phase=0:y" + out) ==
        "gallop: --range init.phase: TO 'y' is not a finite number\n");
  // The shape: the option and the form it takes.
  CHECK(error(orbit + "table.gamma=1:2") ==
        "gallop: --vary: 'table.gamma=1:2' is not KEY=FROM:TO:STEPS (e.g. table.gamma=1:2:101)\n");
  CHECK(error(cont + "table.gamma=1:2:3") ==
        "gallop: --vary: 'table.gamma=1:2:3' is not KEY=FROM:TO (e.g. table.gamma=1.2:1.8)\n");
  CHECK(error("basins --samples 4 --range init.phase=0:1:2" + out).find("is not KEY=FROM:TO (") != std::string::npos);
  CHECK(error("basins --grid init.phase=0:1" + out).find("is not KEY=FROM:TO:N (") != std::string::npos);
  // A '+' is taken wherever a number or count is.
  CHECK(run_cli("orbit --set model.kind=table --vary table.gamma=+1.5:+1.6:+2 --transient 5 --impacts 5" + out)
            .exit_code == 0);
}

TEST_CASE("docs/usage.md: the RUN options and the commands that take them are the table's", "[cli][run_options][docs]") {
  const std::string readme = slurp(std::string(GALLOP_SOURCE_DIR) + "/docs/usage.md");
  // The commands block: the commands whose synopsis has [RUN].
  std::set<std::string> with_run;
  const std::regex synopsis("\ngallop (\\w+) +\\[DESIGN\\] \\[RUN\\]");
  for (auto it = std::sregex_iterator(readme.begin(), readme.end(), synopsis); it != std::sregex_iterator(); ++it)
    with_run.insert((*it)[1]);
  CHECK(with_run == std::set<std::string>(simulating_commands.begin(), simulating_commands.end()));
  // The RUN: paragraph names exactly the table's command-line options, each with its value name.
  const std::size_t at = readme.find("\nRUN:");
  REQUIRE(at != std::string::npos);
  std::size_t end = at + 1;
  while (true) {
    end = readme.find('\n', end);
    if (end == std::string::npos || readme.compare(end + 1, 2, "  ") != 0) break;
    ++end;
  }
  const std::string run = readme.substr(at, end - at);
  std::set<std::string> flags, listed;
  for (const RunOption& o : run_options())
    if (o.flag) {
      flags.insert(o.flag);
      CHECK(run.find(std::string(o.flag) + " " + o.value_name) != std::string::npos);
    }
  const std::regex flag("--[a-z-]+");
  for (auto it = std::sregex_iterator(run.begin(), run.end(), flag); it != std::sregex_iterator(); ++it)
    listed.insert(it->str());
  CHECK(listed == flags);
  for (const std::string& cmd : simulating_commands) CHECK(run.find(cmd) != std::string::npos);
  // And studies/quickstart.toml documents every [run] field.
  const std::string quickstart = slurp(std::string(GALLOP_SOURCE_DIR) + "/studies/quickstart.toml");
  for (const RunOption& o : run_options()) CHECK(quickstart.find(std::string("#   ") + o.name + " = ") != std::string::npos);
}
