// The cluster recipes of tools/: the Slurm job-array script, run against a stand-in
// sbatch (tests/fake_slurm/sbatch) that executes the array tasks and the dependent merge
// job in order, and the GNU parallel recipe's argument checks. The merged CSV must be
// byte-identical to a plain `gallop sweep` of the same study.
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

std::string slurm_env(const std::string& state) {
  return "PATH=" + std::string(GALLOP_SOURCE_DIR) + "/tests/fake_slurm:$PATH FAKE_SLURM_STATE=" + state +
         " GALLOP=" + GALLOP_BINARY + " ";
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
  CHECK(shell("PATH=/usr/bin:/bin " + tools + "sweep_slurm.sh s.toml 2 o.csv >/dev/null 2>&1") == 2);
}
