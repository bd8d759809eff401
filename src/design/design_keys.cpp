#include "gallop/design/design_keys.hpp"
#include "gallop/design/device.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <optional>
#include <string>
#include <sstream>

#include "gallop/design/errors.hpp"
#include "gallop/design/floor_presets.hpp"

namespace gallop {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

double parse_double(std::string_view key, std::string_view text) {
  std::string_view t = trim(text);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  double v = 0;
  auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec == std::errc::result_out_of_range && ptr == t.data() + t.size()) {
    // A number, but beyond a double: say which way (strtod tells underflow by a tiny result).
    const double approx = std::strtod(std::string(t).c_str(), nullptr);
    throw InputError(std::string(key), "'" + std::string(text) + "' is beyond a double's range (" +
                                           (std::fabs(approx) < 1 ? "closer to 0 than 2.2e-308; write 0 for zero"
                                                                  : "larger than 1.8e308") +
                                           ")");
  }
  if (t.empty() || ec != std::errc() || ptr != t.data() + t.size())
    throw InputError(std::string(key), "'" + std::string(text) + "' is not a number");
  if (!std::isfinite(v))
    throw InputError(std::string(key), "'" + std::string(text) + "' is not a finite number");
  return v;
}

int parse_int(std::string_view key, std::string_view text) {
  std::string_view t = trim(text);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  long long v = 0;
  auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc() || ptr != t.data() + t.size())
    throw InputError(std::string(key), "'" + std::string(text) + "' is not an integer");
  if (v < -1'000'000'000LL || v > 1'000'000'000LL)
    throw InputError(std::string(key), "'" + std::string(text) + "' is out of range");
  return static_cast<int>(v);
}

bool parse_bool(std::string_view key, std::string_view text) {
  std::string_view t = trim(text);
  if (t == "true" || t == "1" || t == "yes" || t == "on") return true;
  if (t == "false" || t == "0" || t == "no" || t == "off") return false;
  throw InputError(std::string(key), "'" + std::string(text) + "' is not a boolean (true|false)");
}

std::vector<double> parse_list(std::string_view key, std::string_view text) {
  std::string_view t = trim(text);
  if (!t.empty() && t.front() == '[' && t.back() == ']') t = t.substr(1, t.size() - 2);
  std::vector<double> out;
  if (trim(t).empty()) return out;
  size_t start = 0;
  while (true) {
    size_t comma = t.find(',', start);
    std::string_view item = t.substr(start, comma == std::string_view::npos ? t.npos : comma - start);
    out.push_back(parse_double(key, item));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

// Shortest text that reads back to the same double.
std::string format_double(double v) {
  if (std::isnan(v)) return "";
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, ptr);
}

std::string format_list(const std::vector<double>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += format_double(v[i]);
  }
  return s;
}

// floor.material's line of meaning, from the preset table (one list of names).
const char* floor_material_help() {
  static const std::string help = "floor preset: " + floor_preset_names(" | ") +
                                  " (sets the floor's elastic constants and friction coefficient unless they are given)";
  return help.c_str();
}

struct KeySpec {
  const char* name;
  const char* unit;
  const char* meaning;
  std::function<void(Design&, std::string_view key, std::string_view value)> set;
  std::function<std::string(const Design&)> get;
};

#define GALLOP_DOUBLE_KEY(NAME, FIELD, UNIT, MEANING)                                         \
  KeySpec {                                                                                   \
    NAME, UNIT, MEANING,                                                                      \
        [](Design& d, std::string_view k, std::string_view v) { d.FIELD = parse_double(k, v); }, \
        [](const Design& d) { return format_double(d.FIELD); }                                \
  }
#define GALLOP_INT_KEY(NAME, FIELD, UNIT, MEANING)                                         \
  KeySpec {                                                                                \
    NAME, UNIT, MEANING,                                                                   \
        [](Design& d, std::string_view k, std::string_view v) { d.FIELD = parse_int(k, v); }, \
        [](const Design& d) { return std::to_string(d.FIELD); }                            \
  }

