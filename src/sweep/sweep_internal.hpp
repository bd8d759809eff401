#pragma once
// Helpers private to src/sweep: deterministic number text and the study fingerprint hash.
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

namespace gallop::detail {

// Bumped whenever the CSV layout or the meaning of a column changes; part of the
// fingerprint, so a resume or merge never mixes two layouts. 2: the class column says
// out_of_model for a heave + pitch point past the small-angle bound (format 1 called it
// by what its equations did), so a format-1 partial is not resumed nor merged.
inline constexpr int sweep_format_version = 8;

// Shortest text that reads back to the same double (std::to_chars: locale independent).
inline void append_shortest(std::string& out, double v) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, p);
}
inline void append_integer(std::string& out, std::int64_t v) {
  char buf[32];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, p);
}

// One CSV field: as is, or quoted ("" for a quote) when it holds a comma, quote or line end.
inline void append_field(std::string& out, std::string_view text) {
  if (text.find_first_of(",\"\n\r") == std::string_view::npos) {
    out += text;
    return;
  }
  out += '"';
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

// 64-bit FNV-1a: a stable content hash (not cryptographic; it tells studies apart).
class Fnv1a {
 public:
  void add(std::string_view s) {
    for (unsigned char c : s) {
      h_ ^= c;
      h_ *= 0x100000001b3ULL;
    }
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

}  // namespace gallop::detail
