// gallop regress [FILE] [--root DIR]: re-runs every known stable point (regression.hpp) and checks
// its class, P, K and Floquet multipliers. One line per row; exit 0 when every row
// passes, 1 on any mismatch, 2 on a malformed file (naming FILE:LINE and the field).
// Without FILE: DIR/results/known_stable_points.csv with --root, else the first of
// ./results/..., the binary's folder/../results/... (build/gallop in the repository)
// and the source tree it was built from, so it runs from any folder.
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

#include "cli_common.hpp"
#include "commands.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/analysis/regression.hpp"
#include "gallop/analysis/simulate.hpp"

namespace gallop::cli {
namespace {

constexpr const char* default_file = "results/known_stable_points.csv";

struct RegressArgs {
  std::string path;  // empty: the repository's default_file
  std::string root;
  bool verbose = false;
};

// The file to check: FILE as given; else under --root; else the first that exists of
// the working folder's, the binary's repository's and the source tree's default_file.
std::string regress_file(const RegressArgs& a) {
  namespace fs = std::filesystem;
  if (!a.path.empty()) return a.path;
  std::error_code ec;
  if (!a.root.empty()) {
    if (!fs::is_directory(a.root, ec)) throw InputError("--root " + a.root, "is not a folder");
    const fs::path p = fs::path(a.root) / default_file;
    if (!fs::is_regular_file(p, ec))
      throw InputError("--root " + a.root, "has no " + std::string(default_file) + " (the repository's root?)");
    return p.string();
  }
  std::vector<fs::path> tried{fs::path(default_file)};
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) tried.push_back(exe.parent_path().parent_path() / default_file);
  tried.push_back(fs::path(GALLOP_SOURCE_DIR) / default_file);
  std::string list;
  for (const fs::path& p : tried) {
    if (fs::is_regular_file(p, ec)) return p.lexically_normal().string();
    list += (list.empty() ? "" : ", ") + p.lexically_normal().string();
  }
  throw InputError(default_file, "not found (tried " + list + "); give FILE or --root DIR");
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) {
    if (!s.empty()) s.append(sep);
    s.append(x);
  }
  return s;
}

std::string format_multipliers(const std::vector<std::complex<double>>& m) {
  std::string s;
  for (const auto& z : m) {
    char buf[64];
    if (z.imag() == 0)
      std::snprintf(buf, sizeof buf, "%.6g", z.real());
    else
      std::snprintf(buf, sizeof buf, "%.6g:%.6g", z.real(), z.imag());
    if (!s.empty()) s.push_back(' ');
    s.append(buf);
  }
  return s;
}

int run_regress(const RegressArgs& given) {
  RegressArgs a = given;
  a.path = regress_file(given);
  const std::string text = read_text_file(a.path);
  const std::vector<RegressionRow> rows = parse_regression(text, a.path);  // exit 2 on a bad file
  const auto t0 = std::chrono::steady_clock::now();
  int failed = 0;
  for (const auto& row : rows) {
    const auto r0 = std::chrono::steady_clock::now();
    const Design design = regression_design(row, a.path);
    RowCheck check;
    try {
      const BeamResponse beam = analyze(design);
      const SimulationSummary s = simulate(design, beam, regression_options(row));
      check = check_row(row, s);
    } catch (const NumericalError& e) {
      check.pass = false;
      check.mismatches = {std::string("numerical failure: ") + e.what()};
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    failed += check.pass ? 0 : 1;
    char head[160];
    if (row.motion == MotionClass::periodic)
      std::snprintf(head, sizeof head, "%s %s:%d  %s P=%d K=%lld  max|dmu| %.2e (tol %.1e)  %.2f s", check.pass ? "PASS" : "FAIL",
                    a.path.c_str(), row.line, to_string(row.motion), row.period, static_cast<long long>(row.cycles),
                    check.multiplier_difference, row.tolerance, secs);
    else
      std::snprintf(head, sizeof head, "%s %s:%d  %s  %.2f s", check.pass ? "PASS" : "FAIL", a.path.c_str(), row.line,
                    to_string(row.motion), secs);
    std::printf("%s  [%s]", head, join(row.assignments, " ").c_str());
    if (!check.pass) std::printf("  %s", join(check.mismatches, "; ").c_str());
    if (!check.pass || a.verbose)
      std::printf("  (computed multipliers: %s)", check.computed.empty() ? "none" : format_multipliers(check.computed).c_str());
    std::printf("\n");
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("regress: %zu rows, %zu passed, %d failed, %.2f s\n", rows.size(), rows.size() - static_cast<std::size_t>(failed),
              failed, total);
  std::fflush(stdout);
  return failed == 0 ? 0 : 1;
}

}  // namespace

void add_regress_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("regress", "re-run the known stable points and check class, P, K and Floquet multipliers");
  static RegressArgs args;
  cmd->add_option("file", args.path,
                  "known stable points (CSV; format in include/gallop/analysis/regression.hpp; default: "
                  "results/known_stable_points.csv of --root, of the working folder, or of the repository gallop was "
                  "built in)");
  cmd->add_option("--root", args.root, "the repository's root folder, where results/known_stable_points.csv is");
  cmd->add_flag("--verbose", args.verbose, "also print the computed multipliers of passing rows");
  cmd->callback([&action] { action = [] { return run_regress(args); }; });
}

}  // namespace gallop::cli
