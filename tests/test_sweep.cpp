// Sweeps: rows in grid order whatever the threads, chunks and shards; stop and resume
// at any byte; merge checks; flat memory; and end to end through the binary: 1 vs 2
// threads, a 3-way shard merge, SIGKILL and SIGINT then --resume, bad studies.
// (Test names start with "sweep" for ctest -R sweep.)
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include "catch_compat.hpp"
#include <chrono>
#include <filesystem>
#include <sstream>
#include <thread>

#include "cli_runner.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/sweep/basins.hpp"
#include "gallop/sweep/study.hpp"
#include "gallop/sweep/sweep.hpp"
#include "gallop/bench/sweep_bench.hpp"
#include "gallop/sweep/sweep_csv.hpp"
#include "kept_window.hpp"

using namespace gallop;
using namespace gallop::test;
namespace fs = std::filesystem;

namespace {

// ---- in-process: a fake, deterministic point with a scrambled cost ----------------

void spin(unsigned iterations) {
  volatile unsigned x = 0;
  for (unsigned i = 0; i < iterations; ++i) x = x + i;
}

PointResult fake_point(const Design& d, const RunOptions&) {
  const unsigned h = static_cast<unsigned>(d.drive.voltage * 7919 + d.contact.restitution * 104729);
  spin((h % 13) * 2000);  // points finish out of order on several threads
  PointResult r;
  SimulationSummary& s = r.run;
  s.classification.motion = h % 3 == 0 ? MotionClass::periodic : h % 3 == 1 ? MotionClass::aperiodic : MotionClass::resting;
  s.classification.period = s.classification.motion == MotionClass::periodic ? static_cast<int>(h % 5 + 1) : 0;
  s.classification.cycles = s.classification.period;
  s.max_height_m = d.drive.voltage * 1e-6 / (1 + d.contact.restitution);
  r.feet = 2;
  s.contact_fraction = {d.contact.restitution / 3, 0.1 + d.contact.restitution / 7};
  r.gamma = {d.drive.voltage * 41.5, d.drive.voltage * 37.25};
  s.impacts = static_cast<std::int64_t>(h % 1000);
  s.contact_force_mean_n = {d.drive.voltage * 1e-3, d.contact.restitution * 1e-2};
  s.contact_force_peak_n = {d.drive.voltage * 0.1, d.contact.restitution + 1};
  s.max_pitch_rad = d.contact.restitution * 1e-3;
  s.max_pitch_run_rad = d.contact.restitution * 2e-3;
  return r;
}

const char* fake_study_text = R"(
base = "thesis_paper1"
axes = [ {key = "drive.voltage", from = 5, to = 60, steps = 37},
         {key = "contact.restitution", values = [0.3, 0.45, 0.6, 0.75, 0.9, 0.1, 0.2, 0.35, 0.5, 0.65, 0.8]} ]
)";

std::string rows_of(const Study& s, SweepOptions o, SweepOutcome* outcome = nullptr) {
  if (!o.evaluate) o.evaluate = fake_point;
  std::string rows;
  SweepOutcome r = run_sweep(s, o, [&rows](std::string_view chunk) { rows.append(chunk); });
  if (outcome) *outcome = r;
  return rows;
}

std::string whole_file(const Study& s, int threads = 1) {
  SweepOptions o;
  o.threads = threads;
  return csv_preamble(s, Shard{}) + rows_of(s, o);
}

// ---- end to end: the built binary ------------------------------------------------

const char* table_study = R"(
# the bouncing-ball table limit: fast points, a mix of classes
base = "thesis_paper1"
axes = [ {key = "table.gamma", from = 1.2, to = 6, steps = 20},
         {key = "contact.restitution", from = 0.3, to = 0.85, steps = 10} ]
[fixed]
model.kind = "table"
init.height = 1e-7
[run]
transient = 100
impacts = 100
)";

// Big enough that a kill after a few rows lands in the middle (~0.4 s on one thread).
const char* slow_study = R"(
base = "thesis_paper1"
axes = [ {key = "table.gamma", from = 1.2, to = 6, steps = 40},
         {key = "contact.restitution", from = 0.3, to = 0.85, steps = 25} ]
[fixed]
model.kind = "table"
init.height = 1e-7
[run]
transient = 200
impacts = 200
)";

std::string scratch(const std::string& name) {
  const std::string dir = scratch_dir() + "/sweep";
  fs::create_directories(dir);
  return dir + "/" + name;
}

