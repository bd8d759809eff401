#include "gallop/analysis/regression.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"

namespace gallop {
namespace {

constexpr std::array<const char*, 8> columns = {"keys",   "transient", "impacts",     "class",
                                                "period", "cycles",    "multipliers", "tolerance"};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string> split_words(std::string_view s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    if (j > i) out.emplace_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

struct RowError {
  std::string where;
  [[noreturn]] void fail(const std::string& reason) const { throw InputError(where, reason); }
  [[noreturn]] void field(const char* name, const std::string& reason) const {
    fail(std::string("field '") + name + "': " + reason);
  }
};

// One CSV line into fields: commas separate, double quotes group ("" is a quote).
std::vector<std::string> split_csv(std::string_view line, const RowError& err) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          fields.back() += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  if (quoted) err.fail("unterminated double quote");
  return fields;
}

bool parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

std::int64_t parse_count(std::string_view s, const char* name, std::int64_t min, std::int64_t max, const RowError& err) {
  s = trim(s);
  std::int64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    {
    std::string msg(1, '\'');
    msg.append(s).append("' is not a whole number");
    err.field(name, msg);
  }
  if (v < min || v > max)
    err.field(name, std::to_string(v) + " is outside [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return v;
}

std::complex<double> parse_multiplier(const std::string& token, const RowError& err) {
  const auto colon = token.find(':');
  double re = 0, im = 0;
  const bool ok = colon == std::string::npos
                      ? parse_double(token, re)
                      : parse_double(std::string_view(token).substr(0, colon), re) &&
                            parse_double(std::string_view(token).substr(colon + 1), im);
  if (!ok) err.field("multipliers", "'" + token + "' is not RE or RE:IM (finite numbers)");
  return {re, im};
}

RowCheck finish(RowCheck c, const RegressionRow& row, const std::vector<std::complex<double>>& computed) {
  c.computed = computed;
  c.multiplier_difference = multiplier_distance(row.multipliers, computed);
  if (computed.size() != row.multipliers.size()) {
    c.mismatches.push_back(std::to_string(computed.size()) + " multipliers, expected " +
                           std::to_string(row.multipliers.size()));
  } else if (!(c.multiplier_difference <= row.tolerance)) {
    std::ostringstream s;
    s.precision(3);
    s << "multipliers differ by " << c.multiplier_difference << " > tolerance " << row.tolerance;
    c.mismatches.push_back(s.str());
  }
  return c;
}

}  // namespace

bool parse_motion_class(std::string_view name, MotionClass& out) {
  for (MotionClass c : {MotionClass::periodic, MotionClass::resting, MotionClass::aperiodic, MotionClass::unsettled,
                        MotionClass::chaotic, MotionClass::quasiperiodic, MotionClass::out_of_model,
                        MotionClass::permanent_contact})
    if (name == to_string(c)) {
      out = c;
      return true;
    }
  return false;
}

Design regression_design(const RegressionRow& row, const std::string& source) {
  const RowError err{source + ":" + std::to_string(row.line)};
  Design d;
  try {
    for (const auto& a : row.assignments) set_assignment(d, a);
    validate(d);
  } catch (const InputError& e) {
    err.field("keys", e.what());
  }
  return d;
}

SimulateOptions regression_options(const RegressionRow& row) {
  SimulateOptions o;
  o.transient = row.transient;
  o.impacts = row.impacts;
  o.stability = true;
  return o;
}

std::vector<RegressionRow> parse_regression(std::string_view text, const std::string& source) {
  std::vector<RegressionRow> rows;
  std::array<int, columns.size()> index{};  // column of each named field
  std::size_t ncols = 0;
  bool have_header = false;
  std::string provenance;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view raw = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::string_view line = trim(raw);
    const RowError err{source + ":" + std::to_string(line_no)};
    if (line.empty()) continue;
    if (line.front() == '#') {
      if (!provenance.empty()) provenance += '\n';
      provenance += std::string(trim(line.substr(1)));
      continue;
    }
    std::vector<std::string> fields = split_csv(line, err);
    if (!have_header) {
      ncols = fields.size();
      if (ncols != columns.size())
        err.fail("header has " + std::to_string(ncols) + " columns, expected the " + std::to_string(columns.size()) +
                 " columns keys,transient,impacts,class,period,cycles,multipliers,tolerance");
      std::vector<bool> seen(columns.size(), false);
      for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::string name(trim(fields[i]));
        auto it = std::find(columns.begin(), columns.end(), name);
        if (it == columns.end()) err.fail("header: unknown column '" + name + "'");
        const auto k = static_cast<std::size_t>(it - columns.begin());
        if (seen[k]) err.fail("header: column '" + name + "' given twice");
        seen[k] = true;
        index[k] = static_cast<int>(i);
      }
      have_header = true;
      provenance.clear();
      continue;
    }
    if (fields.size() != ncols)
      err.fail("row has " + std::to_string(fields.size()) + " fields, expected " + std::to_string(ncols) +
               " (a value with a comma must be double-quoted)");
    auto field = [&](std::size_t k) { return trim(fields[static_cast<std::size_t>(index[k])]); };
    RegressionRow row;
    row.line = line_no;
    if (provenance.empty()) err.fail("row has no comment line before it saying where it came from");
    row.provenance = provenance;
    provenance.clear();

