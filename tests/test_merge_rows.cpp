// gallop merge checks every row of every shard (issue 30, item 6): the class a name
// gallop writes, numbers that parse as the writer writes them (no nan), flags, a failed
// point's empty fields, with --study every axis value on the grid; a bad row is one line
// FILE:LINE naming the column, exit 2, and no merged file. Shards of different gallop
// versions merge, the merged file recording each version.
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "catch_compat.hpp"
#include "cli_runner.hpp"
#include "gallop/analysis/classify.hpp"
#include "gallop/sweep/output_columns.hpp"

using namespace gallop;
using namespace gallop::test;
namespace fs = std::filesystem;

namespace {

const char* table_study = R"(
base = "thesis_paper1"
axes = [ {key = "table.gamma", values = [1, 2, 3.3]},
         {key = "contact.restitution", values = [0.3, 0.5]} ]
[fixed]
model.kind = "table"
init.height = 1e-7
[run]
transient = 20
impacts = 20
)";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f(1);
  for (char c : line) {
    if (c == ',') f.emplace_back();
    else f.back().push_back(c);
  }
  return f;
}

std::string join(const std::vector<std::string>& f) {
  std::string s;
  for (std::size_t i = 0; i < f.size(); ++i) s += (i ? "," : "") + f[i];
  return s;
}

// The header's fields, and where data row `row` (from 0) of `text` starts and its line number.
struct Located {
  std::vector<std::string> header;
  std::size_t begin = 0, end = 0;
  int line = 0;
};
Located locate(const std::string& text, int row) {
  Located l;
  std::istringstream in(text);
  std::string s;
  std::size_t pos = 0;
  int n = 0, data = -1;
  while (std::getline(in, s)) {
    ++n;
    if (!s.empty() && s[0] != '#') {
      if (data < 0) l.header = split(s);
      if (data == row) {
        l.begin = pos;
        l.end = pos + s.size();
        l.line = n;
        return l;
      }
      ++data;
    }
    pos += s.size() + 1;
  }
  FAIL("no row " << row);
  return l;
}

// `text` with field `column` of data row `row` set to `value`; the line number in `line`.
std::string with_field(const std::string& text, int row, const std::string& column, const std::string& value,
                       int& line) {
  const Located l = locate(text, row);
  std::vector<std::string> f = split(text.substr(l.begin, l.end - l.begin));
  const auto it = std::find(l.header.begin(), l.header.end(), column);
  REQUIRE(it != l.header.end());
  f[static_cast<std::size_t>(it - l.header.begin())] = value;
  line = l.line;
  return text.substr(0, l.begin) + join(f) + text.substr(l.end);
}

}  // namespace

