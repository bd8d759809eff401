#include "gallop/sweep/sweep_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <map>
#include <sstream>
#include <string_view>
#include <span>
#include <variant>

#include "gallop/analysis/run_option_table.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/sweep/output_columns.hpp"
#include "gallop/sweep/sweep_row_check.hpp"
#include "sweep_internal.hpp"

namespace gallop {
namespace {

using detail::append_field;

void append_number(std::string& out, double v) {
  if (v == v) detail::append_shortest(out, v);  // NaN: empty field
}

void append_value(std::string& out, const ColumnValue& v) {
  if (const double* x = std::get_if<double>(&v)) append_number(out, *x);
  else if (const std::int64_t* n = std::get_if<std::int64_t>(&v)) detail::append_integer(out, *n);
  else if (const bool* b = std::get_if<bool>(&v)) out += *b ? "true" : "false";
  else if (const std::string* t = std::get_if<std::string>(&v)) append_field(out, *t);
}

// Each field of `columns` of `r`, each after a comma.
void append_values(std::string& out, std::span<const OutputColumn> columns, const PointResult& r) {
  for (const OutputColumn& c : columns)
    for (int foot = 0; foot < (c.per_foot ? max_feet : 1); ++foot) {
      out += ',';
      append_value(out, c.value(r, foot));
    }
}

void append_names(std::string& out, std::span<const OutputColumn> columns) {
  for (const OutputColumn& c : columns)
    for (int foot = 0; foot < (c.per_foot ? max_feet : 1); ++foot) {
      out += ',';
      out += field_name(c, foot);
    }
}

// Fields of one CSV line (quotes respected).
int count_fields(std::string_view line) {
  int n = 1;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) ++n;
  }
  return quoted ? -1 : n;
}

bool parse_index(std::string_view line, std::int64_t& index) {
  const std::size_t comma = line.find(',');
  if (comma == std::string_view::npos || comma == 0) return false;
  auto [p, ec] = std::from_chars(line.data(), line.data() + comma, index);
  return ec == std::errc() && p == line.data() + comma;
}

std::string hex(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string first_line_text(const std::string& fingerprint, std::int64_t points, const Shard& shard) {
  return "# gallop sweep format=" + std::to_string(detail::sweep_format_version) + " points=" + std::to_string(points) +
         " shard=" + std::to_string(shard.index) + "/" + std::to_string(shard.count) + " fingerprint=" + fingerprint +
         "\n";
}

struct FirstLine {
  int format = 0;
  std::int64_t points = -1;
  Shard shard{0, 0};
  std::string fingerprint;
};

bool parse_first_line(const std::string& line, FirstLine& f) {
  const std::string prefix = "# gallop sweep ";
  if (line.compare(0, prefix.size(), prefix) != 0) return false;
  std::istringstream ss(line.substr(prefix.size()));
  std::string tok;
  while (ss >> tok) {
    const std::size_t eq = tok.find('=');
    if (eq == std::string::npos) return false;
    const std::string k = tok.substr(0, eq), v = tok.substr(eq + 1);
    // Whole decimal numbers only, as written (5x, +5 or 2/3junk are not this line).
    const auto number = [](std::string_view t, std::int64_t& out) {
      const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
      return ec == std::errc() && p == t.data() + t.size() && !t.empty() && t[0] != '-';
    };
    std::int64_t format = 0;
    if (k == "format") {
      if (!number(v, format) || format > 1000) return false;
      f.format = static_cast<int>(format);
    } else if (k == "points") {
      if (!number(v, f.points)) return false;
    } else if (k == "shard") {
      const std::size_t slash = v.find('/');
      if (slash == std::string::npos || !number(std::string_view(v).substr(0, slash), f.shard.index) ||
          !number(std::string_view(v).substr(slash + 1), f.shard.count))
        return false;
    } else if (k == "fingerprint") f.fingerprint = v;
  }
  return f.format > 0 && f.points >= 0 && f.shard.count >= 1 && f.shard.index >= 1 &&
         f.shard.index <= f.shard.count && !f.fingerprint.empty();
}

// getline that reports whether the line was terminated by '\n' (a torn last line is not).
bool read_line(std::istream& in, std::string& line, bool& terminated) {
  if (!std::getline(in, line)) return false;
  terminated = !in.eof();
  return true;
}

}  // namespace

