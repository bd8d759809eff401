// gallop's CSVs load with numpy by the call the README documents, JSON and CSV agree on
// the -inf Lyapunov exponent of a superstable motion, and the Python tools (tools/plot,
// tools/gallop_tools) read what the binary writes; tools/results.sh refuses bad parts.
#include <sys/wait.h>

#include "catch_compat.hpp"
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

using namespace gallop::test;

namespace {

// A Python that imports `module` (Debian's first), or "" when there is none.
std::string python_with(const std::string& module) {
  for (const char* py : {"/usr/bin/python3", "python3"}) {
    const std::string cmd = std::string(py) + " -c 'import " + module + "' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return py;
  }
  return "";
}
std::string python_with_numpy() { return python_with("numpy"); }

// The README's call, checked on each file: its column names, row count and one value.
const char* numpy_check = R"(import sys
import numpy as np

def load(path):
    with open(path) as f:
        return np.genfromtxt((line for line in f if not line.startswith("#")), delimiter=",",
                             names=True, dtype=None, encoding=None, deletechars="")

sweep, section, points, kept = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
d = load(sweep)
assert d.dtype.names[:4] == ("index", "table.gamma", "contact.restitution", "class"), d.dtype.names
assert d.shape == (points,), d.shape
assert list(d["index"]) == list(range(points))
assert d["lyapunov"][0] == -np.inf, d["lyapunov"][0]
assert d["class"][0] in ("periodic", "resting", "unsettled", "chaotic"), d["class"][0]
s = load(section)
assert s.dtype.names == ("cycle", "phase", "velocity", "foot", "kind"), s.dtype.names
assert s.shape == (kept,), s.shape
assert (s["phase"] >= 0).all() and (s["phase"] < 2 * np.pi).all()
print("numpy loads both")
)";

// The README's pandas call, and the tools' readers through pandas against the csv module:
// the same rows, and the same one-line error for a row cut short.
const char* pandas_check = R"(import math, sys
import pandas as pd
from gallop_tools import readers as rd

sweep, cut, points = sys.argv[1], sys.argv[2], int(sys.argv[3])
d = pd.read_csv(sweep, comment="#")
assert list(d.columns[:4]) == ["index", "table.gamma", "contact.restitution", "class"], list(d.columns)
assert len(d) == points, len(d)
assert list(d["index"]) == list(range(points))
assert d["lyapunov"][0] == -math.inf, d["lyapunov"][0]
through_pandas = rd.read_sweep(sweep)

def error(path):
    try:
        rd.read_sweep(path)
    except rd.InputError as e:
        return str(e)
    return "no error"

cut_pandas = error(cut)
rd.pd = None
assert rd.read_sweep(sweep) == through_pandas
assert error(cut) == cut_pandas and ": line " in cut_pandas, (cut_pandas, error(cut))
print("pandas and csv agree")
)";

// A format-7 sweep CSV (the older names) reads through the tools as its format-8 twin does:
// the same header and rows; every renamed column is one `gallop columns` lists, no old
// name is; a format-8 file is never renamed.
const char* format7_check = R"(import json, subprocess, sys
from gallop_tools import readers as rd

new, old, binary = sys.argv[1], sys.argv[2], sys.argv[3]
assert rd.read_sweep(old)[0]["format"] == "7"
for pandas in (rd.pd, None):
    rd.pd = pandas
    assert rd.read_sweep(old)[1:] == rd.read_sweep(new)[1:]
    assert rd.read_table(old)[1:] == rd.read_table(new)[1:]
    assert rd.read_table(old, need=("contact_force_mean_n_0", "window_kept_points"))[1] == rd.read_table(new)[1]
listed = {c["name"] for c in json.loads(subprocess.check_output([binary, "columns", "--json"]))["columns"]}
for was, (now, per_foot) in rd.FORMAT_7_RENAMES.items():
    assert was not in listed and f"{was}_0" not in listed, was
    assert (f"{now}_0" if per_foot else now) in listed, now
assert rd.renamed_field("contact_force_peak_1") == "contact_force_peak_n_1"
assert rd.renamed_field("gamma_1") == "gamma_1" and rd.renamed_field("period") == "period"
mixed = open(new).read().replace("floquet_modulus_max,", "floquet_modulus,", 1)
open(new + ".mixed", "w").write(mixed)
assert "floquet_modulus" in rd.read_table(new + ".mixed")[1]  # format 8: read as written
print("format 7 reads as format 8")
)";

const char* study = R"(
base = "thesis_paper1"
axes = [ {key = "table.gamma", values = [1.4, 1.45]},
         {key = "contact.restitution", values = [0.5]} ]