bool exists(const std::string& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

int count_newlines(const std::string& path) { return count_data_lines(slurp(path)); }

// The binary in the background (exec'd by sh, so the pid is gallop's own).
pid_t spawn(const std::string& args, const std::string& base) {
  const std::string cmd = "exec " + std::string(GALLOP_BINARY) + " " + args + " >" + base + ".out 2>" + base + ".err </dev/null";
  pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Wait until `partial` holds at least `rows` rows (beyond the header and the `#` lines) while
// `pid` runs; false if the sweep ended first.
bool wait_for_rows(pid_t pid, const std::string& partial, int rows) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    if (exists(partial) && count_newlines(partial) >= 1 + rows) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

int wait_exit(pid_t pid, int* signal_number = nullptr) {
  int status = 0;
  waitpid(pid, &status, 0);
  if (signal_number) *signal_number = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The uninterrupted CSV of slow_study (computed once for the tests that need it).
const std::string& slow_reference() {
  static const std::string csv = [] {
    write_file(scratch("slow.toml"), slow_study);
    const std::string out = scratch("slow_reference.csv");
    auto r = run_cli("sweep " + scratch("slow.toml") + " --threads 2 --out " + out);
    REQUIRE(r.exit_code == 0);
    return slurp(out);
  }();
  return csv;
}

// A whole single-threaded sweep of `s` with the real evaluate_point, as CSV rows split
// into fields (the header first; the `#` preamble left out).
std::vector<std::vector<std::string>> sweep_rows(const Study& s) {
  SweepOptions o;
  o.threads = 1;  // evaluate empty: the real evaluate_point
  std::string text = csv_preamble(s, Shard{});
  run_sweep(s, o, [&text](std::string_view chunk) { text.append(chunk); });
  std::vector<std::vector<std::string>> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#", 0) == 0) continue;
    std::vector<std::string> f;
    std::string field;
    std::istringstream ls(line);
    while (std::getline(ls, field, ',')) f.push_back(field);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    out.push_back(f);
  }
  return out;
}

}  // namespace

TEST_CASE("sweep: rows come in grid order whatever the thread count, chunking and shard split", "[sweep]") {
  const Study s = parse_study(fake_study_text, "fake.toml");
  REQUIRE(s.points == 37 * 11);
  const std::string one = whole_file(s, 1);
  CHECK(whole_file(s, 2) == one);
  CHECK(whole_file(s, 4) == one);
  CHECK(count_lines(one) == 2 + 37 * 11);
  // Indices increase by one.
  std::istringstream lines(one);
  std::string line;
  std::getline(lines, line);
  std::getline(lines, line);
  for (std::int64_t i = 0; std::getline(lines, line); ++i) REQUIRE(line.rfind(std::to_string(i) + ",", 0) == 0);

  for (int n : {2, 3, 5}) {
    std::vector<std::string> texts;
    for (int k = 1; k <= n; ++k) {
      SweepOptions o;
      o.threads = 2;
      o.shard = Shard{k, n};
      texts.push_back(csv_preamble(s, o.shard) + rows_of(s, o));
    }
    std::vector<std::istringstream> streams;
    streams.reserve(texts.size());
    std::vector<MergeInput> inputs;
    for (int k = n; k-- > 0;) {  // any order
      streams.emplace_back(texts[k]);
      inputs.push_back({"shard" + std::to_string(k + 1), &streams.back()});
    }
    std::ostringstream merged;
    CHECK(merge_shards(inputs, merged) == s.points);
    CHECK(merged.str() == one);
  }
}

TEST_CASE("sweep: a stop request writes the points finished before it in order and resumes exactly", "[sweep]") {
  const Study s = parse_study(fake_study_text, "fake.toml");
  const std::string full = rows_of(s, SweepOptions{});
  std::atomic<bool> stop{false};
  std::atomic<int> evaluated{0};
  SweepOptions o;
  o.threads = 2;
  o.stop = &stop;
  o.evaluate = [&](const Design& d, const RunOptions& r) {
    if (++evaluated == 60) stop = true;
    return fake_point(d, r);
  };
  SweepOutcome first;
  const std::string part = rows_of(s, o, &first);
  CHECK_FALSE(first.complete);
  // Points not started when the stop came are not (at most the 8 chunks in flight).
  CHECK(first.done >= 50);
  CHECK(first.done < s.points);
  CHECK(count_lines(part) == first.done);
  CHECK(full.compare(0, part.size(), part) == 0);
  SweepOptions rest;
  rest.threads = 2;
  rest.first = first.done;
  SweepOutcome second;
  CHECK(part + rows_of(s, rest, &second) == full);
  CHECK(second.complete);
}

TEST_CASE("sweep: a stop request abandons the points running, which are neither rows nor failures", "[sweep][signal]") {
  // The 100th point evaluated runs a simulation that would take minutes; the stop comes
  // while it runs.
  const Study s = parse_study(fake_study_text, "fake.toml");
  const std::string full = rows_of(s, SweepOptions{});
  std::atomic<bool> stop{false};
  SweepOptions o;
  o.threads = 2;
  o.stop = &stop;
  std::atomic<bool> long_point_cancelled{false};
  std::atomic<int> evaluated{0};
  o.evaluate = [&](const Design& d, const RunOptions& r) {
    if (++evaluated == 100) {
      REQUIRE(r.simulate.cancel == &stop);
      Design crawler;
      SimulateOptions endless = r.simulate;
      endless.transient = 100'000'000;
      std::thread stopper([&stop] {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        stop = true;
      });
      try {
        simulate(crawler, analyze(crawler), endless);
      } catch (const Cancelled&) {
        long_point_cancelled = true;
        stopper.join();
        throw;
      }
      stopper.join();
    }
    return fake_point(d, r);
  };
  SweepOutcome first;
  const auto start = std::chrono::steady_clock::now();
  const std::string part = rows_of(s, o, &first);
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(5));
  CHECK(long_point_cancelled);
  CHECK_FALSE(first.complete);
  CHECK(first.failed == 0);
  CHECK(first.done < 110);  // not past the long point (at most 8 chunks of 1 in flight)
  CHECK(count_lines(part) == first.done);
  CHECK(part.find("failed") == std::string::npos);
  CHECK(full.compare(0, part.size(), part) == 0);
  SweepOptions rest;
  rest.threads = 2;
  rest.first = first.done;
  CHECK(part + rows_of(s, rest) == full);
}

