// Study files: axes, grid order, [fixed] and [run], the fingerprint, and strict
// validation naming file, line and key. (Test names start with "sweep" for ctest -R sweep.)
#include "catch_compat.hpp"
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "cli_runner.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/sweep/study.hpp"

using namespace gallop;

namespace {

Study parse(const std::string& text) { return parse_study(text, "s.toml"); }

// The InputError culprit (file:line: key) and message of parsing + checking a study.
struct Failure {
  std::string culprit, what;
};
Failure failure_of(const std::string& text) {
  try {
    Study s = parse(text);
    check_grid(s, 2);
  } catch (const InputError& e) {
    return {e.culprit(), e.what()};
  }
  return {"(no error)", ""};
}

const std::string one_axis = "axes = [ {key = \"drive.voltage\", from = 10, to = 50, steps = 9} ]\n";

}  // namespace

TEST_CASE("sweep study: linear, log and list axes give the documented values", "[sweep][study]") {
  Study s = parse(R"(
axes = [ {key = "drive.voltage", from = 10, to = 50, steps = 9},
         {key = "contact.restitution", from = 0.3, to = 0.9, steps = 7},
         {key = "damping.zeta", from = 1e-4, to = 1e-1, steps = 4, scale = "log"},
         {key = "floor.material", values = ["delrin", "steel"]},  # a compliant floor: [fixed] below
         {key = "feet.positions", values = [[0.008, 0.0231], [0.006]]} ]
[fixed]
contact.model = "compliant"
)");
  REQUIRE(s.axes.size() == 5);
  CHECK(s.points == 9 * 7 * 4 * 2 * 2);
  const Axis& v = s.axes[0];
  for (int i = 0; i < 9; ++i) CHECK(std::stod(v.value(i)) == 10.0 + 5.0 * i);
  // Both ends exact, no rounding noise in between.
  const Axis& e = s.axes[1];
  CHECK(e.value(0) == "0.3");
  CHECK(e.value(1) == "0.4");
  CHECK(e.value(2) == "0.5");
  CHECK(e.value(6) == "0.9");
  // Log axes: exact decades.
  const Axis& z = s.axes[2];
  CHECK(std::stod(z.value(0)) == 1e-4);
  CHECK(std::stod(z.value(1)) == 1e-3);
  CHECK(std::stod(z.value(2)) == 1e-2);
  CHECK(std::stod(z.value(3)) == 1e-1);
  CHECK(s.axes[3].value(1) == "steel");
  CHECK(s.axes[4].value(0) == "0.008,0.0231");
  CHECK(s.axes[4].value(1) == "0.006");
  // steps = 1 is just `from`, as numpy.linspace.
  CHECK(parse("axes = [ {key = \"drive.voltage\", from = 7, to = 9, steps = 1} ]").axes[0].value(0) == "7");
}

TEST_CASE("sweep study: the first axis varies slowest and point_design sets every axis key", "[sweep][study]") {
  Study s = parse(R"(
axes = [ {key = "drive.voltage", values = [10, 20, 30]},
         {key = "contact.restitution", values = [0.3, 0.6]} ]
[fixed]
damping.zeta = 0.002
)");
  REQUIRE(s.points == 6);
  CHECK(point_coordinates(s, 0) == std::vector<std::int64_t>{0, 0});
  CHECK(point_coordinates(s, 1) == std::vector<std::int64_t>{0, 1});
  CHECK(point_coordinates(s, 4) == std::vector<std::int64_t>{2, 0});
  Design d = point_design(s, 3);
  CHECK(d.drive.voltage == 20.0);
  CHECK(d.contact.restitution == 0.6);
  CHECK(d.damping.zeta == 0.002);
  // Reusing a workspace gives the same design as a fresh one.
  Design w = point_design(s, 5);
  point_design(s, 3, w);
  for (const KeyInfo& k : design_keys()) CHECK(get_key(w, k.name) == get_key(d, k.name));
}