std::int64_t shard_size(std::int64_t total, const Shard& shard) {
  const std::int64_t first = shard.index - 1;
  return total > first ? (total - first + shard.count - 1) / shard.count : 0;
}

int class_column(const Study& study) { return 1 + static_cast<int>(study.axes.size()); }
int result_field(const Study& study, std::string_view name) {
  int at = class_column(study);
  for (const OutputColumn& c : point_columns()) {
    if (c.name == name) return at;
    at += c.per_foot ? max_feet : 1;
  }
  throw std::logic_error("result_field: no point column " + std::string(name));
}
int unsettled_reason_column(const Study& study) { return result_field(study, "unsettled_reason"); }
int rigid_outside_column(const Study& study) { return result_field(study, "rigid_outside"); }

static int result_columns_of(const Study& study) {
  return field_count(point_columns()) + (study.run.has_basins() ? field_count(basin_columns()) : 0) +
         (study.run.has_tolerance() ? field_count(tolerance_columns()) : 0);
}

int csv_columns(const Study& study) { return 1 + static_cast<int>(study.axes.size()) + result_columns_of(study); }

namespace {
void list_columns(std::vector<ColumnListing>& out, std::span<const OutputColumn> columns) {
  for (const OutputColumn& c : columns)
    for (int foot = 0; foot < (c.per_foot ? max_feet : 1); ++foot) {
      std::string meaning(c.meaning);
      if (c.per_foot) meaning = "foot " + std::to_string(foot) + ": " + meaning;
      out.push_back({field_name(c, foot), std::string(c.unit), std::string(c.json), meaning});
    }
}

// A study axis' field: the design key's unit and meaning (a list element, feet.positions[1],
// has its list's).
ColumnListing axis_listing(const std::string& key, const std::vector<KeyInfo>& keys) {
  const std::string list = key.substr(0, key.find('['));
  for (const KeyInfo& k : keys)
    if (k.name == key || k.name == list)
      return {key, k.unit.empty() ? "1" : k.unit, "", "axis: " + k.meaning};
  return {key, "?", "", "axis"};
}
}  // namespace

std::vector<ColumnListing> csv_listing(const Study* study) {
  std::vector<ColumnListing> out{{"index", "-", "", "the point's place in grid order, from 0 (first axis slowest)"}};
  if (study) {
    const std::vector<KeyInfo> keys = design_keys();
    for (const Axis& a : study->axes) out.push_back(axis_listing(a.key, keys));
  } else {
    out.push_back({"<axis key>", "the key's", "", "one field per study axis: the point's value of that design key "
                                                  "(gallop params gives its unit)"});
  }
  list_columns(out, point_columns());
  if (!study || study->run.has_basins()) list_columns(out, basin_columns());
  if (!study || study->run.has_tolerance()) list_columns(out, tolerance_columns());
  return out;
}

