// A sweep stops within a second of SIGINT/SIGTERM however long its points are, keeps a
// SIGINT it inherited as ignored, exits 3 when its finished map holds failed points, and
// takes --threads 0 as every core, as basins does (issue 30, items 2, 15, 16, 24).
// (Test names start with "sweep" for ctest -R sweep.)
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "catch_compat.hpp"
#include "cli_runner.hpp"

using namespace gallop::test;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::string stop_scratch(const std::string& name) {
  const std::string dir = scratch_dir() + "/sweep_stop";
  fs::create_directories(dir);
  return dir + "/" + name;
}

// `command` run by sh in the background; with exec the pid is gallop's own.
pid_t spawn_shell(const std::string& command, const std::string& base) {
  const std::string cmd = command + " >" + base + ".out 2>" + base + ".err </dev/null";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Waits until `path` holds at least `rows` data rows (and its header) while `pid` runs.
bool wait_for_rows(pid_t pid, const std::string& path, int rows) {
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < deadline) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    std::error_code ec;
    if (fs::exists(path, ec) && count_data_lines(slurp(path)) >= 1 + rows) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

// The exit status of `pid` (128 + N for a death by signal N), killing it after `limit`.
int wait_exit(pid_t pid, std::chrono::seconds limit) {
  const auto deadline = Clock::now() + limit;
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) != pid) {
    if (Clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Each point a census of many release states (seconds to minutes on one thread).
const char* slow_points = "base = \"thesis_paper1\"\naxes = [ {key = \"table.gamma\", values = [2, 2.5]} ]\n[fixed]\nmodel.kind = \"table\"\n"
                          "init.height = 1e-7\n[run]\ntransient = 50\nimpacts = 50\n[basins]\nsamples = 100000\n"
                          "seed = 1\nranges = [{key = \"init.velocity\", from = 0.05, to = 0.3}]\n";
// Forty points of a few hundredths of a second each.
const char* many_points = "base = \"thesis_paper1\"\naxes = [ {key = \"table.gamma\", from = 2, to = 3, steps = 40} ]\n[fixed]\n"
                          "model.kind = \"table\"\ninit.height = 1e-7\n[run]\ntransient = 50\nimpacts = 50\n[basins]\n"
                          "samples = 300\nseed = 1\nranges = [{key = \"init.velocity\", from = 0.05, to = 0.3}]\n";

const std::string& many_points_reference() {
  static const std::string csv = [] {
    write_file(stop_scratch("many.toml"), many_points);
    const std::string out = stop_scratch("many_reference.csv");
    REQUIRE(run_cli("sweep " + stop_scratch("many.toml") + " --quiet --out " + out).exit_code == 0);
    return slurp(out);
  }();
  return csv;
}

}  // namespace

TEST_CASE("sweep cli: SIGTERM or SIGINT stops a sweep inside a long point within a second, resumably",
          "[sweep][cli][signal]") {
  write_file(stop_scratch("slow.toml"), slow_points);
  for (const int sig : {SIGTERM, SIGINT}) {
    INFO("signal " << sig);
    const std::string out = stop_scratch("slow.csv");
    fs::remove(out);
    fs::remove(out + ".partial");
    const std::string base = stop_scratch("slow_run");
    const pid_t pid =
        spawn_shell("exec " + gallop_binary() + " sweep " + stop_scratch("slow.toml") + " --quiet --out " + out, base);
    REQUIRE(wait_for_rows(pid, out + ".partial", 0));  // the preamble: the points are running
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto sent = Clock::now();
    ::kill(pid, sig);
    const int code = wait_exit(pid, std::chrono::seconds(20));
    const double seconds = std::chrono::duration<double>(Clock::now() - sent).count();
    CHECK(code == 128 + sig);
    CHECK(seconds < 2.0);
    CHECK(slurp(base + ".err").find("continue with") != std::string::npos);
    CHECK(count_data_lines(slurp(out + ".partial")) == 1);  // the header: no point was done
  }
  // A point stopped half-way is not written: the resumed map is the uninterrupted one.
  const std::string& reference = many_points_reference();
  const std::string out = stop_scratch("many.csv");
  fs::remove(out);
  fs::remove(out + ".partial");
  const pid_t pid = spawn_shell("exec " + gallop_binary() + " sweep " + stop_scratch("many.toml") + " --quiet --out " +
                                    out,
                                stop_scratch("many_run"));
  REQUIRE(wait_for_rows(pid, out + ".partial", 3));
  ::kill(pid, SIGTERM);
  CHECK(wait_exit(pid, std::chrono::seconds(20)) == 128 + SIGTERM);
  const std::string partial = slurp(out + ".partial");
  CHECK(reference.compare(0, partial.size(), partial) == 0);
  CHECK(run_cli("sweep " + stop_scratch("many.toml") + " --quiet --resume --out " + out).exit_code == 0);
  CHECK(slurp(out) == reference);
}

TEST_CASE("sweep cli: a SIGINT the sweep inherited as ignored stays ignored", "[sweep][cli][signal]") {
  const std::string& reference = many_points_reference();
  const std::string out = stop_scratch("ignored.csv");
  fs::remove(out);
  fs::remove(out + ".partial");
  // A script's background job: sh starts it with SIGINT ignored.
  const pid_t pid = spawn_shell("trap '' INT; exec " + gallop_binary() + " sweep " + stop_scratch("many.toml") +
                                    " --quiet --out " + out,
                                stop_scratch("ignored_run"));
  REQUIRE(wait_for_rows(pid, out + ".partial", 2));
  ::kill(pid, SIGINT);
  CHECK(wait_exit(pid, std::chrono::seconds(60)) == 0);
  CHECK(slurp(out) == reference);
  CHECK(!fs::exists(out + ".partial"));
}

TEST_CASE("sweep cli: a finished map with failed points exits 3, after the whole map is written", "[sweep][cli]") {
  // Grid point 6 releases the crawler below the floor: its row is `failed`. (A list axis
  // of more than 256 values is checked up front at 256 of them only, so it runs.)
  std::string values;
  for (int i = 0; i < 300; ++i) values += std::string(i ? ", " : "") + (i == 6 ? "0" : "1.4e-5");
  write_file(stop_scratch("failing.toml"),
             "base = \"thesis_paper1\"\naxes = [ {key = \"init.height\", values = [" + values + "]} ]\n[run]\ntransient = 5\nimpacts = 5\n");
  const std::string out = stop_scratch("failing.csv");
  fs::remove(out);
  CliResult r = run_cli("sweep " + stop_scratch("failing.toml") + " --quiet --out " + out);
  CHECK(r.exit_code == 3);
  CHECK(r.err.find("exit code 3") != std::string::npos);
  const std::string map = slurp(out);
  CHECK(count_data_lines(map) == 301);
  CHECK(map.find("\n6,0,failed,") != std::string::npos);
  CHECK(!fs::exists(out + ".partial"));
  // Found complete by --resume, and resumed from a partial whose failed row an earlier run
  // wrote: still 3.
  CHECK(run_cli("sweep " + stop_scratch("failing.toml") + " --quiet --resume --out " + out).exit_code == 3);
  const std::size_t row_20 = map.find("\n20,") + 1;
  write_file(out + ".partial", map.substr(0, row_20));
  fs::remove(out);
  CHECK(run_cli("sweep " + stop_scratch("failing.toml") + " --quiet --resume --out " + out).exit_code == 3);
  CHECK(slurp(out) == map);
  // Written through a stream too.
  CHECK(run_cli("sweep " + stop_scratch("failing.toml") + " --quiet --out /dev/null").exit_code == 3);
  // Without a failed point: 0.
  write_file(stop_scratch("fine.toml"),
             "base = \"thesis_paper1\"\naxes = [ {key = \"init.height\", values = [1.4e-5, 2e-5]} ]\n[run]\ntransient = 5\nimpacts = 5\n");
  CHECK(run_cli("sweep " + stop_scratch("fine.toml") + " --quiet --out " + stop_scratch("fine.csv")).exit_code == 0);
}

TEST_CASE("sweep cli: --threads 0 is every core, as in basins, and a negative count is refused by both", "[sweep][cli]") {
  write_file(stop_scratch("threads.toml"), "base = \"thesis_paper1\"\naxes = [ {key = \"table.gamma\", from = 2, to = 3, steps = 9} ]\n[fixed]\n"
                                           "model.kind = \"table\"\ninit.height = 1e-7\n[run]\ntransient = 5\n"
                                           "impacts = 5\n");
  const std::string one = stop_scratch("threads_1.csv"), all = stop_scratch("threads_0.csv");
  REQUIRE(run_cli("sweep " + stop_scratch("threads.toml") + " --quiet --threads 1 --out " + one).exit_code == 0);
  const CliResult r = run_cli("sweep " + stop_scratch("threads.toml") + " --threads 0 --out " + all);
  CHECK(r.exit_code == 0);
  CHECK(slurp(all) == slurp(one));
  const std::string basins = "basins --set model.kind=table --grid init.velocity=0.05:0.3:3 --transient 5 --impacts 5 --quiet";
  CHECK(run_cli(basins + " --threads 0 --out " + stop_scratch("b0.csv")).exit_code == 0);
  CHECK(run_cli(basins + " --threads 1 --out " + stop_scratch("b1.csv")).exit_code == 0);
  CHECK(without_comments(slurp(stop_scratch("b0.csv"))) == without_comments(slurp(stop_scratch("b1.csv"))));
  for (const std::string& cmd : {"sweep " + stop_scratch("threads.toml") + " --out " + stop_scratch("neg.csv"),
                                 basins + " --out " + stop_scratch("neg.csv")}) {
    INFO(cmd);
    const CliResult neg = run_cli(cmd + " --threads -1");
    CHECK(neg.exit_code == 2);
    CHECK(count_lines(neg.err) == 1);
    CHECK(neg.err.find("--threads") != std::string::npos);
    CHECK(!fs::exists(stop_scratch("neg.csv")));
    // Both say what 0 means in their help.
    const CliResult help = run_cli(cmd.substr(0, cmd.find(' ')) + " --help");
    CHECK(help.out.find("0, the default: every core") != std::string::npos);
  }
}
