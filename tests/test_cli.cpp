// The command-line contract end to end: exit codes, one-line errors naming the culprit,
// output files never damaged, JSON fields of architecture.md.
#include "catch_compat.hpp"
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

using namespace gallop::test;

TEST_CASE("params lists every key with default, unit and meaning", "[cli]") {
  auto r = run_cli("params");
  REQUIRE(r.exit_code == 0);
  for (const char* key : {"model.kind", "model.pitch", "model.beam", "table.gamma", "table.frequency", "stator.length",
                          "stator.width", "stator.thickness", "stator.youngs_modulus", "stator.density", "pzt.length",
                          "pzt.thickness", "pzt.youngs_modulus", "pzt.density", "pzt.d31", "pzt.start", "feet.positions",
                          "feet.fractions", "drive.voltage", "drive.mode", "drive.frequency", "damping.zeta",
                          "contact.restitution", "init.height", "init.velocity", "contact.model", "feet.radius",
                          "floor.material", "floor.youngs_modulus", "floor.poisson", "contact.stiffness", "table.mass"})
    CHECK(r.out.find(key) != std::string::npos);
  auto j = nlohmann::json::parse(run_cli("params --json").out);
  CHECK(j["keys"].size() >= 30);
}

// Bad input: exit code 2, one line on stderr naming the culprit, no output file created
// and an existing one untouched.
TEST_CASE("bad input is rejected with exit code 2 naming the culprit", "[cli][input]") {
  const std::string dir = scratch_dir();
  write_file(dir + "/bad_syntax.toml", "[stator\nlength = 1\n");
  write_file(dir + "/bad_key.toml", "[stator]\nlenght = 0.03\n");
  write_file(dir + "/bad_type.toml", "[drive]\nvoltage = \"thirty\"\n");
  write_file(dir + "/bad_range.toml", "[contact]\nrestitution = 1.5\n");
  struct Case {
    std::string args, culprit;
  };
  const std::vector<Case> cases = {
      {"modes --set stator.lenght=0.03", "stator.lenght"},
      {"modes --set stator.length=abc", "stator.length"},
      {"modes --set stator.length=-1", "stator.length"},
      {"modes --set stator.width=0", "stator.width"},
      {"modes --set contact.restitution=1", "contact.restitution"},
      {"modes --set contact.restitution=-0.2", "contact.restitution"},
      {"modes --set damping.zeta=0", "damping.zeta"},
      {"modes --set damping.zeta=-1e-3", "damping.zeta"},
      {"modes --set contact.model=compliant --set contact.restitution=0", "contact.restitution"},
      {"modes --set feet.positions=0.008,0.05", "feet.positions"},
      {"modes --set feet.positions=-1", "feet.positions"},
      {"modes --set feet.fractions=0.2,1.2", "feet.fractions"},
      {"modes --set pzt.length=0.05", "pzt.length"},
      {"modes --set pzt.start=0.02", "pzt.start"},
      {"modes --set drive.voltage=1e12", "drive.voltage"},
      {"modes --set drive.voltage=nan", "drive.voltage"},
      {"modes --set drive.voltage=inf", "drive.voltage"},
      {"modes --set drive.mode=0", "drive.mode"},
      {"modes --set drive.frequency=-5", "drive.frequency"},
      {"modes --set model.kind=ball", "model.kind"},
      {"modes --set model.beam=spline", "model.beam"},
      {"modes --set model.pitch=maybe", "model.pitch"},
      {"modes --set stator.thickness=1e9", "stator.thickness"},
      {"modes --set stator.density=1e-300", "stator.density"},  // a 2.7e156 Hz drive (derived: analyze)
      {"modes --set model.beam=fe --set stator.density=1e-300", "stator.density"},  // the FE frame's solve fails
      {"simulate --set stator.length=1e-9 --set pzt.length=1e-10 --set feet.fractions=0.2,0.8", "stator.length"},
      {"modes --set floor.material=granite", "floor.material"},
      {"modes --set noequals", "--set noequals"},
      {"modes --config " + dir + "/missing.toml", dir + "/missing.toml"},
      {"modes --config " + dir + "/bad_syntax.toml", dir + "/bad_syntax.toml:"},
      {"modes --config " + dir + "/bad_key.toml", "stator.lenght"},
      {"modes --config " + dir + "/bad_type.toml", "drive.voltage"},
      {"modes --config " + dir + "/bad_range.toml", "contact.restitution"},
      {"modes --config " + dir, dir},
      {"simulate --impacts -5", "--impacts"},
      {"simulate --impacts 1e15", "--impacts"},
      {"simulate --impacts 1000000000000000", "--impacts"},
      {"simulate --transient -1", "--transient"},
      {"simulate --small-angle-limit 0", "--small-angle-limit"},
      {"simulate --small-angle-limit -0.1", "--small-angle-limit"},
      {"simulate --small-angle-limit nan", "--small-angle-limit"},
      {"simulate --small-angle-limit inf", "--small-angle-limit"},
      {"simulate --small-angle-limit wide", "--small-angle-limit"},
      {"simulate --set init.height=-1e-6", "init.height"},
      {"simulate --set init.height=1e-7", "init.height"},  // a foot starts below the floor
      {"simulate --events " + dir + "/no/such/dir/events.csv", "--events"},
      {"simulate --section " + dir, "--section"},
      {"simulate --section " + dir + "/keep.csv", "--section"},  // the same file as --events
      {"nosuchcommand", "nosuchcommand"},
  };
  // An earlier run's event log, which a good run would replace: a bad one keeps it.
  const std::string keep = dir + "/keep.csv";
  const std::string precious = "# gallop simulate events version=earlier\nprecious\n";
  for (const auto& c : cases) {
    write_file(keep, precious);
    std::string args = c.args;
    if (args.rfind("simulate", 0) == 0 && args.find("--events") == std::string::npos) args += " --events " + keep;
    INFO(args);
    auto r = run_cli(args);
    CHECK(r.exit_code == 2);
    CHECK(count_lines(r.err) == 1);
    CHECK(r.err.find(c.culprit) != std::string::npos);
    CHECK(r.out.empty());
    CHECK(slurp(keep) == precious);
  }
  // No temporary left behind either.
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    CHECK(entry.path().string().find(".tmp.") == std::string::npos);
}

