#include "run_flags.hpp"

#include <algorithm>

#include "cli_common.hpp"
#include "gallop/analysis/run_option_table.hpp"
#include "gallop/design/errors.hpp"

namespace gallop::cli {

void add_run_flags(CLI::App& cmd, SimulateOptions& run, const std::string& what) {
  const std::string group = "RUN (" + what + ")";
  for (const RunOption& o : run_options()) {
    if (!o.flag) continue;
    const std::string help = std::string(o.help) + "; " + o.limits();
    CLI::Option* opt = nullptr;
    if (o.count_field) opt = cmd.add_option(o.flag, run.*o.count_field, help);
    else if (o.classify_count_field) opt = cmd.add_option(o.flag, run.classify.*o.classify_count_field, help);
    else if (o.real_field) opt = cmd.add_option(o.flag, run.*o.real_field, help);
    else opt = cmd.add_option(o.flag, run.classify.*o.classify_real_field, help);
    if (o.type == RunOption::Type::count) {
      if (o.automatic) {
        // "auto" is the adaptive window's -1; a number is checked against the limits.
        opt->transform(CLI::Validator(
            [check = integer_in(o.min_count, o.max_count, o.limit_note)](std::string& text) {
              if (text == "auto") {
                text = std::to_string(SimulateOptions::automatic);
                return std::string();
              }
              return check(text);
            },
            "", "auto or an integer"));
      } else {
        opt->transform(integer_in(o.min_count, o.max_count, o.limit_note));
      }
    }
    opt->capture_default_str()->type_name(o.value_name)->group(group);
    if (o.automatic && o.get_count(run) == SimulateOptions::automatic) opt->default_str("auto");
  }
}

void check_run_flags(const SimulateOptions& run) {
  for (const RunOption& o : run_options()) {
    if (!o.flag) continue;
    const std::string why = o.refusal(run);
    if (!why.empty()) throw InputError(o.flag, why);
  }
}

nlohmann::json run_flags_json(const SimulateOptions& run) {
  nlohmann::json j = nlohmann::json::object();
  for (const RunOption& o : run_options()) {
    if (!o.flag || !o.applies(run)) continue;
    if (o.automatic && o.get_count(run) == SimulateOptions::automatic)
      j[o.name] = run.fixed_window() ? nlohmann::json(std::stoll(o.text(run))) : nlohmann::json("auto");
    else if (o.type == RunOption::Type::count) j[o.name] = o.get_count(run);
    else j[o.name] = o.get_real(run);
  }
  return j;
}

std::string study_run_help() {
  const SimulateOptions defaults;
  std::string s = "A study's [run] fields (all optional):\n";
  for (const RunOption& o : run_options()) {
    std::string field = "  " + std::string(o.name) + " = " + o.text(defaults);
    field.resize(std::max<std::size_t>(field.size() + 1, 30), ' ');
    s += field + o.help + "; " + o.limits() + "\n";
  }
  return s;
}

}  // namespace gallop::cli
