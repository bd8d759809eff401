// One output rule for every command that writes a file (issue 30, items 1, 19, 23): an
// existing file another kind of run made is replaced only with --force, a `.partial`
// never; a write that fails says the OS's reason in the same words everywhere and
// leaves no empty temporary or partial behind that would block the next run.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>

#include "catch_compat.hpp"
#include "cli_runner.hpp"

using namespace gallop::test;
namespace fs = std::filesystem;

namespace {


const char* tiny_study = "base = \"thesis_paper1\"\naxes = [ {key = \"table.gamma\", values = [2, 2.5]} ]\n[fixed]\nmodel.kind = \"table\"\n"
                         "init.height = 1e-7\n[run]\ntransient = 5\nimpacts = 5\n";
const char* other_study = "base = \"thesis_paper1\"\naxes = [ {key = \"table.gamma\", values = [2, 3]} ]\n[fixed]\nmodel.kind = \"table\"\n"
                          "init.height = 1e-7\n[run]\ntransient = 5\nimpacts = 5\n";

// A command that writes one file: its arguments with that file as TARGET (other outputs
// it needs go to fresh names in `dir`).
struct Writer {
  std::string name;
  std::function<std::string(const std::string& dir, const std::string& target)> args;
};

std::string fresh_name(const std::string& dir) {
  static int n = 0;
  return dir + "/fresh" + std::to_string(n++) + ".csv";
}

// Every command and option that writes a file; `dir` holds study.toml and the shards
// a.csv, b.csv of it.
std::vector<Writer> writers() {
  const std::string table = " --set model.kind=table --set contact.restitution=0.5 --set table.gamma=1.3"
                            " --set init.height=1e-10 --set init.velocity=1.6e-4";
  const std::string simulate = "simulate --set model.kind=table --set table.gamma=2 --transient 5 --impacts 5";
  const std::string orbit = "orbit --set model.kind=table --vary table.gamma=2:2.1:2 --transient 5 --impacts 5 --quiet";
  const std::string cont = "continue" + table + " --vary table.gamma=1.3:1.35 --max-steps 5 --quiet";
  return {
      {"basins --out",
       [](const std::string&, const std::string& t) {
         return "basins --set model.kind=table --grid init.velocity=0.05:0.3:3 --transient 5 --impacts 5 --quiet --out " + t;
       }},
      {"orbit --out", [orbit](const std::string&, const std::string& t) { return orbit + " --out " + t; }},
      {"orbit --events",
       [orbit](const std::string& d, const std::string& t) { return orbit + " --out " + fresh_name(d) + " --events " + t; }},
      {"orbit --section",
       [orbit](const std::string& d, const std::string& t) { return orbit + " --out " + fresh_name(d) + " --section " + t; }},
      {"simulate --events", [simulate](const std::string&, const std::string& t) { return simulate + " --events " + t; }},
      {"simulate --section", [simulate](const std::string&, const std::string& t) { return simulate + " --section " + t; }},
      {"continue --out", [cont](const std::string&, const std::string& t) { return cont + " --out " + t; }},
      {"continue --section",
       [cont](const std::string& d, const std::string& t) { return cont + " --out " + fresh_name(d) + " --section " + t; }},
      {"calibrate --out",
       [](const std::string&, const std::string& t) { return "calibrate --target feet.amplitude=0.45e-6 --out " + t; }},
      {"merge --out",
       [](const std::string& d, const std::string& t) { return "merge " + d + "/a.csv " + d + "/b.csv --out " + t; }},
      {"sweep --out",
       [](const std::string& d, const std::string& t) { return "sweep " + d + "/study.toml --threads 1 --quiet --out " + t; }},
  };
}

// study.toml with its two shards a.csv and b.csv, and other.csv, another study's map.
void make_inputs(const std::string& dir) {
  write_file(dir + "/study.toml", tiny_study);
  write_file(dir + "/other.toml", other_study);
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --quiet --shard 1/2 --out " + dir + "/a.csv").exit_code == 0);
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --quiet --shard 2/2 --out " + dir + "/b.csv").exit_code == 0);
  REQUIRE(run_cli("sweep " + dir + "/other.toml --threads 1 --quiet --out " + dir + "/other.csv").exit_code == 0);
}

// Runs `args` with files limited to 0 bytes (a disk that is full from the first byte:
// write(2) fails with EFBIG, SIGXFSZ ignored); standard error comes back through a pipe.
CliResult run_with_full_disk(const std::string& args) {
  const std::string cmd = "ulimit -f 0; trap '' XFSZ; exec " + gallop_binary() + " " + with_paper1(args) + " 2>&1 </dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p);
  CliResult r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.err.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace

TEST_CASE("outputs: no command replaces a file another kind of run made without --force, nor ever a .partial",
          "[cli][outputs][input]") {
  const std::string dir = fresh_dir("rule");
  make_inputs(dir);
  const std::string sweep_csv = slurp(dir + "/other.csv");
  // An interrupted sweep's rows: the first lines of a map, named as a sweep names them.
  const std::string partial_text = sweep_csv.substr(0, sweep_csv.rfind('\n', sweep_csv.size() - 2) + 1);
  for (const Writer& w : writers()) {
    INFO(w.name);
    // A finished sweep map of another study, and a user's notes: refused, untouched.
    for (const std::string& foreign : {sweep_csv, std::string("my notes\n")}) {
      const std::string target = fresh_name(dir);
      write_file(target, foreign);
      const CliResult r = run_cli(w.args(dir, target));
      CHECK(r.exit_code == 2);
      CHECK(count_lines(r.err) == 1);
      CHECK(r.err.find(target) != std::string::npos);
      CHECK(r.err.find("--force") != std::string::npos);
      CHECK(slurp(target) == foreign);
      // --force replaces it.
      CHECK(run_cli(w.args(dir, target) + " --force").exit_code == 0);
      CHECK(slurp(target) != foreign);
    }
    // A .partial: never, --force or not.
    for (const char* force : {"", " --force"}) {
      const std::string target = fresh_name(dir) + ".partial";
      write_file(target, partial_text);
      const CliResult r = run_cli(w.args(dir, target) + force);
      CHECK(r.exit_code == 2);
      CHECK(count_lines(r.err) == 1);
      CHECK(r.err.find(".partial") != std::string::npos);
      CHECK(slurp(target) == partial_text);
    }
    // Its own output (a rerun), and an empty file, are replaced.
    const std::string target = fresh_name(dir);
    REQUIRE(run_cli(w.args(dir, target)).exit_code == 0);
    CHECK(run_cli(w.args(dir, target)).exit_code == 0);
    const std::string empty = fresh_name(dir);
    write_file(empty, "");
    CHECK(run_cli(w.args(dir, empty)).exit_code == 0);
    CHECK(!slurp(empty).empty());
  }
}

TEST_CASE("outputs: every command says why a file cannot be written in the OS's words", "[cli][outputs][input]") {
  const std::string dir = fresh_dir("reason");
  make_inputs(dir);
  // A full device: every command's message is "writing failed (" + strerror + ")".
  const std::string full = std::string("writing failed (") + std::strerror(ENOSPC) + ")";
  for (const Writer& w : writers()) {
    INFO(w.name);
    const CliResult r = run_cli(w.args(dir, "/dev/full"));
    CHECK(r.exit_code == 2);
    CHECK(count_lines(r.err) == 1);
    CHECK(r.err.find("/dev/full: " + full) != std::string::npos);
  }
  // A folder this user may not write into: "cannot be written (" + strerror + ")". As
  // root (who may write anywhere) the commands run as nobody, if setpriv is there.
  const std::string locked = dir + "/locked";
  fs::create_directories(locked);
  ::chmod(locked.c_str(), 0555);
  std::string as_user;
  if (::geteuid() == 0) {
    if (std::system("command -v setpriv >/dev/null 2>&1") != 0) {
      WARN("root without setpriv: the unwritable-folder half is skipped");
      return;
    }
    as_user = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
    ::chmod(dir.c_str(), 0777);  // the other outputs of a command go there
    ::chmod(scratch_dir().c_str(), 0755);
  }
  const std::string denied = std::string("cannot be written (") + std::strerror(EACCES) + ")";
  for (const Writer& w : writers()) {
    INFO(w.name);
    std::string args = w.args(dir, locked + "/out.csv");
    if (!as_user.empty()) args = as_user + gallop_binary() + " " + with_paper1(args);
    CliResult r;
    if (as_user.empty()) {
      r = run_cli(args);
    } else {  // run_cli prefixes the binary; here setpriv comes first
      const std::string base = scratch_dir() + "/reason_run";
      const int status = std::system((args + " >" + base + ".out 2>" + base + ".err </dev/null").c_str());
      r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      r.err = slurp(base + ".err");
    }
    CHECK(r.exit_code == 2);
    CHECK(count_lines(r.err) == 1);
    CHECK(r.err.find(denied) != std::string::npos);
    CHECK(fs::is_empty(locked));
  }
}

TEST_CASE("outputs: a write that fails on a full disk leaves nothing that blocks the next run", "[cli][outputs]") {
  const std::string dir = fresh_dir("full_disk");
  write_file(dir + "/study.toml", tiny_study);
  const std::string out = dir + "/map.csv";
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --quiet --out " + dir + "/reference.csv").exit_code == 0);
  // The sweep's partial cannot take its first line: exit 2 with the OS's reason, and the
  // empty partial it created is removed (it holds no row).
  const std::string too_large = std::string("writing failed (") + std::strerror(EFBIG) + ")";
  CliResult r = run_with_full_disk("sweep " + dir + "/study.toml --threads 1 --quiet --out " + out);
  CHECK(r.exit_code == 2);
  CHECK(count_lines(r.err) == 1);
  CHECK(r.err.find(too_large) != std::string::npos);
  CHECK(!fs::exists(out + ".partial"));
  CHECK(!fs::exists(out));
  // The next plain run goes ahead; so does one that finds an empty or a torn-preamble
  // partial (a run killed at its first write): nothing there to resume.
  CHECK(run_cli("sweep " + dir + "/study.toml --threads 1 --quiet --out " + out).exit_code == 0);
  CHECK(slurp(out) == slurp(dir + "/reference.csv"));
  const std::string reference = slurp(dir + "/reference.csv");
  for (const std::string& left : {std::string(), reference.substr(0, 20), reference.substr(0, reference.find('\n') + 1)}) {
    fs::remove(out);
    write_file(out + ".partial", left);
    r = run_cli("sweep " + dir + "/study.toml --threads 1 --quiet --out " + out);
    CHECK(r.exit_code == 0);
    CHECK(r.err.empty());
    CHECK(slurp(out) == reference);
    CHECK(!fs::exists(out + ".partial"));
  }
  // A partial that holds rows is still an interrupted sweep: refused without --resume.
  write_file(out + ".partial", reference.substr(0, reference.rfind('\n', reference.size() - 2) + 1));
  r = run_cli("sweep " + dir + "/study.toml --threads 1 --quiet --out " + out);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--resume") != std::string::npos);
  fs::remove(out + ".partial");
  // A command writing through a temporary: the same reason, no temporary left.
  const std::string events = dir + "/events.csv";
  r = run_with_full_disk("simulate --set model.kind=table --transient 5 --impacts 5 --events " + events);
  CHECK(r.exit_code == 2);
  CHECK(count_lines(r.err) == 1);
  CHECK(r.err.find("--events " + events + ": " + too_large) != std::string::npos);
  for (const auto& e : fs::directory_iterator(dir)) CHECK(e.path().filename().string().find("events") == std::string::npos);
}

TEST_CASE("outputs: one file under two spellings is one output, and a merge never writes onto its study",
          "[cli][outputs]") {
  // A second adversarial pass found both: x.csv and $PWD/x.csv (not yet existing) were
  // two outputs of one run, each writer's rows lost to the other; merge --force replaced
  // its own --study file with the merged CSV. Also --threads read as loosely as CLI11 does.
  // A bare name in the working directory: no part of its path exists yet.
  const std::string bare = "gallop_alias_" + std::to_string(::getpid()) + ".csv";
  const std::string simulate = "simulate --set model.kind=table --set table.gamma=2 --transient 5 --impacts 5";
  for (const std::string& second : {"$PWD/" + bare, "./" + bare}) {
    INFO(second);
    fs::remove(bare);
    const CliResult r = run_cli(simulate + " --events " + bare + " --section " + second);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("already another output") != std::string::npos);
    CHECK_FALSE(fs::exists(bare));
  }
  const std::string dir = fresh_dir("merge_onto_study");
  write_file(dir + "/study.toml", tiny_study);
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --quiet --shard 1/2 --out " + dir + "/a.csv").exit_code == 0);
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --quiet --shard 2/2 --out " + dir + "/b.csv").exit_code == 0);
  for (const std::string& out : {dir + "/study.toml", dir + "/./study.toml"}) {
    INFO(out);
    const CliResult r = run_cli("merge " + dir + "/a.csv " + dir + "/b.csv --study " + dir + "/study.toml --force --out " + out);
    CHECK(r.exit_code == 2);
    CHECK(slurp(dir + "/study.toml") == tiny_study);
  }
  for (const char* threads : {"' 1'", "0x1", "1e3", "''", "-1"}) {
    INFO(threads);
    const CliResult r = run_cli("sweep " + dir + "/study.toml --quiet --out " + dir + "/t.csv --threads " + threads);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--threads") != std::string::npos);
  }
  fs::remove(bare);
}
