#include "gallop/sweep/study.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <toml++/toml.h>

#include "gallop/analysis/run_option_table.hpp"
#include "gallop/design/device.hpp"
#include "gallop/design/decimal_text.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/design_toml.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/sweep/basins.hpp"
#include "gallop/sweep/sweep_point.hpp"
#include "gallop/sweep/tolerance.hpp"
#include "sweep_internal.hpp"

namespace gallop {

const char* to_string(AxisScale s) {
  switch (s) {
    case AxisScale::linear: return "linear";
    case AxisScale::log: return "log";
    case AxisScale::list: return "list";
  }
  return "?";
}

namespace {

std::string grid_value(const Axis& axis, std::int64_t i) {
  if (axis.scale == AxisScale::linear) return linear_step_text(axis.from, axis.to, i, axis.steps);
  const std::int64_t last = axis.steps - 1;
  if (i <= 0 || last == 0) return shortest_decimal(axis.from);
  if (i >= last) return shortest_decimal(axis.to);
  const double w0 = static_cast<double>(last - i), w1 = static_cast<double>(i), n = static_cast<double>(last);
  // Rounding noise: a few ulps of the operands, and far below a step.
  constexpr double noise = 4 * std::numeric_limits<double>::epsilon();
  // Log: interpolate the decimal exponent, so decades come out as 0.01, 0.1, 1.
  const double v = std::pow(10.0, (std::log10(axis.from) * w0 + std::log10(axis.to) * w1) / n);
  const double ratio = std::pow(axis.to / axis.from, 1.0 / n);
  return nice_decimal(v, std::min(noise * v, 1e-3 * std::abs(ratio - 1) * v));
}

}  // namespace

namespace {

std::string where(const std::string& source, const toml::node& node) {
  const auto line = node.source().begin.line;
  return line ? source + ":" + std::to_string(line) : source;
}
int line_of(const toml::node& node) { return static_cast<int>(node.source().begin.line); }

[[noreturn]] void fail(const std::string& source, const toml::node& node, const std::string& what,
                       const std::string& reason) {
  throw InputError(where(source, node) + ": " + what, reason);
}

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date or time";
  }
}

std::int64_t get_integer(const std::string& source, const toml::node& n, const std::string& what, std::int64_t lo,
                         std::int64_t hi) {
  auto v = n.as_integer();
  if (!v) fail(source, n, what, std::string("expected an integer, got ") + type_name(n));
  const std::int64_t x = v->get();
  if (x < lo || x > hi)
    fail(source, n, what, std::to_string(x) + " is out of range: must be in [" + std::to_string(lo) + ", " +
                              std::to_string(hi) + "]");
  return x;
}

double get_number(const std::string& source, const toml::node& n, const std::string& what) {
  double x = 0;
  if (auto f = n.as_floating_point()) x = f->get();
  else if (auto i = n.as_integer()) x = static_cast<double>(i->get());
  else fail(source, n, what, std::string("expected a number, got ") + type_name(n));
  if (!std::isfinite(x)) fail(source, n, what, "must be a finite number");
  return x;
}

std::string get_string(const std::string& source, const toml::node& n, const std::string& what) {
  auto s = n.as_string();
  if (!s) fail(source, n, what, std::string("expected a string, got ") + type_name(n));
  return s->get();
}

const toml::table& get_table(const std::string& source, const toml::node& n, const std::string& what) {
  auto t = n.as_table();
  if (!t) fail(source, n, what, std::string("expected a table, got ") + type_name(n));
  return *t;
}

std::string join_fields(std::initializer_list<const char*> fields) {
  std::string s;
  for (const char* f : fields) s += (s.empty() ? "" : ", ") + std::string(f);
  return s;
}

// A value of a list axis as set_key text: numbers shortest round-trip, booleans, strings,
// and arrays of numbers (for list keys such as feet.positions) comma-joined.
std::string value_text(const std::string& source, const toml::node& n, const std::string& what) {
  if (auto f = n.as_floating_point()) {
    if (!std::isfinite(f->get())) fail(source, n, what, "must be a finite number");
    return shortest_decimal(f->get());
  }
  if (auto i = n.as_integer()) return std::to_string(i->get());
  if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
  if (auto s = n.as_string()) {
    for (char c : s->get())
      if (static_cast<unsigned char>(c) < 0x20 || c == '"') fail(source, n, what, "control characters and quotes are not allowed");
    return s->get();
  }
  if (auto a = n.as_array()) {
    std::string text;
    for (std::size_t j = 0; j < a->size(); ++j) {
      const toml::node& e = *a->get(j);
      if (!e.is_number()) fail(source, e, what, std::string("a list value holds numbers, got ") + type_name(e));
      if (j) text += ',';
      text += value_text(source, e, what);
    }
    return text;
  }
  fail(source, n, what, std::string("expected a number, boolean, string or array of numbers, got ") + type_name(n));
}