namespace {
std::string column_header(const Study& study) {
  std::string s = "index";
  for (const Axis& a : study.axes) {
    s += ',';
    append_field(s, a.key);
  }
  append_names(s, point_columns());
  if (study.run.has_basins()) append_names(s, basin_columns());
  if (study.run.has_tolerance()) append_names(s, tolerance_columns());
  return s;
}

// Where reading the preamble of a sweep CSV (first line, `#` lines, column header) ends.
enum class Preamble { ok, torn, foreign };
struct PreambleRead {
  Preamble state = Preamble::torn;
  std::uint64_t bytes = 0;  // the whole preamble's, when ok
  std::string got, want;    // the first differing line, when foreign
};
PreambleRead read_preamble(std::istream& in, const Study& study, const Shard& shard) {
  PreambleRead r;
  std::string want_first = first_line_text(hex(study.fingerprint), study.points, shard);
  want_first.pop_back();
  const std::string want_header = column_header(study);
  std::string line;
  bool terminated = false;
  if (!read_line(in, line, terminated)) return r;
  if (!terminated) {
    if (want_first.compare(0, line.size(), line) == 0) return r;  // torn first line
  }
  if (!terminated || line != want_first) {
    r.state = Preamble::foreign;
    r.got = line;
    r.want = want_first;
    return r;
  }
  r.bytes = line.size() + 1;
  while (read_line(in, line, terminated)) {
    if (!terminated) return {};  // torn within the preamble: rewrite it
    r.bytes += line.size() + 1;
    if (!line.empty() && line[0] == '#') continue;  // provenance (any, or none: older files)
    if (line == want_header) {
      r.state = Preamble::ok;
      return r;
    }
    r.state = Preamble::foreign;
    r.got = line;
    r.want = want_header;
    return r;
  }
  return {};
}
}  // namespace

std::string csv_preamble(const Study& study, const Shard& shard, const std::vector<std::string>& notes) {
  std::string s = first_line_text(hex(study.fingerprint), study.points, shard);
  for (const std::string& n : notes) {
    s += "# ";
    for (char c : n) s += c == '\n' || c == '\r' ? ' ' : c;
    s += '\n';
  }
  s += column_header(study);
  s += '\n';
  return s;
}

std::vector<std::string> study_notes(const Study& study) {
  std::vector<std::string> notes;
  std::string name = study.source;
  const std::size_t slash = name.find_last_of('/');
  if (slash != std::string::npos) name = name.substr(slash + 1);
  notes.push_back("study=" + name + " fingerprint=" + hex(study.fingerprint));
  if (!study.description.empty()) notes.push_back("description: " + study.description);  // plot titles
  // Every key the study set in [fixed], equal to its default or not, and any other key
  // that differs from the default, in design_keys() order (element keys such as
  // feet.positions[1] are in their list's value).
  std::string fixed = "fixed:";
  std::map<std::string, std::string> differs;
  for (auto& [k, v] : non_default_keys(study.base)) differs.emplace(k, v);
  for (const KeyInfo& key : design_keys()) {
    bool set = differs.count(key.name) > 0;
    for (const auto& [name, line] : study.fixed_lines)
      set = set || name == key.name || name.rfind(key.name + "[", 0) == 0;
    if (set) fixed += " " + key.name + "=" + get_key(study.base, key.name);
  }
  notes.push_back(fixed);
  std::string run = "run:";
  for (const RunOption& o : run_options())
    if (o.applies(study.run.simulate)) run += std::string(" ") + o.name + "=" + o.text(study.run.simulate);
  notes.push_back(run);
  if (study.run.has_basins()) {
    const BasinSpec& bs = study.run.basins;
    std::string basins = "basins: samples=" + std::to_string(bs.samples) + " seed=" + std::to_string(bs.seed);
    for (const ReleaseAxis& a : bs.axes) {
      basins += " " + a.key + "=";
      detail::append_shortest(basins, a.from);
      basins += ":";
      detail::append_shortest(basins, a.to);
    }
    notes.push_back(basins);
  }
  if (study.run.has_tolerance()) {
    const ToleranceSpec& t = study.run.tolerance;
    std::string tol = std::string("tolerance: designs=") + to_string(t.designs) + " count=" +
                      std::to_string(tolerance_designs(t));
    if (t.designs == ToleranceDesigns::random) tol += " seed=" + std::to_string(t.seed);
    for (const ToleranceKey& k : t.keys) {
      tol += " " + k.key + "=+/-";
      detail::append_shortest(tol, k.delta);
    }
    notes.push_back(tol);
  }
  return notes;
}

