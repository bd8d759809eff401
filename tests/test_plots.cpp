// tools/plot's figures of a sweep, checked through --describe (title, axis labels and
// scales, legends with their colours and whether they sit outside the data, read back
// from the drawn matplotlib figure): a 3-axis sweep is sliced (--slice, nearest grid
// value) or refused naming its axes; every axis has a unit; the title comes from the
// study, never a path; each motion class has its own colour; axes are linear unless asked;
// tools/plot tolerance maps a [tolerance] study.
#include <sys/wait.h>

#include "catch_compat.hpp"
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "cli_runner.hpp"

using namespace gallop::test;

namespace {

// tools/plot ARGS with the built binary as $GALLOP: exit code, stdout in `out`, stderr in `err`.
int plot(const std::string& args, std::string& out, std::string& err) { return tools_plot(args, out, err); }

// Three axes, the crawler with friction (a speed column), short runs: 18 points in well
// under a second. drive.voltage is log-spaced (0.5, 1, 2): drawn linear unless asked.
const char* three_axis_study = R"(description = "three-axis plot study"
base = "thesis_paper1"
axes = [ {key = "drive.voltage", values = [0.5, 1, 2]},
         {key = "friction.coefficient", values = [0.2, 0.3]},
         {key = "feet.positions[0]", values = [0.007, 0.008, 0.009]} ]
[fixed]
contact.restitution = 0.6
[run]
transient = 50
impacts = 50
)";

// Every axis label of a described figure that is not empty carries a unit: "[...]" at its end.
void check_units(const nlohmann::json& d) {
  int labelled = 0;
  for (const auto& ax : d["axes"]) {
    for (const char* which : {"xlabel", "ylabel"}) {
      const std::string text = ax[which].get<std::string>();
      if (text.empty() || text == "motion class" || text == "P/K" || text == "P") continue;  // strips' row names
      INFO(text);
      CHECK(text.back() == ']');
      CHECK(text.find(" [") != std::string::npos);
      ++labelled;
    }
  }
  CHECK(labelled >= 2);
}

