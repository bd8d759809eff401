#pragma once
// Design keys from TOML text: `[stator] length = 0.028` or `stator.length = 0.028`.
// The caller reads the file; this only parses (numerics stay free of I/O).
#include <map>
#include <string>
#include <string_view>

#include "gallop/design/design.hpp"

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace gallop {

// Where each key was set: "FILE:LINE" by key name, so a later range check (validate())
// can point at the line that set the culprit.
using KeyOrigins = std::map<std::string, std::string>;

// Apply every key of `toml_text` to `design`. `source` (a file name) prefixes errors,
// which name the file, line and key: InputError("FILE:LINE: KEY", reason). A file that
// sets both feet.positions and feet.fractions is refused (one replaces the other). When
// `origins` is given, each key's "FILE:LINE" is recorded in it.
void apply_design_toml(Design& design, std::string_view toml_text, const std::string& source,
                       KeyOrigins* origins = nullptr);

// A TOML parse error's description for the user: toml++'s own, except that a table
// defined twice is named by its header as written on `line` (1-based) of `text`.
std::string toml_error_description(std::string_view description, std::string_view text, std::size_t line);

// Apply the keys of an already parsed table (e.g. a study's [fixed] table).
void apply_design_table(Design& design, const toml::table& table, const std::string& source,
                        KeyOrigins* origins = nullptr);

}  // namespace gallop
