// Outputs that never destroy anything (issue 14): devices and FIFOs are written through,
// symlinks followed and their targets replaced, anything else that is not a regular file
// refused; a finished CSV of another study, or a merge's own input, is never replaced;
// a run killed by SIGINT/SIGTERM leaves no temporary, and a SIGKILL's is cleaned next time.
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>

#include "catch_compat.hpp"
#include "cli_runner.hpp"

using namespace gallop::test;
namespace fs = std::filesystem;

namespace {


mode_t file_type(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return 0;
  return st.st_mode & S_IFMT;
}

const char* quick_simulate = "simulate --set model.kind=table --set table.gamma=2 --transient 5 --impacts 5";

const char* tiny_study = "base = \"thesis_paper1\"\naxes = [ {key = \"table.gamma\", values = [2, 2.5]} ]\n[fixed]\nmodel.kind = \"table\"\n"
                         "init.height = 1e-7\n[run]\ntransient = 5\nimpacts = 5\n";
const char* other_study = "base = \"thesis_paper1\"\naxes = [ {key = \"table.gamma\", values = [2, 3]} ]\n[fixed]\nmodel.kind = \"table\"\n"
                          "init.height = 1e-7\n[run]\ntransient = 5\nimpacts = 5\n";

// Reads everything written into a FIFO while a command runs: holds a reader and a spare
// writer open (so neither gallop's open nor the reads block or hit EOF early), drains it
// from a thread, and returns what arrived once the command ended.
std::string through_fifo(const std::string& fifo, const std::string& args, int& exit_code) {
  const int rd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  REQUIRE(rd >= 0);
  const int spare = ::open(fifo.c_str(), O_WRONLY);
  REQUIRE(spare >= 0);
  ::fcntl(rd, F_SETFL, 0);  // blocking reads from here on
  std::string got;
  std::thread reader([&] {
    char buf[4096];
    for (;;) {
      ssize_t n = ::read(rd, buf, sizeof buf);
      if (n <= 0) break;
      got.append(buf, static_cast<std::size_t>(n));
    }
  });
  exit_code = run_cli(args).exit_code;
  ::close(spare);  // EOF once gallop's bytes (if any came this way) are read
  reader.join();
  ::close(rd);
  return got;
}

pid_t spawn_cli(const std::string& args, const std::string& base) {
  const std::string cmd = "exec " + gallop_binary() + " " + with_paper1(args) + " >" + base + ".out 2>" + base + ".err </dev/null";
  pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

std::vector<std::string> temps_in(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(e.path().string());
  return found;
}

}  // namespace

TEST_CASE("outputs: a character device is written through and stays a device", "[cli][outputs]") {
  const std::string dir = fresh_dir("chardev");
  // Our own /dev/null-like node first (root can make one): a writer that replaces it
  // damages only this node, and then /dev/null itself is not tried.
  const std::string node = dir + "/null";
  const bool own_node = ::mknod(node.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0;
  if (own_node) {
    for (const std::string& args : {std::string(quick_simulate) + " --events " + node,
                                    std::string(quick_simulate) + " --section " + node + " --events " + node}) {
      INFO(args);
      CHECK(run_cli(args).exit_code == 0);
      REQUIRE(file_type(node) == S_IFCHR);
    }
    write_file(dir + "/study.toml", tiny_study);
    CHECK(run_cli("sweep " + dir + "/study.toml --threads 1 --out " + node).exit_code == 0);
    REQUIRE(file_type(node) == S_IFCHR);
    CHECK(!fs::exists(node + ".partial"));
  }
  if (own_node || ::geteuid() != 0) {  // as root, only once the writer has proved safe
    CHECK(run_cli(std::string(quick_simulate) + " --events /dev/null").exit_code == 0);
    CHECK(file_type("/dev/null") == S_IFCHR);
  }
  CHECK(temps_in(dir).empty());
}

TEST_CASE("outputs: a FIFO gets the bytes and stays a FIFO", "[cli][outputs]") {
  const std::string dir = fresh_dir("fifo");
  const std::string fifo = dir + "/pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  int code = -1;
  std::string got = through_fifo(fifo, std::string(quick_simulate) + " --section " + fifo, code);
  CHECK(code == 0);
  CHECK(without_comments(got).rfind("cycle,phase,velocity,foot,kind\n", 0) == 0);
  CHECK(count_lines(without_comments(got)) == 6);
  CHECK(file_type(fifo) == S_IFIFO);

  write_file(dir + "/study.toml", tiny_study);
  got = through_fifo(fifo, "sweep " + dir + "/study.toml --threads 1 --out " + fifo, code);
  CHECK(code == 0);
  CHECK(got.rfind("# gallop sweep format=", 0) == 0);
  CHECK(count_lines(without_comments(got)) == 3);  // header, two points
  CHECK(file_type(fifo) == S_IFIFO);
  CHECK(!fs::exists(fifo + ".partial"));
  CHECK(temps_in(dir).empty());
}

TEST_CASE("outputs: a symlink stays and its target gets the content", "[cli][outputs]") {
  const std::string dir = fresh_dir("symlink");
  fs::create_directories(dir + "/sub");
  write_file(dir + "/sub/target.csv", "old\n");
  fs::create_symlink("sub/target.csv", dir + "/link.csv");  // relative, into another folder
  CHECK(run_cli(std::string(quick_simulate) + " --force --section " + dir + "/link.csv").exit_code == 0);
  CHECK(file_type(dir + "/link.csv") == S_IFLNK);
  CHECK(fs::read_symlink(dir + "/link.csv") == "sub/target.csv");
  CHECK(without_comments(slurp(dir + "/sub/target.csv")).rfind("cycle,phase,velocity,foot,kind\n", 0) == 0);

  // A dangling link creates its target.
  fs::create_symlink("sub/new.csv", dir + "/dangling.csv");
  CHECK(run_cli(std::string(quick_simulate) + " --events " + dir + "/dangling.csv").exit_code == 0);
  CHECK(file_type(dir + "/dangling.csv") == S_IFLNK);
  CHECK(file_type(dir + "/sub/new.csv") == S_IFREG);

  // sweep and merge through links too.
  write_file(dir + "/study.toml", tiny_study);
  fs::create_symlink("sub/map.csv", dir + "/map.csv");
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --out " + dir + "/map.csv").exit_code == 0);
  CHECK(file_type(dir + "/map.csv") == S_IFLNK);
  const std::string map = slurp(dir + "/sub/map.csv");
  CHECK(count_lines(without_comments(map)) == 3);
  fs::create_symlink("sub/merged.csv", dir + "/merged.csv");
  CHECK(run_cli("merge " + dir + "/sub/map.csv --out " + dir + "/merged.csv").exit_code == 0);
  CHECK(file_type(dir + "/merged.csv") == S_IFLNK);
  CHECK(slurp(dir + "/sub/merged.csv") == map);
  CHECK(temps_in(dir).empty());
  CHECK(temps_in(dir + "/sub").empty());
}

TEST_CASE("outputs: a directory, a socket or a link to a directory is refused with exit code 2", "[cli][outputs][input]") {
  const std::string dir = fresh_dir("refused");
  fs::create_directories(dir + "/folder");
  fs::create_symlink("folder", dir + "/to_folder");
  const std::string sock = dir + "/sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, sock.c_str(), sizeof addr.sun_path - 1);
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  write_file(dir + "/study.toml", tiny_study);
  for (const std::string& target : {dir + "/folder", dir + "/to_folder", sock}) {
    for (const std::string& args : {std::string(quick_simulate) + " --events " + target,
                                    std::string(quick_simulate) + " --section " + target,
                                    "sweep " + dir + "/study.toml --out " + target,
                                    "orbit --set model.kind=table --vary table.gamma=2:3:2 --transient 5 --impacts 5 --out " + target}) {
      INFO(args);
      auto r = run_cli(args);
      CHECK(r.exit_code == 2);
      CHECK(count_lines(r.err) == 1);
      CHECK(r.err.find(target) != std::string::npos);
    }
  }
  CHECK(file_type(sock) == S_IFSOCK);
  CHECK(file_type(dir + "/to_folder") == S_IFLNK);
  CHECK(fs::is_empty(dir + "/folder"));
  ::close(fd);
}

TEST_CASE("outputs: a sweep never replaces another study's finished CSV without --force", "[cli][outputs][input]") {
  const std::string dir = fresh_dir("foreign");
  write_file(dir + "/study.toml", tiny_study);
  write_file(dir + "/other.toml", other_study);
  const std::string done = dir + "/done.csv";
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --out " + done).exit_code == 0);
  const std::string finished = slurp(done);
  // Another study, and a file that is no sweep CSV at all: refused, untouched.
  auto r = run_cli("sweep " + dir + "/other.toml --threads 1 --out " + done);
  CHECK(r.exit_code == 2);
  CHECK(count_lines(r.err) == 1);
  CHECK(r.err.find(done) != std::string::npos);
  CHECK(r.err.find("--force") != std::string::npos);
  CHECK(slurp(done) == finished);
  CHECK(!fs::exists(done + ".partial"));
  write_file(dir + "/notes.txt", "my notes\n");
  r = run_cli("sweep " + dir + "/study.toml --threads 1 --out " + dir + "/notes.txt");
  CHECK(r.exit_code == 2);
  CHECK(slurp(dir + "/notes.txt") == "my notes\n");
  // The same study may rerun onto its own file (or find it complete with --resume).
  CHECK(run_cli("sweep " + dir + "/study.toml --threads 1 --out " + done).exit_code == 0);
  CHECK(run_cli("sweep " + dir + "/study.toml --threads 1 --resume --out " + done).exit_code == 0);
  CHECK(slurp(done) == finished);
  // --force replaces it.
  CHECK(run_cli("sweep " + dir + "/other.toml --threads 1 --force --out " + done).exit_code == 0);
  CHECK(slurp(done) != finished);
  CHECK(slurp(done).rfind("# gallop sweep format=", 0) == 0);
}

TEST_CASE("outputs: merge never writes onto its own input, and another study's file only with --force",
          "[cli][outputs][input]") {
  const std::string dir = fresh_dir("merge_self");
  write_file(dir + "/study.toml", tiny_study);
  write_file(dir + "/other.toml", other_study);
  const std::string a = dir + "/a.csv", b = dir + "/b.csv", other = dir + "/other.csv";
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --shard 1/2 --out " + a).exit_code == 0);
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --shard 2/2 --out " + b).exit_code == 0);
  REQUIRE(run_cli("sweep " + dir + "/other.toml --threads 1 --out " + other).exit_code == 0);
  const std::string a_text = slurp(a), other_text = slurp(other);
  fs::create_symlink("a.csv", dir + "/link_a.csv");
  fs::create_hard_link(a, dir + "/hard_a.csv");
  for (const std::string& out : {a, dir + "/link_a.csv", dir + "/hard_a.csv", dir + "/./a.csv"})
    for (const char* force : {"", " --force"}) {
      const std::string args = "merge " + a + " " + b + " --out " + out + force;
      INFO(args);
      auto r = run_cli(args);
      CHECK(r.exit_code == 2);
      CHECK(count_lines(r.err) == 1);
      CHECK(r.err.find("own input") != std::string::npos);
      CHECK(slurp(a) == a_text);
    }
  auto r = run_cli("merge " + a + " " + b + " --out " + other);
  CHECK(r.exit_code == 2);
  CHECK(count_lines(r.err) == 1);
  CHECK(r.err.find("--force") != std::string::npos);
  CHECK(slurp(other) == other_text);
  // Its own study's merged file may be rewritten; --force replaces another's.
  REQUIRE(run_cli("merge " + a + " " + b + " --out " + dir + "/whole.csv").exit_code == 0);
  CHECK(run_cli("merge " + b + " " + a + " --out " + dir + "/whole.csv").exit_code == 0);
  CHECK(run_cli("merge " + a + " " + b + " --out " + other + " --force").exit_code == 0);
  CHECK(slurp(other) == slurp(dir + "/whole.csv"));
}

TEST_CASE("outputs: SIGTERM or SIGINT during simulate --events or orbit --out removes the temporary",
          "[cli][outputs][signal]") {
  struct Case {
    std::string args;
    int sig;
  };
  const std::string dir = fresh_dir("signal");
  const std::string out = dir + "/big.csv";
  const std::vector<Case> cases = {
      {"simulate --transient 100000000 --impacts 100 --events " + out, SIGTERM},
      {"simulate --transient 100000000 --impacts 100 --events " + out, SIGINT},
      {"orbit --set model.kind=table --vary table.gamma=2:3:1000 --transient 10000000 --out " + out, SIGTERM},
  };
  for (const Case& c : cases) {
    INFO(c.args << " signal " << c.sig);
    const pid_t pid = spawn_cli(c.args, dir + "/run");
    // Wait until the temporary exists (and, for simulate, holds events).
    bool writing = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!writing && std::chrono::steady_clock::now() < deadline) {
      for (const std::string& t : temps_in(dir)) {
        std::error_code ec;
        writing = writing || c.args.rfind("orbit", 0) == 0 || fs::file_size(t, ec) > 0;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    CHECK(writing);
    ::kill(pid, c.sig);
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == c.sig);
    CHECK(temps_in(dir).empty());
    CHECK(!fs::exists(out));
  }
}

TEST_CASE("outputs: the next run removes temporaries that a killed run's dead process left", "[cli][outputs][signal]") {
  const std::string dir = fresh_dir("stale");
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  REQUIRE(dead > 0);
  ::waitpid(dead, nullptr, 0);  // now a pid nobody has
  REQUIRE(::kill(dead, 0) != 0);
  const std::string f = dir + "/events.csv", d = std::to_string(dead);
  const std::string stale = f + ".tmp." + d + ".0", stale2 = f + ".tmp." + d + ".12";
  const std::vector<std::string> kept = {f + ".tmp." + std::to_string(::getpid()) + ".0",  // alive
                                         f + ".tmp." + d + ".x", f + ".tmp." + d + ".0.bak", f + ".tmp." + d,
                                         dir + "/other.csv.tmp." + d + ".0", f + ".tmp.-" + d + ".0"};
  for (const std::string& p : kept) write_file(p, "keep\n");
  write_file(stale, "stale\n");
  write_file(stale2, "stale\n");
  REQUIRE(run_cli(std::string(quick_simulate) + " --events " + f).exit_code == 0);
  CHECK(!fs::exists(stale));
  CHECK(!fs::exists(stale2));
  for (const std::string& p : kept) {
    INFO(p);
    CHECK(slurp(p) == "keep\n");
  }
  CHECK(without_comments(slurp(f)).rfind("time_s,", 0) == 0);
}

TEST_CASE("outputs: a partial or shard of an older CSV format is refused in one line that says what to do",
          "[cli][outputs][input]") {
  const std::string dir = fresh_dir("old_format");
  write_file(dir + "/study.toml", tiny_study);
  const std::string done = dir + "/done.csv", shard = dir + "/b.csv";
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --out " + done).exit_code == 0);
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --shard 2/2 --out " + shard).exit_code == 0);
  // What format 7 wrote: its number on the first line, its names in the header, one row kept.
  const auto older = [](std::string text) {
    const std::string now = "format=8 ";
    REQUIRE(text.find(now) != std::string::npos);
    text.replace(text.find(now), now.size(), "format=7 ");
    for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
             {",floquet_modulus_max,", ",floquet_modulus,"}, {",window_kept_points,", ",window_kept,"}})
      if (const std::size_t at = text.find(from); at != std::string::npos) text.replace(at, from.size(), to);
    return text;
  };
  std::string full = older(slurp(done));
  const std::string partial_text = full.substr(0, full.rfind('\n', full.size() - 2) + 1);  // the last row cut
  const std::string partial = done + ".partial";
  write_file(partial, partial_text);
  fs::remove(done);
  auto r = run_cli("sweep " + dir + "/study.toml --threads 1 --resume --out " + done);
  CHECK(r.exit_code == 2);
  CHECK(count_lines(r.err) == 1);
  CHECK(r.err.find(partial) != std::string::npos);
  CHECK(r.err.find("format=7") != std::string::npos);
  CHECK(r.err.find("delete it to start over") != std::string::npos);
  CHECK(slurp(partial) == partial_text);
  CHECK(!fs::exists(done));
  // A plain run leaves it too (its rows are not this format's), pointing at --resume or delete.
  r = run_cli("sweep " + dir + "/study.toml --threads 1 --out " + done);
  CHECK(r.exit_code == 2);
  CHECK(count_lines(r.err) == 1);
  CHECK(r.err.find(partial) != std::string::npos);
  CHECK(slurp(partial) == partial_text);
  // merge: an older shard is named with both formats and what to do; nothing written.
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --shard 1/2 --out " + dir + "/a.csv").exit_code == 0);
  write_file(shard, older(slurp(shard)));
  r = run_cli("merge " + dir + "/a.csv " + shard + " --out " + dir + "/whole.csv");
  CHECK(r.exit_code == 2);
  CHECK(count_lines(r.err) == 1);
  CHECK(r.err.find(shard + ": has CSV format 7, this gallop writes format 8; rerun its sweep") != std::string::npos);
  CHECK(!fs::exists(dir + "/whole.csv"));
}
