// gallop regress: (being written)
#include "commands.hpp"
#include "gallop/errors.hpp"

namespace gallop::cli {

void add_regress_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("regress", "(not yet available)");
  cmd->callback([&action] { action = [] () -> int { throw InputError("regress", "not yet available"); }; });
}

}  // namespace gallop::cli
