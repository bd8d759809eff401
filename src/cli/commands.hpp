#pragma once
// Each subcommand registers itself on the app and sets `action` when it is chosen;
// main() runs the action inside the one place that turns errors into exit codes.
#include <CLI/CLI.hpp>
#include <functional>

namespace gallop::cli {

using Action = std::function<int()>;

void add_params_command(CLI::App& app, Action& action);
void add_columns_command(CLI::App& app, Action& action);
void add_modes_command(CLI::App& app, Action& action);
void add_simulate_command(CLI::App& app, Action& action);
void add_bench_command(CLI::App& app, Action& action);
void add_sweep_command(CLI::App& app, Action& action);
void add_merge_command(CLI::App& app, Action& action);
void add_orbit_command(CLI::App& app, Action& action);
void add_regress_command(CLI::App& app, Action& action);
void add_basins_command(CLI::App& app, Action& action);
void add_continue_command(CLI::App& app, Action& action);
void add_calibrate_command(CLI::App& app, Action& action);

}  // namespace gallop::cli
