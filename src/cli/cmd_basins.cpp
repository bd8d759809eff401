// gallop basins: a census of the attractors one design settles on from many release
// states (sweep/basins.hpp), as CSV (one row per release state: its values, the
// attractor id, class, P, K, sticks) and a summary of the attractors (text, or --json).
//
//   gallop basins [DESIGN] [RUN] --grid KEY=FROM:TO:N ... --out FILE.csv
//   gallop basins [DESIGN] [RUN] --samples N --seed S --range KEY=FROM:TO ... --out FILE.csv
//   ... --vary KEY=FROM:TO:STEPS: a census at every step, attractors followed from step
//       to step (follow_basins); the CSV then has one row per step and attractor:
//       value,branch,class,period,cycles,sticks,states,fraction,fraction_stderr,floquet_modulus_max
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <string_view>

#include "cli_common.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "provenance.hpp"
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
  bool json = false, quiet = false;
  int threads = 0;
  long long transient = 200;
  long long impacts = 200;
  long long max_events = 0;
  long long max_periods = 0;
  double small_angle_limit = ClassifyOptions{}.small_angle_limit_rad;
};

double parse_number(std::string_view s, const std::string& option, const char* what) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double x = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size() || !std::isfinite(x))
    throw InputError(option, std::string(what) + " '" + std::string(s) + "' is not a finite number");
  return x;
}

// KEY=FROM:TO:N (grid) or KEY=FROM:TO (range).
ReleaseAxis parse_axis(const std::string& text, const std::string& option, bool with_count) {
  const std::string form = "'" + text + "' is not " + (with_count ? "KEY=FROM:TO:N" : "KEY=FROM:TO") +
                           (with_count ? " (e.g. init.velocity=0.05:0.3:41)" : " (e.g. init.phase=0:6.283185307179586)");
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(option, form);
  ReleaseAxis a;
  a.key = text.substr(0, eq);
  const std::string name = option + " " + a.key;
  const std::string_view rest = std::string_view(text).substr(eq + 1);
  const auto c1 = rest.find(':');
  if (c1 == std::string_view::npos) throw InputError(option, form);
  const auto c2 = rest.find(':', c1 + 1);
  if (with_count != (c2 != std::string_view::npos) || (c2 != std::string_view::npos && rest.find(':', c2 + 1) != std::string_view::npos))
    throw InputError(option, form);
  a.from = parse_number(rest.substr(0, c1), name, "FROM");
  a.to = parse_number(rest.substr(c1 + 1, with_count ? c2 - c1 - 1 : std::string_view::npos), name, "TO");
  if (with_count) {
    std::string_view n = rest.substr(c2 + 1);
    long long count = 0;
    auto [p, ec] = std::from_chars(n.data(), n.data() + n.size(), count);
    if (n.empty() || p != n.data() + n.size() || ec == std::errc::invalid_argument)
      throw InputError(name, "N '" + std::string(n) + "' is not an integer");
    if (ec == std::errc::result_out_of_range || count > max_basin_states)
      throw InputError(name, "N " + std::string(n) + " exceeds the limit " + std::to_string(max_basin_states));
    a.count = count;
  }
  return a;
}

std::string number_text(double v) { return std::isnan(v) ? "" : shortest_decimal(v); }