TEST_CASE("later --set and --config win, in command-line order", "[cli]") {
  const std::string dir = scratch_dir();
  write_file(dir + "/v10.toml", "[drive]\nvoltage = 10\n");
  auto a = nlohmann::json::parse(run_cli("modes --json --set drive.voltage=20 --config " + dir + "/v10.toml").out);
  auto b = nlohmann::json::parse(run_cli("modes --json --config " + dir + "/v10.toml --set drive.voltage=20").out);
  double amp_a = a["feet"][0]["amplitude_m"], amp_b = b["feet"][0]["amplitude_m"];
  CHECK(amp_b == Approx(2 * amp_a).epsilon(1e-12));
}

TEST_CASE("modes --json has the fields of architecture.md", "[cli]") {
  for (const char* beam : {"analytic", "fe"}) {
    INFO(beam);
    auto r = run_cli(std::string("modes --json --set model.beam=") + beam);
    REQUIRE(r.exit_code == 0);
    auto j = nlohmann::json::parse(r.out);
    REQUIRE(j["modes"].size() >= 3);
    for (const auto& m : j["modes"]) {
      CHECK(m.contains("n"));
      CHECK(m["frequency_hz"].get<double>() > 0);
      CHECK((m["kind"] == "bending" || m["kind"] == "axial"));
      CHECK(m["nodes_m"].is_array());
    }
    REQUIRE(j["feet"].size() == 2);
    for (const auto& f : j["feet"])
      for (const char* field : {"x_m", "amplitude_m", "phase_rad", "gamma"}) CHECK(f.contains(field));
    CHECK(j["mass_kg"].get<double>() > 0);
  }
}

