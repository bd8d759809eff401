// The column table (output_columns.hpp): the sweep CSV's header, its rows, the listing of
// `gallop columns` and the fields of simulate --json all come from it and agree.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "catch_compat.hpp"
#include "cli_runner.hpp"
#include "gallop/sweep/output_columns.hpp"
#include "gallop/sweep/study.hpp"
#include "gallop/sweep/sweep.hpp"
#include "gallop/sweep/sweep_csv.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) fields.emplace_back();
    else fields.back().push_back(c);
  }
  return fields;
}

// The column header of a study's CSV (the last line of its preamble).
std::vector<std::string> header_of(const Study& s) {
  std::string pre = csv_preamble(s, Shard{});
  pre.pop_back();
  return split_fields(pre.substr(pre.rfind('\n') + 1));
}

// Every row of a whole single-threaded sweep of `s`, split into fields.
std::vector<std::vector<std::string>> rows_of(const Study& s) {
  SweepOptions o;
  o.threads = 1;
  std::string text;
  run_sweep(s, o, [&text](std::string_view rows) { text.append(rows); });
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) rows.push_back(split_fields(line));
  return rows;
}

std::size_t at(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  REQUIRE(it != header.end());
  return static_cast<std::size_t>(it - header.begin());
}

const char* crawler_study = R"(
base = "thesis_paper1"
axes = [ {key = "contact.model", values = ["rigid", "compliant"]},
         {key = "feet.positions[1]", values = [0.0231]} ]
[fixed]
friction.coefficient = 0.3
[run]
transient = 30
impacts = 30
[basins]
samples = 2
seed = 1
ranges = [{key = "init.height", from = 3e-6, to = 20e-6}]
)";

}  // namespace

TEST_CASE("columns: every field of a sweep header is listed once, with a unit and a meaning", "[columns]") {
  const Study s = parse_study(crawler_study, "crawler.toml");
  const std::vector<std::string> header = header_of(s);
  REQUIRE(static_cast<int>(header.size()) == csv_columns(s));
  const std::vector<ColumnListing> listed = csv_listing(&s);
  REQUIRE(listed.size() == header.size());
  for (std::size_t i = 0; i < header.size(); ++i) {
    CHECK(listed[i].name == header[i]);
    CHECK(!listed[i].unit.empty());
    CHECK(listed[i].unit != "?");  // an axis key found among the design keys
    CHECK(!listed[i].meaning.empty());
  }
  CHECK(listed[at(header, "feet.positions[1]")].unit == "m");
  CHECK(listed[at(header, "speed_m_s")].unit == "m/s");
  CHECK(listed[at(header, "contact_force_peak_n_1")].unit == "N");
  // The listing without a study has every result and basin field too.
  std::set<std::string> every;
  for (const ColumnListing& c : csv_listing(nullptr)) CHECK(every.insert(c.name).second);
  for (std::size_t i = 1 + s.axes.size(); i < header.size(); ++i) CHECK(every.count(header[i]) == 1);
}

TEST_CASE("columns: a per-foot column has max_feet fields, foot 0 first, empty beyond the design's feet",
          "[columns]") {
  const Study crawler = parse_study(crawler_study, "crawler.toml");
  const Study table = parse_study(R"(
base = "thesis_paper1"
axes = [ {key = "table.gamma", values = [3.0]} ]
[fixed]
model.kind = "table"
[run]
transient = 30
impacts = 30
)", "table.toml");
  const std::vector<std::string> header = header_of(crawler);
  int per_foot = 0;
  for (const OutputColumn& c : point_columns()) {
    const std::string name(c.name);
    if (!c.per_foot) {
      CHECK(std::count(header.begin(), header.end(), name) == 1);
      continue;
    }
    ++per_foot;
    CHECK(std::count(header.begin(), header.end(), name) == 0);
    for (int foot = 0; foot < max_feet; ++foot) CHECK(std::count(header.begin(), header.end(), field_name(c, foot)) == 1);
    CHECK(at(header, field_name(c, 1)) == at(header, field_name(c, 0)) + 1);
  }
  CHECK(per_foot == 6);
  CHECK(field_count(point_columns()) == static_cast<int>(point_columns().size()) + per_foot * (max_feet - 1));

  // A one-foot table: foot 0 has its numbers, foot 1 none.
  const std::vector<std::vector<std::string>> rows = rows_of(table);
  const std::vector<std::string> table_header = header_of(table);
  REQUIRE(rows.size() == 1);
  REQUIRE(rows[0].size() == table_header.size());
  for (const char* stem : {"contact_fraction", "gamma", "contact_force_mean_n", "contact_force_peak_n"}) {
    CHECK(!rows[0][at(table_header, std::string(stem) + "_0")].empty());
    CHECK(rows[0][at(table_header, std::string(stem) + "_1")].empty());
  }
  CHECK(std::stod(rows[0][at(table_header, "gamma_0")]) == Approx(3.0));
}