const std::vector<KeySpec>& key_specs() {
  static const std::vector<KeySpec> specs = {
      {"model.kind", "-", "crawler (beam with two feet) | table (one foot on a sinusoidal table: the bouncing ball)",
       [](Design& d, std::string_view k, std::string_view v) {
         v = trim(v);
         if (v == "crawler") d.model.kind = ModelKind::crawler;
         else if (v == "table") d.model.kind = ModelKind::table;
         else throw InputError(std::string(k), "'" + std::string(v) + "' is not one of crawler|table");
       },
       [](const Design& d) { return std::string(d.model.kind == ModelKind::crawler ? "crawler" : "table"); }},
      {"model.pitch", "-", "false: heave-only body (thesis Paper I); true: heave + pitch",
       [](Design& d, std::string_view k, std::string_view v) { d.model.pitch = parse_bool(k, v); },
       [](const Design& d) { return std::string(d.model.pitch ? "true" : "false"); }},
      {"model.beam", "-", "analytic (uniform Euler-Bernoulli beam, the thesis' model) | fe (Timoshenko frame with the patch layer)",
       [](Design& d, std::string_view k, std::string_view v) {
         v = trim(v);
         if (v == "analytic") d.model.beam = BeamKind::analytic;
         else if (v == "fe") d.model.beam = BeamKind::fe;
         else throw InputError(std::string(k), "'" + std::string(v) + "' is not one of analytic|fe");
       },
       [](const Design& d) { return std::string(d.model.beam == BeamKind::analytic ? "analytic" : "fe"); }},
      GALLOP_INT_KEY("model.modes", model.modes, "-", "elastic modes summed in the steady response"),
      GALLOP_INT_KEY("feet.count", feet.count, "-",
                     "how many feet feet.positions (or feet.fractions) lists: 2, or 1 for a one-foot crawler"),
      GALLOP_INT_KEY("model.fe_elements", model.fe_elements, "-", "finite elements along the stator (model.beam=fe)"),
      GALLOP_DOUBLE_KEY("table.gamma", table.gamma, "-", "peak table acceleration / g (model.kind=table)"),
      GALLOP_DOUBLE_KEY("table.frequency", table.frequency, "Hz", "table vibration frequency (model.kind=table)"),
      GALLOP_DOUBLE_KEY("table.mass", table.mass, "kg", "ball mass (model.kind=table; matters for compliant contact)"),
      GALLOP_DOUBLE_KEY("table.tangential_gamma", table.tangential_gamma, "-",
                        "peak horizontal table acceleration / g, in phase with the vertical (a straight inclined stroke)"),
      GALLOP_DOUBLE_KEY("stator.length", stator.length, "m", "stator beam length L"),
      GALLOP_DOUBLE_KEY("stator.width", stator.width, "m", "stator beam width b"),
      GALLOP_DOUBLE_KEY("stator.thickness", stator.thickness, "m", "stator beam thickness h"),
      GALLOP_DOUBLE_KEY("stator.youngs_modulus", stator.youngs_modulus, "Pa", "stator Young's modulus E"),
      GALLOP_DOUBLE_KEY("stator.density", stator.density, "kg/m^3", "stator density rho"),
      GALLOP_DOUBLE_KEY("stator.poisson", stator.poisson, "-", "stator Poisson's ratio (Timoshenko shear, model.beam=fe)"),
      GALLOP_DOUBLE_KEY("pzt.length", pzt.length, "m", "PZT patch length L_p (nominal: node-to-node of mode 1)"),
      GALLOP_DOUBLE_KEY("pzt.thickness", pzt.thickness, "m", "PZT patch thickness h_p"),
      GALLOP_DOUBLE_KEY("pzt.youngs_modulus", pzt.youngs_modulus, "Pa", "PZT Young's modulus E_p (PZT-5A, 1/s11^E)"),
      GALLOP_DOUBLE_KEY("pzt.density", pzt.density, "kg/m^3", "PZT density rho_p"),
      GALLOP_DOUBLE_KEY("pzt.d31", pzt.d31, "m/V", "PZT piezoelectric strain constant d31"),
      {"pzt.start", "m", "where the patch starts, from the stator's end (empty: centred on the stator)",
       [](Design& d, std::string_view k, std::string_view v) {
         d.pzt.start = trim(v).empty() || trim(v) == "centred" ? std::nan("") : parse_double(k, v);
       },
       [](const Design& d) { return format_double(d.pzt.start); }},
      {"feet.positions", "m", "comma list of foot positions from the stator's end; feet.positions[i] is foot i alone",
       // feet.fractions replaces feet.positions while set: setting the positions later
       // drops the fractions, so the later of the two wins.
       [](Design& d, std::string_view k, std::string_view v) {
         d.feet.positions = parse_list(k, v);
         d.feet.fractions.clear();
       },
       [](const Design& d) { return format_list(d.feet.positions); }},
      {"feet.fractions", "-", "comma list of foot positions as x/L; when set it replaces feet.positions; feet.fractions[i] is foot i",
       [](Design& d, std::string_view k, std::string_view v) { d.feet.fractions = parse_list(k, v); },
       [](const Design& d) { return format_list(d.feet.fractions); }},
      GALLOP_DOUBLE_KEY("feet.radius", feet.radius, "m", "foot tip radius (compliant contact)"),
      GALLOP_DOUBLE_KEY("feet.height", feet.height, "m",
                        "the feet's own height below the stator (their tips move horizontally by (h/2 + height) w')"),
      GALLOP_DOUBLE_KEY("drive.voltage", drive.voltage, "V", "drive voltage amplitude V0"),
      GALLOP_INT_KEY("drive.mode", drive.mode, "-", "drive at the natural frequency of this mode of the chosen beam model (frequency order)"),
      {"drive.frequency", "Hz", "drive frequency; when set it overrides drive.mode (empty: use drive.mode)",
       [](Design& d, std::string_view k, std::string_view v) {
         d.drive.frequency = trim(v).empty() ? std::nan("") : parse_double(k, v);
       },
       [](const Design& d) { return format_double(d.drive.frequency); }},
      GALLOP_DOUBLE_KEY("drive.amplitude_scale", drive.amplitude_scale, "-",
                        "calibration factor on the feet's vibration amplitude (the real device has more loss than zeta suggests)"),
      GALLOP_DOUBLE_KEY("damping.zeta", damping.zeta, "-",
                        "modal damping ratio of the free stator, every mode (the thesis' impedance analyzer: 0.0012 forward, 0.000466 reverse)"),
      GALLOP_DOUBLE_KEY("damping.added_zeta", damping.added_zeta, "-",
                        "modal damping ratio the device adds as driven (feet on the floor, PZT losses at the drive), every mode; "
                        "the LDV calibration (gallop calibrate solves it); every mode is damped by zeta + added_zeta"),
      {"contact.model", "-", "rigid (impacts with restitution) | compliant (Hertz with matched dissipation)",
       [](Design& d, std::string_view k, std::string_view v) {
         v = trim(v);
         if (v == "rigid") d.contact.model = ContactModel::rigid;
         else if (v == "compliant") d.contact.model = ContactModel::compliant;
         else throw InputError(std::string(k), "'" + std::string(v) + "' is not one of rigid|compliant");
       },
       [](const Design& d) { return std::string(d.contact.model == ContactModel::rigid ? "rigid" : "compliant"); }},
      GALLOP_DOUBLE_KEY("contact.restitution", contact.restitution, "-",
                        "Newton's coefficient of restitution e, 0 <= e < 1 (e > 0 with compliant contact)"),
      {"contact.stiffness", "N/m^1.5", "Hertz constant K (empty: (4/3) E* sqrt(R) from feet.radius and the floor); "
       "at least m g / feet.radius^1.5, so the body's weight sinks a foot by less than its radius (Hertz's premise)",
       [](Design& d, std::string_view k, std::string_view v) {
         d.contact.stiffness = trim(v).empty() ? std::nan("") : parse_double(k, v);
       },
       [](const Design& d) { return format_double(d.contact.stiffness); }},
      {"contact.tangential", "-", "tangential side of a compliant contact: mindlin (an elastic spring per foot, its "
       "force capped at mu N; model.md s.7) | rigid (the foot grips or slides at once; heave-only with friction) "
       "(empty: mindlin)",
       [](Design& d, std::string_view k, std::string_view v) {
         v = trim(v);
         if (v.empty()) d.contact.tangential = TangentialModel::unset;
         else if (v == "mindlin") d.contact.tangential = TangentialModel::mindlin;
         else if (v == "rigid") d.contact.tangential = TangentialModel::rigid;
         else throw InputError(std::string(k), "'" + std::string(v) + "' is not one of mindlin|rigid");
       },
       [](const Design& d) {
         switch (d.contact.tangential) {
           case TangentialModel::mindlin: return std::string("mindlin");
           case TangentialModel::rigid: return std::string("rigid");
           default: return std::string();
         }
       }},
      {"contact.tangential_stiffness", "N/m", "Mindlin's tangential stiffness k_t of each foot (empty: 8 G* sqrt(R d) "
       "at the foot's static indentation d, G* from the foot's and the floor's shear moduli)",
       [](Design& d, std::string_view k, std::string_view v) {
         d.contact.tangential_stiffness = trim(v).empty() ? std::nan("") : parse_double(k, v);
       },
       [](const Design& d) { return format_double(d.contact.tangential_stiffness); }},
      {"friction.coefficient", "-", "Coulomb friction coefficient of the feet on the floor (empty: the floor preset's; "
       "heave-only body)",
       [](Design& d, std::string_view k, std::string_view v) {
         d.friction.coefficient = trim(v).empty() ? std::nan("") : parse_double(k, v);
       },
       [](const Design& d) { return format_double(d.friction.coefficient); }},
      {"floor.material", "-", floor_material_help(),
       [](Design& d, std::string_view k, std::string_view v) {
         v = trim(v);
         if (!find_floor_preset(v))
           throw InputError(std::string(k), "'" + std::string(v) + "' is not one of " + floor_preset_names("|"));
         d.floor.material = std::string(v);
       },
       [](const Design& d) { return d.floor.material; }},
      {"floor.youngs_modulus", "Pa", "floor Young's modulus (empty: the preset's)",
       [](Design& d, std::string_view k, std::string_view v) {
         d.floor.youngs_modulus = trim(v).empty() ? std::nan("") : parse_double(k, v);
       },
       [](const Design& d) { return format_double(d.floor.youngs_modulus); }},
      {"floor.poisson", "-", "floor Poisson's ratio (empty: the preset's)",
       [](Design& d, std::string_view k, std::string_view v) {
         d.floor.poisson = trim(v).empty() ? std::nan("") : parse_double(k, v);
       },
       [](const Design& d) { return format_double(d.floor.poisson); }},
      GALLOP_DOUBLE_KEY("load.force", load.force, "N",
                        "constant horizontal load on the body at its centre of mass, against the forward motion: "
                        "a positive value pushes the body toward -X (X'' gets -F/m); the crawler moving toward +X "
                        "then delivers the output power F v"),
      {"power.input", "-", "the input power efficiency divides by: model (the patch's work on the modes, = their modal "
       "damping, calibrated) | circuit (the thesis' measured equivalent circuit, Paper II s.9.2)",
       [](Design& d, std::string_view k, std::string_view v) {
         v = trim(v);
         if (v == "model") d.power.input = InputPower::model;
         else if (v == "circuit") d.power.input = InputPower::circuit;
         else throw InputError(std::string(k), "'" + std::string(v) + "' is not one of model|circuit");
       },
       [](const Design& d) { return std::string(d.power.input == InputPower::model ? "model" : "circuit"); }},
      GALLOP_DOUBLE_KEY("limits.pzt_field", limits.pzt_field, "V/m",
                        "PZT field amplitude (drive.voltage / pzt.thickness) past which a run warns: a third of "
                        "PZT-5A's coercive field 14.9 kV/cm (CTS 3195STD datasheet), a depoling margin"),
      GALLOP_DOUBLE_KEY("limits.stator_stress", limits.stator_stress, "Pa",
                        "stator bending stress amplitude past which a run warns: the endurance limit of annealed "
                        "AISI 304 stainless steel, 240 MPa (typical mill data)"),
      GALLOP_DOUBLE_KEY("init.height", init.height, "m", "initial height of the body above its resting position"),
      GALLOP_DOUBLE_KEY("init.velocity", init.velocity, "m/s", "initial vertical velocity of the body (up positive)"),
      GALLOP_DOUBLE_KEY("init.pitch", init.pitch, "rad", "initial pitch angle (model.pitch=true)"),
      GALLOP_DOUBLE_KEY("init.pitch_rate", init.pitch_rate, "rad/s", "initial pitch rate (model.pitch=true)"),
      GALLOP_DOUBLE_KEY("init.phase", init.phase, "rad", "drive phase omega t at release, in [0, 2 pi)"),
  };
  return specs;
}

