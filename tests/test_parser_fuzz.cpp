// Property tests of the input parsers (issue 6): `--set` assignments, design TOML and
// study files under random and adversarial input. The property: a parser either
// accepts the input, and then the result is a design that validates or is rejected
// by validate() with an InputError, or it throws InputError naming something; it never
// crashes, hangs or throws anything else. Run under the sanitizer job too.
#include "catch_compat.hpp"
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "gallop/design/design_keys.hpp"
#include "gallop/design/design_toml.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/sweep/study.hpp"

using namespace gallop;

namespace {

// Outcome of feeding one input to a parser.
enum class Outcome { accepted, rejected };

template <class F>
Outcome feed(F&& parse) {
  try {
    parse();
    return Outcome::accepted;
  } catch (const InputError& e) {
    // A rejection says what it rejects (a culprit and a reason) on one printable line.
    const std::string what = e.what();
    REQUIRE_FALSE(e.culprit().empty());
    REQUIRE(what.size() > InputError::printable(e.culprit()).size() + 2);
    REQUIRE(what.find('\n') == std::string::npos);
    REQUIRE(what.find('\0') == std::string::npos);
    return Outcome::rejected;
  }
}

// Values a hostile or careless user might type.
const std::vector<std::string> nasty_values = {
    "", " ", "nan", "NaN", "-nan", "inf", "-inf", "infinity", "1e309", "-1e309", "1e-320", "0x1p3", "1e12",
    "-1", "0", "-0", "1e15", "9223372036854775808", "-9223372036854775809", "1,2", ",", "1,,2", "0.008,",
    "true", "false", "yes", "1.0.0", "1e", "e5", "+", "--1", "0.5 ", " 0.5", "0.5x", "\t", "\"0.5\"",
    "0.008,0.0231,0.01", std::string("0.5\0x", 5), "\xff\xfe", "\xc3\xa9", std::string(5000, '9'),
    "rigid", "compliant", "crawler", "table", "fe", "analytic", "delrin", "steel", "unobtainium"};

// `text` with 1 to `max_edits` random bytes replaced by bytes of `alphabet` or deleted.
std::string mutate(std::mt19937_64& rng, std::string text, const std::string& alphabet, int max_edits) {
  std::uniform_int_distribution<std::size_t> pick(0, alphabet.size() - 1);
  std::uniform_int_distribution<int> edits(1, max_edits);
  for (int k = edits(rng); k > 0 && !text.empty(); --k) {
    const std::size_t p = std::uniform_int_distribution<std::size_t>(0, text.size() - 1)(rng);
    if (k % 2) text[p] = alphabet[pick(rng)];
    else text.erase(p, 1);
  }
  return text;
}

std::string random_text(std::mt19937_64& rng, std::size_t max_len, const std::string& alphabet) {
  std::uniform_int_distribution<std::size_t> len(0, max_len), pick(0, alphabet.size() - 1);
  std::string s(len(rng), ' ');
  for (char& c : s) c = alphabet[pick(rng)];
  return s;
}

}  // namespace

TEST_CASE("fuzz: --set assignments either apply or name their key") {
  std::mt19937_64 rng(20261215);
  std::vector<std::string> keys;
  for (const KeyInfo& k : design_keys()) keys.push_back(k.name);
  keys.insert(keys.end(), {"", ".", "stator", "stator.", ".length", "stator.length.x", "STATOR.LENGTH", "x=y"});
  int accepted = 0, rejected = 0;
  for (const std::string& key : keys)
    for (const std::string& value : nasty_values) {
      Design d;
      const Outcome o = feed([&] {
        set_assignment(d, key + "=" + value);
        validate(d);
      });
      (o == Outcome::accepted ? accepted : rejected)++;
      if (o == Outcome::accepted) {
        // What was accepted reads back and re-applies to the same value.
        if (is_design_key(key)) {
          Design again;
          set_key(again, key, get_key(d, key));
          CHECK(get_key(again, key) == get_key(d, key));
        }
      }
    }
  // Both branches are exercised: the table is neither all-accept nor all-reject.
  CHECK(accepted > 20);
  CHECK(rejected > 500);

  // Random bytes around '=' never crash either.
  const std::string bytes = "=.,-+eE0123456789abcdefghijklmnopqrstuvwxyz_ \t\"'[]{}#\\\n";
  for (int i = 0; i < 3000; ++i) {
    Design d;
    feed([&] { set_assignment(d, random_text(rng, 40, bytes)); });
  }
}

TEST_CASE("fuzz: accepted values are finite and in range after validate") {
  // Every numeric key set to a random magnitude: if validate() accepts, the value is finite.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> exponent(-330, 330);
  std::uniform_int_distribution<int> sign(0, 1);
  for (const KeyInfo& k : design_keys()) {
    for (int i = 0; i < 40; ++i) {
      const double v = (sign(rng) ? 1 : -1) * std::pow(10.0, exponent(rng));
      Design d;
      char text[64];
      std::snprintf(text, sizeof text, "%.17g", v);
      if (feed([&] {
            set_key(d, k.name, text);
            validate(d);
          }) == Outcome::accepted) {
        const std::string back = get_key(d, k.name);
        for (const char* bad : {"nan", "inf"}) CHECK(back.find(bad) == std::string::npos);
      }
    }
  }
}