void append_csv_row(std::string& out, const Study& study, std::int64_t index, const PointResult& r) {
  detail::append_integer(out, index);
  // Axis values, first axis slowest (the same decomposition as point_design).
  constexpr std::size_t small = 16;
  const std::string* fixed[small];
  std::vector<const std::string*> many;
  const std::string** v = fixed;
  if (study.axes.size() > small) {
    many.resize(study.axes.size());
    v = many.data();
  }
  std::int64_t rest = index;
  for (std::size_t a = study.axes.size(); a-- > 0;) {
    const std::int64_t n = study.axes[a].size();
    v[a] = &study.axes[a].value(rest % n);
    rest /= n;
  }
  for (std::size_t a = 0; a < study.axes.size(); ++a) {
    out += ',';
    append_field(out, *v[a]);
  }
  if (r.failed) {
    out += ',';
    out += failed_class;
    out.append(static_cast<std::size_t>(result_columns_of(study) - 1), ',');
    out += '\n';
    return;
  }
  append_values(out, point_columns(), r);
  if (study.run.has_basins()) append_values(out, basin_columns(), r);
  if (study.run.has_tolerance()) append_values(out, tolerance_columns(), r);
  out += '\n';
}

PartialScan scan_partial(std::istream& in, const Study& study, const Shard& shard, const std::string& name) {
  const PreambleRead pre = read_preamble(in, study, shard);
  if (pre.state == Preamble::torn) return {};  // rewrite from scratch
  if (pre.state == Preamble::foreign)
    throw InputError(name, "belongs to another study, shard or version (its line '" + pre.got + "', this run's '" +
                               pre.want + "'); delete it to start over");
  PartialScan scan;
  scan.valid_bytes = pre.bytes;
  const std::int64_t size = shard_size(study.points, shard);
  const int columns = csv_columns(study);
  std::string line;
  bool terminated = false;
  while (scan.rows < size && read_line(in, line, terminated)) {
    std::int64_t index = -1;
    if (!terminated || !parse_index(line, index) || index != shard_point(shard, scan.rows) ||
        count_fields(line) != columns)
      break;  // torn or corrupt from here on: recompute
    scan.valid_bytes += line.size() + 1;
    ++scan.rows;
  }
  return scan;
}

bool has_preamble(std::istream& in, const Study& study, const Shard& shard) {
  return read_preamble(in, study, shard).state == Preamble::ok;
}

bool same_study_whole(std::istream& whole, std::istream& shard) {
  std::string a, b;
  bool ta = false, tb = false;
  FirstLine fa, fb;
  if (!read_line(whole, a, ta) || !ta || !parse_first_line(a, fa)) return false;
  if (!read_line(shard, b, tb) || !tb || !parse_first_line(b, fb)) return false;
  return fa.format == fb.format && fa.fingerprint == fb.fingerprint && fa.points == fb.points &&
         fa.shard.index == 1 && fa.shard.count == 1;
}

namespace {
// Why a shard's column header is not the first shard's, in words: line ends changed by an
// editor or a transfer, or the first column that differs.
std::string header_difference(const std::string& got, const std::string& want, const std::string& want_name) {
  if (!got.empty() && got.back() == '\r')
    return "has Windows line ends (CRLF; gallop writes LF): the same study, but edited or copied as text; "
           "convert it back (e.g. dos2unix)";
  const auto split = [](const std::string& line) {
    std::vector<std::string> fields(1);
    for (char c : line) {
      if (c == ',') fields.emplace_back();
      else fields.back().push_back(c);
    }
    return fields;
  };
  const std::vector<std::string> a = split(got), b = split(want);
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const std::string x = i < a.size() ? "'" + a[i] + "'" : "none", y = i < b.size() ? "'" + b[i] + "'" : "none";
    if (x != y)
      return "has the same study's fingerprint but another column header: column " + std::to_string(i + 1) + " is " + x +
             ", in " + want_name + " " + y;
  }
  return "has another column header than " + want_name;
}
}  // namespace

