#include "gallop/design/design_toml.hpp"

#include <charconv>
#include <toml++/toml.h>

#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"

namespace gallop {
namespace {

std::string where(const std::string& source, const toml::node& node) {
  const auto& begin = node.source().begin;
  return begin.line ? source + ":" + std::to_string(begin.line) : source;
}

std::string scalar_text(const toml::node& node, const std::string& culprit) {
  if (auto v = node.as_floating_point()) {
    char buf[64];
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v->get());
    return std::string(buf, p);
  }
  if (auto v = node.as_integer()) return std::to_string(v->get());
  if (auto v = node.as_boolean()) return v->get() ? "true" : "false";
  if (auto v = node.as_string()) return v->get();
  throw InputError(culprit, "expected a number, boolean or string");
}

// Whether `path` names a table of design keys: `drive` of drive.voltage, ...
bool is_key_table(const std::string& path) {
  for (const KeyInfo& k : design_keys())
    if (k.name.size() > path.size() && k.name.compare(0, path.size(), path) == 0 && k.name[path.size()] == '.') return true;
  return false;
}

void apply_node(Design& design, const toml::node& node, const std::string& key, const std::string& source,
                KeyOrigins& origins) {
  if (auto tbl = node.as_table()) {
    // An unknown table is refused even when empty (or nested deep): it holds no key.
    if (!is_key_table(key))
      throw InputError(where(source, node) + ": " + key,
                       is_design_key(key) ? "is a key, not a table: write " + key + " = VALUE"
                                          : "unknown table (gallop params lists the keys and their tables)");
    for (auto&& [k, child] : *tbl)
      apply_node(design, child, key.empty() ? std::string(k.str()) : key + "." + std::string(k.str()), source, origins);
    return;
  }
  std::string culprit = where(source, node) + ": " + key;
  origins[key] = where(source, node);
  // Re-raise a key error with the file and line in front of the key.
  auto at_culprit = [&](auto&& action) {
    try {
      action();
    } catch (const InputError& e) {
      throw InputError(culprit, e.reason());
    }
  };
  if (!is_design_key(key)) at_culprit([&] { set_key(design, key, ""); });  // throws "unknown key; did you mean"
  std::string text;
  if (auto arr = node.as_array()) {
    for (size_t i = 0; i < arr->size(); ++i) {
      if (i) text += ',';
      text += scalar_text(*arr->get(i), culprit);
    }
  } else {
    text = scalar_text(node, culprit);
  }
  at_culprit([&] { set_key(design, key, text); });
}

}  // namespace

void apply_design_table(Design& design, const toml::table& table, const std::string& source, KeyOrigins* origins) {
  KeyOrigins here;
  for (auto&& [k, child] : table) apply_node(design, child, std::string(k.str()), source, here);
  // A file has no order among its keys, so "later wins" cannot choose between the two.
  if (here.count("feet.positions") && here.count("feet.fractions"))
    throw InputError(here["feet.fractions"] + ": feet.fractions",
                     "feet.fractions replaces feet.positions (set on " + here["feet.positions"] + "); keep one");
  if (origins)
    for (auto& [key, at] : here) (*origins)[key] = at;
}

void apply_design_toml(Design& design, std::string_view toml_text, const std::string& source, KeyOrigins* origins) {
  toml::table table;
  try {
    table = toml::parse(toml_text, source);
  } catch (const toml::parse_error& err) {
    const auto& b = err.source().begin;
    throw InputError(source + ":" + std::to_string(b.line), toml_error_description(err.description(), toml_text, b.line));
  }
  apply_design_table(design, table, source, origins);
}

std::string toml_error_description(std::string_view description, std::string_view text, std::size_t line) {
  std::string d(description);
  // toml++ garbles the key of these ('"drdrive"' for ["drive"]): quote the header as written.
  std::size_t at = d.find("cannot redefine existing ");
  if (at == std::string::npos) at = d.find("cannot insert '");
  if (at == std::string::npos) return d;
  std::string_view rest = text;
  for (std::size_t i = 1; i < line; ++i) {
    const auto nl = rest.find('\n');
    if (nl == std::string_view::npos) return d;
    rest.remove_prefix(nl + 1);
  }
  rest = rest.substr(0, rest.find('\n'));
  while (!rest.empty() && (rest.front() == ' ' || rest.front() == '\t')) rest.remove_prefix(1);
  if (rest.empty() || rest.front() != '[') return d;
  while (!rest.empty() && rest.front() == '[') rest.remove_prefix(1);
  std::size_t end = 0;
  char quote = 0;
  for (; end < rest.size(); ++end) {
    const char c = rest[end];
    if (quote) quote = c == quote ? 0 : quote;
    else if (c == '"' || c == '\'') quote = c;
    else if (c == ']') break;
  }
  std::string_view header = rest.substr(0, end);
  while (!header.empty() && (header.back() == ' ' || header.back() == '\t')) header.remove_suffix(1);
  while (!header.empty() && (header.front() == ' ' || header.front() == '\t')) header.remove_prefix(1);
  const std::size_t open = d.find('\'', at);
  std::size_t close = d.find("' as ", open + 1);
  if (close == std::string::npos) close = d.find("' into ", open + 1);
  if (close == std::string::npos) close = d.rfind('\'');
  if (open == std::string::npos || close <= open || header.empty()) return d;
  return d.substr(0, open + 1) + std::string(header) + d.substr(close);
}

}  // namespace gallop