TEST_CASE("sweep: simulate and a census stop within a fraction of a second of their cancel flag", "[sweep][signal]") {
  Design crawler;
  const BeamResponse beam = analyze(crawler);
  SimulateOptions endless;
  endless.transient = 100'000'000;
  std::atomic<bool> cancel{true};
  endless.cancel = &cancel;
  CHECK_THROWS_AS(simulate(crawler, beam, endless), Cancelled);  // at the first event
  cancel = false;
  std::thread stopper([&cancel] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    cancel = true;
  });
  const auto start = std::chrono::steady_clock::now();
  CHECK_THROWS_AS(simulate(crawler, beam, endless), Cancelled);
  stopper.join();
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(2));
  // A census of many short runs: each run looks at the flag at its first event.
  RunOptions run;
  run.simulate.transient = 5;
  run.simulate.impacts = 5;
  run.simulate.cancel = &cancel;
  BasinSpec spec;
  spec.random = true;
  spec.samples = 100'000;
  ReleaseAxis phase;
  phase.key = "init.phase";
  phase.to = 6.283185307179586;
  spec.axes.push_back(phase);
  CHECK_THROWS_AS(run_basins(crawler, run, spec, 1), Cancelled);
  // Without a flag nothing changes: the same summary as before.
  SimulateOptions plain;
  plain.transient = 50;
  plain.impacts = 50;
  SimulateOptions watched = plain;
  cancel = false;
  watched.cancel = &cancel;
  const SimulationSummary a = simulate(crawler, beam, plain), b = simulate(crawler, beam, watched);
  CHECK(a.events == b.events);
  CHECK(a.classification.motion == b.classification.motion);
  CHECK(a.max_height_m == b.max_height_m);
}

TEST_CASE("sweep: a point that throws is a failed row and the sweep goes on", "[sweep]") {
  const Study s = parse_study(fake_study_text, "fake.toml");
  SweepOptions o;
  o.threads = 2;
  o.evaluate = [](const Design& d, const RunOptions& r) {
    if (d.contact.restitution == 0.9) throw NumericalError("no convergence");
    return fake_point(d, r);
  };
  SweepOutcome out;
  const std::string rows = rows_of(s, o, &out);
  CHECK(out.complete);
  CHECK(out.failed == 37);
  CHECK(out.first_failed == 4);
  CHECK(out.first_failure == "no convergence");
  CHECK(rows.find("\n4,5,0.9,failed,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,\n") != std::string::npos);  // 39 empty result fields
}

TEST_CASE("sweep: the header names every column and contact.model=compliant sweeps like any key", "[sweep]") {
  const Study s = parse_study(R"(
base = "thesis_paper1"
axes = [ {key = "contact.model", values = ["rigid", "compliant"]},
         {key = "floor.material", values = ["delrin", "plexiglas"]} ]
[run]
transient = 60
impacts = 60
)", "compliant.toml");
  const std::vector<std::vector<std::string>> lines = sweep_rows(s);
  REQUIRE(lines.size() == 5);
  const std::vector<std::string> header = {
      "index", "contact.model", "floor.material", "class", "period", "cycles", "lyapunov", "floquet_modulus_max",
      "max_height_m", "contact_fraction_0", "contact_fraction_1", "gamma_0", "gamma_1", "impacts",
      "contact_force_mean_n_0", "contact_force_mean_n_1", "contact_force_peak_n_0", "contact_force_peak_n_1",
      "max_pitch_rad", "max_pitch_run_rad", "sticks", "unsettled_reason", "mean_indentation_m_0", "mean_indentation_m_1",
      "speed_m_s", "speed_stderr_m_s", "output_power_w", "output_power_stderr_w", "input_power_w", "efficiency", "slip_fraction_0", "slip_fraction_1",
      "gait_repeats", "sticks_per_pattern", "resolved_impacts", "window_transient_points", "window_transient_periods",
      "window_transient_rule", "window_kept_points", "window_kept_periods", "window_kept_rule",
      "rigid_sink_ratio", "rigid_outside"};
  CHECK(lines[0] == header);
  auto col = [&header](const std::vector<std::string>& row, const std::string& name) {
    const auto at = std::find(header.begin(), header.end(), name) - header.begin();
    REQUIRE(static_cast<std::size_t>(at) < row.size());
    return std::stod(row[at]);
  };
  Design nominal;
  const double weight = analyze(nominal).plant.body.mass_kg * standard_gravity;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const auto& row = lines[r];
    REQUIRE(row.size() == header.size());
    CHECK(row[1] == (r <= 2 ? "rigid" : "compliant"));
    CHECK(row[3] != "failed");
    // The floor carries the weight on average, to the momentum change over the window
    // (kept_window.hpp: computed from the same run's events, simulated again with a tap),
    // and no force is negative.
    const double m0 = col(row, "contact_force_mean_n_0"), m1 = col(row, "contact_force_mean_n_1");
    CHECK(m0 >= 0);
    CHECK(m1 >= 0);
    Design d;
    set_key(d, "contact.model", row[1]);
    set_key(d, "floor.material", row[2]);
    validate(d);
    const BeamResponse beam = analyze(d);
    std::vector<Event> tape;
    const SimulationSummary again = simulate(d, beam, s.run.simulate, [&tape](const Event& ev) { tape.push_back(ev); });
    REQUIRE(again.contact_force_mean_n.size() == 2);
    CHECK(again.contact_force_mean_n[0] == m0);  // the row is that run's
    CHECK(again.contact_force_mean_n[1] == m1);
    const Window w = kept_window(tape, initial_state(d, contact_system(d, beam)), again, s.run.simulate.transient,
                                 beam.plant.omega_rad_s);
    const double theorem = momentum_mean_force(w, beam.plant.body.mass_kg, beam.plant.gravity);
    INFO(row[1] << " on " << row[2] << ": sum F / m g - 1 = " << (m0 + m1) / weight - 1 << ", the theorem's "
                << theorem / weight - 1 << ", residual / m g " << (m0 + m1 - theorem) / weight);
    CHECK(std::fabs(m0 + m1 - theorem) < 1e-12 * weight);  // both engines' impulses balance to rounding
    const auto indentation_at = std::find(header.begin(), header.end(), "mean_indentation_m_0") - header.begin();
    if (row[1] == "rigid") CHECK(row[indentation_at].empty());
    if (row[1] == "compliant") {
      for (int i = 0; i < 2; ++i) {
        const std::string k = std::to_string(i);
        CHECK(col(row, "mean_indentation_m_" + k) > 0);
        CHECK(col(row, "mean_indentation_m_" + k) < 1e-5);  // a few 0.1 um under the crawler's weight
        CHECK(col(row, "contact_fraction_" + k) > 0);
        CHECK(col(row, "contact_fraction_" + k) < 1);
        CHECK(col(row, "contact_force_peak_n_" + k) > col(row, "contact_force_mean_n_" + k));
      }
    }
  }
  // With rigid contact the floor preset sets only the friction coefficient (0.25 on Delrin,
  // 0.5 on Plexiglas): heave-only, friction drives the surge and not the vertical motion,
  // so every column before the speed is the same and the speed is not.
  const auto speed_at = std::find(header.begin(), header.end(), "speed_m_s") - header.begin();
  CHECK(std::vector<std::string>(lines[1].begin() + 3, lines[1].begin() + speed_at) ==
        std::vector<std::string>(lines[2].begin() + 3, lines[2].begin() + speed_at));
  CHECK(lines[1][speed_at] != lines[2][speed_at]);
  CHECK_FALSE(lines[3][speed_at].empty());  // compliant contact: friction too (heave-only)
  CHECK(std::vector<std::string>(lines[3].begin() + 3, lines[3].end()) !=
        std::vector<std::string>(lines[4].begin() + 3, lines[4].end()));
}

