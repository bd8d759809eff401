// Signs of life off a terminal: progress lines every GALLOP_PROGRESS_INTERVAL seconds
// and a closing summary on standard error for sweep (progress for orbit); --quiet
// silences them; nothing of it reaches the output files.
#include "catch_compat.hpp"
#include <sys/wait.h>

#include <cstdlib>
#include <regex>

#include "cli_runner.hpp"

using namespace gallop::test;

namespace {

// gallop with GALLOP_PROGRESS_INTERVAL set (stderr a file: not a terminal).
CliResult run_with_interval(const std::string& interval, const std::string& args) {
  static int counter = 0;
  const std::string base = scratch_dir() + "/progress" + std::to_string(counter++);
  const std::string cmd = "GALLOP_PROGRESS_INTERVAL=" + interval + " " + GALLOP_BINARY + " " + with_paper1(args) + " >" + base +
                          ".out 2>" + base + ".err </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  return r;
}

const char* study = R"(
base = "thesis_paper1"
axes = [ {key = "table.gamma", from = 1.2, to = 3.8, steps = 40},
         {key = "contact.restitution", values = [0.3, 0.5]} ]
[fixed]
model.kind = "table"
[run]
transient = 1000
impacts = 200
)";

}  // namespace

TEST_CASE("progress: off a terminal a sweep prints progress lines and a closing summary, --quiet nothing",
          "[progress][sweep][cli]") {
  const std::string dir = scratch_dir();
  write_file(dir + "/progress_study.toml", study);
  auto r = run_with_interval("0.001", "sweep " + dir + "/progress_study.toml --threads 1 --out " + dir + "/p1.csv");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  // At least one progress line: done / total, rate, time left.
  const std::regex line(R"(gallop sweep: \d+ / 80 points \(\d+\.\d%\)  \S+ points/s  \d+:\d\d:\d\d left, \d+:\d\d:\d\d elapsed\n)");
  CHECK(std::regex_search(r.err, line));
  // The summary: points, wall time, every class's share (they add up), unsettled with its hint.
  const std::regex summary(R"(gallop sweep: 80 points \(80 computed\) in \d+\.\d s wall time on 1 thread: .*periodic \d+\.\d%)");
  CHECK(std::regex_search(r.err, summary));
  // Unsettled points come with what to raise: per reason (the CSV's unsettled_reason), or
  // one generic hint when no reason was recorded.
  if (r.err.find(" unsettled ") != std::string::npos)
    CHECK((std::regex_search(r.err, std::regex(R"(gallop sweep:   [a-z_]+ \d+ \([^\n]*raise)")) ||
           r.err.find("raise [run] transient and impacts") != std::string::npos));
  CHECK(r.err.find("gallop: wrote " + dir + "/p1.csv\n") != std::string::npos);

  auto q = run_with_interval("0.001", "sweep " + dir + "/progress_study.toml --threads 2 --quiet --out " + dir + "/p2.csv");
  REQUIRE(q.exit_code == 0);
  CHECK(q.err.empty());
  CHECK(slurp(dir + "/p2.csv") == slurp(dir + "/p1.csv"));  // progress never reaches the CSV
}

TEST_CASE("progress: orbit prints progress lines off a terminal, --quiet silences them", "[progress][orbit][cli]") {
  const std::string dir = scratch_dir();
  const std::string args = "orbit --set model.kind=table --set contact.restitution=0.5 --vary table.gamma=1.45:3.75:60 "
                           "--transient 1000 --out " + dir + "/po.csv";
  auto r = run_with_interval("0.001", args);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(std::regex_search(r.err, std::regex(R"(gallop orbit: \d+ / 60 steps \(\d+\.\d%\)  \S+ steps/s  \S+ left)")));
  auto q = run_with_interval("0.001", args + " --quiet");
  REQUIRE(q.exit_code == 0);
  CHECK(q.err.empty());
}

TEST_CASE("progress: a GALLOP_PROGRESS_INTERVAL that is not a positive number is refused, naming it",
          "[progress][input]") {
  auto r = run_with_interval("ten", "orbit --set model.kind=table --vary table.gamma=1.2:1.3:2 --out " + scratch_dir() +
                                        "/bad_interval.csv");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("GALLOP_PROGRESS_INTERVAL=ten") != std::string::npos);
}
