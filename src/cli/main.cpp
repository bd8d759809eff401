// gallop: where a piezoelectric ultrasonic crawler moves periodically, and where it does not.
#include <CLI/CLI.hpp>
#include <iostream>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "commands.hpp"
#include "provenance.hpp"
#include "gallop/design/errors.hpp"

int main(int argc, char** argv) {
  using namespace gallop::cli;
#if defined(__GLIBC__)
  // simulate() keeps its window's section points (tens of MB at a sweep point); glibc
  // would give every such block back to the kernel when freed and fault the next
  // point's in page by page (a tenth of a simulation's time, measured by `gallop
  // bench`). Freed memory stays with the process instead, up to its high-water mark.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
  CLI::App app{"gallop: vertical periodicity of a galloping piezoelectric crawler (event-driven contact model)"};
  app.require_subcommand(1);
  record_command(argc, argv);
  app.set_version_flag("--version", std::string("gallop ") + gallop_version());
  Action action;
  add_params_command(app, action);
  add_columns_command(app, action);
  add_modes_command(app, action);
  add_simulate_command(app, action);
  add_orbit_command(app, action);
  add_basins_command(app, action);
  add_continue_command(app, action);
  add_sweep_command(app, action);
  add_merge_command(app, action);
  add_regress_command(app, action);
  add_bench_command(app, action);
  add_calibrate_command(app, action);
  if (argc < 2) {
    std::cerr << "gallop: a command is required (gallop --help lists them)\n";
    return 2;
  }
  if (argv[1][0] != '-') {
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) known = known || sub->get_name() == argv[1];
    if (!known) {
      std::cerr << "gallop: " << argv[1] << ": unknown command (gallop --help lists them)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "gallop: " << e.what() << "\n";
    return 2;
  }
  // An empty file name ("--out ''", an unset shell variable) is a mistake, never "the default".
  for (const CLI::App* sub : app.get_subcommands())
    for (const CLI::Option* opt : sub->get_options()) {
      static const char* const file_options[] = {"--out", "--events", "--section", "--config", "--root",
                                                 "file",  "study",    "shards"};
      bool is_file = false;
      for (const char* name : file_options) is_file = is_file || opt->get_name() == name;
      if (!is_file) continue;
      for (const std::string& value : opt->results())
        if (value.empty()) {
          std::cerr << "gallop: " << opt->get_name() << ": empty file name\n";
          return 2;
        }
    }
  try {
    return action ? action() : 0;
  } catch (const gallop::InputError& e) {
    std::cerr << "gallop: " << e.what() << "\n";
    return 2;
  } catch (const gallop::NumericalError& e) {
    std::cerr << "gallop: numerical failure: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "gallop: " << e.what() << "\n";
    return 1;
  }
}