TEST_CASE("sweep: a partial file cut at any byte resumes to the same bytes", "[sweep]") {
  const Study s = parse_study(R"(
base = "thesis_paper1"
axes = [ {key = "drive.voltage", from = 5, to = 60, steps = 6},
         {key = "contact.restitution", values = [0.3, 0.6, 0.9]} ]
)",
                              "small.toml");
  const std::string full = whole_file(s);
  const std::string preamble = csv_preamble(s, Shard{});
  for (std::size_t cut = 0; cut <= full.size(); ++cut) {
    std::istringstream in(full.substr(0, cut));
    const PartialScan scan = scan_partial(in, s, Shard{}, "p.csv.partial");
    REQUIRE(scan.valid_bytes <= cut);
    SweepOptions o;
    o.first = scan.rows;
    const std::string head = scan.valid_bytes ? full.substr(0, scan.valid_bytes) : preamble;
    REQUIRE(head + rows_of(s, o) == full);
  }
  // A corrupt row (a torn write after a power cut) ends the kept prefix there.
  std::string bad = full;
  const std::size_t row3 = bad.find("\n3,") + 1;
  bad[row3] = '\0';
  std::istringstream in(bad);
  const PartialScan scan = scan_partial(in, s, Shard{}, "p.csv.partial");
  CHECK(scan.rows == 3);
  CHECK(scan.valid_bytes == row3);
  // Another study's partial is refused, naming the file.
  const Study other = parse_study(fake_study_text, "fake.toml");
  std::istringstream foreign(whole_file(other));
  CHECK_THROWS_WITH(scan_partial(foreign, s, Shard{}, "p.csv.partial"), gallop::test::contains_text("p.csv.partial: belongs to another"));
  std::istringstream wrong_shard(full);
  CHECK_THROWS_AS(scan_partial(wrong_shard, s, Shard{1, 2}, "p.csv.partial"), InputError);
}

