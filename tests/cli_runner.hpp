#pragma once
// Runs the built gallop binary for end-to-end tests: exit code, stdout, stderr.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace gallop::test {

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// This test process's scratch folder. A folder of the same name left by an earlier run
// whose process had this PID (PIDs wrap: CI runs the suite twice) is emptied on first use,
// so no test reads another run's files (a stale t1.csv of another study made a sweep refuse
// to replace it).
inline std::string scratch_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("gallop_tests_" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    return d;
  }();
  std::filesystem::create_directories(dir);
  return dir.string();
}

// An empty folder `name` in the scratch folder (emptied if it was there).
inline std::string fresh_dir(const std::string& name) {
  const std::string dir = scratch_dir() + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The gallop binary under test: the build's, or $GALLOP_TEST_BINARY (to check that a
// new test fails on an older binary).
inline std::string gallop_binary() {
  const char* env = std::getenv("GALLOP_TEST_BINARY");
  return env && *env ? env : GALLOP_BINARY;
}

// The thesis' Paper I model as a --config (studies/designs/thesis_paper1.toml).
inline std::string paper1() {
  return std::string(" --config ") + GALLOP_SOURCE_DIR + "/studies/designs/thesis_paper1.toml";
}

// Runs gallop with `args` (passed to /bin/sh, so quote as in a shell) exactly as given.
inline CliResult run_cli_as_given(const std::string& args) {
  static int counter = 0;
  std::string base = scratch_dir() + "/run" + std::to_string(counter++);
  std::string cmd = gallop_binary() + " " + args + " >" + base + ".out 2>" + base + ".err </dev/null";
  int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  return r;
}

// The tests are written against the thesis' Paper I model, while the tool's default design
// is the device: a command that takes design keys runs with the Paper I file first (the
// test's own --config and --set apply over it). run_cli_device() runs the tool's defaults.
inline std::string with_paper1(const std::string& args) {
  static const char* const with_design[] = {"simulate", "orbit", "basins", "continue", "modes", "calibrate"};
  const std::size_t start = args.find_first_not_of(' ');
  const std::size_t end = args.find(' ', start);
  const std::string command = start == std::string::npos ? "" : args.substr(start, end - start);
  for (const char* c : with_design)
    if (command == c) return command + paper1() + (end == std::string::npos ? "" : args.substr(end));
  return args;
}
inline CliResult run_cli(const std::string& args) { return run_cli_as_given(with_paper1(args)); }
inline CliResult run_cli_device(const std::string& args) { return run_cli_as_given(args); }

// Runs `cmd` with /bin/sh: its exit code (-1 if it did not exit).
inline int shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// tools/plot ARGS with the built binary as $GALLOP (after `env`, e.g. "GALLOP_PYTHON=..."):
// exit code, stdout in `out`, stderr in `err`.
inline int tools_plot(const std::string& args, std::string& out, std::string& err, const std::string& env = "") {
  static int counter = 0;
  const std::string base = scratch_dir() + "/tools_plot" + std::to_string(counter++);
  const int rc = shell(env + " GALLOP=" + gallop_binary() + " " + GALLOP_SOURCE_DIR + "/tools/plot " + args + " >" +
                       base + ".out 2>" + base + ".err </dev/null");
  out = slurp(base + ".out");
  err = slurp(base + ".err");
  return rc;
}

inline void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

inline int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// Lines that are not `#` comments (the provenance lines every output file starts with).
inline int count_data_lines(const std::string& s) {
  int n = 0;
  bool start = true;
  for (char c : s) {
    if (start && c == '#') n -= 1;  // cancelled by its own '\n'
    if (c == '\n') ++n;
    start = c == '\n';
  }
  return n;
}

// `text` without its `#` comment lines.
inline std::string without_comments(const std::string& text) {
  std::string out;
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    end = end == std::string::npos ? text.size() : end + 1;
    if (text[at] != '#') out.append(text, at, end - at);
    at = end;
  }
  return out;
}

}  // namespace gallop::test