// set_key on a scratch design, re-raised at `node` (the reason keeps set_key's words).
void check_value(const std::string& source, const toml::node& node, const std::string& key, const std::string& text,
                 const std::string& context) {
  Design scratch;
  try {
    set_key(scratch, key, text);
  } catch (const InputError& e) {
    fail(source, node, key, e.reason() + context);
  }
}

// The grid with this axis (of `size` values) after the `earlier` ones: refused at once
// beyond max_study_points, before the axis' values are made.
void check_grid_size(const std::string& source, const Axis& axis, std::int64_t size, const std::vector<Axis>& earlier) {
  std::int64_t points = size;
  for (const Axis& a : earlier) {
    if (points > max_study_points / a.size())
      throw InputError(source + ":" + std::to_string(axis.line) + ": axes",
                       "the grid has more than " + std::to_string(max_study_points) + " points (axis " + axis.key +
                           " of " + std::to_string(size) + " values makes it so)");
    points *= a.size();
  }
  if (points > max_study_points)
    throw InputError(source + ":" + std::to_string(axis.line) + ": axes",
                     "the grid has more than " + std::to_string(max_study_points) + " points");
}

Axis parse_axis(const std::string& source, const toml::node& node, std::size_t index, const std::set<std::string>& seen,
                const std::vector<Axis>& earlier) {
  const std::string name = "axes[" + std::to_string(index) + "]";
  const toml::table& t = get_table(source, node, name);
  Axis axis;
  axis.line = line_of(node);
  const toml::node* key = nullptr;
  const toml::node* from = nullptr;
  const toml::node* to = nullptr;
  const toml::node* steps = nullptr;
  const toml::node* scale = nullptr;
  const toml::node* values = nullptr;
  for (auto&& [k, v] : t) {
    const std::string field(k.str());
    if (field == "key") key = &v;
    else if (field == "from") from = &v;
    else if (field == "to") to = &v;
    else if (field == "steps") steps = &v;
    else if (field == "scale") scale = &v;
    else if (field == "values") values = &v;
    else fail(source, v, name + "." + field, "unknown field; an axis has " + join_fields({"key", "from", "to", "steps", "scale", "values"}));
  }
  if (!key) fail(source, node, name, "needs key = \"DESIGN.KEY\"");
  // Spaces around a key are what set_key ignores too ("  table.gamma " is table.gamma).
  axis.key = get_string(source, *key, name + ".key");
  axis.key.erase(0, axis.key.find_first_not_of(" \t"));
  axis.key.erase(axis.key.find_last_not_of(" \t") + 1);
  if (!is_design_key(axis.key)) check_value(source, *key, axis.key, "", "");  // throws: unknown key, with a hint
  if (seen.count(axis.key)) {
    int other = 0;
    for (const Axis& a : earlier)
      if (a.key == axis.key) other = a.line;
    fail(source, *key, axis.key, "is swept twice (also on line " + std::to_string(other) + ")");
  }
  const std::string ctx = " (" + name + ")";
  if (values) {
    if (from || to || steps || scale)
      fail(source, node, name, axis.key + ": values = [...] and from/to/steps/scale are exclusive");
    auto arr = values->as_array();
    if (!arr) fail(source, *values, name + ".values", std::string("expected an array, got ") + type_name(*values));
    if (arr->empty()) fail(source, *values, name + ".values", axis.key + ": empty axis (no values)");
    axis.scale = AxisScale::list;
    check_grid_size(source, axis, static_cast<std::int64_t>(arr->size()), earlier);
    for (std::size_t j = 0; j < arr->size(); ++j) {
      const toml::node& e = *arr->get(j);
      std::string text = value_text(source, e, name + ".values[" + std::to_string(j) + "]");
      check_value(source, e, axis.key, text, ctx);
      axis.values.push_back(std::move(text));
      axis.value_lines.push_back(line_of(e) ? line_of(e) : axis.line);
    }
    return axis;
  }
  if (!from || !to || !steps)
    fail(source, node, name, axis.key + ": needs from, to and steps (or values = [...]); missing " +
                                 std::string(!from ? "from" : !to ? "to" : "steps"));
  axis.from = get_number(source, *from, name + ".from");
  axis.to = get_number(source, *to, name + ".to");
  if (!steps->as_integer()) fail(source, *steps, name + ".steps", std::string("expected an integer, got ") + type_name(*steps));
  axis.steps = steps->as_integer()->get();
  if (axis.steps < 1) fail(source, *steps, name + ".steps", axis.key + ": steps = " + std::to_string(axis.steps) + " must be >= 1");
  if (axis.steps > max_axis_steps)
    fail(source, *steps, name + ".steps", axis.key + ": steps = " + std::to_string(axis.steps) + " exceeds the limit " +
                                              std::to_string(max_axis_steps));
  axis.scale = AxisScale::linear;
  if (scale) {
    const std::string s = get_string(source, *scale, name + ".scale");
    if (s == "log") axis.scale = AxisScale::log;
    else if (s != "linear") fail(source, *scale, name + ".scale", "'" + s + "' is not one of linear|log");
  }
  if (axis.scale == AxisScale::log && !(axis.from > 0 && axis.to > 0))
    fail(source, axis.from > 0 ? *to : *from, name + (axis.from > 0 ? ".to" : ".from"),
         axis.key + ": a log axis needs positive bounds, got from = " + shortest_decimal(axis.from) +
             ", to = " + shortest_decimal(axis.to));
  check_grid_size(source, axis, axis.steps, earlier);  // before any value is made
  // Each value must parse for its key (e.g. an integer key on a non-integer step).
  axis.values.reserve(static_cast<std::size_t>(axis.steps));
  for (std::int64_t i = 0; i < axis.steps; ++i) {
    axis.values.push_back(grid_value(axis, i));
    check_value(source, node, axis.key, axis.values.back(), " (" + name + " value " + std::to_string(i) + ")");
  }
  return axis;
}