TEST_CASE("sweep study: [run] options reach the simulation, [output] the file name", "[sweep][study]") {
  Study s = parse(one_axis + R"(
[run]
transient = 7
impacts = 11
max_events = 123
max_periods = 456
phase_tolerance = 1e-5
velocity_tolerance = 0.001
max_period = 16
repeats = 2
small_angle_limit = 0.05
[output]
csv = "maps/v.csv"
)");
  const SimulateOptions& r = s.run.simulate;
  CHECK(r.transient == 7);
  CHECK(r.impacts == 11);
  CHECK(r.max_events == 123);
  CHECK(r.max_periods == 456);
  CHECK(r.classify.phase_tolerance == 1e-5);
  CHECK(r.classify.velocity_tolerance == 0.001);
  CHECK(r.classify.max_period == 16);
  CHECK(r.classify.repeats == 2);
  CHECK(r.classify.small_angle_limit_rad == 0.05);
  CHECK(parse(one_axis).run.simulate.classify.small_angle_limit_rad == 0.1);  // the default
  CHECK(s.output_csv == "maps/v.csv");
}

TEST_CASE("sweep study: the fingerprint follows the results, not the spelling", "[sweep][study]") {
  const Study inline_axes = parse(R"(
axes = [ {key = "drive.voltage", from = 10, to = 50, steps = 9} ]
[fixed]
contact.restitution = 0.7
)");
  const Study table_axes = parse(R"(
# a comment, another description, another output: same results
description = "same study"
[[axes]]
key = "drive.voltage"
from = 10.0
to = 50
steps = 9
[fixed.contact]
restitution = 0.7
[output]
csv = "elsewhere.csv"
)");
  CHECK(inline_axes.fingerprint == table_axes.fingerprint);
  CHECK(parse(one_axis).fingerprint != inline_axes.fingerprint);  // a [fixed] value
  CHECK(parse(one_axis + "[run]\nimpacts = 201\n").fingerprint != parse(one_axis).fingerprint);
  // The small-angle bound decides out_of_model, so it is part of the results.
  CHECK(parse(one_axis + "[run]\nsmall_angle_limit = 0.2\n").fingerprint != parse(one_axis).fingerprint);
  CHECK(parse(one_axis + "[run]\nsmall_angle_limit = 0.1\n").fingerprint == parse(one_axis).fingerprint);
  CHECK(parse("axes = [ {key = \"drive.voltage\", from = 10, to = 50, steps = 5} ]").fingerprint !=
        parse(one_axis).fingerprint);
}