TEST_CASE("merge: every shard row is checked, a bad one named by file, line and column", "[merge][cli]") {
  const std::string dir = scratch_dir() + "/merge_rows";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string study = dir + "/t.toml";
  write_file(study, table_study);
  REQUIRE(run_cli("sweep " + study + " --quiet --out " + dir + "/whole.csv").exit_code == 0);
  REQUIRE(run_cli("sweep " + study + " --shard 1/2 --quiet --out " + dir + "/s1.csv").exit_code == 0);
  REQUIRE(run_cli("sweep " + study + " --shard 2/2 --quiet --out " + dir + "/s2.csv").exit_code == 0);
  const std::string s1 = dir + "/s1.csv", s2 = dir + "/s2.csv", bad = dir + "/bad.csv", out = dir + "/m.csv";
  const std::string good = slurp(s2);
  // The good shards merge, with and without --study, to the whole run's bytes.
  REQUIRE(run_cli("merge " + s1 + " " + s2 + " --out " + out).exit_code == 0);
  CHECK(slurp(out) == slurp(dir + "/whole.csv"));
  fs::remove(out);
  CHECK(run_cli("merge " + s1 + " " + s2 + " --study " + study + " --out " + out).exit_code == 0);
  CHECK(slurp(out) == slurp(dir + "/whole.csv"));
  fs::remove(out);

  struct Attack {
    int row;
    std::string column, value, why;
    bool needs_study = false;
  };
  const std::vector<Attack> attacks = {
      {0, "class", "NaNclass", "is not one gallop writes"},
      {1, "class", "", "column class is empty"},
      {2, "class", "Periodic", "is not one gallop writes"},
      {0, "lyapunov", "nan", "never nan"},
      {1, "max_height_m", "NaN", "never nan"},
      {1, "max_height_m", "1.5e", "not a number"},
      {2, "max_height_m", " 1", "not a number"},
      {0, "max_height_m", "+1", "not a number"},
      {0, "lyapunov", "-infinity", "not a number"},
      {0, "gamma_0", "0x1p3", "not a number"},
      {1, "period", "1.5", "not an integer"},
      {1, "period", "01", "not an integer"},
      {2, "impacts", "-0", "not an integer"},
      {2, "impacts", "99999999999999999999", "not an integer"},
      {0, "sticks", "yes", "neither true nor false"},
      {0, "unsettled_reason", "bored", "is not one gallop writes"},
      {0, "unsettled_reason", "observer", "is not one gallop writes"},
      {0, "index", "01", "not an index"},
      {1, "table.gamma", "2.5", "on the grid", true},
      {1, "table.gamma", "2.0", "on the grid", true},
      {0, "contact.restitution", "0.50", "on the grid", true},
      {0, "contact.restitution", "", "an axis) is empty"},
  };
  for (const Attack& a : attacks) {
    INFO(a.column << " = '" << a.value << "'");
    int line = 0;
    write_file(bad, with_field(good, a.row, a.column, a.value, line));
    const CliResult r = run_cli("merge " + s1 + " " + bad + (a.needs_study ? " --study " + study : "") + " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK(count_lines(r.err) == 1);
    CHECK_THAT(r.err, starts_with_text("gallop: " + bad + ":" + std::to_string(line) + ": "));
    CHECK_THAT(r.err, contains_text(a.why));
    CHECK_FALSE(fs::exists(out));
  }
  // A failed point's row holds nothing after its class.
  {
    int line = 0;
    std::string text = with_field(good, 1, "class", std::string(failed_class), line);
    write_file(bad, text);
    const CliResult r = run_cli("merge " + s1 + " " + bad + " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, contains_text(bad + ":" + std::to_string(line) + ": column period"));
    CHECK_THAT(r.err, contains_text("failed point"));
  }
  // CRLF rows under an LF header: named as such.
  {
    const Located l = locate(good, 0);
    write_file(bad, good.substr(0, l.end) + "\r" + good.substr(l.end));
    const CliResult r = run_cli("merge " + s1 + " " + bad + " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, contains_text(bad + ":" + std::to_string(l.line) + ": "));
    CHECK_THAT(r.err, contains_text("CRLF"));
    CHECK_FALSE(fs::exists(out));
  }
  // A first line read loosely before (atoi, sscanf): 5x, +5, 6abc, 2/2junk are not gallop's.
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"format=8", "format=8x"}, {"format=8", "format=+8"}, {"points=6", "points=6abc"},
           {"shard=2/2", "shard=2/2junk"}, {"shard=2/2", "shard=2/+2"}}) {
    INFO(to);
    std::string text = good;
    text.replace(text.find(from), from.size(), to);
    write_file(bad, text);
    const CliResult r = run_cli("merge " + s1 + " " + bad + " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, starts_with_text("gallop: " + bad + ": is not a gallop sweep CSV"));
    CHECK_FALSE(fs::exists(out));
  }
  // An empty --study is refused, never read as "no study".
  CHECK_THAT(run_cli("merge " + s1 + " " + s2 + " --study '' --out " + out).err,
             starts_with_text("gallop: --study: empty file name"));
  CHECK_FALSE(fs::exists(out));
  // sweep --shard takes two decimal numbers only.
  for (const std::string shard : {"' 1/2'", "+1/2", "1/+2", "'1/2 '", "1/2x", "0x1/2"}) {
    INFO(shard);
    const CliResult r = run_cli("sweep " + study + " --quiet --shard " + shard + " --out " + dir + "/x.csv");
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, starts_with_text("gallop: --shard "));
  }
  // --study of another study is refused, naming it.
  {
    write_file(dir + "/other.toml", std::string(table_study) + "max_events = 999\n");
    const CliResult r = run_cli("merge " + s1 + " " + s2 + " --study " + dir + "/other.toml --out " + out);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, starts_with_text("gallop: " + dir + "/other.toml: is not the study of the shards"));
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("merge: shards of different gallop versions merge, the merged CSV recording each", "[merge][cli]") {
  const std::string dir = scratch_dir() + "/merge_versions";
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_file(dir + "/t.toml", table_study);
  std::vector<std::string> shards;
  for (int k = 1; k <= 3; ++k) {
    shards.push_back(dir + "/s" + std::to_string(k) + ".csv");
    REQUIRE(run_cli("sweep " + dir + "/t.toml --quiet --shard " + std::to_string(k) + "/3 --out " + shards.back())
                .exit_code == 0);
  }
  const std::string text = slurp(shards[1]);
  const std::size_t at = text.find("\n# version=") + 1;
  REQUIRE(at > 0);
  const std::size_t end = text.find('\n', at);
  const std::string version = text.substr(at + 10, end - at - 10);
  write_file(shards[1], text.substr(0, at) + "# version=evil" + text.substr(end));
  const std::string out = dir + "/m.csv";
  const CliResult r = run_cli("merge " + shards[0] + " " + shards[1] + " " + shards[2] + " --out " + out);
  REQUIRE(r.exit_code == 0);
  const std::string merged = slurp(out);
  CHECK_THAT(merged, contains_text("\n# version=" + version + " shards=1,3\n# version=evil shards=2\n"));
  CHECK(merged.find("\n# version=" + version + "\n") == std::string::npos);
  CHECK_THAT(r.err, contains_text("different gallop versions"));
  // Agreeing versions: the single line of the whole run, and no note.
  write_file(shards[1], text);
  const CliResult same = run_cli("merge " + shards[0] + " " + shards[1] + " " + shards[2] + " --out " + out);
  REQUIRE(same.exit_code == 0);
  CHECK_THAT(slurp(out), contains_text("\n# version=" + version + "\n"));
  CHECK(same.err.empty());
}

TEST_CASE("merge: the row check knows every column's kind and the words the writer uses", "[merge]") {
  std::set<std::string> classes;
  for (const OutputColumn& c : point_columns())
    if (c.name == "class")
      for (const std::string& w : column_words(c)) classes.insert(w);
  for (MotionClass m : {MotionClass::periodic, MotionClass::resting, MotionClass::aperiodic, MotionClass::unsettled,
                        MotionClass::chaotic, MotionClass::quasiperiodic, MotionClass::out_of_model,
                        MotionClass::permanent_contact})
    CHECK(classes.count(to_string(m)) == 1);
  CHECK(classes.count(std::string(failed_class)) == 1);
  CHECK(classes.size() == 9);
  // Kinds as the accessors return them.
  for (const OutputColumn& c : point_columns()) {
    INFO(c.name);
    if (c.unit == "text") CHECK(field_kind(c) == FieldKind::word);
    else if (c.unit == "bool") CHECK(field_kind(c) == FieldKind::flag);
    else if (c.unit == "count" || c.unit == "impacts" || c.unit == "drive periods")
      CHECK(field_kind(c) == FieldKind::integer);
    else CHECK(field_kind(c) == FieldKind::real);
  }
}