namespace {
struct Source {
  const MergeInput* input = nullptr;
  FirstLine first;
  std::int64_t line = 2;  // lines read so far
  std::int64_t rows = 0;
  std::string notes;      // its provenance lines
};

constexpr std::string_view version_prefix = "# version=";

// A shard's version: its first `# version=` line's text ("unknown" without one).
std::string version_of(const std::string& notes) {
  const std::size_t at = notes.rfind(version_prefix, 0) == 0 ? 0 : notes.find("\n" + std::string(version_prefix));
  if (at == std::string::npos) return "unknown";
  const std::size_t from = at + (at == 0 ? 0 : 1) + version_prefix.size();
  return notes.substr(from, notes.find('\n', from) - from);
}

// Shard numbers as ranges: 1-3,5.
std::string shard_ranges(const std::vector<std::int64_t>& ks) {
  std::string s;
  for (std::size_t i = 0; i < ks.size();) {
    std::size_t j = i;
    while (j + 1 < ks.size() && ks[j + 1] == ks[j] + 1) ++j;
    s += (s.empty() ? "" : ",") + std::to_string(ks[i]) + (j > i ? "-" + std::to_string(ks[j]) : "");
    i = j + 1;
  }
  return s;
}

// The merged file's provenance lines: shard 1's (they hold nothing shard-specific), its
// version line replaced by `# version=V shards=K..` for each version when the shards'
// differ (`mixed` then lists them).
std::string merged_notes(const std::vector<Source*>& by_shard, std::string& mixed) {
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> versions;
  for (const Source* s : by_shard) {
    const std::string v = version_of(s->notes);
    auto it = std::find_if(versions.begin(), versions.end(), [&v](const auto& e) { return e.first == v; });
    if (it == versions.end()) it = versions.insert(versions.end(), {v, {}});
    it->second.push_back(s->first.shard.index);
  }
  const std::string& first = by_shard.front()->notes;
  if (versions.size() == 1) return first;
  std::string lines;
  for (const auto& [v, ks] : versions) {
    lines += std::string(version_prefix) + v + " shards=" + shard_ranges(ks) + "\n";
    mixed += (mixed.empty() ? "" : "; ") + v + ": shard" + (ks.size() > 1 ? "s " : " ") + shard_ranges(ks);
  }
  std::size_t at = first.rfind(version_prefix, 0) == 0 ? 0 : first.find("\n" + std::string(version_prefix));
  if (at == std::string::npos) return lines + first;
  if (at > 0) ++at;
  return first.substr(0, at) + lines + first.substr(first.find('\n', at) + 1);
}
}  // namespace

