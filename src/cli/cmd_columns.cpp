// gallop columns: every field a sweep CSV can hold, with its unit, its simulate --json key
// and its meaning (all from the column table, output_columns.hpp).
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "provenance.hpp"
#include "gallop/sweep/study.hpp"
#include "gallop/sweep/sweep_csv.hpp"

namespace gallop::cli {
namespace {

struct ColumnsArgs {
  std::string study;
  bool json = false;
};

int run_columns(const ColumnsArgs& a) {
  Study study;
  if (!a.study.empty()) study = parse_study(read_text_file(a.study), a.study);
  const std::vector<ColumnListing> columns = csv_listing(a.study.empty() ? nullptr : &study);
  if (a.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const ColumnListing& c : columns) {
      nlohmann::json one{{"name", c.name}, {"unit", c.unit}, {"meaning", c.meaning}};
      if (!c.json.empty()) one["json"] = c.json;
      list.push_back(one);
    }
    std::cout << nlohmann::json{{"columns", list}, {"provenance", provenance_json(nullptr)}}.dump(2) << "\n";
    return 0;
  }
  std::size_t name_width = 6, unit_width = 6, json_width = 6;
  for (const ColumnListing& c : columns) {
    name_width = std::max(name_width, c.name.size() + 2);
    unit_width = std::max(unit_width, c.unit.size() + 2);
    json_width = std::max(json_width, c.json.size() + 2);
  }
  std::cout << std::left << std::setw(static_cast<int>(name_width)) << "column" << std::setw(static_cast<int>(unit_width))
            << "unit" << std::setw(static_cast<int>(json_width)) << "json" << "meaning\n";
  for (const ColumnListing& c : columns)
    std::cout << std::setw(static_cast<int>(name_width)) << c.name << std::setw(static_cast<int>(unit_width)) << c.unit
              << std::setw(static_cast<int>(json_width)) << (c.json.empty() ? "-" : c.json) << c.meaning << "\n";
  std::cout << "\nAn empty field means not available (not computed, not modelled, or beyond the design's feet); a "
               "failed point says `failed` under class and leaves the rest empty. json: the key in simulate --json "
               "(a per-foot column there is one array). Read with pandas.read_csv(path, comment=\"#\").\n";
  return 0;
}

}  // namespace

void add_columns_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("columns", "list every sweep CSV column with its unit and meaning");
  static ColumnsArgs args;
  cmd->add_option("study", args.study, "a study file (TOML): list exactly the columns its CSV has");
  cmd->add_flag("--json", args.json, "one JSON object instead of the table");
  cmd->callback([&action] { action = [] { return run_columns(args); }; });
}

}  // namespace gallop::cli
