#pragma once
// What made an output: the gallop version (git describe at build time), the command
// (argv), the non-default design keys and the run options. JSON outputs carry it as a
// `provenance` object, CSV outputs as leading `#` lines.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gallop/design/design.hpp"

namespace gallop::cli {

// `git describe --always --dirty` of the source tree at build time, or the project
// version where git or .git was absent (generated: src/cli/version.cpp.in).
const char* gallop_version();
const char* gallop_project_version();

// main() records argv once; command_words() and command_line() give it back.
void record_command(int argc, const char* const* argv);
const std::vector<std::string>& command_words();
std::string command_line();  // shell-quoted, one line
// The same without the options in `valued` (each with its value, also as --opt=value)
// and the flags in `flags`: the command as far as it decides an output's bytes.
std::string command_line_without(const std::vector<std::string>& valued, const std::vector<std::string>& flags);

// {"version", "command" (argv), "non_default" {key: value}, "run" {option: value}};
// design may be null (a command without one).
nlohmann::json provenance_json(const Design* design, const nlohmann::json& run = nlohmann::json::object());

// The same as `#` lines, each ending in '\n':
//   # gallop WHAT version=V
//   # command: ...
//   # non_default: key=value ...
//   # run: option=value ...
// `extra` lines (without '#') go after the first line.
// `command`: the command line to record instead of command_line() (an output that must
// be the same bytes whatever --threads it was run with records command_line_without).
std::string provenance_comment(const std::string& what, const Design* design,
                               const nlohmann::json& run = nlohmann::json::object(),
                               const std::vector<std::string>& extra = {}, const std::string* command = nullptr);

// A JSON value as `key=value` text: strings bare, numbers as JSON writes them.
std::string option_text(const nlohmann::json& value);

}  // namespace gallop::cli