std::int64_t merge_shards(const std::vector<MergeInput>& inputs, std::ostream& out, const Study* study,
                          std::string* mixed_versions) {
  if (inputs.empty()) throw InputError("merge", "no shard files given");
  std::vector<Source> sources;
  std::string header;
  for (const MergeInput& m : inputs) {
    Source s;
    s.input = &m;
    std::string line1, line2;
    bool t1 = false, t2 = false;
    if (!read_line(*m.in, line1, t1) || !t1 || !parse_first_line(line1, s.first))
      throw InputError(m.name, "is not a gallop sweep CSV (its first line should be '# gallop sweep format=...')");
    if (s.first.format != detail::sweep_format_version)
      throw InputError(m.name, "has CSV format " + std::to_string(s.first.format) + ", this gallop writes format " +
                                   std::to_string(detail::sweep_format_version) +
                                   "; rerun its sweep with this gallop");
    for (;;) {  // provenance `#` lines, then the column header
      if (!read_line(*m.in, line2, t2) || !t2) throw InputError(m.name, "has no column header");
      ++s.line;
      if (line2.empty() || line2[0] != '#') break;
      s.notes += line2;
      s.notes += '\n';
    }
    --s.line;
    if (!sources.empty()) {
      const Source& f = sources.front();
      if (s.first.fingerprint != f.first.fingerprint || s.first.points != f.first.points)
        throw InputError(m.name, "is from another study than " + f.input->name + " (fingerprint " + s.first.fingerprint +
                                     ", " + std::to_string(s.first.points) + " points; " + f.input->name + ": " +
                                     f.first.fingerprint + ", " + std::to_string(f.first.points) + " points)");
      if (line2 != header) throw InputError(m.name, header_difference(line2, header, f.input->name));
      if (s.first.shard.count != f.first.shard.count)
        throw InputError(m.name, "is shard " + std::to_string(s.first.shard.index) + "/" + std::to_string(s.first.shard.count) +
                                     " but " + f.input->name + " is of a split into " + std::to_string(f.first.shard.count));
      for (const Source& o : sources)
        if (o.first.shard.index == s.first.shard.index)
          throw InputError(m.name, "is shard " + std::to_string(s.first.shard.index) + "/" +
                                       std::to_string(s.first.shard.count) + " again (also " + o.input->name + ")");
    } else {
      header = line2;
    }
    sources.push_back(std::move(s));
  }
  const std::int64_t n = sources.front().first.shard.count;
  const std::int64_t total = sources.front().first.points;
  std::vector<Source*> by_shard(static_cast<std::size_t>(n), nullptr);
  for (Source& s : sources) by_shard[static_cast<std::size_t>(s.first.shard.index - 1)] = &s;
  for (std::int64_t k = 0; k < n; ++k)
    if (!by_shard[static_cast<std::size_t>(k)])
      throw InputError("shard " + std::to_string(k + 1) + "/" + std::to_string(n),
                       "missing: none of the " + std::to_string(inputs.size()) + " files given is this shard of study " +
                           sources.front().first.fingerprint);
  const std::string& fingerprint = sources.front().first.fingerprint;
  if (study && (hex(study->fingerprint) != fingerprint || study->points != total))
    throw InputError(study->source, "is not the study of the shards (its fingerprint " + hex(study->fingerprint) + ", " +
                                        std::to_string(study->points) + " points; the shards': " + fingerprint + ", " +
                                        std::to_string(total) + " points)");
  const SweepRowCheck check(header, study, sources.front().input->name);
  // Fields per row: from the header.
  int columns = 1;
  for (char c : header) columns += c == ',';

  std::string mixed;
  out << first_line_text(fingerprint, total, Shard{1, 1}) << merged_notes(by_shard, mixed) << header << '\n';
  if (mixed_versions) *mixed_versions = mixed;
  std::string line;
  bool terminated = false;
  for (std::int64_t g = 0; g < total; ++g) {
    Source& s = *by_shard[static_cast<std::size_t>(g % n)];
    const std::string& name = s.input->name;
    const std::int64_t expected_rows = shard_size(total, s.first.shard);
    if (!read_line(*s.input->in, line, terminated))
      throw InputError(name, "is incomplete: " + std::to_string(s.rows) + " of its " + std::to_string(expected_rows) +
                                 " points (finish it with gallop sweep --resume)");
    ++s.line;
    std::int64_t index = -1;
    if (!terminated)
      throw InputError(name + ":" + std::to_string(s.line), "torn last line: the shard is incomplete");
    const std::string where = name + ":" + std::to_string(s.line);
    const int fields = count_fields(line);
    if (fields < 0) throw InputError(where, "malformed row: an open quote");
    if (fields != columns)
      throw InputError(where, "malformed row: " + std::to_string(fields) + " fields, the header " + std::to_string(columns));
    if (!parse_index(line, index)) throw InputError(where, "malformed row: no index (a whole number) first");
    if (index != g)
      throw InputError(where, "expected point " + std::to_string(g) + ", found point " + std::to_string(index) +
                                  " (a point lost or duplicated)");
    if (const std::string why = check.problem(line, g); !why.empty()) throw InputError(where, why);
    out << line << '\n';
    ++s.rows;
  }
  for (Source& s : sources)
    if (read_line(*s.input->in, line, terminated))
      throw InputError(s.input->name + ":" + std::to_string(s.line + 1),
                       "has more rows than the " + std::to_string(shard_size(total, s.first.shard)) + " of its shard");
  if (!out) throw InputError("--out", "writing failed (disk full?)");
  return total;
}

}  // namespace gallop
