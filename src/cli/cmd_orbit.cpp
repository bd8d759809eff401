// gallop orbit: a bifurcation (orbit) diagram over one numeric design key, with state
// continuation from step to step (orbit_diagram.hpp), written as CSV
// `value,class,period,cycles,phase,velocity,foot`: one row per kept section point, one
// row with the last three fields empty for a step without any (resting, or a run that
// kept nothing). An out_of_model step (P = K = 0) still lists its kept points: they are
// the small-angle equations' section, not a crawler's.
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

#include "cli_common.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "provenance.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/analysis/orbit_diagram.hpp"

namespace gallop::cli {
namespace {

struct OrbitArgs {
  DesignOptions design;
  std::string vary, out, events_path, section_path;
  bool down = false;
  long long transient = 200;
  long long impacts = 64;
  long long max_events = 0;
  long long max_periods = 0;  // 0: as simulate (1e5 per requested point, at least 1e8)
  double small_angle_limit = ClassifyOptions{}.small_angle_limit_rad;
  bool quiet = false;
};

// KEY=FROM:TO:STEPS
OrbitVary parse_vary(const std::string& text, bool down) {
  const std::string form = "'" + text + "' is not KEY=FROM:TO:STEPS (e.g. table.gamma=1:2:101)";
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--vary", form);
  OrbitVary v;
  v.key = text.substr(0, eq);
  v.down = down;
  const std::string_view rest = std::string_view(text).substr(eq + 1);
  const auto c1 = rest.find(':');
  const auto c2 = c1 == std::string_view::npos ? c1 : rest.find(':', c1 + 1);
  if (c2 == std::string_view::npos || rest.find(':', c2 + 1) != std::string_view::npos)
    throw InputError("--vary", form);
  auto number = [&](std::string_view s, const char* what) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    double x = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
    if (s.empty() || ec != std::errc() || p != s.data() + s.size() || !std::isfinite(x))
      throw InputError("--vary " + v.key, std::string(what) + " '" + std::string(s) + "' is not a finite number");
    return x;
  };
  v.from = number(rest.substr(0, c1), "FROM");
  v.to = number(rest.substr(c1 + 1, c2 - c1 - 1), "TO");
  std::string_view steps = rest.substr(c2 + 1);
  if (!steps.empty() && steps.front() == '+') steps.remove_prefix(1);
  long long n = 0;
  auto [p, ec] = std::from_chars(steps.data(), steps.data() + steps.size(), n);
  if (steps.empty() || p != steps.data() + steps.size() || (ec != std::errc() && ec != std::errc::result_out_of_range))
    throw InputError("--vary " + v.key, "STEPS '" + std::string(steps) + "' is not an integer");
  if (ec == std::errc::result_out_of_range || n > max_orbit_steps)
    throw InputError("--vary " + v.key, "STEPS " + std::string(steps) + " exceeds the limit " + std::to_string(max_orbit_steps));
  if (n < 1) throw InputError("--vary " + v.key, "STEPS " + std::to_string(n) + " must be at least 1");
  v.steps = n;
  return v;
}

int run_orbit(CLI::App* cmd, const OrbitArgs& a) {
  check_run_options(a.transient, a.impacts, a.max_events, a.max_periods, a.small_angle_limit);
  const Design design = a.design.build(*cmd);
  const OrbitVary vary = parse_vary(a.vary, a.down);
  check_orbit_vary(design, vary);
  OutputFile out(a.out, "--out");
  OutputFile events, section;  // optional: every event, and the whole kept section, of every step
  if (!a.events_path.empty()) events = OutputFile(a.events_path, "--events");
  if (!a.section_path.empty()) section = OutputFile(a.section_path, "--section");
  // Every file starts with what made it; `# vary=KEY ...` names the value column's key.
  const nlohmann::json run{{"transient", a.transient},     {"impacts", a.impacts},
                           {"max_events", a.max_events},   {"max_periods", a.max_periods},
                           {"small_angle_limit", a.small_angle_limit}};
  const std::vector<std::string> vary_line = {"vary=" + vary.key + " from=" + format_double(vary.from) +
                                              " to=" + format_double(vary.to) + " steps=" + std::to_string(vary.steps) +
                                              " direction=" + (vary.down ? "down" : "up")};
  if (events.is_open())
    events.stream() << provenance_comment("orbit events", &design, run, vary_line) << "value," << event_csv_header << "\n";
  if (section.is_open())
    section.stream() << provenance_comment("orbit section", &design, run, vary_line) << "value," << section_csv_header
                     << "\n";
  OrbitEventTap tap;
  if (events.is_open())
    tap = [&events](std::int64_t, const std::string& value, double omega, const Event& ev) {
      events.stream() << value << "," << event_csv_row(ev, omega) << "\n";
    };

  SimulateOptions opt;
  opt.transient = a.transient;
  opt.impacts = a.impacts;
  opt.max_events = a.max_events;
  opt.max_periods = a.max_periods;
  opt.classify.small_angle_limit_rad = a.small_angle_limit;

  Progress progress("orbit", "steps", a.quiet);
  std::ofstream& csv = out.stream();
  csv << provenance_comment("orbit", &design, run, vary_line) << "value,class,period,cycles,phase,velocity,foot\n";
  orbit_diagram(design, vary, opt, [&](const OrbitStep& step) {
    const Classification& c = step.summary.classification;
    const std::string head = step.value_text + "," + to_string(c.motion) + "," + std::to_string(c.period) + "," +
                             std::to_string(c.cycles) + ",";
    int rows = 0;
    if (step.summary.equations.motion != MotionClass::resting)
      for (const SectionPoint& p : step.summary.section) {
        if (p.kind == EventKind::liftoff) continue;  // not a point of the impact map
        csv << head << format_double(p.time.phase) << "," << format_double(p.velocity) << "," << p.foot << "\n";
        ++rows;
      }
    if (rows == 0) csv << head << ",,\n";
    if (section.is_open())
      for (const SectionPoint& p : step.summary.section) section.stream() << step.value_text << "," << section_csv_row(p) << "\n";
    progress.update(step.index + 1, vary.steps, 0, vary.key + " = " + step.value_text + "  " + to_string(c.motion));
    return true;
  }, tap);
  progress.clear();
  if (events.is_open()) events.commit();
  if (section.is_open()) section.commit();
  out.commit();
  return 0;
}

}  // namespace