[fixed]
model.kind = "table"
)";

}  // namespace

TEST_CASE("csv readers: numpy loads a sweep CSV and a simulate section CSV, # lines and all", "[csv][provenance]") {
  const std::string py = python_with_numpy();
  if (py.empty()) {
    WARN("skipped: no Python with numpy found (tried /usr/bin/python3, python3)");
    return;
  }
  const std::string dir = scratch_dir();
  write_file(dir + "/np_study.toml", study);
  write_file(dir + "/np_check.py", numpy_check);
  auto sw = run_cli("sweep " + dir + "/np_study.toml --out " + dir + "/np_sweep.csv");
  INFO(sw.err);
  REQUIRE(sw.exit_code == 0);
  auto sim = run_cli("simulate --set model.kind=table --set table.gamma=1.4 --set contact.restitution=0.5 "
                     "--impacts 50 --section " + dir + "/np_section.csv");
  REQUIRE(sim.exit_code == 0);
  const int kept = count_data_lines(slurp(dir + "/np_section.csv")) - 1;
  REQUIRE(kept > 0);
  const std::string cmd = py + " " + dir + "/np_check.py " + dir + "/np_sweep.csv " + dir + "/np_section.csv 2 " +
                          std::to_string(kept) + " >" + dir + "/np.out 2>&1";
  const int status = std::system(cmd.c_str());
  INFO(slurp(dir + "/np.out"));
  CHECK(status == 0);
}

TEST_CASE("csv readers: pandas loads a sweep CSV by the README's call and the tools read the same rows", "[csv][tools]") {
  const std::string py = python_with("pandas");
  if (py.empty()) {
    WARN("skipped: no Python with pandas found (tried /usr/bin/python3, python3)");
    return;
  }
  const std::string dir = scratch_dir();
  write_file(dir + "/pd_study.toml", study);
  write_file(dir + "/pd_check.py", pandas_check);
  REQUIRE(run_cli("sweep " + dir + "/pd_study.toml --out " + dir + "/pd_sweep.csv").exit_code == 0);
  const std::string csv = slurp(dir + "/pd_sweep.csv");
  write_file(dir + "/pd_cut.csv", csv.substr(0, csv.rfind(',')) + "\n");
  const std::string cmd = "PYTHONPATH=" + std::string(GALLOP_SOURCE_DIR) + "/tools " + py + " " + dir +
                          "/pd_check.py " + dir + "/pd_sweep.csv " + dir + "/pd_cut.csv 2 >" + dir + "/pd.out 2>&1";
  const int status = std::system(cmd.c_str());
  INFO(slurp(dir + "/pd.out"));
  CHECK(status == 0);
}

TEST_CASE("csv readers: the tools read a format-7 sweep CSV under format 8's column names", "[csv][tools]") {
  const std::string py = python_with("numpy");
  if (py.empty()) {
    WARN("skipped: no Python found (tried /usr/bin/python3, python3)");
    return;
  }
  const std::string dir = scratch_dir();
  write_file(dir + "/f7_study.toml", study);
  write_file(dir + "/f7_check.py", format7_check);
  REQUIRE(run_cli("sweep " + dir + "/f7_study.toml --out " + dir + "/f7_new.csv").exit_code == 0);
  // What format 7 wrote: its number, and these names (sweep_csv.hpp's format history).
  std::string text = slurp(dir + "/f7_new.csv");
  REQUIRE(text.rfind("# gallop sweep format=8 ", 0) == 0);
  text.replace(0, 24, "# gallop sweep format=7 ");
  const std::size_t header_at = text.find("\nindex,") + 1;
  const std::size_t header_size = text.find('\n', header_at) - header_at;
  std::string header = text.substr(header_at, header_size);
  for (const auto& [now, was] : std::vector<std::pair<std::string, std::string>>{
           {"floquet_modulus_max", "floquet_modulus"}, {"contact_force_mean_n_0", "contact_force_mean_0"},
           {"contact_force_mean_n_1", "contact_force_mean_1"}, {"contact_force_peak_n_0", "contact_force_peak_0"},
           {"contact_force_peak_n_1", "contact_force_peak_1"}, {"mean_indentation_m_0", "mean_indentation_0"},
           {"mean_indentation_m_1", "mean_indentation_1"}, {"window_transient_points", "window_transient"},
           {"window_kept_points", "window_kept"}, {"rigid_outside", "outside_validity"}}) {
    const std::size_t at = (header + ",").find("," + now + ",");
    REQUIRE(at != std::string::npos);
    header.replace(at + 1, now.size(), was);
  }
  text.replace(header_at, header_size, header);
  write_file(dir + "/f7_old.csv", text);
  const std::string cmd = "PYTHONPATH=" + std::string(GALLOP_SOURCE_DIR) + "/tools " + py + " " + dir + "/f7_check.py " +
                          dir + "/f7_new.csv " + dir + "/f7_old.csv " + gallop_binary() + " >" + dir + "/f7.out 2>&1";
  const int status = std::system(cmd.c_str());
  INFO(slurp(dir + "/f7.out"));
  CHECK(status == 0);
}