// Every design key the [fixed] table sets, flattened, with its line.
void collect_fixed_lines(const toml::table& t, const std::string& prefix, std::map<std::string, int>& out) {
  for (auto&& [k, v] : t) {
    std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (auto sub = v.as_table()) collect_fixed_lines(*sub, key, out);
    else out[key] = line_of(v);
  }
}

// [basins]: samples, seed, ranges = [{key, from, to}, ...] over release-state keys.
void parse_basins(const std::string& source, const toml::table& t, BasinSpec& spec) {
  spec.random = true;
  spec.samples = 0;
  spec.seed = 1;
  const toml::node* ranges = nullptr;
  for (auto&& [k, v] : t) {
    const std::string field(k.str());
    const std::string what = "basins." + field;
    if (field == "samples") spec.samples = get_integer(source, v, what, 1, 100'000);
    else if (field == "seed") spec.seed = static_cast<std::uint64_t>(get_integer(source, v, what, 0, std::numeric_limits<std::int64_t>::max()));
    else if (field == "ranges") ranges = &v;
    else fail(source, v, what, "unknown field; [basins] has " + join_fields({"samples", "seed", "ranges"}));
  }
  if (spec.samples == 0) throw InputError(source, "[basins] needs samples = N (release states per point, >= 1)");
  if (!ranges) throw InputError(source, "[basins] needs ranges = [{key = \"init.height\", from = ..., to = ...}, ...]");
  const toml::array* arr = ranges->as_array();
  if (!arr || arr->empty()) fail(source, *ranges, "basins.ranges", "expected a non-empty array of {key, from, to} tables");
  for (const toml::node& n : *arr) {
    const toml::table& r = get_table(source, n, "basins.ranges");
    ReleaseAxis a;
    const toml::node *key = nullptr, *from = nullptr, *to = nullptr;
    for (auto&& [k, v] : r) {
      const std::string field(k.str());
      if (field == "key") key = &v;
      else if (field == "from") from = &v;
      else if (field == "to") to = &v;
      else fail(source, v, "basins.ranges." + field, "unknown field; a range has " + join_fields({"key", "from", "to"}));
    }
    if (!key || !from || !to) fail(source, n, "basins.ranges", "a range needs key, from and to");
    a.key = get_string(source, *key, "basins.ranges.key");
    a.from = get_number(source, *from, "basins.ranges.from");
    a.to = get_number(source, *to, "basins.ranges.to");
    if (!is_release_key(a.key))
      fail(source, *key, "basins.ranges.key",
           "'" + a.key + "' is not a release-state key (init.height, init.velocity, init.pitch, init.pitch_rate, "
                         "init.phase)");
    for (const ReleaseAxis& b : spec.axes)
      if (b.key == a.key) fail(source, *key, "basins.ranges.key", "'" + a.key + "' is given twice");
    if (!(a.from < a.to)) fail(source, *from, "basins.ranges." + a.key, "from must be below to");
    // Each end must be a valid value of its key (its own range, as validate() checks it).
    for (double x : {a.from, std::nextafter(a.to, a.from)}) {
      Design d;
      set_key(d, a.key, shortest_decimal(x));
      try {
        validate(d);
      } catch (const InputError& e) {
        if (e.culprit() == a.key) fail(source, *from, "basins.ranges." + a.key, e.reason());
      }
    }
    spec.axes.push_back(a);
  }
}

// [tolerance]: KEY = DELTA (dotted keys may nest: [tolerance.contact] restitution = 0.05),
// designs, samples, seed. The keys are checked against grid point 0 in parse_study.
void parse_tolerance(const std::string& source, const toml::table& t, const std::string& prefix, Study& study,
                     std::vector<std::pair<const toml::node*, ToleranceKey>>& keys) {
  ToleranceSpec& spec = study.run.tolerance;
  for (auto&& [k, v] : t) {
    const std::string field(k.str());
    const std::string what = "tolerance." + prefix + field;
    if (prefix.empty() && field == "designs") {
      const std::string d = get_string(source, v, what);
      if (d == "one_at_a_time") spec.designs = ToleranceDesigns::one_at_a_time;
      else if (d == "corners") spec.designs = ToleranceDesigns::corners;
      else if (d == "random") spec.designs = ToleranceDesigns::random;
      else fail(source, v, what, "'" + d + "' is not one of one_at_a_time|corners|random");
    } else if (prefix.empty() && field == "samples") {
      spec.samples = get_integer(source, v, what, 1, max_tolerance_samples);
    } else if (prefix.empty() && field == "seed") {
      spec.seed = static_cast<std::uint64_t>(get_integer(source, v, what, 0, std::numeric_limits<std::int64_t>::max()));
    } else if (const toml::table* sub = v.as_table()) {
      parse_tolerance(source, *sub, prefix + field + ".", study, keys);
    } else {
      const std::string key = prefix + field;
      if (!v.is_number()) fail(source, v, key, std::string("a tolerance is a number (the +/- delta), got ") + type_name(v));
      const double delta = get_number(source, v, key);
      if (!(delta > 0)) fail(source, v, key, "the delta " + shortest_decimal(delta) + " must be positive");
      keys.push_back({&v, ToleranceKey{key, delta}});
    }
  }
}

// The [tolerance] keys in the order written, each checked on grid point 0 (`at`).
void finish_tolerance(const std::string& source, const toml::node& table, Study& study,
                      std::vector<std::pair<const toml::node*, ToleranceKey>>& keys, const Design& at) {
  ToleranceSpec& spec = study.run.tolerance;
  if (keys.empty()) fail(source, table, "[tolerance]", "lists no key: KEY = DELTA, e.g. \"feet.positions[0]\" = 5e-4");
  std::stable_sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) {
    const auto &x = a.first->source().begin, &y = b.first->source().begin;
    return x.line != y.line ? x.line < y.line : x.column < y.column;
  });
  std::vector<std::string> axis_keys;
  for (const Axis& a : study.axes) axis_keys.push_back(a.key);
  for (auto& [node, k] : keys) {
    if (const std::string why = tolerance_key_problem(at, k.key, axis_keys); !why.empty()) fail(source, *node, k.key, why);
    study.tolerance_lines[k.key] = line_of(*node);
    spec.keys.push_back(std::move(k));
  }
  if (spec.designs == ToleranceDesigns::random && spec.samples == 0)
    fail(source, table, "tolerance.samples", "designs = \"random\" needs samples = N (designs per point, >= 1)");
  if (spec.samples > 0 && spec.designs != ToleranceDesigns::random)
    fail(source, table, "tolerance.samples", "samples = N needs designs = \"random\"");
  if (spec.keys.size() > max_tolerance_keys)
    fail(source, table, "[tolerance]", std::to_string(spec.keys.size()) + " keys; at most " + std::to_string(max_tolerance_keys));
  if (spec.designs == ToleranceDesigns::corners && spec.keys.size() > max_corner_keys)
    fail(source, table, "tolerance.designs", "corners of " + std::to_string(spec.keys.size()) + " keys are more than 2^" +
                                                 std::to_string(max_corner_keys) + " designs; use random");
}