#undef GALLOP_DOUBLE_KEY
#undef GALLOP_INT_KEY

const KeySpec* find_spec(std::string_view key) {
  for (const auto& s : key_specs())
    if (key == s.name) return &s;
  return nullptr;
}

// Edit distance with transpositions (optimal string alignment): "drive.voltag" is 1
// from "drive.voltage", "stator.lenght" 1 from "stator.length".
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

std::string nearest_key(std::string_view key) {
  // A typo (the closest key within a quarter of its length, at least 2 edits), else a key
  // with the same last component in another table ("voltage" -> "drive.voltage").
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, key.size() / 4) + 1;
  for (const auto& s : key_specs()) {
    const std::size_t dist = edit_distance(key, s.name);
    if (dist < best_distance) best_distance = dist, best = s.name;
  }
  if (!best.empty()) return best;
  size_t dot = key.rfind('.');
  std::string_view leaf = dot == std::string_view::npos ? key : key.substr(dot + 1);
  for (const auto& s : key_specs()) {
    std::string_view n = s.name;
    if (n.substr(n.rfind('.') + 1) == leaf) return s.name;
  }
  return best;
}

// Check `value` is within [lo, hi] (closed) and name the key if not.
void require_range(const char* key, double value, double lo, double hi, const char* what) {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream os;
    os << format_double(value) << " is out of range: " << what;
    throw InputError(key, os.str());
  }
}
void require_positive(const char* key, double value, double hi, const char* unit) {
  if (!(value > 0 && value <= hi)) {
    std::ostringstream os;
    os << format_double(value) << " is out of range: must be > 0 and <= " << format_double(hi) << " " << unit;
    throw InputError(key, os.str());
  }
}

