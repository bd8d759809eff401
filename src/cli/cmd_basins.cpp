// gallop basins: a census of the attractors one design settles on from many release
// states (sweep/basins.hpp), as CSV (one row per release state: its values, the
// attractor id, class, P, K, sticks) and a summary of the attractors (text, or --json).
//
//   gallop basins [DESIGN] [RUN] --grid KEY=FROM:TO:N ... --out FILE.csv
//   gallop basins [DESIGN] [RUN] --samples N --seed S --range KEY=FROM:TO ... --out FILE.csv
//   ... --vary KEY=FROM:TO:STEPS: a census at every step, attractors followed from step
//       to step (follow_basins); the CSV then has one row per step and attractor:
//       value,branch,class,period,cycles,sticks,states,fraction,fraction_stderr,floquet_modulus_max
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "provenance.hpp"
#include "range_text.hpp"
#include "run_flags.hpp"
#include "gallop/design/decimal_text.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/sweep/basins.hpp"
#include "gallop/sweep/sweep.hpp"

namespace gallop::cli {
namespace {

struct BasinArgs {
  DesignOptions design;
  std::vector<std::string> grid, ranges;
  long long samples = 0;
  unsigned long long seed = 1;
  std::string out, vary;
  bool json = false, quiet = false, force = false;
  int threads = 0;
  SimulateOptions run;
};

// --grid KEY=FROM:TO:N and --range KEY=FROM:TO.
ReleaseAxis parse_release_axis(const std::string& option, const std::string& text) {
  const bool grid = option == "--grid";
  const RangeForm form = grid ? RangeForm{"N", 1, max_basin_states, "init.velocity=0.05:0.3:41"}
                              : RangeForm{nullptr, 0, 0, "init.phase=0:6.283185307179586"};
  const RangeText r = parse_range_text(option, text, form);
  ReleaseAxis a;
  a.key = r.key;
  a.from = r.from;
  a.to = r.to;
  if (grid) a.count = r.count;
  return a;
}

std::string number_text(double v) { return std::isnan(v) ? "" : shortest_decimal(v); }

nlohmann::json number_json(double v) {
  if (std::isnan(v)) return nullptr;
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

// The windows the releases' runs used (docs/windows.md): each count's and span's least,
// mean and greatest, and how many of the runs each rule ended.
nlohmann::json window_census_json(const std::vector<WindowReport>& windows) {
  const auto spread = [&windows](auto field) {
    double lo = INFINITY, hi = -INFINITY, sum = 0;
    for (const WindowReport& w : windows) {
      const double v = static_cast<double>(field(w));
      lo = std::fmin(lo, v), hi = std::fmax(hi, v), sum += v;
    }
    if (windows.empty()) return nlohmann::json(nullptr);
    return nlohmann::json{{"min", lo}, {"mean", sum / static_cast<double>(windows.size())}, {"max", hi}};
  };
  nlohmann::json transient_rules = nlohmann::json::object(), kept_rules = nlohmann::json::object();
  for (const WindowReport& w : windows) {
    transient_rules[to_string(w.transient_rule)] = transient_rules.value(to_string(w.transient_rule), 0) + 1;
    kept_rules[to_string(w.kept_rule)] = kept_rules.value(to_string(w.kept_rule), 0) + 1;
  }
  return {{"transient_points", spread([](const WindowReport& w) { return w.transient_points; })},
          {"transient_periods", spread([](const WindowReport& w) { return w.transient_periods; })},
          {"kept_points", spread([](const WindowReport& w) { return w.kept_points; })},
          {"kept_periods", spread([](const WindowReport& w) { return w.kept_periods; })},
          {"transient_rule", transient_rules},
          {"kept_rule", kept_rules}};
}

// The memory this process may use, bytes: the machine's, or less under ulimit -v / -d.
double usable_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  double bytes = pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page)
                                       : std::numeric_limits<double>::infinity();
  for (const int resource : {RLIMIT_AS, RLIMIT_DATA}) {
    rlimit r{};
    if (getrlimit(resource, &r) == 0 && r.rlim_cur != RLIM_INFINITY) bytes = std::min(bytes, static_cast<double>(r.rlim_cur));
  }
  return bytes;
}

// A census must fit in memory with room to spare: its states' signatures are held until grouped.
void check_census_memory(const BasinSpec& spec) {
  const double need = basin_census_bytes(spec), have = usable_memory_bytes();
  if (need <= 0.5 * have) return;
  char text[160];
  std::snprintf(text, sizeof text, "%lld states hold about %.3g GB of attractor signatures, more than half of the "
                "%.3g GB this process may use (the machine's memory, or ulimit)",
                static_cast<long long>(basin_states(spec)), need / 1e9, have / 1e9);
  throw InputError(spec.random ? "--samples" : "--grid", text);
}

// The command line as far as it decides the CSV's bytes: without --threads, --quiet,
// --json and --out (the CSV is the same for any thread count, wherever it is written).
std::string reproducible_command() { return command_line_without({"--threads", "--out"}, {"--quiet", "--json"}); }

// --vary: one census per step, attractors followed along.
int follow(const Design& design, const RunOptions& run, const BasinSpec& spec, const OrbitVary& vary, const BasinArgs& a,
           OutputFile& out, const nlohmann::json& run_json, const std::string& release) {
  Progress progress("basins", "steps", a.quiet);
  std::ostream& csv = out.stream();
  const std::string command = reproducible_command();
  csv << provenance_comment("basins", &design, run_json,
                            {release, "vary=" + vary.key + " from=" + shortest_decimal(vary.from) + " to=" +
                                          shortest_decimal(vary.to) + " steps=" + std::to_string(vary.steps)},
                            &command)
      << "value,branch,class,period,cycles,sticks,states,fraction,fraction_stderr,floquet_modulus_max\n";
  nlohmann::json steps = nlohmann::json::array();
  follow_basins(design, run, spec, vary, a.threads, [&](const BasinStep& step) {
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t k = 0; k < step.census.attractors.size(); ++k) {
      const BasinAttractor& at = step.census.attractors[k];
      const AttractorSignature& s = at.signature;
      csv << step.value_text << "," << step.branch[k] << "," << to_string(s.motion) << "," << s.period << ","
          << s.cycles << "," << (s.sticks ? "true" : "false") << "," << at.count << "," << shortest_decimal(at.fraction)
          << "," << shortest_decimal(at.fraction_stderr) << "," << number_text(at.floquet_modulus_max) << "\n";
      list.push_back({{"branch", step.branch[k]}, {"class", to_string(s.motion)}, {"period", s.period},
                      {"cycles", s.cycles}, {"sticks", s.sticks},
                      {"sticks_per_pattern", s.sticks_per_pattern}, {"resolved_impacts", s.resolved_impacts},
                      {"states", at.count}, {"fraction", at.fraction},
                      {"fraction_stderr", at.fraction_stderr},
                      {"floquet_modulus_max", number_json(at.floquet_modulus_max)}});
    }
    steps.push_back({{"value", step.value_text}, {"attractors", list},
                     {"boundary_share", number_json(step.census.boundary_share)}});
    progress.update(step.index + 1, vary.steps, 0,
                    vary.key + " = " + step.value_text + "  " + std::to_string(step.census.attractors.size()) +
                        " attractors");
  });
  progress.clear();
  out.commit();
  if (a.json) {
    nlohmann::json j{{"vary", vary.key}, {"steps", steps}, {"sampling", spec.random ? "random" : "grid"}};
    j["provenance"] = provenance_json(&design, run_json);
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%lld steps of %s; per step the attractors (branch: class P/K, share of the states):\n",
                static_cast<long long>(vary.steps), vary.key.c_str());
    for (const auto& st : steps) {
      std::printf("  %s =", st["value"].get<std::string>().c_str());
      for (const auto& at : st["attractors"])
        std::printf("  %d: %s %d/%lld %.1f %%", at["branch"].get<int>(), at["class"].get<std::string>().c_str(),
                    at["period"].get<int>(), at["cycles"].get<long long>(), 100 * at["fraction"].get<double>());
      std::printf("\n");
    }
  }
  return 0;
}

