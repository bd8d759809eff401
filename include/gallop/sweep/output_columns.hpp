#pragma once
// The result columns of a point's output row, declared once: each column's name, unit,
// whether it has one field per foot, its key in `simulate --json`, a line of meaning and
// the accessor that reads it from a PointResult. The sweep CSV's header and rows, the
// JSON fields of simulate and `gallop columns` are all made from these tables.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "gallop/sweep/sweep_point.hpp"

namespace gallop {

// One field: nothing (an empty CSV field, JSON null), a number (NaN: nothing too), a
// count, a flag or a word.
using ColumnValue = std::variant<std::monostate, double, std::int64_t, bool, std::string>;

// How a column appears in `simulate --json` (a per-foot column: an array over the feet
// that have a value).
enum class InJson {
  no,            // CSV only
  yes,           // under OutputColumn::json; per foot an array, [] when no foot has a value
  null_if_none,  // per foot: null when no foot has a value
  omit_if_none,  // per foot: the key left out when no foot has a value
  stability,     // written by simulate's stability block (with its error, spectrum, ...)
};

struct OutputColumn {
  std::string_view name;     // CSV name; a per-foot column's fields are name_0, name_1
  std::string_view unit;     // SI unit, or 1 (a ratio), count, bool, text
  bool per_foot = false;     // max_feet fields, foot 0 first; empty beyond the design's feet
  std::string_view json;     // the key in simulate --json ("" with InJson::no)
  InJson in_json = InJson::no;
  std::string_view meaning;  // one line
  ColumnValue (*value)(const PointResult& point, int foot) = nullptr;  // foot 0 unless per_foot
};

// Every sweep row's result columns, in CSV order (after index and the axes).
std::span<const OutputColumn> point_columns();
// After those when a study has a [basins] table (RunOptions::has_basins).
std::span<const OutputColumn> basin_columns();
// After those when a study has a [tolerance] table (RunOptions::has_tolerance).
std::span<const OutputColumn> tolerance_columns();

// CSV fields of `columns`, per-foot ones counted max_feet times.
int field_count(std::span<const OutputColumn> columns);
// The CSV name of foot `foot`'s field of a column (its name unless per_foot).
std::string field_name(const OutputColumn& column, int foot);

// The class field of a point whose evaluation threw (every other result field empty).
inline constexpr std::string_view failed_class = "failed";

// What a column's fields hold, as its accessor returns it (read on a point where every
// column has a value); any field may also be empty (not available). A real is written
// shortest round-trip, NaN as empty (never "nan"), infinities as inf and -inf.
enum class FieldKind : std::uint8_t { real, integer, flag, word };
FieldKind field_kind(const OutputColumn& column);
// The words a text column is written with, from the code's own names: class every
// MotionClass and failed_class; top_class every MotionClass; unsettled_reason every
// reason and run bound it can name ("" too). Empty: any text.
std::vector<std::string> column_words(const OutputColumn& column);

}  // namespace gallop
