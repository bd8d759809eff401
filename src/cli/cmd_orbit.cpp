// gallop orbit: a bifurcation (orbit) diagram over one numeric design key, with state
// continuation from step to step (orbit_diagram.hpp), written as CSV
// `value,class,period,cycles,phase,velocity,foot`: one row per kept section point, one
// row with the last three fields empty for a step without any (resting, or a run that
// kept nothing). An out_of_model step (P = K = 0) still lists its kept points: they are
// the small-angle equations' section, not a crawler's.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "provenance.hpp"
#include "range_text.hpp"
#include "run_flags.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/analysis/orbit_diagram.hpp"

namespace gallop::cli {
namespace {

struct OrbitArgs {
  DesignOptions design;
  std::string vary, out, events_path, section_path;
  bool down = false;
  // The adaptive window by default; a fixed one keeps 64 points unless --impacts says.
  SimulateOptions run = [] {
    SimulateOptions r;
    r.fixed_impacts = 64;
    return r;
  }();
  bool quiet = false, force = false;
};

int run_orbit(CLI::App* cmd, const OrbitArgs& a) {
  check_run_flags(a.run);
  const Design design = a.design.build(*cmd);
  warn_outside_validity(design, analyze(design));
  const OrbitVary vary = parse_orbit_vary("--vary", a.vary, a.down);
  check_orbit_vary(design, vary);
  OutputFile out(a.out, "--out", made_by("orbit", a.force));
  OutputFile events, section;  // optional: every event, and the whole kept section, of every step
  if (!a.events_path.empty()) events = OutputFile(a.events_path, "--events", made_by("orbit events", a.force));
  if (!a.section_path.empty()) section = OutputFile(a.section_path, "--section", made_by("orbit section", a.force));
  // Every file starts with what made it; `# vary=KEY ...` names the value column's key.
  const nlohmann::json run = run_flags_json(a.run);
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

  Progress progress("orbit", "steps", a.quiet);
  std::ostream& csv = out.stream();
  csv << provenance_comment("orbit", &design, run, vary_line) << "value,class,period,cycles,phase,velocity,foot\n";
  orbit_diagram(design, vary, a.run, [&](const OrbitStep& step) {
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
  add_force_flag(*cmd, args.force);
  add_run_flags(*cmd, args.run, "the simulation at every step");
  cmd->callback([&action, cmd] { action = [cmd] { return run_orbit(cmd, args); }; });
}

}  // namespace gallop::cli