int run_basins_command(CLI::App* cmd, const BasinArgs& a) {
  check_run_flags(a.run);
  const bool random = a.samples != 0 || !a.ranges.empty();
  if (random && !a.grid.empty()) throw InputError("--grid", "give either --grid or --samples with --range, not both");
  if (!random && a.grid.empty()) throw InputError("--grid", "give --grid KEY=FROM:TO:N, or --samples N with --range KEY=FROM:TO");
  if (random && a.ranges.empty()) throw InputError("--range", "--samples needs at least one --range KEY=FROM:TO");
  const Design design = a.design.build(*cmd);
  warn_outside_validity(design, analyze(design));

  BasinSpec spec;
  spec.random = random;
  spec.samples = a.samples;
  spec.seed = a.seed;
  for (const std::string& g : a.grid) spec.axes.push_back(parse_release_axis("--grid", g));
  for (const std::string& r : a.ranges) spec.axes.push_back(parse_release_axis("--range", r));
  OrbitVary vary;
  if (a.vary.empty()) {
    validate_basin_spec(design, spec);
  } else {
    vary = parse_orbit_vary("--vary", a.vary, false);
    check_basin_vary(design, spec, vary);  // the spec at the first and last step
  }
  check_census_memory(spec);
  OutputFile out(a.out, "--out", made_by("basins", a.force));

  RunOptions run;
  run.simulate = a.run;
  const nlohmann::json run_json = run_flags_json(a.run);
  std::string release = random ? "release: samples=" + std::to_string(a.samples) + " seed=" + std::to_string(a.seed)
                               : std::string("release: grid");
  for (const ReleaseAxis& x : spec.axes)
    release += " " + x.key + "=" + shortest_decimal(x.from) + ":" + shortest_decimal(x.to) +
               (random ? "" : ":" + std::to_string(x.count));
  if (!a.vary.empty()) return follow(design, run, spec, vary, a, out, run_json, release);

  Progress progress("basins", "states", a.quiet);
  const BasinCensus census = run_basins(design, run, spec, a.threads, [&](const BasinProgress& p) {
    progress.update(p.done, p.total);
  });
  progress.clear();

  // The CSV: what made it (the command without what does not change its bytes), one row
  // per release state.
  const std::string command = reproducible_command();
  std::ostream& csv = out.stream();
  csv << provenance_comment("basins", &design, run_json, {release}, &command) << "index";
  for (const ReleaseAxis& x : spec.axes) csv << "," << x.key;
  csv << ",attractor,class,period,cycles,sticks\n";
  for (std::int64_t i = 0; i < census.states; ++i) {
    const int id = census.attractor[static_cast<std::size_t>(i)];
    const AttractorSignature& s = census.attractors[static_cast<std::size_t>(id)].signature;
    csv << i;
    for (double v : release_values(spec, i)) csv << "," << shortest_decimal(v);
    csv << "," << id << "," << to_string(s.motion) << "," << s.period << "," << s.cycles << ","
        << (s.sticks ? "true" : "false") << "\n";
  }
  out.commit();

  if (a.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const BasinAttractor& at : census.attractors) {
      nlohmann::json section = nlohmann::json::array();
      for (const SectionPoint& p : at.signature.pattern)
        section.push_back({{"phase", p.time.phase}, {"velocity", p.velocity}, {"foot", p.foot}, {"kind", to_string(p.kind)}});
      list.push_back({{"id", at.id},
                      {"class", to_string(at.signature.motion)},
                      {"period", at.signature.period},
                      {"cycles", at.signature.cycles},
                      {"sticks", at.signature.sticks},
                      {"sticks_per_pattern", at.signature.sticks_per_pattern},
                      {"resolved_impacts", at.signature.resolved_impacts},
                      {"states", at.count},
                      {"fraction", at.fraction},
                      {"fraction_stderr", at.fraction_stderr},
                      {"representative", at.representative},
                      {"section", section},
                      {"floquet_modulus_max", number_json(at.floquet_modulus_max)},
                      {"lyapunov", number_json(at.lyapunov)},
                      {"speed_m_s", number_json(at.speed_m_s)},
                      {"speed_stderr_m_s", number_json(at.speed_stderr_m_s)},
                      {"speed_min_m_s", number_json(at.speed_min_m_s)},
                      {"speed_max_m_s", number_json(at.speed_max_m_s)},
                      // against load.force: F times the attractor's mean speed, and its error
                      {"output_power_w", number_json(design.load.force * at.speed_m_s)},
                      {"output_power_stderr_w", number_json(std::fabs(design.load.force) * at.speed_stderr_m_s)}});
    }
    nlohmann::json j{{"states", census.states},
                     {"load_force_n", design.load.force},
                     {"attractors", list},
                     {"boundary_share", number_json(census.boundary_share)},
                     {"sampling", random ? "random" : "grid"},
                     {"window", window_census_json(census.window)}};
    j["provenance"] = provenance_json(&design, run_json);
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("%lld release states, %zu attractors", static_cast<long long>(census.states), census.attractors.size());
  if (!std::isnan(census.boundary_share))
    std::printf(", %.1f %% of the grid on a basin boundary", 100 * census.boundary_share);
  const bool speeds = !std::isnan(census.speed_mean_m_s);
  std::printf("\n  id  class          P/K        sticks  fraction            floquet |mu|max%s\n",
              speeds ? "  speed (m/s, mean +- error over its releases)" : "");
  for (const BasinAttractor& at : census.attractors) {
    const AttractorSignature& s = at.signature;
    const std::string pk = s.motion == MotionClass::periodic ? std::to_string(s.period) + "/" + std::to_string(s.cycles) : "-";
    std::printf("%4d  %-13s  %-9s  %-6s  %6.2f %% +- %5.2f  %-15s", at.id, to_string(s.motion), pk.c_str(),
                s.motion == MotionClass::periodic ? (s.sticks ? "yes" : "no") : "-", 100 * at.fraction,
                100 * at.fraction_stderr, number_text(at.floquet_modulus_max).c_str());
    if (speeds) std::printf("  %.4g +- %.2g", at.speed_m_s, at.speed_stderr_m_s);
    std::printf("\n");
  }
  return 0;
}

}  // namespace