// A drive or table frequency, in [min_frequency_hz, max_frequency_hz].
void require_frequency(const char* key, double hz) {
  if (!(hz >= min_frequency_hz && hz <= max_frequency_hz))
    throw InputError(key, format_double(hz) + " is out of range: " + frequency_range_text());
}

}  // namespace

std::string frequency_range_text() {
  static_assert(min_frequency_hz == 1 && max_frequency_hz == 1e8, "the text below says the range");
  return "must be in [1, 1e8] Hz";
}

std::vector<KeyInfo> design_keys() {
  const Design defaults = device_design();
  std::vector<KeyInfo> out;
  for (const auto& s : key_specs()) out.push_back({s.name, s.unit, s.meaning, s.get(defaults)});
  return out;
}

std::vector<std::pair<std::string, std::string>> non_default_keys(const Design& design) {
  const Design nominal = device_design();
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& s : key_specs()) {
    std::string value = s.get(design);
    if (value != s.get(nominal)) out.emplace_back(s.name, std::move(value));
  }
  return out;
}

namespace {

// An element of a list key, `feet.positions[1]`: lets a study sweep one foot at a time
// (trailing x leading). The list must already have that element (set the whole list first).
struct ListElement {
  std::vector<double>* (*list)(Design&);
  std::string name;  // the list key
  std::size_t index = 0;
};
std::optional<ListElement> parse_list_element(std::string_view key) {
  const std::size_t open = key.find('[');
  if (open == std::string_view::npos || key.size() < open + 3 || key.back() != ']') return std::nullopt;
  const std::string_view name = key.substr(0, open), digits = key.substr(open + 1, key.size() - open - 2);
  if (digits.empty() || digits.size() > 3 || digits.find_first_not_of("0123456789") != std::string_view::npos)
    return std::nullopt;
  ListElement e;
  if (name == "feet.positions") e.list = [](Design& d) { return &d.feet.positions; };
  else if (name == "feet.fractions") e.list = [](Design& d) { return &d.feet.fractions; };
  else return std::nullopt;
  e.name = std::string(name);
  e.index = static_cast<std::size_t>(std::stoi(std::string(digits)));
  return e;
}

double& list_element(Design& design, const ListElement& e, std::string_view key) {
  if (e.name == "feet.positions" && !design.feet.fractions.empty())
    throw InputError(std::string(key), "feet.fractions is set and replaces feet.positions; use feet.fractions[" +
                                           std::to_string(e.index) + "] (or set feet.positions as a whole list)");
  std::vector<double>& list = *e.list(design);
  if (e.index >= list.size())
    throw InputError(std::string(key), "there is no foot " + std::to_string(e.index) + ": " + e.name + " has " +
                                           std::to_string(list.size()) + (list.size() == 1 ? " entry" : " entries") +
                                           " (feet count from 0; set the whole list first to add one)");
  return list[e.index];
}

}  // namespace

