#pragma once
// Each subcommand registers itself on the app and sets `action` when it is chosen;
// main() runs the action inside the one place that turns errors into exit codes.
#include <CLI/CLI.hpp>
#include <functional>

namespace gallop::cli {

using Action = std::function<int()>;

using AddCommand = void(CLI::App& app, Action& action);
AddCommand add_params_command, add_columns_command, add_modes_command, add_simulate_command, add_bench_command,
    add_sweep_command, add_merge_command, add_orbit_command, add_regress_command, add_basins_command,
    add_continue_command, add_calibrate_command;

}  // namespace gallop::cli