void add_basins_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("basins", "attractors reached from many release states, and their basins' shares");
  static BasinArgs args;
  args.design.add_to(*cmd);
  cmd->add_option("--grid", args.grid,
                  "KEY=FROM:TO:N over a release-state key, both ends included (repeatable; the first varies slowest); "
                  "init.phase over one whole period, FROM:FROM+2pi, gives N distinct phases 2 pi / N apart");
  cmd->add_option("--samples", args.samples, "N release states drawn uniformly in the --range box")
      ->transform(integer_in(1, max_basin_states));
  cmd->add_option("--seed", args.seed, "seed of the random release states (as a study's seed: 0 .. 2^63 - 1)")
      ->transform(integer_in(0, std::numeric_limits<std::int64_t>::max()))
      ->capture_default_str();
  cmd->add_option("--range", args.ranges, "KEY=FROM:TO: a side of the random box (repeatable)");
  cmd->add_option("--out", args.out, "the CSV file: one row per release state with its attractor")->required();
  cmd->add_flag("--json", args.json, "the attractors as JSON on standard output");
  cmd->add_option("--vary", args.vary,
                  "KEY=FROM:TO:STEPS: a census at every step of a design key, attractors followed along");
  cmd->add_flag("--quiet", args.quiet, "no progress on standard error");
  add_threads_option(*cmd, args.threads);
  add_force_flag(*cmd, args.force);
  add_run_flags(*cmd, args.run, "the simulation of every release state");
  cmd->callback([&action, cmd] { action = [cmd] { return run_basins_command(cmd, args); }; });
}

}  // namespace gallop::cli
