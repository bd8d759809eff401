#pragma once
// Is a sweep CSV row one this gallop writes? `gallop merge` checks every row of every
// shard with it before a byte of the merged file is kept:
//   index           the point's index, as written (no sign, no leading zeros)
//   axis fields     with a study: exactly the grid's value text at that index, as the
//                   sweep writes it (Axis::values, quoted when it holds a comma); without
//                   one: not empty
//   result fields   of their column's kind (output_columns.hpp, field_kind): a number
//                   (no "nan": the writer writes NaN as an empty field), an integer, true
//                   or false, or one of column_words(); empty where not available, except
//                   the class; a failed point's fields after its class all empty.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "gallop/sweep/output_columns.hpp"
#include "gallop/sweep/study.hpp"

namespace gallop {

class SweepRowCheck {
 public:
  // `header`: the column header line (no line end). Throws InputError(culprit, why) when
  // its result columns are not this gallop's, or (with `study`) its axes not the study's.
  // `study` (may be null) must outlive the check.
  SweepRowCheck(std::string_view header, const Study* study, const std::string& culprit);
  // "" when `row` (no line end) could be point `index`'s row; else why, naming the column.
  std::string problem(std::string_view row, std::int64_t index) const;

 private:
  struct Field {
    std::string name;
    FieldKind kind = FieldKind::word;
    std::vector<std::string> words;  // empty: any text
  };
  std::string field_problem(const Field& f, std::string_view text) const;

  const Study* study_ = nullptr;
  std::size_t axes_ = 0;
  std::vector<std::string> axis_names_;
  std::vector<Field> results_;  // the class first
};

}  // namespace gallop
