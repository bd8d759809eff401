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

void apply_node(Design& design, const toml::node& node, const std::string& key, const std::string& source,
                KeyOrigins& origins) {
  if (auto tbl = node.as_table()) {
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
    for (size_t i = 0; i < arr->size(); ++i) text += (i ? "," : "") + scalar_text(*arr->get(i), culprit);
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
    throw InputError(source + ":" + std::to_string(b.line), std::string(err.description()));
  }
  apply_design_table(design, table, source, origins);
}

}  // namespace gallop