bool is_design_key(std::string_view key) { return find_spec(key) != nullptr || parse_list_element(key).has_value(); }

void set_key(Design& design, std::string_view key, std::string_view value) {
  if (auto e = parse_list_element(trim(key))) {
    list_element(design, *e, trim(key)) = parse_double(trim(key), value);
    return;
  }
  const KeySpec* spec = find_spec(trim(key));
  if (!spec) {
    std::string hint = nearest_key(trim(key));
    throw InputError(std::string(trim(key)),
                     "unknown key" + (hint.empty() ? std::string(" (gallop params lists them)") : "; did you mean " + hint + "?"));
  }
  spec->set(design, spec->name, value);
}

void set_assignment(Design& design, std::string_view assignment) {
  size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || trim(assignment.substr(0, eq)).empty())
    throw InputError("--set " + std::string(assignment), "expected KEY=VALUE");
  set_key(design, assignment.substr(0, eq), assignment.substr(eq + 1));
}

std::string get_key(const Design& design, std::string_view key) {
  if (auto e = parse_list_element(key)) {
    Design copy = design;  // list_element needs a mutable design; reading does not change it
    return format_double(list_element(copy, *e, key));
  }
  const KeySpec* spec = find_spec(key);
  if (!spec) throw InputError(std::string(key), "unknown key");
  return spec->get(design);
}