TEST_CASE("sweep study: malformed studies name the file, line and key", "[sweep][study][input]") {
  struct Case {
    std::string text, culprit;  // culprit: expected start of InputError::culprit()
  };
  const std::vector<Case> cases = {
      {"axes = [ {key=\"drive.voltage\", from=10, to=50, steps=9} ]\n[runs]\nimpacts = 3\n", "s.toml:2: runs"},
      {"axes = [ {key=\"drive.voltage\", from=10, to=50, steps=9, step=3} ]\n", "s.toml:1: axes[0].step"},
      {"\naxes = [ {key=\"drive.voltage\", from=\"ten\", to=50, steps=9} ]\n", "s.toml:2: axes[0].from"},
      {"axes = [ {key=\"drive.voltage\", from=10, to=50, steps=0} ]\n", "s.toml:1: axes[0].steps"},
      {"axes = [ {key=\"drive.voltage\", from=10, to=50, steps=2.5} ]\n", "s.toml:1: axes[0].steps"},
      {"axes = [ {key=\"contact.restitution\", values=[]} ]\n", "s.toml:1: axes[0].values"},
      {"axes = [ {key=\"damping.zeta\", from=0, to=0.1, steps=3, scale=\"log\"} ]\n", "s.toml:1: axes[0].from"},
      {"axes = [ {key=\"damping.zeta\", from=1e-3, to=-1, steps=3, scale=\"log\"} ]\n", "s.toml:1: axes[0].to"},
      {"axes = [ {key=\"drive.voltag\", from=10, to=50, steps=9} ]\n", "s.toml:1: drive.voltag"},
      {"axes = [ {key=\"contact.restitution\", from=0.5, to=1.2, steps=8} ]\n", "s.toml:1: contact.restitution"},
      {"axes = [ {key=\"contact.restitution\", values=[0.3,\n 0.6,\n 1.5]} ]\n", "s.toml:3: contact.restitution"},
      {one_axis + "[fixed]\ncontact.restitution = 2\n", "s.toml:3: contact.restitution"},
      {one_axis + "[fixed]\nstator.lenght = 2\n", "s.toml:3: stator.lenght"},
      {one_axis + "[run]\nimpacts = 0\n", "s.toml:3: run.impacts"},
      {one_axis + "[run]\nimpacts = \"many\"\n", "s.toml:3: run.impacts"},
      {one_axis + "[run]\nphase_tolerance = 0\n", "s.toml:3: run.phase_tolerance"},
      {one_axis + "[run]\nsmall_angle_limit = 0\n", "s.toml:3: run.small_angle_limit"},
      {one_axis + "[run]\nsmall_angle_limit = -0.1\n", "s.toml:3: run.small_angle_limit"},
      {one_axis + "[run]\nsmall_angle_limit = inf\n", "s.toml:3: run.small_angle_limit"},
      {one_axis + "[run]\nsmall_angle_limit = \"small\"\n", "s.toml:3: run.small_angle_limit"},
      {one_axis + "[output]\ncsv = 3\n", "s.toml:3: output.csv"},
      {one_axis + "[output]\nplot = \"x.png\"\n", "s.toml:3: output.plot"},
      {"[fixed]\ndrive.voltage = 3\n", "s.toml"},
      {"axes = []\n", "s.toml:1: axes"},
      {"axes = 3\n", "s.toml:1: axes"},
      {"axes = [ {key=\"drive.voltage\", values=[1]},\n {key=\"drive.voltage\", values=[2]} ]\n", "s.toml:2: drive.voltage"},
      {one_axis + "[fixed]\ndrive.voltage = 3\n", "s.toml:3: drive.voltage"},
      {"axes = [ {key=\"drive.mode\", from=1, to=4, steps=3} ]\n", "s.toml:1: drive.mode"},
      {"axes = [ {key=\"floor.material\", values=[\"delrin\", \"granite\"]} ]\n", "s.toml:1: floor.material"},
      {"axes = [ {key=\"drive.voltage\", from=10, to=50, steps=9, scale=\"cubic\"} ]\n", "s.toml:1: axes[0].scale"},
      {one_axis + "[run\nimpacts = 3\n", "s.toml:2"},
      {"\n\naxes = [ {key=\"stator.length\", from=0.01, to=0.03, steps=5} ]\n", "s.toml:3: stator.length"},
      {"axes = [ {key=\"drive.voltage\", values=[10], from=3} ]\n", "s.toml:1: axes[0]"},
      {"axes = [ {key=\"drive.voltage\", from=10, steps=3} ]\n", "s.toml:1: axes[0]"},
      {"axes = [ {from=10, to=20, steps=3} ]\n", "s.toml:1: axes[0]"},
      {"axes = [ 5 ]\n", "s.toml:1: axes[0]"},
      {"description = 5\n" + one_axis, "s.toml:1: description"},
      {"axes = [ {key=\"drive.voltage\", from=10, to=50, steps=2000000} ]\n", "s.toml:1: axes[0].steps"},
  };
  for (const Case& c : cases) {
    INFO(c.text);
    const Failure f = failure_of(c.text);
    CHECK(f.culprit.rfind(c.culprit, 0) == 0);
    CHECK(f.what.size() > f.culprit.size() + 10);  // and a reason
  }
}

TEST_CASE("sweep study: an axis key with a control character is named whole and said to be unknown", "[sweep][study][input]") {
  // The key prints as stator.len\x01gth, three characters longer than it is: the reason
  // must not be cut out of the message by the key's length.
  const Failure f = failure_of("axes = [ {key = \"stator.len\\u0001gth\", from = 0.02, to = 0.03, steps = 3} ]\n");
  CHECK(f.culprit == "s.toml:1: stator.len\x01gth");
  CHECK(f.what.rfind("s.toml:1: stator.len\\x01gth: unknown key", 0) == 0);
}

TEST_CASE("sweep study: a bad grid point is found wherever it is and reported with its coordinates", "[sweep][study][input]") {
  // 200 x 100 points, only the very last one bad: the parallel check must find it.
  const Failure f = failure_of(R"(
axes = [ {key = "drive.voltage", from = 10, to = 50, steps = 200},
         {key = "contact.restitution", from = 0.1, to = 1.0, steps = 100} ]
)");
  CHECK(f.culprit == "s.toml:3: contact.restitution");
  CHECK(f.what.find("grid point 100 of 20000 (index 99:") != std::string::npos);  // counted from 1, as "of" counts
  CHECK(f.what.find("drive.voltage=10, contact.restitution=1") != std::string::npos);
}

