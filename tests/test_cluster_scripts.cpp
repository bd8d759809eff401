// The cluster recipes of tools/: the Slurm job-array script, run against a stand-in
// sbatch (tests/fake_slurm/sbatch) that executes the array tasks and the dependent merge
// job in order, and a stand-in sinfo (tests/fake_slurm/sinfo) for the partition's nodes,
// and the GNU parallel recipe's argument checks. The merged CSV must be byte-identical to
// a plain `gallop sweep` of the same study. tests/slurm_cluster.sh does the same on a
// real single-node Slurm.
#include "catch_compat.hpp"
#include <cstdlib>
#include <filesystem>
#include <string>

#include "cli_runner.hpp"

using namespace gallop::test;
namespace fs = std::filesystem;

namespace {

const char* small_table_study = R"(
base = "thesis_paper1"
axes = [ {key = "table.gamma", from = 1.2, to = 5, steps = 8},
         {key = "contact.restitution", values = [0.3, 0.5, 0.8]} ]
[fixed]
model.kind = "table"
init.height = 1e-7
[run]
transient = 50
impacts = 50
)";

// Parses, so the scripts submit it, but every sweep of it stops at its grid check (exit 2).
const char* grid_fails_study = "base = \"thesis_paper1\"\naxes = [ {key = \"stator.density\", values = [1e-300]} ]\n";

std::string scratch(const std::string& name) { return scratch_dir() + "/cluster_" + name; }

// The stand-in cluster: a default partition of 2-CPU nodes, a big one and a starved one.
std::string slurm_env(const std::string& state,
                      const std::string& nodes = "short* 2 4000;long 8 64000;tiny 1 100") {
  return "PATH=" + std::string(GALLOP_SOURCE_DIR) + "/tests/fake_slurm:$PATH FAKE_SLURM_STATE=" + state +
         " FAKE_SLURM_NODES='" + nodes + "' GALLOP=" + GALLOP_BINARY + " ";
}

}  // namespace

TEST_CASE("slurm: an array of shards and a dependent merge give the plain sweep's CSV", "[cluster]") {
  const std::string study = scratch("slurm.toml");
  write_file(study, small_table_study);
  const std::string ref = scratch("slurm_ref.csv");
  REQUIRE(run_cli("sweep " + study + " --out " + ref).exit_code == 0);

  const std::string out = scratch("slurm_out.csv"), state = scratch("slurm_state");
  fs::remove_all(state);
  fs::remove(out);
  REQUIRE(shell(slurm_env(state) + std::string(GALLOP_SOURCE_DIR) + "/tools/sweep_slurm.sh " + study + " 3 " + out +
                " -p short >" + scratch("slurm.log") + " 2>&1") == 0);
  REQUIRE(fs::exists(out));
  CHECK(slurp(out) == slurp(ref));
  // The merge job removed the shard files; both jobs ran.
  for (int k = 1; k <= 3; ++k) CHECK_FALSE(fs::exists(out + ".shard-" + std::to_string(k) + "-of-3.csv"));
  const std::string log = slurp(state + "/log");
  CHECK(count_lines(log) == 2);
  CHECK(log.find("skipped") == std::string::npos);
}

TEST_CASE("slurm: a bad study fails every task and the merge never runs", "[cluster]") {
  // It parses (the submission's check passes) but its grid point fails the sweep's check.
  const std::string study = scratch("slurm_bad.toml");
  write_file(study, grid_fails_study);
  const std::string out = scratch("slurm_bad_out.csv"), state = scratch("slurm_bad_state");
  fs::remove_all(state);
  fs::remove(out);
  REQUIRE(shell(slurm_env(state) + std::string(GALLOP_SOURCE_DIR) + "/tools/sweep_slurm.sh " + study + " 2 " + out +
                " >/dev/null 2>&1") == 0);  // submission itself succeeds, as with real Slurm
  CHECK_FALSE(fs::exists(out));
  CHECK(slurp(state + "/log").find("skipped") != std::string::npos);
  // Each task's log names the culprit key.
  CHECK(slurp(state + "/job_1001_1.out").find("stator.density") != std::string::npos);
}