int line_count(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST_CASE("tools/plot: a 3-axis sweep is refused without --slice and sliced at the nearest grid value", "[plots]") {
  const std::string dir = fresh_dir("plots_slice");
  write_file(dir + "/plot3.toml", three_axis_study);
  REQUIRE(run_cli("sweep " + dir + "/plot3.toml --out " + dir + "/plot3.csv --quiet").exit_code == 0);
  const std::string csv = dir + "/plot3.csv";
  std::string out, err;
  int rc = plot("map " + csv + " --out " + dir + "/none.png", out, err);
  if (rc == 3) {
    WARN("plots skipped: " << err);
    return;
  }
  // Refused: exit 2, one line naming the three axes, no file.
  for (const char* kind : {"map", "speed"}) {
    rc = plot(std::string(kind) + " " + csv + " --out " + dir + "/none.png", out, err);
    INFO(kind << ": " << err);
    CHECK(rc == 2);
    CHECK(line_count(err) == 1);
    CHECK(err.find("3 axes (drive.voltage, friction.coefficient, feet.positions[0])") != std::string::npos);
    CHECK(err.find("--slice") != std::string::npos);
    CHECK(!std::filesystem::exists(dir + "/none.png"));
  }
  // Sliced: the nearest grid value, said on stderr (0.27 -> 0.3, 0.23 -> 0.2).
  rc = plot("speed " + csv + " --slice friction.coefficient=0.27 --out " + dir + "/speed.png --describe", out, err);
  INFO(err);
  REQUIRE(rc == 0);
  CHECK(err.find("took the nearest grid value friction.coefficient=0.3 ") != std::string::npos);
  CHECK(slurp(dir + "/speed.png").rfind("\x89PNG", 0) == 0);
  auto d = nlohmann::json::parse(out);
  CHECK(d["title"].get<std::string>().find("friction.coefficient = 0.3") != std::string::npos);
  CHECK(d["title"].get<std::string>().find("9 points") != std::string::npos);  // 3 x 3 of the 18
  rc = plot("map " + csv + " --slice friction.coefficient=0.23 --out " + dir + "/map.png --describe", out, err);
  REQUIRE(rc == 0);
  CHECK(err.find("took the nearest grid value friction.coefficient=0.2 ") != std::string::npos);
  d = nlohmann::json::parse(out);
  CHECK(d["title"].get<std::string>().find("friction.coefficient = 0.2") != std::string::npos);
  // Two slices leave one axis (a strip); a slice of a key that is no axis names the axes.
  rc = plot("map " + csv + " --slice friction.coefficient=0.2 --slice feet.positions[0]=0.0084 --describe", out, err);
  REQUIRE(rc == 0);
  CHECK(err.find("feet.positions[0]=0.008 ") != std::string::npos);
  CHECK(plot("map " + csv + " --slice table.gamma=1 --describe", out, err) == 2);
  CHECK(line_count(err) == 1);
  CHECK(err.find("table.gamma is not an axis") != std::string::npos);
}

TEST_CASE("tools/plot: axis labels carry units, the title is the study's, legends sit outside", "[plots]") {
  const std::string dir = fresh_dir("plots_labels");
  write_file(dir + "/plot3.toml", three_axis_study);
  REQUIRE(run_cli("sweep " + dir + "/plot3.toml --out " + dir + "/plot3.csv --quiet").exit_code == 0);
  const std::string csv = dir + "/plot3.csv";
  std::string out, err;
  int rc = plot("speed " + csv + " --slice friction.coefficient=0.3 --describe", out, err);
  if (rc == 3) {
    WARN("plots skipped: " << err);
    return;
  }
  INFO(err);
  REQUIRE(rc == 0);
  auto d = nlohmann::json::parse(out);
  INFO(d.dump(1));
  check_units(d);
  // Positions in mm, voltage in V, the speed in m/s (from gallop params / gallop columns).
  const std::string all = d.dump();
  CHECK(all.find("(feet.positions[0]) [mm]") != std::string::npos);
  CHECK(all.find("(drive.voltage) [V]") != std::string::npos);
  CHECK(all.find("(speed_m_s) [m/s]") != std::string::npos);
  // The title: the study's description and file name, not the CSV's path.
  const std::string title = d["title"];
  CHECK(title.find("three-axis plot study (plot3.toml)") == 0);
  CHECK(title.find(dir) == std::string::npos);
  CHECK(title.find(".csv") == std::string::npos);
  for (const auto& leg : d["legends"]) CHECK(leg["outside"] == true);
  // Linear axes unless asked: drive.voltage (0.5, 1, 2) is log-spaced.
  CHECK(d["axes"][0]["xscale"] == "linear");
  REQUIRE(plot("speed " + csv + " --slice friction.coefficient=0.3 --log-x --describe", out, err) == 0);
  CHECK(nlohmann::json::parse(out)["axes"][0]["xscale"] == "log");

  // The map of the same slice, and the CSV moved away from its study: the CSV's own
  // `# description:` note still titles it, and still no path.
  std::filesystem::create_directories(dir + "/elsewhere");
  std::filesystem::copy_file(csv, dir + "/elsewhere/moved.csv");
  REQUIRE(plot("map " + dir + "/elsewhere/moved.csv --slice friction.coefficient=0.3 --describe", out, err) == 0);
  d = nlohmann::json::parse(out);
  check_units(d);
  CHECK(d["title"].get<std::string>().find("three-axis plot study (plot3.toml): 9 points") == 0);
  CHECK(d["title"].get<std::string>().find(dir) == std::string::npos);
  for (const auto& leg : d["legends"]) CHECK(leg["outside"] == true);
}

TEST_CASE("tools/plot speed: every motion class has its own colour (chaotic and unsettled differ)", "[plots]") {
  const std::string dir = fresh_dir("plots_classes");
  write_file(dir + "/plot3.toml", three_axis_study);
  REQUIRE(run_cli("sweep " + dir + "/plot3.toml --out " + dir + "/plot3.csv --quiet").exit_code == 0);
  // Relabel every other point unsettled, one resting (index 4, in the slice), the rest chaotic.
  std::istringstream in(slurp(dir + "/plot3.csv"));
  std::string text, line;
  int row = 0;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#' && line.rfind("index,", 0) != 0) {
      std::size_t at = 0;
      for (int field = 0; field < 4; ++field) at = line.find(',', at) + 1;  // index + 3 axes
      const std::size_t end = line.find(',', at);
      const char* cls = row % 2 ? "unsettled" : row == 4 ? "resting" : "chaotic";  // 4: in the slice
      line = line.substr(0, at) + cls + line.substr(end);
      ++row;
    }
    text += line + "\n";
  }
  write_file(dir + "/relabelled.csv", text);
  std::string out, err;
  const int rc = plot("speed " + dir + "/relabelled.csv --slice feet.positions[0]=0.008 --describe", out, err);
  if (rc == 3) {
    WARN("plots skipped: " << err);
    return;
  }
  INFO(err);
  REQUIRE(rc == 0);
  const auto d = nlohmann::json::parse(out);
  INFO(d.dump(1));
  std::map<std::string, std::string> colour;  // class -> its legend colour
  for (const auto& leg : d["legends"])
    for (std::size_t i = 0; i < leg["labels"].size(); ++i) {
      const std::string label = leg["labels"][i];
      for (const char* cls : {"chaotic", "unsettled", "resting"})
        if (label.rfind(std::string(cls) + " ", 0) == 0) colour[cls] = leg["colours"][i];
    }
  REQUIRE(colour.size() == 3);
  CHECK(colour["chaotic"] != colour["unsettled"]);
  CHECK(colour["chaotic"] != colour["resting"]);
  CHECK(colour["unsettled"] != colour["resting"]);
}