TEST_CASE("an output never replaces an input of the same run", "[cli][input]") {
  const std::string dir = scratch_dir();
  const std::string config = dir + "/own.toml", study = dir + "/own_study.toml";
  const std::string config_text = "[drive]\nvoltage = 20\n";
  const std::string study_text = "base = \"thesis_paper1\"\naxes = [ {key = \"table.gamma\", values = [2]} ]\n[fixed]\nmodel.kind = \"table\"\n"
                                 "init.height = 1e-7\n[run]\ntransient = 5\nimpacts = 5\n";
  write_file(config, config_text);
  write_file(study, study_text);
  for (const std::string& args : {"simulate --config " + config + " --events " + config,
                                  "simulate --config " + config + " --section " + config,
                                  "orbit --config " + config + " --vary drive.voltage=1:2:2 --out " + config,
                                  "sweep " + study + " --out " + study}) {
    INFO(args);
    auto r = run_cli(args);
    CHECK(r.exit_code == 2);
    CHECK(count_lines(r.err) == 1);
    CHECK(r.err.find("overwritten") != std::string::npos);
  }
  CHECK(slurp(config) == config_text);
  CHECK(slurp(study) == study_text);
}

TEST_CASE("simulate --json reports a pitching nominal crawler out_of_model, with its bound and whole-run pitch",
          "[cli][pitch]") {
  // The nominal drive with pitch spins the body far past the small-angle model (the
  // README's "it would tumble"); a low-drive orbit with tiny pitch stays periodic until
  // the bound is set below its pitch.
  const std::string nominal = "simulate --json --set model.pitch=true --set contact.restitution=0.6 "
                              "--set init.height=13.75e-6 --transient 50 --impacts 50";
  auto r = run_cli(nominal);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());  // the class says it; no separate note
  auto j = nlohmann::json::parse(r.out);
  CHECK(j["class"] == "out_of_model");
  CHECK(j["small_angle_limit_rad"].get<double>() == 0.1);
  CHECK(j["max_pitch_run_rad"].get<double>() > 0.1);
  CHECK(j["max_pitch_run_rad"].get<double>() >= j["max_pitch_rad"].get<double>());
  CHECK(j["period"] == 0);
  CHECK(j["cycles"] == 0);
  REQUIRE(j["equations"].is_object());
  CHECK(j["equations"]["class"] != "out_of_model");  // what the small-angle equations did
  CHECK(j["lyapunov"].is_number());                  // computed: of the equations

  const std::string low = "simulate --json --set model.pitch=true --set contact.restitution=0.3 "
                          "--set drive.voltage=0.004 --transient 300 --impacts 100";
  auto p = nlohmann::json::parse(run_cli(low).out);
  CHECK(p["class"] == "periodic");
  CHECK(p["period"] == 16);
  CHECK(p["max_pitch_run_rad"].get<double>() < 0.1);
  CHECK(p["equations"]["class"] == "periodic");
  REQUIRE(p["max_pitch_run_rad"].get<double>() > 1e-5);
  auto t = run_cli(low + " --small-angle-limit 1e-5");
  REQUIRE(t.exit_code == 0);
  auto q = nlohmann::json::parse(t.out);
  CHECK(q["class"] == "out_of_model");
  CHECK(q["small_angle_limit_rad"].get<double>() == 1e-5);
  CHECK(q["max_pitch_run_rad"] == p["max_pitch_run_rad"]);  // the bound changes the class, not the run
  CHECK(q["equations"]["class"] == "periodic");
  CHECK(q["equations"]["period"] == 16);
  CHECK(q["floquet_modulus_max"] == p["floquet_modulus_max"]);
  // The table says it too.
  auto text = run_cli("simulate --set model.pitch=true --set contact.restitution=0.6 --set init.height=13.75e-6 "
                      "--transient 50 --impacts 50");
  REQUIRE(text.exit_code == 0);
  CHECK(text.out.find("class          out_of_model") != std::string::npos);
  // Heave-only never, however tight the bound.
  auto h = nlohmann::json::parse(
      run_cli("simulate --json --set contact.restitution=0.6 --set init.height=13.75e-6 --transient 20 --impacts 20 "
              "--small-angle-limit 1e-300")
          .out);
  CHECK(h["class"] != "out_of_model");
  CHECK(h["max_pitch_run_rad"].get<double>() == 0);
}