TEST_CASE("cluster scripts refuse bad arguments with exit code 2", "[cluster]") {
  const std::string tools = std::string(GALLOP_SOURCE_DIR) + "/tools/";
  const std::string state = scratch("args_state");
  for (const std::string& args : {std::string("sweep_parallel.sh"), std::string("sweep_parallel.sh s.toml 0 o.csv"),
                                  std::string("sweep_parallel.sh s.toml x o.csv"), std::string("sweep_slurm.sh"),
                                  std::string("sweep_slurm.sh s.toml -1 o.csv")}) {
    INFO(args);
    CHECK(shell(slurm_env(state) + tools + args + " >/dev/null 2>&1") == 2);
  }
  // No sbatch on PATH: a clear refusal, not a half-submitted job.
  // (An empty PATH, the shell named directly: this machine may have a real sbatch in /usr/bin.)
  const std::string study = scratch("args.toml");
  write_file(study, small_table_study);
  const std::string log = scratch("args.log");
  CHECK(shell("PATH=/nonexistent /bin/bash " + tools + "sweep_slurm.sh " + study + " 2 o.csv >" + log + " 2>&1") == 2);
  CHECK_THAT(slurp(log), gallop::test::contains_text("sbatch not found"));
}

TEST_CASE("slurm: without -c a task asks for what the partition's nodes have, or nothing is submitted",
          "[cluster]") {
  // A bad study: each task fails at once, so only the submission is exercised.
  const std::string study = scratch("slurm_fit.toml");
  write_file(study, grid_fails_study);
  const std::string out = scratch("slurm_fit_out.csv"), state = scratch("slurm_fit_state");
  const std::string script = std::string(GALLOP_SOURCE_DIR) + "/tools/sweep_slurm.sh " + study + " 2 " + out;
  // What the array job got: min(4, the most CPUs a node has, its memory / 256M), or the user's.
  struct Fit {
    std::string env, options, cpus;
  };
  for (const Fit& f : {Fit{"", "", "2"}, Fit{"", "-p long", "4"}, Fit{"", "--partition=tiny,long", "4"},
                       Fit{"SBATCH_PARTITION=long", "", "4"}, Fit{"", "-p tiny --mem-per-cpu=64M", "1"},
                       Fit{"", "-p long -c 3", "3"}, Fit{"", "--cpus-per-task=8", "8"}}) {
    INFO(f.env + " " + f.options);
    fs::remove_all(state);
    CHECK(shell(slurm_env(state) + f.env + " " + script + " " + f.options + " >/dev/null 2>&1") == 0);
    CHECK(slurp(state + "/cpus_1001") == f.cpus + "\n");
  }
  // -c given: sinfo is not even asked (here it would fail).
  fs::remove_all(state);
  CHECK(shell(slurm_env(state, "") + script + " -c 2 >/dev/null 2>&1") == 0);
  CHECK(slurp(state + "/cpus_1001") == "2\n");

  // Nothing fits, or Slurm cannot say: exit 2, one line naming the reason, no job.
  struct Refusal {
    std::string nodes, options, reason;
  };
  for (const Refusal& r : {Refusal{"short* 2 4000;tiny 1 100", "-p tiny", "256M of memory"},
                           Refusal{"short* 2 4000", "-p nope", "no nodes in partition 'nope'"},
                           Refusal{"short 2 4000", "", "no nodes in the default partition"},
                           Refusal{"", "-p short", "Unable to contact slurm controller"}}) {
    INFO(r.nodes + " / " + r.options);
    fs::remove_all(state);
    const std::string log = scratch("slurm_fit.log");
    CHECK(shell(slurm_env(state, r.nodes) + script + " " + r.options + " >" + log + " 2>&1") == 2);
    const std::string text = slurp(log);
    CHECK(count_lines(text) == 1);
    CHECK(text.find(r.reason) != std::string::npos);
    CHECK_FALSE(fs::exists(state + "/last_id"));
  }
}

// Issue 30, item 7: every argument checked before anything runs or is submitted.
TEST_CASE("parallel: N 010 is ten shards (decimal), merged to the plain sweep's CSV", "[cluster]") {
  const std::string study = scratch("par.toml");
  write_file(study, small_table_study);
  const std::string ref = scratch("par_ref.csv"), out = scratch("par_out.csv"), log = scratch("par_jobs.log");
  REQUIRE(run_cli("sweep " + study + " --quiet --out " + ref).exit_code == 0);
  fs::remove(out);
  fs::remove(log);
  // The stand-in parallel (tests/fake_parallel) first on PATH: no GNU parallel needed.
  REQUIRE(shell("PATH=" + std::string(GALLOP_SOURCE_DIR) + "/tests/fake_parallel:$PATH FAKE_PARALLEL_LOG=" + log +
                " GALLOP=" + GALLOP_BINARY + " " + GALLOP_SOURCE_DIR + "/tools/sweep_parallel.sh " + study +
                " 010 " + out + " >/dev/null 2>&1") == 0);
  CHECK(count_lines(slurp(log)) == 10);
  CHECK(slurp(log).find("--shard 10/10 ") != std::string::npos);
  CHECK(slurp(out) == slurp(ref));
  for (int k = 1; k <= 10; ++k) CHECK_FALSE(fs::exists(out + ".shard-" + std::to_string(k) + "-of-10.csv"));
}

