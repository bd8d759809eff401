// gallop's CSVs load with numpy by the call the README documents, and JSON and CSV
// agree on the -inf Lyapunov exponent of a superstable motion.
#include "catch_compat.hpp"
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

using namespace gallop::test;

namespace {

// A Python with numpy (Debian's first), or "" when there is none.
std::string python_with_numpy() {
  for (const char* py : {"/usr/bin/python3", "python3"}) {
    const std::string cmd = std::string(py) + " -c 'import numpy' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return py;
  }
  return "";
}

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

const char* study = R"(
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