std::optional<KeyWithoutEffect> key_without_effect(const Design& d, std::string_view key_text) {
  std::string_view key = trim(key_text);
  if (const std::size_t open = key.find('['); open != std::string_view::npos) key = key.substr(0, open);
  const auto is = [&](std::initializer_list<std::string_view> names) {
    for (std::string_view n : names)
      if (key == n) return true;
    return false;
  };
  const auto in_table = [&](std::string_view table) { return key.substr(0, key.find('.')) == table; };
  const auto none = [](std::string reason, std::vector<std::string> deciding) {
    return std::optional<KeyWithoutEffect>(KeyWithoutEffect{std::move(reason), std::move(deciding)});
  };
  const bool crawler = d.model.kind == ModelKind::crawler;
  const bool compliant = d.contact.model == ContactModel::compliant;
  // Hertz's constant from the foot (the stator's steel) and the floor, unless contact.stiffness gives it.
  const bool hertz_from_materials = compliant && std::isnan(d.contact.stiffness);
  // Mindlin's tangential stiffness from the same materials, unless contact.tangential_stiffness gives it.
  const bool tangential_from_materials = compliant && d.contact.tangential != TangentialModel::rigid &&
                                         friction_modelled(d) && std::isnan(d.contact.tangential_stiffness);
  const std::string k(key);

  if (is({"stator.youngs_modulus", "stator.poisson"})) {
    const bool beam_reads = crawler && (key == "stator.youngs_modulus" || d.model.beam == BeamKind::fe);
    if (beam_reads || hertz_from_materials || tangential_from_materials) return std::nullopt;
    return none(k + " enters only " + (key == "stator.poisson" ? "the FE beam (model.beam=fe) and " : "the crawler's beam and ") +
                    "Hertz's constant of compliant contact without contact.stiffness",
                {"model.kind", "model.beam", "contact.model", "contact.stiffness"});
  }
  const bool crawler_only = in_table("stator") || in_table("pzt") || in_table("drive") || in_table("damping") ||
                            in_table("limits") || key == "power.input" ||
                            is({"feet.positions", "feet.fractions", "feet.height", "model.pitch", "model.beam", "model.modes",
                                "model.fe_elements", "init.pitch", "init.pitch_rate"});
  if (!crawler && crawler_only)
    return none(k + " belongs to the crawler's beam and body; model.kind=table has none", {"model.kind"});
  if (crawler && in_table("table"))
    return none(k + " applies to model.kind=table only (this is the crawler)", {"model.kind"});
  if (crawler && !d.model.pitch && is({"init.pitch", "init.pitch_rate"}))
    return none(k + " needs model.pitch=true (the body is heave-only)", {"model.kind", "model.pitch"});
  if (crawler && key == "drive.mode" && !std::isnan(d.drive.frequency))
    return none("drive.frequency is set and overrides drive.mode", {"drive.frequency"});
  if (crawler && key == "feet.positions" && !d.feet.fractions.empty())
    return none("feet.fractions is set and replaces feet.positions", {"feet.fractions"});
  if (crawler && key == "model.fe_elements" && d.model.beam != BeamKind::fe)
    return none("model.fe_elements needs model.beam=fe", {"model.beam"});
  const bool friction = friction_modelled(d);
  const bool mindlin = compliant && d.contact.tangential != TangentialModel::rigid;
  if (key == "friction.coefficient" && crawler && d.model.pitch) {
    if (!compliant || mindlin) return std::nullopt;  // setting it is what turns the coupled friction on
    return none(k + " with model.pitch=true on a compliant floor needs contact.tangential=mindlin",
                {"model.pitch", "contact.model", "contact.tangential"});
  }
  if (is({"feet.height", "table.tangential_gamma", "floor.material"}) && !friction && crawler && d.model.pitch && !compliant)
    return none(k + " enters only the friction and surge; with model.pitch=true friction acts only where "
                    "friction.coefficient is set",
                {"model.pitch", "friction.coefficient"});
  if (is({"friction.coefficient", "feet.height", "table.tangential_gamma", "contact.tangential",
          "contact.tangential_stiffness"}) &&
      compliant && !friction)
    return none(k + " enters only the friction and surge; with model.pitch=true friction acts only where "
                    "friction.coefficient is set (and contact.tangential=mindlin)",
                {"model.pitch", "friction.coefficient", "contact.tangential"});
  if (key == "load.force" && !friction)
    return none(k + " acts on the surge, which is modelled only with friction; with model.pitch=true friction acts "
                    "only where friction.coefficient is set (and contact.tangential=mindlin)",
                {"model.pitch", "friction.coefficient", "contact.tangential"});
  if (key == "contact.tangential_stiffness" && compliant && !mindlin)
    return none(k + " is the Mindlin spring's; contact.tangential=rigid has none", {"contact.tangential"});
  if (is({"feet.height", "table.tangential_gamma", "contact.tangential", "contact.tangential_stiffness"}) && friction &&
      d.friction.coefficient == 0)
    return none(k + " enters only the friction and surge, and friction.coefficient = 0 makes the feet frictionless",
                {"friction.coefficient"});
  if (key == "floor.material" && friction && std::isnan(d.friction.coefficient)) return std::nullopt;
  if (key == "floor.material" && friction && !compliant)
    return none("friction.coefficient is set and contact is rigid, so the floor's material does not enter",
                {"contact.model", "friction.coefficient"});
  if (!compliant && (in_table("floor") || is({"contact.stiffness", "feet.radius", "contact.tangential", "contact.tangential_stiffness"})))
    return none(k + " applies to contact.model=compliant only (contact is rigid)", {"contact.model"});
  if (compliant && !std::isnan(d.contact.stiffness) && in_table("floor") && !tangential_from_materials)
    return none("contact.stiffness is set, so the floor's material does not enter", {"contact.model", "contact.stiffness", "friction.coefficient"});
  return std::nullopt;
}

double floor_youngs_modulus(const Design& d) {
  if (!std::isnan(d.floor.youngs_modulus)) return d.floor.youngs_modulus;
  const FloorPreset* p = find_floor_preset(d.floor.material);
  return p ? p->youngs_modulus : std::nan("");
}
double floor_poisson(const Design& d) {
  if (!std::isnan(d.floor.poisson)) return d.floor.poisson;
  const FloorPreset* p = find_floor_preset(d.floor.material);
  return p ? p->poisson : std::nan("");
}

double friction_coefficient(const Design& d) {
  if (!std::isnan(d.friction.coefficient)) return d.friction.coefficient;
  const FloorPreset* p = find_floor_preset(d.floor.material);
  return p ? p->friction : std::nan("");
}
bool friction_modelled(const Design& d) {
  return d.model.kind == ModelKind::table || !d.model.pitch ||
         (!std::isnan(d.friction.coefficient) &&
          (d.contact.model == ContactModel::rigid || d.contact.tangential != TangentialModel::rigid));
}

