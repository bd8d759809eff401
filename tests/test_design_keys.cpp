// The key space: every key round-trips, defaults are the nominal design, bad values are
// rejected naming the key.
#include "catch_compat.hpp"
#include <cmath>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/device.hpp"
#include "gallop/design/design_toml.hpp"
#include "gallop/design/errors.hpp"

using namespace gallop;

namespace {
std::string culprit_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.culprit();
  }
  return "(no error)";
}
}  // namespace

TEST_CASE("every key round-trips through get_key/set_key", "[design]") {
  Design d;
  for (const auto& k : design_keys()) {
    Design copy;
    REQUIRE_NOTHROW(set_key(copy, k.name, get_key(d, k.name)));
    CHECK(get_key(copy, k.name) == get_key(d, k.name));
  }
}

TEST_CASE("defaults are the nominal design of model.md section 1", "[design]") {
  Design d;
  CHECK(d.stator.length == 28e-3);
  CHECK(d.stator.thickness == 5e-3);
  CHECK(d.pzt.thickness == 0.5e-3);
  CHECK(d.pzt.length == 15.45e-3);
  CHECK(d.patch_start() == Approx((28e-3 - 15.45e-3) / 2));
  CHECK(d.foot_positions() == std::vector<double>{8.0e-3, 23.1e-3});
  CHECK(d.drive.voltage == 30.0);
  CHECK(d.damping.zeta == 0.001);
  CHECK(d.init.height == 13.75e-6);
  REQUIRE_NOTHROW(validate(d));
}

TEST_CASE("feet.fractions replaces feet.positions and follows the length", "[design]") {
  Design d;
  set_key(d, "feet.fractions", "0.25,0.75");
  set_key(d, "stator.length", "0.04");
  auto x = d.foot_positions();
  REQUIRE(x.size() == 2);
  CHECK(x[0] == Approx(0.01));
  CHECK(x[1] == Approx(0.03));
}

TEST_CASE("bad values name their key", "[design][input]") {
  struct Case {
    const char* key;
    const char* value;
  };
  const Case parse_errors[] = {{"stator.length", "abc"}, {"stator.length", "1.0x"}, {"drive.voltage", "nan"},
                               {"drive.voltage", "inf"}, {"model.kind", "ball"},    {"model.pitch", "maybe"},
                               {"drive.mode", "1.5"},    {"feet.positions", "0.01,,0.02"}, {"stator.lenght", "1"}};
  for (const auto& c : parse_errors) {
    Design d;
    INFO(c.key << "=" << c.value);
    CHECK(culprit_of([&] { set_key(d, c.key, c.value); }) == c.key);
  }
  const Case range_errors[] = {{"stator.length", "-1"},     {"stator.length", "0"},        {"contact.restitution", "1"},
                               {"contact.restitution", "-0.1"}, {"damping.zeta", "0"},     {"feet.positions", "0.001,0.05"},
                               {"pzt.length", "0.05"},       {"pzt.start", "0.02"},        {"drive.voltage", "1e12"},
                               {"drive.mode", "0"},          {"feet.fractions", "0.5,1.5"}, {"init.height", "-1"},
                               {"stator.thickness", "1e9"},  {"table.gamma", "-1"},        {"pzt.d31", "0"}};
  for (const auto& c : range_errors) {
    Design d;
    INFO(c.key << "=" << c.value);
    REQUIRE_NOTHROW(set_key(d, c.key, c.value));
    CHECK(culprit_of([&] { validate(d); }) == c.key);
  }
}

TEST_CASE("validate: the compliant law needs e > 0, the rigid law takes e = 0", "[design][input]") {
  Design d;
  d.contact.restitution = 0;
  CHECK_NOTHROW(validate(d));  // rigid: a plastic impact
  d.contact.model = ContactModel::compliant;
  CHECK(culprit_of([&] { validate(d); }) == "contact.restitution");
  d.contact.restitution = 0.05;
  CHECK_NOTHROW(validate(d));
}

TEST_CASE("unknown keys suggest the nearest one", "[design][input]") {
  Design d;
  try {
    set_key(d, "contact.restituton", "0.5");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("unknown key") != std::string::npos);
  }
  try {
    set_key(d, "drive.voltage_amplitude", "1");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(e.culprit() == "drive.voltage_amplitude");
  }
}

TEST_CASE("TOML design files set keys from tables and dotted keys", "[design]") {
  Design d;
  apply_design_toml(d, "contact.restitution = 0.3\n[stator]\nlength = 0.030\n[feet]\npositions = [0.009, 0.021]\n"
                       "[model]\npitch = true\nmodes = 7\n", "design.toml");
  CHECK(d.contact.restitution == 0.3);
  CHECK(d.stator.length == 0.030);
  CHECK(d.feet.positions == std::vector<double>{0.009, 0.021});
  CHECK(d.model.pitch);
  CHECK(d.model.modes == 7);
}