// [run]: every field is a run option of the table (run_option_table.hpp), its limits and
// its reason for a refusal the same as on the command line.
void parse_run(const std::string& source, const toml::table& t, RunOptions& run) {
  for (auto&& [k, v] : t) {
    const std::string field(k.str());
    const std::string what = "run." + field;
    const RunOption* o = find_run_option(field);
    if (!o) {
      std::string fields;
      for (const RunOption& known : run_options()) fields += (fields.empty() ? "" : ", ") + std::string(known.name);
      fail(source, v, what, "unknown field; [run] has " + fields);
    }
    std::string why;
    if (o->automatic && v.as_string() && v.as_string()->get() == "auto") {
      o->set_count(run.simulate, SimulateOptions::automatic);
    } else if (o->type == RunOption::Type::count) {
      const auto x = v.as_integer();
      if (!x)
        fail(source, v, what,
             std::string(o->automatic ? "expected an integer or \"auto\", got " : "expected an integer, got ") +
                 type_name(v));
      why = o->refusal(x->get());
      if (why.empty()) o->set_count(run.simulate, x->get());
    } else {
      double x = 0;
      if (auto f = v.as_floating_point()) x = f->get();
      else if (auto i = v.as_integer()) x = static_cast<double>(i->get());
      else fail(source, v, what, std::string("expected a number, got ") + type_name(v));
      why = o->refusal(x);
      if (why.empty()) o->set_real(run.simulate, x);
    }
    if (!why.empty()) fail(source, v, what, why);
  }
}