TEST_CASE("tools/plot tolerance: three maps with units and the robust points, a strip when sliced", "[plots][tolerance]") {
  // Two foot axes on the crawler with friction, each foot +/- 0.5 mm: the speed, its
  // relative range and the class-kept share; the fastest robust point is the one the
  // CSV's columns say (recomputed here from the rows), and a CSV without the columns is refused.
  const std::string dir = fresh_dir("plots_tolerance");
  write_file(dir + "/tol.toml", R"(description = "tolerance plot study"
base = "thesis_paper1"
axes = [ {key = "feet.positions[0]", values = [0.006, 0.007, 0.008]},
         {key = "feet.positions[1]", values = [0.022, 0.023]} ]
[fixed]
drive.amplitude_scale = 0.17454867847972394
contact.restitution = 0.6
floor.material = "delrin"
[run]
transient = 300
impacts = 200
[tolerance]
"feet.positions[0]" = 5e-4
"feet.positions[1]" = 5e-4
)");
  REQUIRE(run_cli("sweep " + dir + "/tol.toml --out " + dir + "/tol.csv --quiet").exit_code == 0);
  const std::string csv = dir + "/tol.csv";
  std::string out, err;
  int rc = plot("tolerance " + csv + " --out " + dir + "/tol.png --describe", out, err);
  if (rc == 3) {
    WARN("plots skipped: " << err);
    return;
  }
  INFO(err);
  REQUIRE(rc == 0);
  CHECK(slurp(dir + "/tol.png").rfind("\x89PNG", 0) == 0);
  auto d = nlohmann::json::parse(out);
  INFO(d.dump(1));
  check_units(d);
  const std::string all = d.dump();
  CHECK(all.find("(feet.positions[0]) [mm]") != std::string::npos);
  CHECK(all.find("(speed_m_s) [m/s]") != std::string::npos);
  CHECK(all.find("(tolerance_class_kept) [-]") != std::string::npos);
  const std::string title = d["title"];
  CHECK(title.find("tolerance plot study (tol.toml): 6 points") == 0);
  CHECK(title.find("feet.positions[0] +/- 0.5 mm") != std::string::npos);
  CHECK(title.find(dir) == std::string::npos);
  for (const auto& leg : d["legends"]) CHECK(leg["outside"] == true);
  // The fastest robust point: the largest |speed| whose range is within 20 % of it.
  std::istringstream in(slurp(csv));
  std::vector<std::string> header;
  double best = -1;
  std::string best_x;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f(1);
    for (char c : line) {
      if (c == ',') f.emplace_back();
      else f.back().push_back(c);
    }
    if (header.empty()) {
      header = f;
      continue;
    }
    const auto at = [&](const char* name) { return f[std::find(header.begin(), header.end(), name) - header.begin()]; };
    const double s = std::stod(at("speed_m_s")), lo = std::stod(at("tolerance_speed_min_m_s")),
                 hi = std::stod(at("tolerance_speed_max_m_s"));
    if (hi - lo <= 0.2 * std::abs(s) && std::abs(s) > best) {
      best = std::abs(s);
      best_x = f[1] + "," + f[2];
    }
  }
  if (best < 0) {
    CHECK(d["fastest_robust"].is_null());
  } else {
    REQUIRE(d["fastest_robust"].is_object());
    CHECK(std::abs(std::abs(d["fastest_robust"]["speed_m_s"].get<double>()) - best) == 0);
    std::ostringstream x;
    x << d["fastest_robust"]["feet.positions[0]"].get<double>() << "," << d["fastest_robust"]["feet.positions[1]"].get<double>();
    CHECK(x.str() == best_x);
  }
  // Sliced to one axis: the speed with its range, the kept share below.
  rc = plot("tolerance " + csv + " --slice feet.positions[1]=0.023 --describe", out, err);
  REQUIRE(rc == 0);
  d = nlohmann::json::parse(out);
  check_units(d);
  CHECK(d["title"].get<std::string>().find("3 points at feet.positions[1] = 23 mm") != std::string::npos);
  // A sweep without [tolerance]: one line naming the missing column, exit 2, no file.
  write_file(dir + "/plain.toml", "base = \"thesis_paper1\"\naxes = [ {key = \"drive.voltage\", values = [1, 2]} ]\n[run]\ntransient = 20\nimpacts = 20\n");
  REQUIRE(run_cli("sweep " + dir + "/plain.toml --out " + dir + "/plain.csv --quiet").exit_code == 0);
  rc = plot("tolerance " + dir + "/plain.csv --out " + dir + "/none.png", out, err);
  CHECK(rc == 2);
  CHECK(line_count(err) == 1);
  CHECK(err.find("tolerance_speed_min_m_s") != std::string::npos);
  CHECK(!std::filesystem::exists(dir + "/none.png"));
}