// The kept window is held in memory: --impacts beyond the cap (1 GiB at 128 B a point)
// is refused before any work, naming --impacts and the limit; `timeout` bounds a binary
// that would instead start and grow until memory runs out.
TEST_CASE("a kept window that would exceed the memory cap is refused up front", "[cli][input]") {
  const std::string dir = scratch_dir();
  write_file(dir + "/huge_impacts.toml", "base = \"thesis_paper1\"\naxes = [ {key = \"table.gamma\", values = [2]} ]\n[fixed]\n"
                                         "model.kind = \"table\"\n[run]\nimpacts = 1000000000\n");
  for (const std::string& args : {std::string("simulate --impacts 1000000000"),
                                  std::string("simulate --impacts 6710887 --transient 0"),
                                  "orbit --set model.kind=table --vary table.gamma=2:3:2 --impacts 9000000 --out " + dir +
                                      "/never.csv",
                                  "sweep " + dir + "/huge_impacts.toml --out " + dir + "/never.csv"}) {
    INFO(args);
    const std::string base = dir + "/huge";
    const int status = std::system(("timeout 5 " + gallop_binary() + " " + with_paper1(args) + " >" + base + ".out 2>" + base +
                                    ".err </dev/null").c_str());
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 2);
    const std::string err = slurp(base + ".err");
    CHECK(count_lines(err) == 1);
    CHECK((err.find("--impacts") != std::string::npos || err.find("impacts") != std::string::npos));
    CHECK(err.find("6710886") != std::string::npos);
    CHECK(!std::filesystem::exists(dir + "/never.csv"));
  }
  CHECK(run_cli("simulate --set model.kind=table --set table.gamma=2 --transient 0 --impacts 6710886 --max-events 10")
            .exit_code == 0);  // at the cap: accepted (and bounded here by --max-events)
}

// A compliant floor too soft for the body's weight (the static sink (m g / K)^(2/3)
// beyond the foot radius, outside Hertz's law) is refused at once, naming the key; it
// used to run ~15 s and exit 1 ("step limit exceeded in one advance()").
TEST_CASE("a compliant floor that would bury the feet is refused up front", "[cli][input][compliant]") {
  const std::string dir = scratch_dir();
  struct Case {
    std::string args, culprit;
  };
  for (const Case& c : {Case{"simulate --set contact.model=compliant --set contact.stiffness=1e-6", "contact.stiffness"},
                        Case{"simulate --set model.kind=table --set contact.model=compliant --set table.mass=1e6",
                             "table.mass"}}) {
    INFO(c.args);
    const std::string base = dir + "/soft";
    const int status = std::system(("timeout 5 " + gallop_binary() + " " + with_paper1(c.args) + " >" + base + ".out 2>" + base +
                                    ".err </dev/null").c_str());
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 2);
    const std::string err = slurp(base + ".err");
    CHECK(count_lines(err) == 1);
    CHECK(err.rfind("gallop: " + c.culprit + ": ", 0) == 0);
    CHECK(err.find("feet.radius") != std::string::npos);
  }
  // A soft but physical floor (the shipped studies' softest, 1e7) still runs.
  CHECK(run_cli("simulate --set contact.model=compliant --set contact.stiffness=1e7 --transient 5 --impacts 5").exit_code == 0);
}