TEST_CASE("sweep study: every shipped study parses and every grid point validates", "[sweep][study]") {
  namespace fs = std::filesystem;
  int n = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(GALLOP_SOURCE_DIR) / "studies")) {
    if (entry.path().extension() != ".toml") continue;
    INFO(entry.path().string());
    const std::string path = entry.path().string();
    Study s = parse_study(gallop::test::slurp(path), path);
    CHECK_NOTHROW(check_grid(s));
    CHECK(s.points >= 1);
    ++n;
  }
  CHECK(n >= 1);
}

TEST_CASE("sweep study: trailing x leading foot axes over list elements", "[sweep][study]") {
  const Study s = parse_study(R"(
axes = [ {key = "feet.positions[0]", from = 0.005, to = 0.009, steps = 3},
         {key = "feet.positions[1]", values = [0.021, 0.023]} ]
)",
                              "feet.toml");
  REQUIRE(s.points == 6);
  Design d = point_design(s, 5);  // last point: trailing foot 0.009, leading 0.023
  CHECK(d.feet.positions.size() == 2);
  CHECK(d.feet.positions[0] == 0.009);
  CHECK(d.feet.positions[1] == 0.023);
  CHECK_NOTHROW(check_grid(s, 1));
  // An element the fixed list lacks is an error naming the file, line and key.
  try {
    parse_study(R"(
axes = [ {key = "feet.fractions[1]", values = [0.8]} ]
)",
                "frac.toml");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("frac.toml:2") != std::string::npos);
    CHECK(std::string(e.what()).find("feet.fractions[1]") != std::string::npos);
  }
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
// "at grid point N of M (index N - 1: ...)": the index, or -1.
long long reported_point(const std::string& what) {
  const auto at = what.find("at grid point ");
  return at == std::string::npos ? -1 : std::atoll(what.c_str() + at + 14) - 1;
}
}  // namespace

TEST_CASE("sweep study: an impossible grid is refused at once, before its values are made", "[sweep][study]") {
  std::string text = "axes = [\n";
  for (const char* key : {"drive.voltage", "damping.zeta", "init.velocity", "init.height", "stator.width",
                          "stator.thickness", "stator.density", "stator.youngs_modulus", "pzt.density",
                          "pzt.thickness", "table.gamma", "table.mass", "table.frequency", "feet.radius",
                          "init.pitch_rate", "pzt.youngs_modulus"})
    text += std::string("  {key = \"") + key + "\", from = 1e-3, to = 2e-3, steps = 1000000},\n";
  text += "]\n";
  const auto t0 = std::chrono::steady_clock::now();
  const Failure f = failure_of(text);
  CHECK(seconds_since(t0) < 1.0);  // it was 25 s and 1 GB: all 16 axes made, then refused
  CHECK(f.culprit == "s.toml:3: axes");  // the second axis already passes 1e10 points
  CHECK(f.what.find("more than 10000000000 points") != std::string::npos);
}

TEST_CASE("sweep study: a 1e8-point grid of keys validated alone is checked per axis value", "[sweep][study]") {
  const Study s = parse(R"(
axes = [ {key = "drive.voltage", from = 1, to = 30, steps = 10000},
         {key = "damping.zeta", from = 1e-3, to = 1e-2, steps = 10000} ]
)");
  REQUIRE(s.points == 100'000'000);
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_NOTHROW(check_grid(s, 2));
  CHECK(seconds_since(t0) < 1.0);  // point by point it was ~37 s
}

