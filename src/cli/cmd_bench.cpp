// gallop bench: placeholder until the engine lands.
#include "commands.hpp"
#include "gallop/errors.hpp"

namespace gallop::cli {
void add_bench_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("bench", "benchmarks: engine impacts per second and speed ratios");
  cmd->callback([&action] { action = [] { throw NumericalError("bench is not implemented yet"); return 1; }; });
}
}  // namespace gallop::cli