void parse_output(const std::string& source, const toml::table& t, Study& study) {
  for (auto&& [k, v] : t) {
    const std::string field(k.str());
    if (field == "csv") {
      study.output_csv = get_string(source, v, "output.csv");
      if (study.output_csv.empty()) fail(source, v, "output.csv", "empty file name");
    } else {
      fail(source, v, "output." + field, "unknown field; [output] has csv");
    }
  }
}

std::uint64_t study_fingerprint(const Study& s) {
  detail::Fnv1a h;
  // Fields separated by ' ', records by '\n' (added piecewise: no temporaries).
  auto field = [&h](std::string_view text) {
    h.add(text);
    h.add(" ");
  };
  field("gallop-sweep-format");
  field(std::to_string(detail::sweep_format_version));
  h.add("\n");
  for (const KeyInfo& k : design_keys()) {
    field(k.name);
    field(get_key(s.base, k.name));
    h.add("\n");
  }
  for (const Axis& a : s.axes) {
    field("axis");
    field(a.key);
    field(to_string(a.scale));
    for (const std::string& v : a.values) {
      h.add("\x1f");
      h.add(v);
    }
    h.add("\n");
  }
  field("run");
  for (const RunOption& o : run_options())
    if (o.applies(s.run.simulate)) field(o.text(s.run.simulate));
  h.add("\n");
  if (s.run.has_basins()) {
    const BasinSpec& b = s.run.basins;
    field("basins");
    field(std::to_string(b.samples));
    field(std::to_string(b.seed));
    for (const ReleaseAxis& a : b.axes) {
      field(a.key);
      field(shortest_decimal(a.from));
      field(shortest_decimal(a.to));
    }
    h.add("\n");
  }
  if (s.run.has_tolerance()) {
    const ToleranceSpec& t = s.run.tolerance;
    field("tolerance");
    field(to_string(t.designs));
    field(std::to_string(t.samples));
    field(std::to_string(t.seed));
    for (const ToleranceKey& k : t.keys) {
      field(k.key);
      field(shortest_decimal(k.delta));
    }
    h.add("\n");
  }
  return h.value();
}

}  // namespace