TEST_CASE("sweep: merge refuses foreign, repeated, missing, incomplete and shuffled shards", "[sweep][input]") {
  const Study s = parse_study(fake_study_text, "fake.toml");
  const Study other = parse_study(R"(axes = [ {key = "drive.voltage", values = [1, 2, 3]} ])", "o.toml");
  auto shard_text = [](const Study& st, int k, int n) {
    SweepOptions o;
    o.shard = Shard{k, n};
    return csv_preamble(st, o.shard) + rows_of(st, o);
  };
  const std::string a = shard_text(s, 1, 3), b = shard_text(s, 2, 3), c = shard_text(s, 3, 3);
  auto merge_error = [](std::vector<std::pair<std::string, std::string>> files) -> std::string {
    std::vector<std::istringstream> streams;
    streams.reserve(files.size());
    std::vector<MergeInput> inputs;
    for (auto& [name, text] : files) {
      streams.emplace_back(text);
      inputs.push_back({name, &streams.back()});
    }
    std::ostringstream out;
    try {
      merge_shards(inputs, out);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(merged)";
  };
  CHECK(merge_error({{"a", a}, {"b", b}, {"c", c}}) == "(merged)");
  CHECK_THAT(merge_error({{"a", a}, {"b", b}}), gallop::test::starts_with_text("shard 3/3: missing"));
  CHECK_THAT(merge_error({{"a", a}, {"b", b}, {"b2", b}, {"c", c}}), gallop::test::starts_with_text("b2: is shard 2/3 again"));
  CHECK_THAT(merge_error({{"a", a}, {"o", shard_text(other, 2, 3)}, {"c", c}}), gallop::test::starts_with_text("o: is from another study"));
  CHECK_THAT(merge_error({{"a", a}, {"b", shard_text(s, 2, 4)}, {"c", c}}), gallop::test::starts_with_text("b: is shard 2/4"));
  CHECK_THAT(merge_error({{"a", a}, {"b", b.substr(0, b.size() - 1)}, {"c", c}}), gallop::test::starts_with_text("b:"));
  CHECK_THAT(merge_error({{"a", a}, {"b", b.substr(0, b.rfind('\n', b.size() - 2) + 1)}, {"c", c}}),
             gallop::test::starts_with_text("b: is incomplete"));
  CHECK_THAT(merge_error({{"a", a}, {"b", b + b.substr(b.rfind('\n', b.size() - 2) + 1)}, {"c", c}}),
             gallop::test::starts_with_text("b:"));
  // A row moved to another shard: the lost and the duplicated point are caught.
  std::string shuffled = a;
  const std::size_t second_row = shuffled.find("\n3,") + 1;
  shuffled.replace(second_row, 2, "6,");
  CHECK_THAT(merge_error({{"a", shuffled}, {"b", b}, {"c", c}}), gallop::test::contains_text("expected point 3, found point 6"));
  CHECK_THAT(merge_error({{"x", "index,a\n1,2\n"}}), gallop::test::starts_with_text("x: is not a gallop sweep CSV"));
}

TEST_CASE("sweep: memory stays flat as the grid grows", "[sweep]") {
  // 200,000 points through the whole machinery (validation, generation, ordering,
  // formatting); the rows are counted and dropped as a file writer would.
  const Study s = parse_study(R"(
base = "thesis_paper1"
axes = [ {key = "drive.voltage", from = 1, to = 60, steps = 500},
         {key = "contact.restitution", from = 0.1, to = 0.9, steps = 400} ]
)",
                              "big.toml");
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  check_grid(s, 2);
  SweepOptions o;
  o.threads = 2;
  o.evaluate = [](const Design& d, const RunOptions&) {
    PointResult r;
    r.run.max_height_m = d.drive.voltage;
    return r;
  };
  std::int64_t bytes = 0;
  SweepOutcome out = run_sweep(s, o, [&bytes](std::string_view rows) { bytes += static_cast<std::int64_t>(rows.size()); });
  rusage after{};
  getrusage(RUSAGE_SELF, &after);
  CHECK(out.complete);
  CHECK(bytes > 200'000 * 20);
#ifndef __SANITIZE_ADDRESS__  // AddressSanitizer's quarantine keeps freed memory resident
  CHECK(after.ru_maxrss - before.ru_maxrss < 32 * 1024);  // KB: the grid's CSV alone is ~10 MB
#endif
}

TEST_CASE("sweep: the speedup helper times 1 and 2 threads", "[sweep]") {
  // The evaluator keeps its own clock: call k of the helper's warm-up (the last 2 x 2
  // points), its 1-thread run and its 2-thread run. A run's wall time is at least its
  // evaluations' time, all of it on one thread and half of it on two, so the speedup is
  // at most 2 x seconds_1 / busy_2. (The speedup itself is a benchmark, gallop bench.)
  const Study s = parse_study(R"(axes = [ {key = "drive.voltage", from = 1, to = 60, steps = 40} ])", "bench.toml");
  std::atomic<int> calls{0};
  std::vector<double> busy(3 * 40, 0.0);
  const SweepSpeedup r = measure_sweep_speedup(s, 2, [&](const Design& d, const RunOptions& run) {
    const int k = calls++;
    const auto t0 = std::chrono::steady_clock::now();
    spin(200'000);
    PointResult out = fake_point(d, run);
    if (k < static_cast<int>(busy.size())) busy[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  });
  CHECK(r.points == 40);
  CHECK(r.threads == 2);
  CHECK(calls == 4 + 40 + 40);
  double busy_1 = 0, busy_2 = 0;
  for (int k = 4; k < 44; ++k) busy_1 += busy[k];
  for (int k = 44; k < 84; ++k) busy_2 += busy[k];
  REQUIRE(busy_1 > 0);
  REQUIRE(busy_2 > 0);
  CHECK(r.seconds_1 >= busy_1);
  CHECK(r.seconds_n >= busy_2 / 2);
  CHECK(r.speedup <= 2 * r.seconds_1 / busy_2);
  CHECK(speedup_study().points >= 64);
}

TEST_CASE("sweep cli: the CSV is byte-identical for 1 and 2 threads and for a 3-way shard merge", "[sweep][cli]") {
  const std::string study = scratch("table.toml");
  write_file(study, table_study);
  auto r1 = run_cli("sweep " + study + " --threads 1 --out " + scratch("t1.csv"));
  REQUIRE(r1.exit_code == 0);
  // Off a terminal: no progress line in a short run, the closing summary only.
  CHECK(r1.err.rfind("gallop sweep: 200 points (200 computed) in ", 0) == 0);
  CHECK(r1.err.find("gallop: wrote " + scratch("t1.csv") + "\n") != std::string::npos);
  auto r2 = run_cli("sweep " + study + " --threads 2 --out " + scratch("t2.csv"));
  REQUIRE(r2.exit_code == 0);
  const std::string one = slurp(scratch("t1.csv"));
  CHECK(count_data_lines(one) == 1 + 200);
  CHECK(one.rfind("# gallop sweep format=8 points=200 shard=1/1 fingerprint=", 0) == 0);
  CHECK(slurp(scratch("t2.csv")) == one);
  // Shards without --out get their default names next to the study.
  std::string shards;
  for (int k : {2, 3, 1}) {
    auto r = run_cli("sweep " + study + " --threads 2 --shard " + std::to_string(k) + "/3");
    REQUIRE(r.exit_code == 0);
    shards += ' ';
    shards += scratch("table.shard-" + std::to_string(k) + "-of-3.csv");
  }
  auto m = run_cli("merge" + shards + " --out " + scratch("merged.csv"));
  REQUIRE(m.exit_code == 0);
  CHECK(slurp(scratch("merged.csv")) == one);
  // Without --out the whole map goes next to the study.
  REQUIRE(run_cli("sweep " + study).exit_code == 0);
  CHECK(slurp(scratch("table.csv")) == one);
}

TEST_CASE("sweep cli: a sweep killed with SIGKILL (twice) resumes to the uninterrupted CSV", "[sweep][cli]") {
  const std::string& reference = slow_reference();
  const std::string out = scratch("killed.csv");
  fs::remove(out);
  fs::remove(out + ".partial");
  const std::string args = "sweep " + scratch("slow.toml") + " --threads 1 --out " + out + " --resume";
  for (int rows : {5, 150}) {
    const pid_t pid = spawn(args, scratch("killed"));
    REQUIRE(wait_for_rows(pid, out + ".partial", rows));
    kill(pid, SIGKILL);
    int sig = 0;
    wait_exit(pid, &sig);
    CHECK(sig == SIGKILL);
    CHECK_FALSE(exists(out));  // never a half-written result
    CHECK(exists(out + ".partial"));
  }
  auto r = run_cli(args);  // on one thread too: the split of work does not matter
  REQUIRE(r.exit_code == 0);
  CHECK(slurp(out) == reference);
  CHECK_FALSE(exists(out + ".partial"));
}

TEST_CASE("sweep cli: SIGINT keeps the finished points, says how to resume, and --resume completes", "[sweep][cli]") {
  const std::string& reference = slow_reference();
  const std::string out = scratch("interrupted.csv");
  fs::remove(out);
  fs::remove(out + ".partial");
  const std::string base = scratch("interrupted");
  const pid_t pid = spawn("sweep " + scratch("slow.toml") + " --threads 2 --out " + out, base);
  REQUIRE(wait_for_rows(pid, out + ".partial", 5));
  kill(pid, SIGINT);
  CHECK(wait_exit(pid) == 130);
  const std::string err = slurp(base + ".err");
  CHECK_THAT(err, gallop::test::contains_text("interrupted after"));
  CHECK_THAT(err, gallop::test::contains_text("--resume"));
  CHECK_FALSE(exists(out));
  // What is there is a prefix of the answer, in order, cut at a row.
  const std::string partial = slurp(out + ".partial");
  CHECK(reference.compare(0, partial.size(), partial) == 0);
  CHECK(partial.back() == '\n');
  // Without --resume the partial is not thrown away.
  auto refused = run_cli("sweep " + scratch("slow.toml") + " --out " + out);
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.err, gallop::test::contains_text(out + ".partial"));
  CHECK_THAT(refused.err, gallop::test::contains_text("--resume"));
  CHECK(slurp(out + ".partial") == partial);
  auto r = run_cli("sweep " + scratch("slow.toml") + " --threads 2 --out " + out + " --resume");
  REQUIRE(r.exit_code == 0);
  CHECK(slurp(out) == reference);
  // --resume on a finished map is a no-op.
  auto again = run_cli("sweep " + scratch("slow.toml") + " --out " + out + " --resume");
  CHECK(again.exit_code == 0);
  CHECK(slurp(out) == reference);
}

TEST_CASE("sweep cli: bad study files exit 2 naming the culprit and leave the output untouched", "[sweep][cli][input]") {
  const std::string axis = "axes = [ {key=\"table.gamma\", from=1, to=3, steps=3} ]\n[fixed]\nmodel.kind=\"table\"\n";
  struct Case {
    std::string name, text, culprit;
  };
  const std::vector<Case> cases = {
      {"b01", axis + "[runs]\nimpacts = 3\n", "b01.toml:4: runs"},
      {"b02", "axes = [ {key=\"table.gamma\", from=1, to=3, steps=3, step=1} ]\n", "b02.toml:1: axes[0].step"},
      {"b03", "axes = [ {key=\"table.gamma\", from=\"one\", to=3, steps=3} ]\n", "b03.toml:1: axes[0].from"},
      {"b04", "axes = [ {key=\"table.gamma\", from=1, to=3, steps=0} ]\n", "b04.toml:1: axes[0].steps"},
      {"b05", "axes = [ {key=\"contact.restitution\", values=[]} ]\n", "b05.toml:1: axes[0].values"},
      {"b06", "axes = [ {key=\"damping.zeta\", from=-1, to=0.1, steps=3, scale=\"log\"} ]\n", "b06.toml:1: axes[0].from"},
      {"b07", "axes = [ {key=\"table.gama\", from=1, to=3, steps=3} ]\n", "b07.toml:1: table.gama"},
      {"b08", "axes = [ {key=\"contact.restitution\", from=0.5, to=1.5, steps=3} ]\n", "b08.toml:1: contact.restitution"},
      {"b09", "axes = [ {key=\"contact.restitution\", values=[0.2,\n 0.5,\n 1.0]} ]\n", "b09.toml:3: contact.restitution"},
      {"b10", axis + "contact.restitution = -1\n", "b10.toml:4: contact.restitution"},
      {"b11", axis + "[run]\nimpacts = 0\n", "b11.toml:5: run.impacts"},
      {"b12", axis + "[run]\ntransient = 1.5\n", "b12.toml:5: run.transient"},
      {"b13", axis + "[output]\ncsv = false\n", "b13.toml:5: output.csv"},
      {"b14", "axes = []\n", "b14.toml:1: axes"},
      {"b15", "[fixed]\nmodel.kind=\"table\"\n", "b15.toml"},
      {"b16", axis + "table.gamma = 2\n", "b16.toml:4: table.gamma"},
      {"b17", "axes = [ {key=\"model.pitch\", values=[false, \"maybe\"]} ]\n", "b17.toml:1: model.pitch"},
      {"b18", "axes = [ {key=\"floor.material\", values=[\"steel\", \"granite\"]} ]\n", "b18.toml:1: floor.material"},
      {"b19", axis + "[run\n", "b19.toml:4"},
      {"b20", "axes = [ {key=\"stator.length\", values=[0.028, 0.01]} ]\n", "b20.toml:1: stator.length"},
  };
  for (const Case& c : cases) {
    INFO(c.name << ": " << c.text);
    const std::string study = scratch(c.name + ".toml");
    const std::string out = scratch(c.name + ".csv");
    write_file(study, c.text);
    write_file(out, "keep\n");
    auto r = run_cli("sweep " + study + " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, gallop::test::starts_with_text("gallop: " + scratch(c.culprit)));
    CHECK(count_lines(r.err) == 1);
    CHECK(slurp(out) == "keep\n");
    CHECK_FALSE(exists(out + ".partial"));
    // And with the default output name: nothing created.
    fs::remove(out);
    CHECK(run_cli("sweep " + study).exit_code == 2);
    CHECK_FALSE(exists(out));
    CHECK_FALSE(exists(out + ".partial"));
  }
  // Bad options.
  write_file(scratch("good.toml"), table_study);
  for (const std::string& opt : {std::string("--shard 0/3"), std::string("--shard 4/3"), std::string("--shard 2"),
                                 std::string("--threads -1"), std::string("--out ") + scratch("no/such/dir.csv")}) {
    INFO(opt);
    auto r = run_cli("sweep " + scratch("good.toml") + " " + opt);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, gallop::test::starts_with_text("gallop: "));
  }
  auto missing = run_cli("sweep " + scratch("missing.toml"));
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, gallop::test::contains_text(scratch("missing.toml")));
}

TEST_CASE("sweep cli: merge errors exit 2 naming the file and leave the output untouched", "[sweep][cli][input]") {
  const std::string study = scratch("m.toml");
  write_file(study, table_study);
  write_file(scratch("m_diff.toml"), std::string(table_study) + "max_events = 5000\n");  // another study
  for (int k = 1; k <= 3; ++k) {
    REQUIRE(run_cli("sweep " + study + " --shard " + std::to_string(k) + "/3").exit_code == 0);
    REQUIRE(run_cli("sweep " + scratch("m_diff.toml") + " --shard " + std::to_string(k) + "/3").exit_code == 0);
  }
  auto shard = [](const std::string& stem, int k) { return scratch(stem + ".shard-" + std::to_string(k) + "-of-3.csv"); };
  const std::string torn = scratch("m_torn.csv");
  const std::string s2 = slurp(shard("m", 2));
  write_file(torn, s2.substr(0, s2.size() - 10));
  struct Case {
    std::string files, culprit;
  };
  const std::vector<Case> cases = {
      {shard("m", 1) + " " + shard("m", 2), "shard 3/3"},
      {shard("m", 1) + " " + shard("m", 2) + " " + shard("m", 2) + " " + shard("m", 3), shard("m", 2)},
      {shard("m", 1) + " " + shard("m_diff", 2) + " " + shard("m", 3), shard("m_diff", 2)},
      {shard("m", 1) + " " + torn + " " + shard("m", 3), torn},
      {shard("m", 1) + " " + study + " " + shard("m", 3), study},
      {shard("m", 1) + " " + scratch("nope.csv") + " " + shard("m", 3), scratch("nope.csv")},
  };
  const std::string out = scratch("m_merged.csv");
  for (const Case& c : cases) {
    INFO(c.files);
    write_file(out, "keep\n");
    auto r = run_cli("merge " + c.files + " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, gallop::test::starts_with_text("gallop: " + c.culprit));
    CHECK(slurp(out) == "keep\n");
  }
  // "keep" is no merged CSV of this study: replacing it takes --force.
  CHECK(run_cli("merge " + shard("m", 3) + " " + shard("m", 1) + " " + shard("m", 2) + " --out " + out).exit_code == 2);
  CHECK(slurp(out) == "keep\n");
  auto ok = run_cli("merge " + shard("m", 3) + " " + shard("m", 1) + " " + shard("m", 2) + " --out " + out + " --force");
  CHECK(ok.exit_code == 0);
  CHECK(count_data_lines(slurp(out)) == 201);
}

TEST_CASE("sweep cli: tools/sweep_parallel.sh (or a plain shell loop) shards and merges", "[sweep][cli]") {
  const std::string study = scratch("par.toml");
  write_file(study, table_study);
  const std::string ref = scratch("par_ref.csv");
  REQUIRE(run_cli("sweep " + study + " --out " + ref).exit_code == 0);
  const std::string out = scratch("par_out.csv");
  fs::remove(out);
  std::string cmd;
  if (std::system("command -v parallel >/dev/null 2>&1") == 0) {
    cmd = "GALLOP=" + std::string(GALLOP_BINARY) + " " + GALLOP_SOURCE_DIR + "/tools/sweep_parallel.sh " + study +
          " 3 " + out + " >/dev/null 2>&1";
  } else {
    WARN("GNU parallel is not installed: exercising shard + merge with a shell loop");
    const std::string g = GALLOP_BINARY;
    cmd = "set -e; for k in 1 2 3; do " + g + " sweep " + study + " --shard $k/3 --out " + out +
          ".shard-$k-of-3.csv; done; " + g + " merge " + out + ".shard-*-of-3.csv --out " + out;
  }
  REQUIRE(std::system(cmd.c_str()) == 0);
  CHECK(slurp(out) == slurp(ref));
}

TEST_CASE("sweep: a pitch study's class column says out_of_model where the pitch passed the bound", "[sweep][pitch]") {
  // 30 V: the nominal drive spins the pitching body far past the small-angle model;
  // 4 mV: a chattering orbit with tiny pitch (results/known_stable_points.csv), periodic
  // until [run] small_angle_limit is set below its pitch.
  const std::string base = R"(
base = "thesis_paper1"
axes = [ {key = "drive.voltage", values = [0.004, 30]} ]
[fixed]
model.pitch = true
contact.restitution = 0.3
[run]
transient = 300
impacts = 100
)";
  const auto lines = sweep_rows(parse_study(base, "pitch.toml"));
  REQUIRE(lines.size() == 3);
  const std::vector<std::string>& header = lines[0];
  auto at = [&header](const std::string& name) {
    const auto k = static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
    REQUIRE(k < header.size());
    return k;
  };
  const auto& low = lines[1];
  const auto& nominal = lines[2];
  CHECK(low[at("class")] == "periodic");
  CHECK(low[at("period")] == "16");
  CHECK(std::stod(low[at("max_pitch_run_rad")]) < 0.1);
  CHECK(nominal[at("class")] == "out_of_model");
  CHECK(nominal[at("period")] == "0");
  CHECK(nominal[at("cycles")] == "0");
  CHECK(nominal[at("floquet_modulus_max")].empty());
  CHECK(std::stod(nominal[at("max_pitch_run_rad")]) > 0.1);
  CHECK(std::stod(nominal[at("max_pitch_run_rad")]) >= std::stod(nominal[at("max_pitch_rad")]));
  // The bound is the study's: below the low-drive orbit's pitch, it is out of the model too.
  const auto tight = sweep_rows(parse_study(base + "small_angle_limit = 1e-6\n", "pitch.toml"));
  REQUIRE(tight.size() == 3);
  CHECK(std::stod(low[at("max_pitch_run_rad")]) > 1e-6);
  CHECK(tight[1][at("class")] == "out_of_model");
  CHECK(tight[1][at("max_pitch_run_rad")] == low[at("max_pitch_run_rad")]);
}

TEST_CASE("sweep: a [basins] table adds each point's census, the same for any thread count", "[sweep][basins]") {
  // The table at e = 0.7 over Gamma: at 1.0 part of the releases come to rest, at 1.14
  // (the n = 1 and n = 2 windows overlap, model.md s.4) every release reaches a periodic
  // orbit, several of them; the columns say so, and 1 and 2 threads write the same bytes.
  const char* text = R"(
base = "thesis_paper1"
axes = [{key = "table.gamma", values = [1.0, 1.14]}]
[fixed]
model.kind = "table"
table.frequency = 50
contact.restitution = 0.7
init.height = 1.4e-4
[basins]
samples = 48
seed = 3
ranges = [{key = "init.velocity", from = 0.02, to = 0.3}, {key = "init.phase", from = 0, to = 6.283185307179586}]
)";
  const Study s = parse_study(text, "basins.toml");
  REQUIRE(s.run.has_basins());
  auto csv = [&](int threads) {
    std::string out;
    SweepOptions o;
    o.threads = threads;
    run_sweep(s, o, [&out](std::string_view rows) { out.append(rows); });
    return out;
  };
  const std::string one = csv(1), two = csv(2);
  CHECK(one == two);
  const std::vector<std::vector<std::string>> lines = sweep_rows(s);
  REQUIRE(lines.size() == 3);
  const std::vector<std::string>& h = lines[0];
  const auto col = [&h](const std::string& name) {
    return static_cast<std::size_t>(std::find(h.begin(), h.end(), name) - h.begin());
  };
  REQUIRE(col("speed_max_m_s") == h.size() - 1);
  REQUIRE(col("speed_min_m_s") == col("chaotic_fraction") + 1);
  REQUIRE(col("attractors") == col("rigid_outside") + 1);
  const std::vector<std::string>& rest = lines[1];  // Gamma = 1: some releases rest
  const std::vector<std::string>& multi = lines[2];  // Gamma = 1.14
  CHECK(std::stod(rest[col("periodic_fraction")]) < 1);
  CHECK(std::stod(multi[col("periodic_fraction")]) == 1);
  CHECK(std::stoi(multi[col("attractors")]) >= 2);
  CHECK(std::stod(multi[col("top_fraction")]) > 1.0 / std::stoi(multi[col("attractors")]));
  CHECK(multi[col("top_class")] == "periodic");
  CHECK(std::stod(multi[col("speed_mean_m_s")]) == 0);  // the table has no surge: speed 0 exactly
  // Bad [basins]: a key that is not a release key, a missing field, an empty range.
  const std::pair<const char*, const char*> bad[] = {
      {"[basins]\nsamples = 4\nranges = [{key = \"drive.voltage\", from = 0, to = 1}]\n", "basins.ranges.key"},
      {"[basins]\nranges = [{key = \"init.phase\", from = 0, to = 1}]\n", "samples"},
      {"[basins]\nsamples = 4\nranges = [{key = \"init.phase\", from = 1, to = 1}]\n", "basins.ranges.init.phase"},
      {"[basins]\nsamples = 4\nranges = [{key = \"init.phase\", from = 0, to = 9}]\n", "basins.ranges.init.phase"},
      {"[basins]\nsamples = 0\nranges = [{key = \"init.phase\", from = 0, to = 1}]\n", "basins.samples"},
      {"[basins]\nsamples = 4\nseeds = 1\nranges = [{key = \"init.phase\", from = 0, to = 1}]\n", "basins.seeds"},
  };
  for (const auto& [table, culprit] : bad) {
    const std::string t = std::string("base = \"thesis_paper1\"\naxes = [{key = \"table.gamma\", values = [1.0]}]\n") + table;
    INFO(t);
    try {
      parse_study(t, "bad.toml");
      FAIL("accepted");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find(culprit) != std::string::npos);
      CHECK(std::string(e.what()).find("bad.toml") != std::string::npos);
    }
  }
}