void add_orbit_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("orbit", "bifurcation (orbit) diagram over one numeric design key, with continuation");
  static OrbitArgs args;
  args.design.add_to(*cmd);
  cmd->add_option("--vary", args.vary, "KEY=FROM:TO:STEPS: STEPS values from FROM to TO inclusive")->required();
  cmd->add_option("--out", args.out, "the CSV file: value,class,period,cycles,phase,velocity,foot")->required();
  cmd->add_flag("--quiet", args.quiet, "no progress on standard error");
  cmd->add_flag("--down", args.down, "walk TO -> FROM instead of FROM -> TO");
  cmd->add_option("--events", args.events_path, "write every event of every step to this CSV file (value first)");
  cmd->add_option("--section", args.section_path,
                  "write the kept section of every step, lift-offs included, to this CSV file (value first)");
  cmd->add_option("--transient", args.transient, "section points discarded at every step")->capture_default_str();
  cmd->add_option("--impacts", args.impacts, "section points kept (and written) at every step")->capture_default_str();
  cmd->add_option("--max-events", args.max_events, "bound on events per step (0: 8 x (transient + impacts) + 1000)")
      ->capture_default_str();
  cmd->add_option("--max-periods", args.max_periods, "bound on simulated drive periods per step (0: 1e5 per requested point, at least 1e8)")->capture_default_str();
  cmd->add_option("--small-angle-limit", args.small_angle_limit,
                  "rad: a heave + pitch step whose |theta| exceeds this anywhere is out_of_model")
      ->capture_default_str();
  cmd->callback([&action, cmd] { action = [cmd] { return run_orbit(cmd, args); }; });
}

}  // namespace gallop::cli