Study parse_study(std::string_view toml_text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(toml_text, std::string_view(source));
  } catch (const toml::parse_error& err) {
    const auto& b = err.source().begin;
    throw InputError(source + ":" + std::to_string(b.line), toml_error_description(err.description(), toml_text, b.line));
  }
  Study study;
  study.source = source;
  study.base = device_design();
  const toml::node* axes = nullptr;
  const toml::node* fixed = nullptr;
  const toml::node* tolerance = nullptr;
  std::vector<std::pair<const toml::node*, ToleranceKey>> tolerance_keys;
  for (auto&& [k, v] : root) {
    const std::string name(k.str());
    if (name == "description") study.description = get_string(source, v, name);
    else if (name == "base") {
      const std::string base = get_string(source, v, name);
      const auto design = named_design(base);
      if (!design) fail(source, v, name, "'" + base + "' is not a base design; one of " + named_design_list);
      study.base = *design;
    }
    else if (name == "axes") axes = &v;
    else if (name == "fixed") fixed = &get_table(source, v, "[fixed]");
    else if (name == "run") parse_run(source, get_table(source, v, "[run]"), study.run);
    else if (name == "basins") parse_basins(source, get_table(source, v, "[basins]"), study.run.basins);
    else if (name == "output") parse_output(source, get_table(source, v, "[output]"), study);
    else if (name == "tolerance") {
      tolerance = &v;
      parse_tolerance(source, get_table(source, v, "[tolerance]"), "", study, tolerance_keys);
    } else
      fail(source, v, name, "unknown table or field; a study has " +
                                join_fields({"description", "base", "axes", "[fixed]", "[run]", "[basins]", "[tolerance]",
                                             "[output]"}));
  }
  if (!axes) throw InputError(source, "no axes: a study needs axes = [{key = ..., ...}, ...] or [[axes]] tables");
  auto arr = axes->as_array();
  if (!arr) fail(source, *axes, "axes", std::string("expected an array of tables, got ") + type_name(*axes));
  if (arr->empty()) fail(source, *axes, "axes", "a study needs at least one axis");
  // The grid's size from the axes' steps and value counts alone: an impossible grid is
  // refused before any axis' values are made (parse_axis checks each axis in full).
  {
    std::int64_t points = 1;
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::table* t = arr->get(i)->as_table();
      if (!t) continue;
      std::int64_t n = 0;
      if (const toml::node* v = t->get("values"); v && v->as_array()) n = static_cast<std::int64_t>(v->as_array()->size());
      else if (const toml::node* st = t->get("steps"); st && st->as_integer()) n = st->as_integer()->get();
      if (n < 1 || n > max_axis_steps) continue;
      if (points > max_study_points / n)
        throw InputError(source + ":" + std::to_string(line_of(*arr->get(i))) + ": axes",
                         "the grid has more than " + std::to_string(max_study_points) + " points");
      points *= n;
    }
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    study.axes.push_back(parse_axis(source, *arr->get(i), i, seen, study.axes));
    seen.insert(study.axes.back().key);
  }
  if (fixed) {
    const toml::table& ft = *fixed->as_table();
    apply_design_table(study.base, ft, source);
    collect_fixed_lines(ft, "", study.fixed_lines);
    for (const Axis& a : study.axes) {
      auto it = study.fixed_lines.find(a.key);
      if (it != study.fixed_lines.end())
        throw InputError(source + ":" + std::to_string(it->second) + ": " + a.key,
                         "is fixed and also swept by the axis on line " + std::to_string(a.line) + "; keep one");
    }
  }
  // An axis that cannot change any result gives identical rows: refuse it, unless another
  // axis varies what decides that (model.kind, contact.model, ...).
  for (const Axis& a : study.axes) {
    const auto dead = key_without_effect(study.base, a.key);
    if (!dead) continue;
    bool decided_by_an_axis = false;
    for (const Axis& b : study.axes)
      for (const std::string& k : dead->deciding) decided_by_an_axis = decided_by_an_axis || b.key == k;
    if (!decided_by_an_axis)
      throw InputError(source + ":" + std::to_string(a.line) + ": " + a.key,
                       "this axis cannot change anything: " + dead->reason);
  }
  if (tolerance) finish_tolerance(source, *tolerance, study, tolerance_keys, point_design(study, 0));
  std::int64_t points = 1;
  for (const Axis& a : study.axes) {
    if (points > max_study_points / a.size())
      throw InputError(source + ":" + std::to_string(a.line) + ": axes",
                       "the grid has more than " + std::to_string(max_study_points) + " points");
    points *= a.size();
  }
  study.points = points;
  study.fingerprint = study_fingerprint(study);
  return study;
}