TEST_CASE("TOML errors name the file, line and key", "[design][input]") {
  Design d;
  CHECK(culprit_of([&] { apply_design_toml(d, "[stator]\nlenght = 0.03\n", "a.toml"); }) == "a.toml:2: stator.lenght");
  CHECK(culprit_of([&] { apply_design_toml(d, "[stator]\nlength = \"long\"\n", "b.toml"); }) == "b.toml:2: stator.length");
  CHECK(culprit_of([&] { apply_design_toml(d, "[stator\nlength = 1\n", "c.toml"); }).rfind("c.toml:", 0) == 0);
}

TEST_CASE("InputError keeps the culprit and the reason apart", "[design][input]") {
  const InputError e("stator.len\x01gth", "bad\nvalue");
  CHECK(e.culprit() == "stator.len\x01gth");
  CHECK(e.reason() == "bad\nvalue");
  CHECK(std::string(e.what()) == "stator.len\\x01gth: bad\\x0avalue");
}

TEST_CASE("a TOML key with a control character is named whole and said to be unknown", "[design][input]") {
  // The reason is not cut out of the message: the key's escape is longer than the key.
  Design d;
  try {
    apply_design_toml(d, "\"stator.len\\u0001gth\" = 0.03\n", "a.toml");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(e.culprit() == "a.toml:1: stator.len\x01gth");
    CHECK(e.reason().rfind("unknown key", 0) == 0);
    CHECK(std::string(e.what()).rfind("a.toml:1: stator.len\\x01gth: unknown key", 0) == 0);
  }
}

TEST_CASE("list elements: feet.positions[i] sets one foot and reads back", "[design][input]") {
  Design d;
  REQUIRE(d.feet.positions.size() == 2);
  REQUIRE(is_design_key("feet.positions[1]"));
  set_key(d, "feet.positions[1]", "0.02");
  CHECK(d.feet.positions[1] == 0.02);
  CHECK(d.feet.positions[0] == Approx(0.008));  // the other foot untouched
  CHECK(get_key(d, "feet.positions[1]") == "0.02");
  set_assignment(d, "feet.positions[0]=0.005");
  CHECK(get_key(d, "feet.positions") == "0.005,0.02");
  // A later whole-list assignment wins, as any later assignment does.
  set_key(d, "feet.positions", "0.007,0.021");
  CHECK(get_key(d, "feet.positions[0]") == "0.007");
  // Elements the list lacks, malformed indices and non-list keys are refused by name.
  for (const char* bad : {"feet.positions[2]", "feet.fractions[0]"}) {
    INFO(bad);
    try {
      set_key(d, bad, "0.01");
      FAIL("accepted");
    } catch (const InputError& e) {
      CHECK(e.culprit() == bad);
      CHECK(std::string(e.what()).find("set the whole list first") != std::string::npos);
    }
  }
  for (const char* bad : {"feet.positions[]", "feet.positions[-1]", "feet.positions[x]", "stator.length[0]",
                          "feet.positions[0", "feet.positions[1234]"}) {
    INFO(bad);
    CHECK_FALSE(is_design_key(bad));
    CHECK_THROWS_AS(set_key(d, bad, "0.01"), InputError);
  }
  CHECK_THROWS_AS(set_key(d, "feet.positions[0]", "abc"), InputError);
  // Out-of-range element values are caught by validate(), naming the list.
  set_key(d, "feet.positions[0]", "-0.01");
  CHECK_THROWS_WITH(validate(d), gallop::test::contains_text("feet.positions"));
}

TEST_CASE("non_default_keys lists exactly the keys that differ from the defaults, in key order", "[design][provenance]") {
  Design d = device_design();  // the tool's defaults
  CHECK(non_default_keys(d).empty());
  set_assignment(d, "contact.restitution=0.3");
  set_assignment(d, "model.kind=table");
  set_assignment(d, "drive.voltage=30");  // the default value: not listed
  const auto keys = non_default_keys(d);
  REQUIRE(keys.size() == 2);
  CHECK(keys[0] == std::make_pair(std::string("model.kind"), std::string("table")));
  CHECK(keys[1] == std::make_pair(std::string("contact.restitution"), std::string("0.3")));
  // Every key listed round-trips: applying them to a default design gives the same design.
  Design again = device_design();
  for (const auto& [k, v] : keys) set_key(again, k, v);
  CHECK(non_default_keys(again) == keys);
}