    row.assignments = split_words(field(0));
    if (row.assignments.empty()) err.field("keys", "empty (at least model.kind or one KEY=VALUE)");
    for (const auto& a : row.assignments)
      if (a.find('=') == std::string::npos) err.field("keys", "'" + a + "' is not KEY=VALUE");
    row.transient = parse_count(field(1), "transient", 0, 100'000'000, err);
    row.impacts = parse_count(field(2), "impacts", 1, 100'000'000, err);
    const std::string cls(field(3));
    if (!parse_motion_class(cls, row.motion))
      err.field("class", "'" + cls + "' is not one of periodic, resting, chaotic, quasiperiodic, unsettled, aperiodic, out_of_model");
    row.period = static_cast<int>(parse_count(field(4), "period", 0, 1'000'000, err));
    row.cycles = parse_count(field(5), "cycles", 0, 1'000'000'000, err);
    const bool periodic = row.motion == MotionClass::periodic;
    if (periodic && (row.period < 1 || row.cycles < 1))
      err.field(row.period < 1 ? "period" : "cycles", "must be >= 1 for a periodic row");
    if (!periodic && (row.period != 0 || row.cycles != 0))
      err.field(row.period != 0 ? "period" : "cycles", "must be 0 unless the class is periodic");
    for (const auto& t : split_words(field(6))) row.multipliers.push_back(parse_multiplier(t, err));
    if (periodic && row.multipliers.empty()) err.field("multipliers", "a periodic row needs its expected multipliers");
    if (!periodic && !row.multipliers.empty()) err.field("multipliers", "must be empty unless the class is periodic");
    if (row.multipliers.size() > 4) err.field("multipliers", "more than 4 (the section has at most 4 dimensions)");
    double tol = 0;
    if (!parse_double(field(7), tol) || !(tol > 0))
      err.field("tolerance", "'" + std::string(field(7)) + "' is not a positive number");
    row.tolerance = tol;
    regression_design(row, source);  // throws naming the key
    rows.push_back(std::move(row));
  }
  if (!have_header) throw InputError(source, "no header line (keys,transient,impacts,class,period,cycles,multipliers,tolerance)");
  if (rows.empty()) throw InputError(source, "no data rows");
  return rows;
}

double multiplier_distance(const std::vector<std::complex<double>>& expected,
                           const std::vector<std::complex<double>>& computed) {
  if (expected.size() != computed.size()) return std::numeric_limits<double>::infinity();
  std::vector<std::size_t> perm(computed.size());
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double worst = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) worst = std::max(worst, std::abs(expected[i] - computed[perm[i]]));
    best = std::min(best, worst);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return expected.empty() ? 0.0 : best;
}

RowCheck check_row(const RegressionRow& row, const SimulationSummary& s) {
  RowCheck c;
  const Classification& k = s.classification;
  if (k.motion != row.motion)
    c.mismatches.push_back(std::string("class ") + to_string(k.motion) + ", expected " + to_string(row.motion));
  if (k.period != row.period || k.cycles != row.cycles)
    c.mismatches.push_back("P = " + std::to_string(k.period) + ", K = " + std::to_string(k.cycles) + ", expected P = " +
                           std::to_string(row.period) + ", K = " + std::to_string(row.cycles));
  if (row.motion == MotionClass::periodic) {
    if (!s.floquet.computed) {
      c.mismatches.push_back("no Floquet multipliers computed" + (s.floquet.note.empty() ? "" : " (" + s.floquet.note + ")"));
      c.multiplier_difference = std::numeric_limits<double>::quiet_NaN();
    } else {
      c = finish(std::move(c), row, s.floquet.multipliers);
    }
  } else {
    c.multiplier_difference = std::numeric_limits<double>::quiet_NaN();
  }
  c.pass = c.mismatches.empty();
  return c;
}

RowCheck check_row(const RegressionRow& row, const PeriodicOrbit& orbit) {
  RowCheck c;
  if (!orbit.converged) {
    c.mismatches.push_back("Newton did not converge" + (orbit.failure.empty() ? "" : " (" + orbit.failure + ")"));
    c.multiplier_difference = std::numeric_limits<double>::quiet_NaN();
    return c;
  }
  if (row.motion != MotionClass::periodic) c.mismatches.push_back(std::string("periodic orbit, expected ") + to_string(row.motion));
  if (orbit.impacts != row.period || orbit.cycles != row.cycles)
    c.mismatches.push_back("P = " + std::to_string(orbit.impacts) + ", K = " + std::to_string(orbit.cycles) +
                           ", expected P = " + std::to_string(row.period) + ", K = " + std::to_string(row.cycles));
  c = finish(std::move(c), row, orbit.multipliers);
  c.pass = c.mismatches.empty();
  return c;
}

}  // namespace gallop