std::vector<std::int64_t> point_coordinates(const Study& study, std::int64_t index) {
  std::vector<std::int64_t> c(study.axes.size());
  for (std::size_t a = study.axes.size(); a-- > 0;) {
    const std::int64_t n = study.axes[a].size();
    c[a] = index % n;
    index /= n;
  }
  return c;
}

void point_design(const Study& study, std::int64_t index, Design& out) {
  out = study.base;
  for (std::size_t a = study.axes.size(); a-- > 0;) {
    const Axis& axis = study.axes[a];
    const std::int64_t n = axis.size();
    set_key(out, axis.key, axis.value(index % n));
    index /= n;
  }
}

Design point_design(const Study& study, std::int64_t index) {
  Design d;
  point_design(study, index, d);
  return d;
}

namespace {

// The first bad index of [0, n) in increasing order, in parallel: `bad(i, d)` says
// whether item i is bad (d: a scratch design per task). n if none.
template <class Bad>
std::int64_t first_bad_of(std::int64_t n, int threads, std::atomic<std::int64_t>& checked, std::int64_t total,
                          const GridCheckProgress& progress, std::mutex& progress_mutex, Bad bad) {
  std::atomic<std::int64_t> first{n};
  auto scan = [&] {
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, n, 1024), [&](const tbb::blocked_range<std::int64_t>& r) {
      Design d;
      for (std::int64_t i = r.begin(); i != r.end(); ++i) {
        if (i >= first.load(std::memory_order_relaxed)) break;
        if (bad(i, d)) {
          std::int64_t cur = first.load();
          while (i < cur && !first.compare_exchange_weak(cur, i)) {
          }
          break;
        }
      }
      const std::int64_t done = checked.fetch_add(static_cast<std::int64_t>(r.size())) + static_cast<std::int64_t>(r.size());
      if (progress && progress_mutex.try_lock()) {
        progress(std::min(done, total), total);
        progress_mutex.unlock();
      }
    });
  };
  if (threads > 0) tbb::task_arena(threads).execute(scan);
  else scan();
  return first.load();
}

bool invalid(const Design& d) {
  try {
    validate(d);
    return false;
  } catch (const InputError&) {
    return true;
  }
}

// A bad grid point's error, at the line of the culprit key (its axis value or its
// [fixed] entry), with the point counted from 1 and its coordinates.
InputError at_grid_point(const Study& study, std::int64_t bad, const InputError& e) {
  const std::vector<std::int64_t> c = point_coordinates(study, bad);
  std::string at;
  for (std::size_t a = 0; a < study.axes.size(); ++a)
    at += (a ? ", " : "") + study.axes[a].key + "=" + study.axes[a].value(c[a]);
  const std::string& key = e.culprit();
  const std::string& reason = e.reason();
  int line = 0;
  for (std::size_t a = 0; a < study.axes.size() && !line; ++a) {
    const Axis& axis = study.axes[a];
    if (axis.key == key) line = axis.scale == AxisScale::list ? axis.value_lines[c[a]] : axis.line;
  }
  if (!line) {
    auto it = study.fixed_lines.find(key);
    if (it != study.fixed_lines.end()) line = it->second;
  }
  // A key the study leaves at its default: point at the axis the reason mentions.
  for (std::size_t a = 0; a < study.axes.size() && !line; ++a)
    if (reason.find(study.axes[a].key) != std::string::npos) line = study.axes[a].line;
  if (!line) line = study.axes.front().line;
  return InputError(study.source + ":" + std::to_string(line) + ": " + key,
                    "at grid point " + std::to_string(bad + 1) + " of " + std::to_string(study.points) + " (index " +
                        std::to_string(bad) + ": " + at + "): " + reason);
}

