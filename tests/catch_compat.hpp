#pragma once
// Catch2 v2 (Debian 12's catch2 2.13) or v3 (Debian 13's 3.x): one spelling for the
// tests. CMake defines GALLOP_CATCH2_V3 when it found v3.
#include <string>

#ifdef GALLOP_CATCH2_V3
#include <catch2/catch_all.hpp>
using Catch::Approx;  // v3 keeps Approx in its namespace only
#else
#include <catch2/catch.hpp>
#endif

namespace gallop::test {

// String matchers: v3 moved them into Catch::Matchers and renamed Contains.
#ifdef GALLOP_CATCH2_V3
inline auto contains_text(const std::string& s) { return Catch::Matchers::ContainsSubstring(s); }
inline auto starts_with_text(const std::string& s) { return Catch::Matchers::StartsWith(s); }
#else
inline auto contains_text(const std::string& s) { return Catch::Contains(s); }
inline auto starts_with_text(const std::string& s) { return Catch::StartsWith(s); }
#endif

}  // namespace gallop::test