TEST_CASE("cluster scripts check N, the study, OUT and their options before running or submitting",
          "[cluster]") {
  const std::string tools = std::string(GALLOP_SOURCE_DIR) + "/tools/";
  const std::string dir = scratch("check");
  fs::remove_all(dir);
  fs::create_directories(dir + "/folder");
  const std::string study = dir + "/s.toml", out = dir + "/o.csv";
  write_file(study, small_table_study);
  write_file(dir + "/bad.toml", "base = \"thesis_paper1\"\naxes = [ {key = \"table.gama\", values = [2]} ]\n");
  write_file(dir + "/s{.}.toml", small_table_study);
  const std::string state = dir + "/state", jobs = dir + "/jobs.log", log = dir + "/err.log";
  const std::string env = slurm_env(state) + "PATH=" + std::string(GALLOP_SOURCE_DIR) +
                          "/tests/fake_parallel:$PATH FAKE_PARALLEL_LOG=" + jobs + " ";
  struct Bad {
    std::string args, why;
  };
  const std::vector<Bad> common = {
      {study + " 00 " + out, "between 1 and 10000"},
      {study + " 0 " + out, "between 1 and 10000"},
      {study + " 10001 " + out, "between 1 and 10000"},
      {study + " 99999999999999999999 " + out, "between 1 and 10000"},
      {study + " 0x10 " + out, "positive decimal integer"},
      {study + " 1e3 " + out, "positive decimal integer"},
      {study + " ' 2' " + out, "positive decimal integer"},
      {study + " '' " + out, "positive decimal integer"},
      {dir + "/missing.toml 2 " + out, "no such file"},
      {dir + "/folder 2 " + out, "is a folder"},
      {"/dev/null 2 " + out, "not a regular file"},
      {dir + "/bad.toml 2 " + out, "table.gama"},
      {study + " 2 ''", "OUT is empty"},
      {"'' 2 " + out, "STUDY is empty"},
      {study + " 2 " + dir + "/nowhere/o.csv", "does not exist"},
      {study + " 2 " + dir + "/folder", "is a folder"},
      {study + " 2 " + dir + "/folder/", "names a folder"},
      {study + " 2 '" + dir + "/a\nb.csv'", "control character"},
  };
  std::vector<Bad> cases;  // {the command after tools/, the reason}
  for (const Bad& b : common) {
    cases.push_back({"sweep_parallel.sh " + b.args, b.why});
    cases.push_back({"sweep_slurm.sh " + b.args, b.why});
  }
  for (const std::string& o : {dir + "/o{}.csv", dir + "/o{#}.csv", dir + "/o{=1=}.csv"})
    cases.push_back({"sweep_parallel.sh " + study + " 2 " + o, "GNU parallel would replace"});
  cases.push_back({"sweep_parallel.sh '" + dir + "/s{.}.toml' 2 " + out, "GNU parallel would replace"});
  cases.push_back({"THREADS=0", "THREADS"});
  cases.push_back({"JOBS=x", "JOBS"});
  for (const std::string o : {"--array=1-2", "-a 1-2", "-a1-2", "--arr=3", "--dependency=afterok:1", "-d singleton"})
    cases.push_back({"sweep_slurm.sh " + study + " 2 " + out + " " + o, "this script's"});
  for (const Bad& bad : cases) {
    // "VAR=value": the environment of a parallel run with good arguments.
    const std::string cmd = bad.args.find('=') != std::string::npos && bad.args.find(' ') == std::string::npos
                                ? bad.args + " " + tools + "sweep_parallel.sh " + study + " 2 " + out
                                : tools + bad.args;
    INFO(cmd);
    fs::remove_all(state);
    fs::remove(jobs);
    CHECK(shell(env + cmd + " >" + log + " 2>&1") == 2);
    const std::string text = slurp(log);
    CHECK(count_lines(text) == 1);
    CHECK_THAT(text, gallop::test::contains_text(bad.why));
    CHECK_FALSE(fs::exists(state + "/last_id"));  // nothing submitted
    CHECK_FALSE(fs::exists(jobs));                // nothing run
    CHECK_FALSE(fs::exists(out));
  }
  // The same arguments, well formed, do run (the checks refuse nothing good).
  CHECK(shell(env + tools + "sweep_parallel.sh " + study + " 2 " + out + " >" + log + " 2>&1") == 0);
  CHECK(fs::exists(out));
  fs::remove(out);
  fs::remove_all(state);
  CHECK(shell(env + tools + "sweep_slurm.sh " + study + " 2 " + out + " -c 1 >" + log + " 2>&1") == 0);
  CHECK(fs::exists(out));
}