TEST_CASE("say what the user meant: empty names, file lines, dead axes, shards and partials", "[cli][input]") {
  const std::string dir = scratch_dir() + "/meant";
  std::filesystem::create_directories(dir);
  const auto one_line_exit_2 = [](const CliResult& r, const std::string& start) {
    CHECK(r.exit_code == 2);
    CHECK(count_lines(r.err) == 1);
    CHECK_THAT(r.err, starts_with_text(start));
  };
  // An empty file name is refused, never read as "the default".
  write_file(dir + "/t.toml", "base = \"thesis_paper1\"\naxes = [ {key = \"table.gamma\", values = [1, 1.5]} ]\n[fixed]\nmodel.kind = \"table\"\n"
                              "[run]\ntransient = 10\nimpacts = 10\n");
  one_line_exit_2(run_cli("sweep " + dir + "/t.toml --out ''"), "gallop: --out: empty file name");
  CHECK_FALSE(std::filesystem::exists(dir + "/t.csv"));
  one_line_exit_2(run_cli("simulate --events ''"), "gallop: --events: empty file name");
  one_line_exit_2(run_cli("orbit --vary drive.voltage=1:2:2 --out ''"), "gallop: --out: empty file name");
  // A --config value out of range names its file and line.
  write_file(dir + "/bad.toml", "[contact]\nrestitution = 1.5\n");
  one_line_exit_2(run_cli("simulate --config " + dir + "/bad.toml"), "gallop: " + dir + "/bad.toml:2: contact.restitution:");
  // ... unless a later --set replaced it.
  CHECK(run_cli("simulate --config " + dir + "/bad.toml --set contact.restitution=0.5 --impacts 10 --transient 0").exit_code == 0);
  // An orbit diagram over a key that changes nothing, or a foot that does not exist.
  one_line_exit_2(run_cli("orbit --vary table.gamma=1:2:3 --out " + dir + "/o.csv"),
                  "gallop: table.gamma: varying it cannot change anything");
  one_line_exit_2(run_cli("orbit --vary 'feet.positions[2]=0.001:0.002:3' --out " + dir + "/o.csv"),
                  "gallop: feet.positions[2]: there is no foot 2");
  CHECK_FALSE(std::filesystem::exists(dir + "/o.csv"));
  // Merge: a shard with CRLF line ends or a renamed column says so (the fingerprints agree).
  REQUIRE(run_cli("sweep " + dir + "/t.toml --shard 1/2 --quiet --out " + dir + "/s1.csv").exit_code == 0);
  REQUIRE(run_cli("sweep " + dir + "/t.toml --shard 2/2 --quiet --out " + dir + "/s2.csv").exit_code == 0);
  std::string crlf;
  for (char c : slurp(dir + "/s2.csv")) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  write_file(dir + "/s2_crlf.csv", crlf);
  one_line_exit_2(run_cli("merge " + dir + "/s1.csv " + dir + "/s2_crlf.csv --out " + dir + "/m.csv"),
                  "gallop: " + dir + "/s2_crlf.csv: has Windows line ends (CRLF");
  std::string renamed = slurp(dir + "/s2.csv");
  renamed.replace(renamed.find("\nindex,"), 7, "\nidx,");
  write_file(dir + "/s2_renamed.csv", renamed);
  const CliResult r = run_cli("merge " + dir + "/s1.csv " + dir + "/s2_renamed.csv --out " + dir + "/m.csv");
  one_line_exit_2(r, "gallop: " + dir + "/s2_renamed.csv: has the same study's fingerprint but another column header");
  CHECK_THAT(r.err, contains_text("column 1 is 'idx'"));
  CHECK_FALSE(std::filesystem::exists(dir + "/m.csv"));
  CHECK(run_cli("merge " + dir + "/s1.csv " + dir + "/s2.csv --out " + dir + "/m.csv").exit_code == 0);
  // A folder where the sweep keeps its partial rows is named as that, not as --out.
  std::filesystem::create_directories(dir + "/p.csv.partial");
  one_line_exit_2(run_cli("sweep " + dir + "/t.toml --out " + dir + "/p.csv"),
                  "gallop: " + dir + "/p.csv.partial: is a directory where this sweep keeps its partial rows");
}