nlohmann::json number_json(double v) {
  if (std::isnan(v)) return nullptr;
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

// The command line as far as it decides the CSV's bytes: without --threads, --quiet,
// --json and --out (the CSV is the same for any thread count, wherever it is written).
std::string reproducible_command() { return command_line_without({"--threads", "--out"}, {"--quiet", "--json"}); }

// KEY=FROM:TO:STEPS, as gallop orbit's --vary.
OrbitVary parse_vary_option(const std::string& text) {
  const ReleaseAxis x = parse_axis(text, "--vary", true);
  OrbitVary v;
  v.key = x.key;
  v.from = x.from;
  v.to = x.to;
  v.steps = x.count;
  if (v.steps < 1 || v.steps > max_orbit_steps)
    throw InputError("--vary " + v.key, "STEPS must be in [1, " + std::to_string(max_orbit_steps) + "]");
  return v;
}

// --vary: one census per step, attractors followed along.
int follow(const Design& design, const RunOptions& run, const BasinSpec& spec, const OrbitVary& vary, const BasinArgs& a,
           OutputFile& out, const nlohmann::json& run_json, const std::string& release) {
  Progress progress("basins", "steps", a.quiet);
  std::ofstream& csv = out.stream();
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
                      {"cycles", s.cycles}, {"sticks", s.sticks}, {"states", at.count}, {"fraction", at.fraction},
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
  check_run_options(a.transient, a.impacts, a.max_events, a.max_periods, a.small_angle_limit);
  if (a.threads < 0) throw InputError("--threads", std::to_string(a.threads) + " must be >= 1");
  const bool random = a.samples != 0 || !a.ranges.empty();
  if (random && !a.grid.empty()) throw InputError("--grid", "give either --grid or --samples with --range, not both");
  if (!random && a.grid.empty()) throw InputError("--grid", "give --grid KEY=FROM:TO:N, or --samples N with --range KEY=FROM:TO");
  if (random && a.samples < 1) throw InputError("--samples", std::to_string(a.samples) + " must be at least 1");
  if (random && a.ranges.empty()) throw InputError("--range", "--samples needs at least one --range KEY=FROM:TO");
  const Design design = a.design.build(*cmd);

  BasinSpec spec;
  spec.random = random;
  spec.samples = a.samples;
  spec.seed = a.seed;
  for (const std::string& g : a.grid) spec.axes.push_back(parse_axis(g, "--grid", true));
  for (const std::string& r : a.ranges) spec.axes.push_back(parse_axis(r, "--range", false));
  OrbitVary vary;
  if (a.vary.empty()) {
    validate_basin_spec(design, spec);
  } else {
    vary = parse_vary_option(a.vary);
    check_basin_vary(design, spec, vary);  // the spec at the first and last step
  }
  OutputFile out(a.out, "--out");

  RunOptions run;
  run.simulate.transient = a.transient;
  run.simulate.impacts = a.impacts;
  run.simulate.max_events = a.max_events;
  run.simulate.max_periods = a.max_periods;
  run.simulate.classify.small_angle_limit_rad = a.small_angle_limit;

  const nlohmann::json run_json{{"transient", a.transient},   {"impacts", a.impacts},
                                {"max_events", a.max_events}, {"max_periods", a.max_periods},
                                {"small_angle_limit", a.small_angle_limit}};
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
  std::ofstream& csv = out.stream();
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
                      {"states", at.count},
                      {"fraction", at.fraction},
                      {"fraction_stderr", at.fraction_stderr},
                      {"representative", at.representative},
                      {"section", section},
                      {"floquet_modulus_max", number_json(at.floquet_modulus_max)},
                      {"lyapunov", number_json(at.lyapunov)}});
    }
    nlohmann::json j{{"states", census.states},
                     {"attractors", list},
                     {"boundary_share", number_json(census.boundary_share)},
                     {"sampling", random ? "random" : "grid"}};
    j["provenance"] = provenance_json(&design, run_json);
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("%lld release states, %zu attractors", static_cast<long long>(census.states), census.attractors.size());
  if (!std::isnan(census.boundary_share))
    std::printf(", %.1f %% of the grid on a basin boundary", 100 * census.boundary_share);
  std::printf("\n  id  class          P/K        sticks  fraction            floquet |mu|max\n");
  for (const BasinAttractor& at : census.attractors) {
    const AttractorSignature& s = at.signature;
    const std::string pk = s.motion == MotionClass::periodic ? std::to_string(s.period) + "/" + std::to_string(s.cycles) : "-";
    std::printf("%4d  %-13s  %-9s  %-6s  %6.2f %% +- %5.2f  %s\n", at.id, to_string(s.motion), pk.c_str(),
                s.motion == MotionClass::periodic ? (s.sticks ? "yes" : "no") : "-", 100 * at.fraction,
                100 * at.fraction_stderr, number_text(at.floquet_modulus_max).c_str());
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
  cmd->add_option("--samples", args.samples, "N release states drawn uniformly in the --range box");
  cmd->add_option("--seed", args.seed, "seed of the random release states")->capture_default_str();
  cmd->add_option("--range", args.ranges, "KEY=FROM:TO: a side of the random box (repeatable)");
  cmd->add_option("--out", args.out, "the CSV file: one row per release state with its attractor")->required();
  cmd->add_flag("--json", args.json, "the attractors as JSON on standard output");
  cmd->add_option("--vary", args.vary,
                  "KEY=FROM:TO:STEPS: a census at every step of a design key, attractors followed along");
  cmd->add_flag("--quiet", args.quiet, "no progress on standard error");
  cmd->add_option("--threads", args.threads, "worker threads (0: all cores available)")->capture_default_str();
  cmd->add_option("--transient", args.transient, "section points discarded per release state")->capture_default_str();
  cmd->add_option("--impacts", args.impacts, "section points kept and classified per release state")->capture_default_str();
  cmd->add_option("--max-events", args.max_events, "bound on events per state (0: 8 x (transient + impacts) + 1000)")
      ->capture_default_str();
  cmd->add_option("--max-periods", args.max_periods,
                  "bound on simulated drive periods per state (0: 1e5 per requested point, at least 1e8)")
      ->capture_default_str();
  cmd->add_option("--small-angle-limit", args.small_angle_limit,
                  "rad: a heave + pitch run whose |theta| exceeds this anywhere is out_of_model")
      ->capture_default_str();
  cmd->callback([&action, cmd] { action = [cmd] { return run_basins_command(cmd, args); }; });
}

}  // namespace gallop::cli
