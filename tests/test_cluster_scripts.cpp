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
axes = [ {key = "table.gamma", from = 1.2, to = 5, steps = 8},
         {key = "contact.restitution", values = [0.3, 0.5, 0.8]} ]
[fixed]
model.kind = "table"
init.height = 1e-7
[run]
transient = 50
impacts = 50
)";

std::string scratch(const std::string& name) { return scratch_dir() + "/cluster_" + name; }

int shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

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
  const std::string study = scratch("slurm_bad.toml");
  write_file(study, "axes = [ {key = \"table.gama\", values = [2]} ]\n");
  const std::string out = scratch("slurm_bad_out.csv"), state = scratch("slurm_bad_state");
  fs::remove_all(state);
  fs::remove(out);
  REQUIRE(shell(slurm_env(state) + std::string(GALLOP_SOURCE_DIR) + "/tools/sweep_slurm.sh " + study + " 2 " + out +
                " >/dev/null 2>&1") == 0);  // submission itself succeeds, as with real Slurm
  CHECK_FALSE(fs::exists(out));
  CHECK(slurp(state + "/log").find("skipped") != std::string::npos);
  // Each task's log names the culprit key.
  CHECK(slurp(state + "/job_1001_1.out").find("table.gama") != std::string::npos);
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
  CHECK(shell("PATH=/nonexistent /bin/bash " + tools + "sweep_slurm.sh s.toml 2 o.csv >/dev/null 2>&1") == 2);
}

TEST_CASE("slurm: without -c a task asks for what the partition's nodes have, or nothing is submitted",
          "[cluster]") {
  // A bad study: each task fails at once, so only the submission is exercised.
  const std::string study = scratch("slurm_fit.toml");
  write_file(study, "axes = [ {key = \"table.gama\", values = [2]} ]\n");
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
