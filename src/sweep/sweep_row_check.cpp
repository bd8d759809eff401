#include "gallop/sweep/sweep_row_check.hpp"

#include <charconv>
#include <cmath>

#include "gallop/design/errors.hpp"
#include "sweep_internal.hpp"

namespace gallop {
namespace {

// The fields of one CSV line as written, quotes included (a quote toggles quoting).
void split_raw(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  bool quoted = false;
  std::size_t start = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '"') quoted = !quoted;
    else if (line[i] == ',' && !quoted) {
      out.push_back(line.substr(start, i - start));
      start = i + 1;
    }
  }
  out.push_back(line.substr(start));
}

// A field's text for a message: quoted, cut when long, a CR named.
std::string shown(std::string_view text) {
  std::string s(text.substr(0, 40));
  if (text.size() > 40) s += "...";
  return "'" + s + "'";
}

std::string joined(const std::vector<std::string>& words) {
  std::string s;
  for (const std::string& w : words)
    if (!w.empty()) s += (s.empty() ? "" : ", ") + w;
  return s;
}

bool is_real(std::string_view t) {
  double v = 0;
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || p != t.data() + t.size() || std::isnan(v)) return false;
  return !std::isinf(v) || t == "inf" || t == "-inf";
}

bool is_integer(std::string_view t) {
  std::int64_t v = 0;
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || p != t.data() + t.size()) return false;
  std::string canonical;
  detail::append_integer(canonical, v);
  return canonical == t;
}

void add_fields(std::vector<std::string>& names, std::span<const OutputColumn> columns) {
  for (const OutputColumn& c : columns)
    for (int foot = 0; foot < (c.per_foot ? max_feet : 1); ++foot) names.push_back(field_name(c, foot));
}

}  // namespace

SweepRowCheck::SweepRowCheck(std::string_view header, const Study* study, const std::string& culprit)
    : study_(study) {
  std::vector<std::string_view> got;
  split_raw(header, got);
  std::vector<std::string> point, basins, tolerance;
  add_fields(point, point_columns());
  add_fields(basins, basin_columns());
  add_fields(tolerance, tolerance_columns());
  // The result columns end the header: the point's, then perhaps the [basins] ones, then
  // perhaps the [tolerance] ones.
  const auto ends_with = [&got](const std::vector<std::string>& tail, std::size_t from_end) {
    if (got.size() < tail.size() + from_end + 1) return false;
    const std::size_t at = got.size() - from_end - tail.size();
    for (std::size_t i = 0; i < tail.size(); ++i)
      if (got[at + i] != tail[i]) return false;
    return true;
  };
  const bool with_tolerance = ends_with(tolerance, 0);
  const std::size_t after_basins = with_tolerance ? tolerance.size() : 0;
  const bool with_basins = ends_with(basins, after_basins) && ends_with(point, basins.size() + after_basins);
  if (!with_basins && !ends_with(point, after_basins))
    throw InputError(culprit, "has a column header this gallop does not write (its result columns differ: "
                              "`gallop columns` lists them)");
  const std::size_t results = point.size() + (with_basins ? basins.size() : 0) + after_basins;
  if (got.front() != "index" || got.size() < results + 2)
    throw InputError(culprit, "has a column header this gallop does not write (index and at least one axis first)");
  axes_ = got.size() - 1 - results;
  for (std::size_t a = 0; a < axes_; ++a) axis_names_.emplace_back(got[1 + a]);
  if (study_) {
    bool same = study_->axes.size() == axes_ && with_basins == study_->run.has_basins() &&
                with_tolerance == study_->run.has_tolerance();
    for (std::size_t a = 0; same && a < axes_; ++a) {
      std::string key;
      detail::append_field(key, study_->axes[a].key);
      same = key == axis_names_[a];
    }
    if (!same) throw InputError(culprit, "has another column header than the study " + study_->source + " writes");
  }
  const auto add = [this](std::span<const OutputColumn> columns) {
    for (const OutputColumn& c : columns)
      for (int foot = 0; foot < (c.per_foot ? max_feet : 1); ++foot)
        results_.push_back({field_name(c, foot), field_kind(c), column_words(c)});
  };
  add(point_columns());
  if (with_basins) add(basin_columns());
  if (with_tolerance) add(tolerance_columns());
}

std::string SweepRowCheck::field_problem(const Field& f, std::string_view t) const {
  if (!t.empty() && t.back() == '\r')
    return "column " + f.name + " ends in a carriage return (Windows line ends, CRLF; gallop writes LF): convert "
           "the file back (e.g. dos2unix)";
  if (t.empty()) return "";  // not available
  switch (f.kind) {
    case FieldKind::real:
      if (is_real(t)) return "";
      return "column " + f.name + ": " + shown(t) + " is not a number as gallop writes one" +
             (t.find("nan") != std::string_view::npos || t.find("NaN") != std::string_view::npos
                  ? " (a value not available is an empty field, never nan)"
                  : "");
    case FieldKind::integer:
      if (is_integer(t)) return "";
      return "column " + f.name + ": " + shown(t) + " is not an integer as gallop writes one";
    case FieldKind::flag:
      if (t == "true" || t == "false") return "";
      return "column " + f.name + ": " + shown(t) + " is neither true nor false";
    case FieldKind::word:
      if (f.words.empty()) return "";
      for (const std::string& w : f.words)
        if (t == w) return "";
      return "column " + f.name + ": " + shown(t) + " is not one gallop writes (" + joined(f.words) + ")";
  }
  return "";
}

std::string SweepRowCheck::problem(std::string_view row, std::int64_t index) const {
  thread_local std::vector<std::string_view> got;
  split_raw(row, got);
  if (got.size() != 1 + axes_ + results_.size())
    return "has " + std::to_string(got.size()) + " fields, the header " + std::to_string(1 + axes_ + results_.size());
  if (!is_integer(got[0])) return "column index: " + shown(got[0]) + " is not an index as gallop writes one";
  std::int64_t rest = index;
  for (std::size_t a = axes_; a-- > 0;) {
    const std::string_view t = got[1 + a];
    if (!study_) {
      if (t.empty()) return "column " + axis_names_[a] + " (an axis) is empty";
      continue;
    }
    const Axis& axis = study_->axes[a];
    std::string want;
    detail::append_field(want, axis.value(rest % axis.size()));
    rest /= axis.size();
    if (t != want)
      return "column " + axis_names_[a] + ": " + shown(t) + " is not point " + std::to_string(index) +
             "'s value on the grid of " + study_->source + " (" + shown(want) + ")";
  }
  const std::size_t first = 1 + axes_;
  const bool failed = got[first] == failed_class;
  if (got[first].empty()) return "column " + results_.front().name + " is empty";
  for (std::size_t i = 0; i < results_.size(); ++i) {
    if (failed && i > 0 && !got[first + i].empty())
      return "column " + results_[i].name + ": " + shown(got[first + i]) + " in the row of a failed point (gallop " +
             "leaves every field after its class empty)";
    if (std::string why = field_problem(results_[i], got[first + i]); !why.empty()) return why;
  }
  return "";
}

}  // namespace gallop