TEST_CASE("feet.positions and feet.fractions: the later of the two wins", "[design][input]") {
  Design d;
  set_assignment(d, "feet.fractions=0.3,0.8");
  set_assignment(d, "feet.positions=0.001,0.002");
  CHECK(d.foot_positions() == std::vector<double>{0.001, 0.002});
  set_assignment(d, "feet.fractions=0.25,0.5");
  CHECK(d.foot_positions() == std::vector<double>{0.25 * d.stator.length, 0.5 * d.stator.length});
  // One element of the replaced list cannot be set: which foot it moves is not clear.
  try {
    set_key(d, "feet.positions[0]", "0.001");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(e.culprit() == "feet.positions[0]");
    CHECK_THAT(e.reason(), gallop::test::contains_text("feet.fractions[0]"));
  }
  // In one file the keys have no order: both is refused, naming both lines.
  try {
    Design f;
    apply_design_toml(f, "feet.positions = [0.001, 0.002]\nfeet.fractions = [0.3, 0.8]\n", "both.toml");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(e.culprit() == "both.toml:2: feet.fractions");
    CHECK_THAT(e.reason(), gallop::test::contains_text("both.toml:1"));
  }
}

TEST_CASE("messages: typos get the nearest key, numbers beyond a double say so", "[design][input]") {
  const auto reason = [](const char* key, const char* value) {
    Design d;
    try {
      set_key(d, key, value);
    } catch (const InputError& e) {
      return e.reason();
    }
    return std::string("(no error)");
  };
  CHECK_THAT(reason("drive.voltag", "3"), gallop::test::contains_text("did you mean drive.voltage?"));
  CHECK_THAT(reason("stator.lenght", "3"), gallop::test::contains_text("did you mean stator.length?"));
  CHECK_THAT(reason("voltage", "3"), gallop::test::contains_text("did you mean drive.voltage?"));  // its leaf
  CHECK_THAT(reason("zzzz.qqqq", "3"), gallop::test::contains_text("gallop params lists them"));
  CHECK_THAT(reason("drive.voltage", "1e-400"), gallop::test::contains_text("closer to 0 than 2.2e-308"));
  CHECK_THAT(reason("drive.voltage", "-1e400"), gallop::test::contains_text("larger than 1.8e308"));
  CHECK_THAT(reason("drive.voltage", "1e-3x"), gallop::test::contains_text("is not a number"));
  CHECK_THAT(reason("feet.positions[2]", "0.01"), gallop::test::contains_text("there is no foot 2"));
}

TEST_CASE("validate: a constraint between two keys names the one that was changed", "[design][input]") {
  CHECK(culprit_of([] {
          Design d;
          d.stator.length = 0.01;  // shorter than the nominal patch
          validate(d);
        }) == "stator.length");
  CHECK(culprit_of([] {
          Design d;
          d.pzt.length = 0.03;  // longer than the nominal stator
          validate(d);
        }) == "pzt.length");
  CHECK(culprit_of([] {
          Design d;
          d.pzt.length = 0.005;
          d.stator.length = 0.02;  // the leading foot (23.1 mm) is now off the stator
          validate(d);
        }) == "stator.length");
  CHECK(culprit_of([] {
          Design d;
          d.feet.positions = {0.008, 0.03};  // the foot moved off the nominal stator
          validate(d);
        }) == "feet.positions");
}