TEST_CASE("csv readers: JSON and CSV agree on the -inf exponent of a superstable motion", "[csv][cli]") {
  // Gamma 1.4, e = 0.5 on the table: a periodic motion with a sticking phase.
  const std::string dir = scratch_dir();
  write_file(dir + "/inf_study.toml", study);
  auto sw = run_cli("sweep " + dir + "/inf_study.toml --out " + dir + "/inf_sweep.csv");
  REQUIRE(sw.exit_code == 0);
  const std::string csv = without_comments(slurp(dir + "/inf_sweep.csv"));
  const std::string row0 = csv.substr(csv.find('\n') + 1, csv.find('\n', csv.find('\n') + 1) - csv.find('\n') - 1);
  INFO(row0);
  CHECK(row0.find(",-inf,") != std::string::npos);  // the lyapunov column
  auto sim = run_cli("simulate --set model.kind=table --set table.gamma=1.4 --set contact.restitution=0.5 --json");
  REQUIRE(sim.exit_code == 0);
  const auto j = nlohmann::json::parse(sim.out);
  CHECK(j["lyapunov_superstable"] == true);
  CHECK(j["lyapunov"] == "-inf");  // the CSV's text: JSON has no infinity
  CHECK(j["lyapunov_per_period"] == "-inf");
  for (const auto& x : j["lyapunov_spectrum"]) CHECK((x.is_number() || x == "-inf"));
}

namespace {

// A shell command's exit code.
bool is_png(const std::string& path) { return slurp(path).rfind("\x89PNG\r\n\x1a\n", 0) == 0; }

}  // namespace

TEST_CASE("tools/plot: the package's readers and plots take what gallop writes", "[csv][tools]") {
  const std::string dir = scratch_dir();
  write_file(dir + "/tp_study.toml", study);
  REQUIRE(run_cli("sweep " + dir + "/tp_study.toml --out " + dir + "/tp_sweep.csv").exit_code == 0);
  std::string out, err;
  // summary: every point counted once, in the classes it lists.
  REQUIRE(tools_plot("summary " + dir + "/tp_sweep.csv", out, err) == 0);
  INFO(out << err);
  CHECK(out.find("2 points (of 2, shard 1/1), axes: table.gamma, contact.restitution") != std::string::npos);
  int counted = 0;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| ", 0) == 0 && line.find(" | class |") == std::string::npos && line.find('%') != std::string::npos)
      counted += std::stoi(line.substr(line.find(" | ") + 3));
  }
  CHECK(counted == 2);
  // A row cut short: one line naming the file and the line, exit 2.
  std::string csv = slurp(dir + "/tp_sweep.csv");
  write_file(dir + "/tp_cut.csv", csv.substr(0, csv.rfind(',')) + "\n");
  CHECK(tools_plot("summary " + dir + "/tp_cut.csv", out, err) == 2);
  const int last_line = count_lines(csv);  // the file's own line number of the cut row
  CHECK(err.find(dir + "/tp_cut.csv: line " + std::to_string(last_line) + ": ") != std::string::npos);
  CHECK(tools_plot("nosuch", out, err) == 2);
  CHECK(err.find("no such command (map, orbit, section, basins, speed") != std::string::npos);

  // The plots: each kind draws a PNG, or the launcher says no Python has matplotlib (exit 3).
  REQUIRE(run_cli("simulate --set model.kind=table --set table.gamma=1.4 --set contact.restitution=0.5 "
                  "--impacts 50 --section " + dir + "/tp_section.csv").exit_code == 0);
  REQUIRE(run_cli("orbit --set model.kind=table --set contact.restitution=0.5 --set init.height=1e-10 "
                  "--set init.velocity=1.6e-4 --vary table.gamma=1.45:1.55:3 --transient 100 --impacts 16 --out " +
                  dir + "/tp_orbit.csv").exit_code == 0);
  const int map_rc =
      tools_plot("map " + dir + "/tp_sweep.csv --out " + dir + "/tp_map.png --mark 1.4,0.5,here", out, err);
  if (map_rc == 3) {
    CHECK(err.find("no Python interpreter with matplotlib") != std::string::npos);
    WARN("plots skipped: " << err);
    return;
  }
  INFO(err);
  CHECK(map_rc == 0);
  CHECK(is_png(dir + "/tp_map.png"));
  CHECK(tools_plot("section " + dir + "/tp_section.csv --out " + dir + "/tp_section.png", out, err) == 0);
  CHECK(is_png(dir + "/tp_section.png"));
  CHECK(tools_plot("orbit " + dir + "/tp_orbit.csv --out " + dir + "/tp_orbit.png", out, err) == 0);
  CHECK(is_png(dir + "/tp_orbit.png"));
  // The wrong kind of CSV is refused, naming the file.
  CHECK(tools_plot("map " + dir + "/tp_section.csv --out " + dir + "/tp_bad.png", out, err) == 2);
  CHECK(err.find("tp_section.csv: header must start with 'index'") != std::string::npos);
  CHECK(!std::filesystem::exists(dir + "/tp_bad.png"));
}