// A point can pass validate() and still not start: the derived quantities, Hertz's
// premise, a foot below the floor at release (init.height = 0 while a foot's vibration
// points down). Checked up front on grid point 0 and along every axis through it (at
// most 256 values per axis, both ends included): a value that cannot start there is
// refused before any work, not left to failed rows. Other combinations that cannot
// start remain failed rows naming the reason.
void check_starts(const Study& study, const std::vector<std::int64_t>& stride) {
  constexpr std::int64_t max_values = 256;
  auto check = [&](std::int64_t index) {
    try {
      check_point_starts(point_design(study, index), study.run);
    } catch (const InputError& e) {
      throw at_grid_point(study, index, e);
    }
  };
  check(0);
  for (std::size_t a = 0; a < study.axes.size(); ++a) {
    const std::int64_t n = study.axes[a].size();
    const std::int64_t checks = std::min(n, max_values);
    for (std::int64_t k = 1; k < checks; ++k) check((checks == n ? k : k * (n - 1) / (checks - 1)) * stride[a]);
  }
}

}  // namespace

void check_grid(const Study& study, int threads, const GridCheckProgress& progress) {
  // Strides of the grid index; the axes split into those validated alone (each value
  // once) and the rest, whose sub-grid is checked point by point.
  const std::size_t na = study.axes.size();
  std::vector<std::int64_t> stride(na, 1);
  for (std::size_t a = na - 1; a-- > 0;) stride[a] = stride[a + 1] * study.axes[a + 1].size();
  std::vector<std::size_t> alone, joint;
  for (std::size_t a = 0; a < na; ++a) (validated_alone(study.axes[a].key) ? alone : joint).push_back(a);
  std::int64_t joint_points = 1;
  for (std::size_t a : joint) joint_points *= study.axes[a].size();
  std::int64_t alone_values = 0;
  for (std::size_t a : alone) alone_values += study.axes[a].size();
  const std::int64_t total = joint_points + alone_values;
  std::atomic<std::int64_t> checked{0};
  std::mutex progress_mutex;

  // The joint axes at sub-grid point j (grid order), set on `d` = base.
  auto set_joint = [&](std::int64_t j, Design& d) {
    d = study.base;
    for (std::size_t k = joint.size(); k-- > 0;) {
      const Axis& axis = study.axes[joint[k]];
      set_key(d, axis.key, axis.value(j % axis.size()));
      j /= axis.size();
    }
  };
  auto grid_index = [&](std::int64_t j) {  // joint sub-grid point j, the other axes at 0
    std::int64_t index = 0;
    for (std::size_t k = joint.size(); k-- > 0;) {
      const std::size_t a = joint[k];
      index += (j % study.axes[a].size()) * stride[a];
      j /= study.axes[a].size();
    }
    return index;
  };
  std::int64_t bad = study.points;
  const std::int64_t first_joint_bad =
      first_bad_of(joint_points, threads, checked, total, progress, progress_mutex, [&](std::int64_t j, Design& d) {
        set_joint(j, d);
        return invalid(d);
      });
  if (first_joint_bad < joint_points) bad = grid_index(first_joint_bad);
  // A valid joint point to check the lone values on (a lone key's check reads no other
  // key, so its value is valid on this design iff it is valid everywhere).
  // (None valid at joint point 0: grid point 0 is the first bad one already.)
  if (first_joint_bad > 0) {
    Design on;
    set_joint(0, on);
    for (std::size_t a : alone) {
      const Axis& axis = study.axes[a];
      const std::int64_t j = first_bad_of(axis.size(), threads, checked, total, progress, progress_mutex,
                                          [&](std::int64_t v, Design& d) {
                                            d = on;
                                            set_key(d, axis.key, axis.value(v));
                                            return invalid(d);
                                          });
      if (j < axis.size()) bad = std::min(bad, j * stride[a]);
    }
  }
  if (bad >= study.points) {
    check_starts(study, stride);
    check_tolerance(study, threads);
    return;
  }
  if (!invalid(point_design(study, bad))) {
    // Cannot happen while validated_alone() matches validate(); be safe: every point.
    bad = first_bad_of(study.points, threads, checked, total, progress, progress_mutex,
                       [&](std::int64_t i, Design& d) {
                         point_design(study, i, d);
                         return invalid(d);
                       });
    if (bad >= study.points) {
      check_starts(study, stride);
      check_tolerance(study, threads);
      return;
    }
  }
  // Redo the first bad point serially for its message, and point at the culprit's line.
  try {
    validate(point_design(study, bad));
  } catch (const InputError& e) {
    throw at_grid_point(study, bad, e);
  }
}

}  // namespace gallop