bool validated_alone(std::string_view key) {
  // Keep in step with validate(): only keys checked by their own range (or not at all).
  static constexpr std::string_view alone[] = {
      "model.beam",       "model.fe_elements", "table.gamma",
      "table.frequency",  "table.mass",        "stator.width",          "stator.thickness",
      "stator.youngs_modulus", "stator.density", "stator.poisson",      "pzt.thickness",
      "pzt.youngs_modulus", "pzt.density",     "pzt.d31",               "feet.radius",
      "drive.voltage",    "drive.amplitude_scale", "damping.zeta",      "contact.stiffness", "damping.added_zeta",
      "init.height",      "init.velocity",     "init.pitch",            "init.pitch_rate",
      "init.phase",       "feet.height",       "table.tangential_gamma", "friction.coefficient",
      "contact.tangential_stiffness", "load.force", "power.input", "limits.pzt_field", "limits.stator_stress"};
  for (std::string_view k : alone)
    if (k == key) return true;
  return false;
}

void validate(const Design& d) {
  // Sizes: positive, and below a metre (the model is a millimetre-scale ultrasonic stator).
  require_positive("stator.length", d.stator.length, 1.0, "m");
  require_positive("stator.width", d.stator.width, 1.0, "m");
  require_positive("stator.thickness", d.stator.thickness, 1.0, "m");
  require_positive("stator.youngs_modulus", d.stator.youngs_modulus, 1e13, "Pa");
  require_positive("stator.density", d.stator.density, 1e5, "kg/m^3");
  require_range("stator.poisson", d.stator.poisson, -0.999, 0.4999, "must be in (-1, 0.5)");
  require_positive("pzt.length", d.pzt.length, 1.0, "m");
  require_positive("pzt.thickness", d.pzt.thickness, 1.0, "m");
  require_positive("pzt.youngs_modulus", d.pzt.youngs_modulus, 1e13, "Pa");
  require_positive("pzt.density", d.pzt.density, 1e5, "kg/m^3");
  require_range("pzt.d31", d.pzt.d31, -1e-8, 1e-8, "must be within +/-1e-8 m/V");
  if (d.pzt.d31 == 0) throw InputError("pzt.d31", "0 gives no drive");
  // A constraint between two keys names the one the user changed (the other at its default).
  const Design nominal;
  const bool stator_shortened = d.stator.length != nominal.stator.length;
  if (d.pzt.length > d.stator.length) {
    if (stator_shortened && d.pzt.length == nominal.pzt.length)
      throw InputError("stator.length", format_double(d.stator.length) + " m is shorter than the patch (pzt.length " +
                                            format_double(d.pzt.length) + " m)");
    throw InputError("pzt.length", format_double(d.pzt.length) + " m is longer than stator.length " +
                                       format_double(d.stator.length) + " m");
  }
  if (!std::isnan(d.pzt.start)) {
    if (d.pzt.start < 0 || d.pzt.start + d.pzt.length > d.stator.length * (1 + 1e-12))
      throw InputError("pzt.start", format_double(d.pzt.start) + " m puts the patch outside the stator [0, " +
                                        format_double(d.stator.length) + "] m");
  }
  std::vector<double> feet = d.foot_positions();
  const char* feet_key = d.feet.fractions.empty() ? "feet.positions" : "feet.fractions";
  if (d.model.kind == ModelKind::crawler) {
    if (d.feet.count < 1 || d.feet.count > 2)
      throw InputError("feet.count", std::to_string(d.feet.count) + ": the crawler has one or two feet");
    if (feet.size() != static_cast<std::size_t>(d.feet.count))
      throw InputError(feet_key, "lists " + std::to_string(feet.size()) + " feet, feet.count is " +
                                     std::to_string(d.feet.count) +
                                     (feet.size() == 1 ? " (set feet.count=1 for a one-foot crawler)" : ""));
    for (double x : feet)
      if (!(x >= 0 && x <= d.stator.length))
        throw InputError(stator_shortened && d.feet.fractions.empty() && d.feet.positions == nominal.feet.positions
                             ? "stator.length"
                             : feet_key, "a foot at " + format_double(x) + " m is outside the stator [0, " +
                                       format_double(d.stator.length) + "] m");
  }
  require_positive("feet.radius", d.feet.radius, 1.0, "m");
  require_range("drive.voltage", d.drive.voltage, 0, 1e4, "must be in [0, 1e4] V");
  if (d.drive.mode < 1 || d.drive.mode > 50)
    throw InputError("drive.mode", std::to_string(d.drive.mode) + " is out of range: must be 1..50");
  if (!std::isnan(d.drive.frequency)) require_frequency("drive.frequency", d.drive.frequency);
  require_range("drive.amplitude_scale", d.drive.amplitude_scale, 0, 1e3, "must be in [0, 1e3]");
  if (!(d.damping.zeta > 0 && d.damping.zeta < 1))
    throw InputError("damping.zeta", format_double(d.damping.zeta) + " is out of range: must be in (0, 1)");
  if (!(d.damping.added_zeta >= 0 && d.damping.added_zeta < 1))
    throw InputError("damping.added_zeta", format_double(d.damping.added_zeta) + " is out of range: must be in [0, 1)");
  if (!(d.damping.total() < 1))
    throw InputError("damping.added_zeta", "damping.zeta + damping.added_zeta = " + format_double(d.damping.total()) +
                                               " must be below 1");
  if (d.model.modes < 1 || d.model.modes > 50)
    throw InputError("model.modes", std::to_string(d.model.modes) + " is out of range: must be 1..50");
  if (d.drive.mode > d.model.modes && std::isnan(d.drive.frequency))
    throw InputError("drive.mode", std::to_string(d.drive.mode) + " exceeds model.modes = " + std::to_string(d.model.modes));
  if (d.model.fe_elements < 4 || d.model.fe_elements > 5000)
    throw InputError("model.fe_elements", std::to_string(d.model.fe_elements) + " is out of range: must be 4..5000");
  if (!(d.contact.restitution >= 0 && d.contact.restitution < 1))
    throw InputError("contact.restitution", format_double(d.contact.restitution) + " is out of range: must be in [0, 1)");
  // The compliant law's damping factor matched to e grows without bound as e -> 0.
  if (d.contact.model == ContactModel::compliant && d.contact.restitution == 0)
    throw InputError("contact.restitution",
                     "0 is out of range: must be in (0, 1) with contact.model=compliant (e = 0 needs an infinite "
                     "damping factor in the compliant law)");
  if (!std::isnan(d.contact.stiffness)) require_positive("contact.stiffness", d.contact.stiffness, 1e15, "N/m^1.5");
  if (!std::isnan(d.contact.tangential_stiffness))
    require_positive("contact.tangential_stiffness", d.contact.tangential_stiffness, 1e15, "N/m");
  if (d.contact.model == ContactModel::rigid &&
      (d.contact.tangential != TangentialModel::unset || !std::isnan(d.contact.tangential_stiffness)))
    throw InputError(d.contact.tangential != TangentialModel::unset ? "contact.tangential" : "contact.tangential_stiffness",
                     "applies to contact.model=compliant only: a rigid floor has no tangential compliance");
  if (d.contact.model == ContactModel::compliant && d.contact.tangential == TangentialModel::rigid &&
      !std::isnan(d.contact.tangential_stiffness))
    throw InputError("contact.tangential_stiffness", "is the Mindlin spring's; contact.tangential=rigid has none");
  if (d.contact.model == ContactModel::compliant && d.model.kind == ModelKind::crawler && d.model.pitch &&
      d.contact.tangential == TangentialModel::rigid && !std::isnan(d.friction.coefficient))
    throw InputError("contact.tangential",
                     "rigid with model.pitch=true and friction.coefficient on a compliant floor: the rigid-tangential "
                     "compliant model is heave-only (use contact.tangential=mindlin)");
  if (!find_floor_preset(d.floor.material)) throw InputError("floor.material", "unknown material '" + d.floor.material + "'");
  require_positive("floor.youngs_modulus", floor_youngs_modulus(d), 1e13, "Pa");
  require_range("floor.poisson", floor_poisson(d), -0.999, 0.4999, "must be in (-1, 0.5)");
  require_range("table.gamma", d.table.gamma, 0, 1e6, "must be in [0, 1e6]");
  require_range("table.tangential_gamma", d.table.tangential_gamma, -1e6, 1e6, "must be within +/-1e6");
  require_range("feet.height", d.feet.height, 0, 1.0, "must be in [0, 1] m");
  if (!std::isnan(d.friction.coefficient))
    require_range("friction.coefficient", d.friction.coefficient, 0, 10, "must be in [0, 10]");
  require_frequency("table.frequency", d.table.frequency);
  require_range("load.force", d.load.force, -1e3, 1e3, "must be finite and within +/-1e3 N");
  require_positive("limits.pzt_field", d.limits.pzt_field, 1e9, "V/m");
  require_positive("limits.stator_stress", d.limits.stator_stress, 1e11, "Pa");
  require_positive("table.mass", d.table.mass, 1e6, "kg");
  if (d.model.kind == ModelKind::table && d.model.pitch)
    throw InputError("model.pitch", "true needs model.kind=crawler (the table's one foot has no pitch)");
  require_range("init.height", d.init.height, 0, 10.0,
                "must be in [0, 10] m above the resting height (where the undeflected feet touch the floor)");
  require_range("init.velocity", d.init.velocity, -100, 100, "must be within +/-100 m/s");
  require_range("init.pitch", d.init.pitch, -0.1, 0.1, "must be within +/-0.1 rad (small-angle model)");
  require_range("init.pitch_rate", d.init.pitch_rate, -1e5, 1e5, "must be within +/-1e5 rad/s");
  if (!(d.init.phase >= 0 && d.init.phase < 2 * std::numbers::pi))
    throw InputError("init.phase", "must be in [0, 2 pi) rad (the drive phase at release)");
}

}  // namespace gallop