TEST_CASE("tools/plot: an interpreter without matplotlib is named, a check without numpy skipped", "[tools]") {
  // -S: no site packages, so neither matplotlib nor numpy (Debian's live in dist-packages).
  const std::string bare = scratch_dir() + "/bare_python";
  write_file(bare, "#!/bin/sh\nexec /usr/bin/python3 -S \"$@\"\n");
  std::filesystem::permissions(bare, std::filesystem::perms::owner_all);
  if (shell(bare + " -c 'import sys' >/dev/null 2>&1") != 0) {
    WARN("skipped: no /usr/bin/python3");
    return;
  }
  std::string out, err;
  CHECK(tools_plot("map x.csv --out x.png", out, err, "GALLOP_PYTHON=" + bare) == 3);
  CHECK(err.find("GALLOP_PYTHON=" + bare + ": cannot import matplotlib") != std::string::npos);
  CHECK(tools_plot("check-readme-numbers", out, err, "GALLOP_PYTHON=" + bare) == 77);
  // The standard-library commands run on it.
  CHECK(tools_plot("stable-points 0.5:1:1.45", out, err, "GALLOP_PYTHON=" + bare) == 0);
  CHECK(out.find("model.kind=table table.frequency=30000 table.gamma=1.45 contact.restitution=0.5") !=
        std::string::npos);
}

TEST_CASE("tools/plot lyapunov-check: the exponent from the section alone is gallop's", "[csv][tools]") {
  // The nominal crawler, heave-only, e = 0.6 (chaotic): the 2x2 Jacobians rebuilt from the
  // impact times and speeds multiply out to the tangent map's exponent.
  const std::string dir = scratch_dir();
  auto modes = run_cli("modes --json");
  REQUIRE(modes.exit_code == 0);
  write_file(dir + "/ly_modes.json", modes.out);
  auto sim = run_cli("simulate --set contact.restitution=0.6 --set init.height=13.75e-6 --transient 200 --impacts 400 "
                     "--json --section " + dir + "/ly_section.csv");
  REQUIRE(sim.exit_code == 0);
  const double gallop_exponent = nlohmann::json::parse(sim.out)["lyapunov"].get<double>();
  std::string out, err;
  const int rc = tools_plot("lyapunov-check " + dir + "/ly_section.csv " + dir + "/ly_modes.json 0.6", out, err);
  INFO(err);
  REQUIRE(rc == 0);
  const auto j = nlohmann::json::parse(out);
  CHECK(j["impacts"] == 399);
  // They agree to 2e-4 here; the long-flight estimate (bouncing_ball) is 10 % off.
  CHECK(std::fabs(j["exact"].get<double>() - gallop_exponent) < 2e-3 * gallop_exponent);
  CHECK(j["sum_of_exponents_expected"].get<double>() == Approx(2 * std::log(0.6)));
}

TEST_CASE("tools/results.sh refuses an unknown part, arguments to a part and a missing binary", "[tools]") {
  const std::string driver = std::string(GALLOP_SOURCE_DIR) + "/tools/results.sh";
  const std::string results = "RESULTS=" + scratch_dir() + "/results_driver ";
  CHECK(shell(results + driver + " bogus >/dev/null 2>&1") == 2);
  CHECK(shell(results + driver + " nominal extra >/dev/null 2>&1") == 2);
  CHECK(shell(results + driver + " studies not_a_study >/dev/null 2>&1") == 2);
  CHECK(shell(results + "GALLOP=/nonexistent " + driver + " friction >/dev/null 2>&1") == 2);
  CHECK(!std::filesystem::exists(scratch_dir() + "/results_driver"));
}