TEST_CASE("columns: the header and every row have the same number of fields, failed rows too", "[columns]") {
  const Study s = parse_study(crawler_study, "crawler.toml");
  const std::vector<std::string> header = header_of(s);
  const std::vector<std::vector<std::string>> rows = rows_of(s);
  REQUIRE(rows.size() == 2);
  for (const auto& row : rows) {
    CHECK(row.size() == header.size());
    CHECK(row[at(header, "class")] != "failed");
    CHECK(!row[at(header, "attractors")].empty());
  }
  // Rigid with friction: a speed and no indentation; compliant: an indentation per foot.
  CHECK(!rows[0][at(header, "speed_m_s")].empty());
  CHECK(rows[0][at(header, "mean_indentation_m_0")].empty());
  CHECK(std::stod(rows[1][at(header, "mean_indentation_m_1")]) > 0);
  PointResult failed;
  failed.failed = true;
  std::string line;
  append_csv_row(line, s, 1, failed);
  line.pop_back();
  const std::vector<std::string> fields = split_fields(line);
  CHECK(fields.size() == header.size());
  CHECK(fields[at(header, "class")] == "failed");
}

TEST_CASE("columns: gallop columns lists a study's header, and simulate --json has every key it names", "[columns][cli]") {
  const std::string dir = scratch_dir() + "/columns";
  std::filesystem::create_directories(dir);
  write_file(dir + "/study.toml", crawler_study);
  const CliResult listed = run_cli("columns " + dir + "/study.toml --json");
  REQUIRE(listed.exit_code == 0);
  const nlohmann::json columns = nlohmann::json::parse(listed.out)["columns"];
  REQUIRE(run_cli("sweep " + dir + "/study.toml --threads 1 --quiet --out " + dir + "/map.csv").exit_code == 0);
  std::istringstream csv(slurp(dir + "/map.csv"));
  std::string line;
  while (std::getline(csv, line) && line[0] == '#') {}
  const std::vector<std::string> header = split_fields(line);
  REQUIRE(columns.size() == header.size());
  for (std::size_t i = 0; i < header.size(); ++i) {
    CHECK(columns[i]["name"] == header[i]);
    CHECK(!columns[i]["unit"].get<std::string>().empty());
  }
  // The plain listing names every field too.
  const CliResult table = run_cli("columns");
  REQUIRE(table.exit_code == 0);
  for (std::size_t i = 1 + 2; i < header.size(); ++i) CHECK(table.out.find("\n" + header[i] + " ") != std::string::npos);

  // Every JSON key the listing names is in simulate --json (mean_indentation_m: compliant only).
  const nlohmann::json rigid =
      nlohmann::json::parse(run_cli("simulate --set friction.coefficient=0.3 --transient 30 --impacts 30 --json").out);
  const nlohmann::json compliant =
      nlohmann::json::parse(run_cli("simulate --set contact.model=compliant --set model.pitch=true --transient 30 --impacts 30 --json").out);
  int keys = 0;
  for (const auto& c : columns) {
    if (!c.contains("json")) continue;
    const std::string key = c["json"];
    ++keys;
    CHECK(compliant.contains(key));
    if (key != "mean_indentation_m") CHECK(rigid.contains(key));
  }
  CHECK(keys > 20);
  CHECK(!rigid.contains("mean_indentation_m"));
  CHECK(rigid["slip_fraction"].size() == 2);
  CHECK(compliant["slip_fraction"].is_null());  // friction with pitch: rigid floors only
  CHECK(compliant.contains("speed_note"));
  CHECK(compliant["mean_indentation_m"].size() == 2);
}

TEST_CASE("columns: a column in simulate --json has the same name in the sweep CSV", "[columns]") {
  // A CSV field is the JSON key, per foot with _0, _1 after it (format 8; format 7's older
  // names: tools/gallop_tools/readers.py). P and K keep the contract's period and cycles.
  int in_json = 0;
  for (std::span<const OutputColumn> table : {point_columns(), basin_columns(), tolerance_columns()})
    for (const OutputColumn& c : table) {
      INFO(c.name);
      CHECK((c.in_json == InJson::no) == c.json.empty());
      if (c.in_json == InJson::no) continue;
      ++in_json;
      CHECK(c.json == c.name);
    }
  CHECK(in_json > 20);
  const auto unit_of = [](std::string_view name) {
    for (const OutputColumn& c : point_columns())
      if (c.name == name) return std::string(c.unit);
    return std::string("?");
  };
  CHECK(unit_of("period") == "impacts");
  CHECK(unit_of("cycles") == "drive periods");
}