// The per-value check finds the same first bad point, with the same message, as a check
// of every point: lone axes, joint axes (the stator length with the feet on it) and both.
TEST_CASE("sweep study: the first bad point is the one a point-by-point check finds", "[sweep][study]") {
  const std::vector<std::string> studies = {
      // a lone axis bad at value 3, ahead of a joint one (stride 2)
      "axes = [ {key = \"drive.voltage\", values = [1, 2, 3, 2e4, 5]},\n"
      "         {key = \"stator.length\", values = [0.028, 0.03]} ]\n",
      // joint: the leading foot is off a short stator only
      "axes = [ {key = \"damping.zeta\", values = [0.01, 0.02]},\n"
      "         {key = \"stator.length\", values = [0.028, 0.021, 0.03]},\n"
      "         {key = \"feet.positions[1]\", values = [0.02, 0.022]} ]\n",
      // both: the joint failure comes first in grid order
      "axes = [ {key = \"stator.length\", values = [0.028, 0.016]},\n"
      "         {key = \"drive.voltage\", values = [1, 2e4]} ]\n",
      // both: the lone failure comes first
      "axes = [ {key = \"drive.voltage\", values = [1, 2e4]},\n"
      "         {key = \"stator.length\", values = [0.028, 0.016]} ]\n",
      // the base (fixed) is bad unless a joint axis fixes it
      "axes = [ {key = \"stator.length\", values = [0.01, 0.028]},\n"
      "         {key = \"drive.voltage\", values = [1, 2, 2e4]} ]\n",
  };
  for (const std::string& text : studies) {
    INFO(text);
    const Study s = parse(text);
    long long brute = -1;
    for (std::int64_t i = 0; i < s.points && brute < 0; ++i) {
      try {
        validate(point_design(s, i));
      } catch (const InputError&) {
        brute = i;
      }
    }
    const Failure f = failure_of(text);
    CHECK(reported_point(f.what) == brute);
  }
}

TEST_CASE("sweep study: an axis that cannot change anything is refused, naming its line and why", "[sweep][study][input]") {
  struct Case {
    std::string text, culprit, why;
  };
  const std::vector<Case> cases = {
      {"axes = [ {key = \"drive.voltage\", values = [1, 2]},\n"
       "         {key = \"table.gamma\", values = [1, 2]} ]\n",
       "s.toml:2: table.gamma", "model.kind=table only"},
      {"axes = [ {key = \"drive.mode\", values = [1, 2]} ]\n[fixed]\ndrive.frequency = 30000\n", "s.toml:1: drive.mode",
       "drive.frequency is set"},
      {"axes = [ {key = \"feet.positions[0]\", from = 0.001, to = 0.002, steps = 3} ]\n[fixed]\nfeet.fractions = [0.3, 0.8]\n",
       "s.toml:1: feet.positions[0]", "feet.fractions is set"},
      {"base = \"thesis_paper1\"\naxes = [ {key = \"contact.stiffness\", values = [1e8, 1e9]} ]\n",
       "s.toml:2: contact.stiffness", "contact.model=compliant only"},  // the rigid floor of Paper I
  };
  for (const Case& c : cases) {
    INFO(c.text);
    const Failure f = failure_of(c.text);
    CHECK(f.culprit == c.culprit);
    CHECK_THAT(f.what, gallop::test::contains_text("this axis cannot change anything"));
    CHECK_THAT(f.what, gallop::test::contains_text(c.why));
  }
  // Kept when another axis varies what decides it: table.gamma along model.kind.
  const Study s = parse(
      "axes = [ {key = \"model.kind\", values = [\"crawler\", \"table\"]},\n"
      "         {key = \"table.gamma\", values = [1, 2]} ]\n");
  CHECK(s.points == 4);
  CHECK_NOTHROW(check_grid(s, 1));
}

TEST_CASE("sweep study: spaces around an axis key are dropped, as --set drops them", "[sweep][study][input]") {
  const Study s = parse("axes = [ {key = \"  table.gamma \", values = [1, 2]} ]\n[fixed]\nmodel.kind = \"table\"\n");
  CHECK(s.axes[0].key == "table.gamma");
  CHECK(point_design(s, 1).table.gamma == 2);
}

TEST_CASE("sweep study: a release that buries a foot is refused up front, not left to failed rows", "[sweep][study][input]") {
  // init.height = 0 at init.phase 0: foot 1's vibration points down at any voltage.
  const Failure f = failure_of(
      "axes = [ {key = \"drive.voltage\", values = [1, 2]},\n"
      "         {key = \"init.height\", values = [1e-5, 0]} ]\n");
  CHECK(f.culprit == "s.toml:2: init.height");
  CHECK_THAT(f.what, gallop::test::contains_text("at grid point 2 of 4 (index 1: drive.voltage=1, init.height=0)"));
  CHECK_THAT(f.what, gallop::test::contains_text("init.height must be at least"));
  // The same as a fixed key names its [fixed] line.
  const Failure g = failure_of("axes = [ {key = \"drive.voltage\", values = [1, 2]} ]\n[fixed]\ninit.height = 0\n");
  CHECK(g.culprit == "s.toml:3: init.height");
}
