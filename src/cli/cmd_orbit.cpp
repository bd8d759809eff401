// gallop orbit: (being written)
#include "commands.hpp"
#include "gallop/errors.hpp"

namespace gallop::cli {

void add_orbit_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("orbit", "(not yet available)");
  cmd->callback([&action] { action = [] () -> int { throw InputError("orbit", "not yet available"); }; });
}

}  // namespace gallop::cli
