#include "provenance.hpp"

#include "gallop/design/design_keys.hpp"

namespace gallop::cli {
namespace {

std::vector<std::string>& argv_words() {
  static std::vector<std::string> words;
  return words;
}

std::string shell_word(const std::string& s) {
  if (!s.empty() &&
      s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+./=:,@%[]") ==
          std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else if (c == '\n' || c == '\r') q += ' ';  // one line, whatever the argument held
    else q += c;
  }
  return q + "'";
}

}  // namespace

void record_command(int argc, const char* const* argv) {
  argv_words().assign(argv, argv + argc);
}

const std::vector<std::string>& command_words() { return argv_words(); }

std::string command_line() {
  std::string s;
  for (const std::string& w : argv_words()) {
    if (!s.empty()) s += ' ';
    s += shell_word(w);
  }
  return s;
}

std::string command_line_without(const std::vector<std::string>& valued, const std::vector<std::string>& flags) {
  auto in = [](const std::vector<std::string>& list, const std::string& w) {
    for (const std::string& x : list)
      if (w == x || (w.size() > x.size() && w.compare(0, x.size(), x) == 0 && w[x.size()] == '=')) return true;
    return false;
  };
  std::string s;
  const std::vector<std::string>& words = argv_words();
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (in(flags, w)) continue;
    if (in(valued, w)) {
      if (w.find('=') == std::string::npos) ++i;  // its value is the next word
      continue;
    }
    if (!s.empty()) s += ' ';
    s += shell_word(w);
  }
  return s;
}

std::string option_text(const nlohmann::json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

nlohmann::json provenance_json(const Design* design, const nlohmann::json& run) {
  nlohmann::json non_default = nlohmann::json::object();
  if (design)
    for (const auto& [k, v] : non_default_keys(*design)) non_default[k] = v;
  return {{"version", gallop_version()}, {"command", command_words()}, {"non_default", non_default}, {"run", run}};
}

std::string provenance_comment(const std::string& what, const Design* design, const nlohmann::json& run,
                               const std::vector<std::string>& extra, const std::string* command) {
  std::string s = "# gallop " + what + " version=" + gallop_version() + "\n";
  for (const std::string& e : extra) s += "# " + e + "\n";
  s += "# command: " + (command ? *command : command_line()) + "\n";
  s += "# non_default:";
  if (design)
    for (const auto& [k, v] : non_default_keys(*design)) s += " " + k + "=" + shell_word(v);
  s += "\n# run:";
  for (const auto& [k, v] : run.items()) s += " " + k + "=" + shell_word(option_text(v));
  s += "\n";
  return s;
}

}  // namespace gallop::cli