TEST_CASE("key_without_effect: keys that cannot change a design's results, and what decides it", "[design][input]") {
  const Design crawler;
  Design table;
  table.model.kind = ModelKind::table;
  const auto dead = [](const Design& d, const char* key) { return key_without_effect(d, key).has_value(); };
  CHECK(dead(crawler, "table.gamma"));
  CHECK(key_without_effect(crawler, "table.gamma")->deciding == std::vector<std::string>{"model.kind"});
  CHECK(dead(table, "drive.voltage"));
  CHECK(dead(table, "feet.positions[0]"));
  CHECK(dead(crawler, "init.pitch"));  // heave-only
  CHECK(dead(crawler, "floor.youngs_modulus"));  // rigid contact
  // The floor's material sets the friction coefficient of a heave-only run unless
  // friction.coefficient is given; friction is not modelled with pitch or compliant contact.
  CHECK_FALSE(dead(crawler, "floor.material"));
  CHECK_FALSE(dead(crawler, "friction.coefficient"));
  CHECK_FALSE(dead(crawler, "feet.height"));
  Design given_mu;
  given_mu.friction.coefficient = 0.4;
  CHECK(dead(given_mu, "floor.material"));
  // With pitch (rigid floor) friction acts once friction.coefficient is set: setting it
  // matters, the keys only friction reads do not until then; compliant, it is not modelled.
  Design pitched;
  pitched.model.pitch = true;
  CHECK_FALSE(dead(pitched, "friction.coefficient"));
  CHECK(dead(pitched, "feet.height"));
  CHECK(key_without_effect(pitched, "feet.height")->reason.find("friction.coefficient is set") != std::string::npos);
  CHECK(dead(pitched, "floor.material"));
  Design pitched_mu = pitched;
  pitched_mu.friction.coefficient = 0.3;
  CHECK_FALSE(dead(pitched_mu, "feet.height"));
  CHECK_FALSE(dead(pitched_mu, "friction.coefficient"));
  Design pitched_compliant = pitched_mu;
  pitched_compliant.contact.model = ContactModel::compliant;
  CHECK_FALSE(dead(pitched_compliant, "friction.coefficient"));  // the Mindlin spring carries it
  CHECK_FALSE(dead(pitched_compliant, "contact.tangential_stiffness"));
  pitched_compliant.contact.tangential = TangentialModel::rigid;
  CHECK(dead(pitched_compliant, "friction.coefficient"));
  CHECK(key_without_effect(pitched_compliant, "friction.coefficient")->reason.find("mindlin") != std::string::npos);
  CHECK(dead(crawler, "contact.tangential"));  // a rigid floor
  CHECK(dead(table, "feet.height"));
  CHECK_FALSE(dead(table, "table.tangential_gamma"));
  CHECK(dead(crawler, "table.tangential_gamma"));
  CHECK(dead(crawler, "contact.stiffness"));
  CHECK(dead(crawler, "stator.poisson"));  // analytic beam, rigid contact
  CHECK(dead(crawler, "model.fe_elements"));
  Design fixed_frequency;
  fixed_frequency.drive.frequency = 30e3;
  CHECK(dead(fixed_frequency, "drive.mode"));
  CHECK_FALSE(dead(crawler, "drive.mode"));
  Design fractions;
  fractions.feet.fractions = {0.3, 0.8};
  CHECK(dead(fractions, "feet.positions[1]"));
  CHECK_FALSE(dead(fractions, "feet.fractions[1]"));
  // Live: the crawler's own keys; the stator's steel in Hertz's constant of a compliant
  // table; the floor with compliant contact unless contact.stiffness is given.
  for (const char* key : {"drive.voltage", "stator.length", "feet.positions[0]", "contact.restitution", "init.height",
                          "init.phase", "damping.zeta", "stator.youngs_modulus"})
    CHECK_FALSE(dead(crawler, key));
  Design compliant_table = table;
  compliant_table.contact.model = ContactModel::compliant;
  CHECK_FALSE(dead(compliant_table, "stator.youngs_modulus"));
  CHECK_FALSE(dead(compliant_table, "stator.poisson"));
  CHECK_FALSE(dead(compliant_table, "floor.material"));
  CHECK_FALSE(dead(table, "table.mass"));  // the contact forces scale with it
  compliant_table.contact.stiffness = 1e9;
  CHECK_FALSE(dead(compliant_table, "floor.material"));  // it still sets the friction coefficient
  compliant_table.friction.coefficient = 0.3;
  // ...and Mindlin's tangential stiffness, 8 G* sqrt(R d), unless that is given too
  CHECK_FALSE(dead(compliant_table, "floor.youngs_modulus"));
  CHECK_FALSE(dead(compliant_table, "stator.youngs_modulus"));
  compliant_table.contact.tangential_stiffness = 1e5;
  CHECK(dead(compliant_table, "floor.material"));
  CHECK(dead(compliant_table, "floor.youngs_modulus"));
  CHECK(dead(compliant_table, "stator.youngs_modulus"));
  CHECK_FALSE(dead(compliant_table, "feet.radius"));  // Hertz's premise still reads it
}

TEST_CASE("a one-foot crawler is built only when asked for (feet.count=1), never by a short list", "[design][input]") {
  Design one;
  set_key(one, "feet.positions", "0.008");
  CHECK_THROWS_WITH(validate(one), gallop::test::contains_text("feet.count=1"));
  set_key(one, "feet.count", "1");
  CHECK_NOTHROW(validate(one));
  CHECK(analyze(one).plant.feet.size() == 1);
  Design two;  // feet.count=1 with the two nominal feet: the list and the count disagree
  set_key(two, "feet.count", "1");
  CHECK_THROWS_WITH(validate(two), gallop::test::contains_text("feet.positions"));
  set_key(two, "feet.count", "3");
  CHECK_THROWS_WITH(validate(two), gallop::test::contains_text("feet.count"));
  Design fractions;  // the same rule for feet.fractions
  set_key(fractions, "feet.fractions", "0.3");
  CHECK_THROWS_WITH(validate(fractions), gallop::test::contains_text("feet.fractions"));
  Design table;  // the table's one foot needs no count
  set_key(table, "model.kind", "table");
  CHECK_NOTHROW(validate(table));
}