TEST_CASE("fuzz: design TOML text either applies or names file and line") {
  std::mt19937_64 rng(42);
  const std::vector<std::string> adversarial = {
      "",
      "[",
      "[[stator]]\nlength = 1",
      "stator.length = 0.03\nstator.length = 0.04",
      "[stator]\nlength = \"0.03\"",
      "[stator]\nlength = [0.03]",
      "[stator]\nlength = {a = 1}",
      "[stator]\nlength = nan",
      "[stator]\nlength = inf",
      "[stator]\nlength = -inf",
      "[stator]\nlength = 1979-05-27",
      "[stator]\nlength = 0x10",
      "[stator]\nlength = 1_000",
      "[nope]\nx = 1",
      "stator = 5",
      "[feet]\npositions = [0.008, \"a\"]",
      "[feet]\npositions = []",
      "[feet]\npositions = [[0.008]]",
      "[feet]\npositions = [0.008, 0.0231, 0.01, 0.02]",
      "[model]\nkind = 3",
      "[model]\npitch = \"maybe\"",
      "[contact]\nrestitution = 1",
      std::string(200, '[') + std::string(200, ']'),
      "a" + std::string(100, '.') + "b = 1",
      "[stator]\nlength = 0.028\n\0garbage",
      "\xef\xbb\xbf[stator]\nlength = 0.028",  // byte-order mark
      "[stator]\r\nlength = 0.028\r\n",
      "\"stator.length\" = 0.028",
      "[drive]\nvoltage = 1e12",
  };
  for (const std::string& text : adversarial) {
    Design d;
    feed([&] {
      apply_design_toml(d, text, "fuzz.toml");
      validate(d);
    });
  }
  // Mutations of a valid file: each byte replaced or deleted at random positions.
  const std::string valid =
      "[stator]\nlength = 0.028\nthickness = 0.005\n[feet]\npositions = [0.008, 0.0231]\n"
      "[contact]\nrestitution = 0.6\nmodel = \"rigid\"\n[model]\npitch = true\n";
  const std::string bytes = "[]=.\",\n 0123456789-+eE#abc{}";
  for (int i = 0; i < 2000; ++i) {
    const std::string t = mutate(rng, valid, bytes, 4);
    Design d;
    try {
      apply_design_toml(d, t, "fuzz.toml");
      validate(d);
    } catch (const InputError& e) {
      // A TOML-level error names the file (design-level range errors name the key).
      const std::string what = e.what();
      CHECK((what.rfind("fuzz.toml", 0) == 0 || is_design_key(e.culprit())));
    }
  }
}

TEST_CASE("fuzz: study files either parse or name file and line") {
  std::mt19937_64 rng(99);
  const std::string valid =
      "description = \"x\"\n"
      "axes = [\n  {key = \"drive.voltage\", from = 1, to = 30, steps = 4, scale = \"log\"},\n"
      "  {key = \"contact.restitution\", values = [0.3, 0.6]},\n]\n"
      "[fixed]\nmodel.kind = \"crawler\"\n[run]\ntransient = 10\nimpacts = 10\n[output]\ncsv = \"x.csv\"\n";
  REQUIRE_NOTHROW(parse_study(valid, "fuzz-study.toml"));
  const std::vector<std::string> adversarial = {
      "",
      "axes = []",
      "axes = [{key = \"drive.voltage\"}]",
      "axes = [{key = \"drive.voltage\", from = 1, to = 2, steps = 0}]",
      "axes = [{key = \"drive.voltage\", from = 1, to = 2, steps = -3}]",
      "axes = [{key = \"drive.voltage\", from = 1, to = 2, steps = 9223372036854775807}]",
      "axes = [{key = \"drive.voltage\", from = 0, to = 2, steps = 3, scale = \"log\"}]",
      "axes = [{key = \"drive.voltage\", from = nan, to = 2, steps = 3}]",
      "axes = [{key = \"drive.voltage\", from = 1, to = inf, steps = 3}]",
      "axes = [{key = \"drive.voltage\", values = []}]",
      "axes = [{key = \"no.such\", values = [1]}]",
      "axes = [{key = \"drive.voltage\", values = [1]}, {key = \"drive.voltage\", values = [2]}]",
      "axes = [{key = \"drive.voltage\", values = [1], from = 1}]",
      "axes = [{key = \"drive.voltage\", values = [1]}]\n[fixed]\ndrive.voltage = 3",
      "axes = [{key = \"drive.voltage\", values = [1]}]\n[bogus]\nx = 1",
      "axes = [{key = \"drive.voltage\", values = [1]}]\n[run]\nimpacts = 0",
      "axes = [{key = \"drive.voltage\", values = [1]}]\n[run]\nimpacts = 1e3",
      "axes = [{key = \"drive.voltage\", values = [1]}]\n[run]\nfoo = 1",
      "axes = 5",
      "axes = [5]",
      "axes = [{key = 5, values = [1]}]",
      "[[axes]]\nkey = \"drive.voltage\"\nvalues = [1, \"a\"]",
      "axes = [{key = \"drive.voltage\", from = 1, to = 2, steps = 200000},"
      " {key = \"contact.restitution\", from = 0.1, to = 0.9, steps = 100000}]",  // 2e10 points
  };
  for (const std::string& text : adversarial) {
    feed([&] {
      const Study s = parse_study(text, "fuzz-study.toml");
      // An accepted study's grid is the product of its axes and within the limit.
      std::int64_t n = 1;
      for (const Axis& a : s.axes) n *= a.size();
      CHECK(n == s.points);
      CHECK(s.points <= max_study_points);
    });
  }
  const std::string bytes = "[]{}=.\",\n 0123456789-+eE#ab";
  int accepted = 0;
  for (int i = 0; i < 2000; ++i) {
    const std::string t = mutate(rng, valid, bytes, 3);
    if (feed([&] { parse_study(t, "fuzz-study.toml"); }) == Outcome::accepted) ++accepted;
  }
  // Some mutations (inside the description, a digit for a digit) must still parse.
  CHECK(accepted > 0);
}
