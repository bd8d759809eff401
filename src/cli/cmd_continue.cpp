// gallop continue: pseudo-arclength continuation of a periodic orbit over one numeric
// design key (continuation.hpp), through folds, along stable and unstable parts, with its
// special points located (fold, flip, Neimark-Sacker, grazing, sticking) and, with
// --switch DEPTH, the period-doubled branches followed from each flip.
//
// The start: the periodic orbit at KEY = FROM, found by simulating the design there
// (RUN options) and refining its last impact by Newton; with --orbit P/K the orbit of P
// impacts over K drive periods, from the simulated one if it is that, else from a scan of
// impact phases (64 per foot, velocity g pi K / (omega P)), the stable one first; with
// --guess FOOT:PHASE:VELOCITY[:PITCH:PITCH_RATE] too, Newton from that section point only
// (orbits no scan reaches: the crawler's alternating two-foot gaits,
// results/continuation/README.md).
//
// --out: `#` provenance lines, then one row per branch point
//   value,phase,velocity,pitch,pitch_rate,P,K,mult_re_0,mult_im_0,...,stable,special,branch,foot
//   [,phase_1,velocity_1,pitch_1,pitch_rate_1,foot_1,...,foot_{Pmax-1}]
// value the key's value; (phase in [0, 2 pi), velocity Y' just after the impact, pitch,
// pitch_rate) the orbit's first section point (periodic_orbit.hpp; pitch columns 0
// heave-only); P impacts over K periods; the multipliers, largest modulus first (2
// heave-only, 4 with pitch); stable true when every |mu| < 1; special empty or fold, flip,
// neimark_sacker, grazing, sticking; branch the index of the branch (0 the start's, then
// the doubled ones in the order they were started), foot the section's foot. Then the
// orbit's other section points in order, the state just after its k-th impact after the
// first (phase_k in [0, 2 pi), velocity_k, pitch_k, pitch_rate_k, foot_k the foot struck),
// for k = 1 .. Pmax - 1, Pmax the largest P in the file (none when every P is 1); empty
// where k >= the row's P.
// --section FILE: every impact of each branch point's orbit, one row each
//   point,branch,value,impact,phase,velocity,pitch,pitch_rate,foot
// (point the row of --out, impact 0 its section point, then the orbit's next P - 1).
// --json: one object on standard output (docs/architecture.md's `continue --json`).
//
// --vary2 KEY2=FROM:TO --follow fold|flip|grazing: the branch over KEY is continued at
// KEY2 = FROM (the start orbit simulated there), its first fold, flip or grazing is
// followed in the (KEY, KEY2) plane (special_point_curve.hpp), and --out gets the curve
// instead of the branch:
//   value,value2,phase,velocity,pitch,pitch_rate,P,K,mult_re_0,mult_im_0,...
#include <algorithm>
#include <charconv>
#include <deque>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <tuple>
#include <string>
#include <string_view>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "provenance.hpp"
#include "range_text.hpp"
#include "run_flags.hpp"
#include "gallop/analysis/continuation.hpp"
#include "gallop/analysis/orbit_diagram.hpp"
#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/analysis/special_point_curve.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/sweep/basin_spec.hpp"

namespace gallop::cli {
namespace {

struct ContinueArgs {
  DesignOptions design;
  std::string vary, out, orbit, vary2, follow, section, guess;
  bool json = false, quiet = false, force = false;
  int switch_depth = 0;
  long long max_steps = 1000;
  double step = ContinuationOptions{}.step;
  SimulateOptions run = run_defaults_with_impacts(64);  // the simulation at FROM
};

struct Range {
  std::string key;
  double from = 0, to = 0;
};

// KEY=FROM:TO, a numeric design key, FROM != TO, both ends valid designs.
Range parse_range(const std::string& option, const std::string& text, const Design& design) {
  const RangeText t = parse_range_text(option, text, RangeForm{nullptr, 0, 0, "table.gamma=1.2:1.8"});
  Range r{t.key, t.from, t.to};
  const std::string culprit = option + " " + r.key;
  if (!is_design_key(r.key)) throw InputError(culprit, "unknown design key (gallop params lists them)");
  (void)get_key(design, r.key);  // a list element the design lacks (feet.positions[2]) says so
  if (!is_numeric_key(r.key, design)) throw InputError(culprit, "is not a numeric key: continuation varies one number");
  // As basins refuses them: a release key moves only the start simulation's release, not the orbit.
  if (is_release_key(r.key))
    throw InputError(culprit, "is a release-state key: it moves only where the start simulation is released, not "
                              "the orbit; vary a design key");
  if (r.from == r.to) throw InputError(culprit, "FROM = TO: the interval is empty");
  check_vary_interval(design, r.key, r.from, r.to);  // both ends' designs, their derived quantities too
  return r;
}

// P/K
std::pair<int, long long> parse_orbit(const std::string& text) {
  const auto slash = text.find('/');
  int p = 0;
  long long k = 0;
  bool ok = slash != std::string::npos;
  if (ok) {
    auto [a, ea] = std::from_chars(text.data(), text.data() + slash, p);
    auto [b, eb] = std::from_chars(text.data() + slash + 1, text.data() + text.size(), k);
    ok = ea == std::errc() && a == text.data() + slash && eb == std::errc() && b == text.data() + text.size();
  }
  if (!ok) throw InputError("--orbit", "'" + text + "' is not P/K (impacts / drive periods, e.g. 1/1)");
  if (p < 1 || p > 64 || k < 1 || k > 1'000'000'000LL)
    throw InputError("--orbit", "'" + text + "': P must be in [1, 64] and K in [1, 1e9]");
  return {p, k};
}

// --guess FOOT:PHASE:VELOCITY[:PITCH:PITCH_RATE]: a section point of foot FOOT (phase rad,
// Y' m/s just after its impact; theta rad, theta' rad/s with pitch) Newton starts from.
struct Guess {
  int foot = 0;
  SectionState z;
};
Guess parse_guess(const std::string& text) {
  const std::string form = "'" + text + "' is not FOOT:PHASE:VELOCITY[:PITCH:PITCH_RATE]";
  std::vector<std::string_view> parts;
  std::string_view rest(text);
  for (;;) {
    const auto c = rest.find(':');
    parts.push_back(rest.substr(0, c));
    if (c == std::string_view::npos) break;
    rest.remove_prefix(c + 1);
  }
  if (parts.size() != 3 && parts.size() != 5) throw InputError("--guess", form);
  Guess g;
  const double foot = parse_finite(parts[0], "--guess", "FOOT");
  if (!(foot == 0 || foot == 1)) throw InputError("--guess", form + ": FOOT is 0 or 1");
  g.foot = static_cast<int>(foot);
  g.z.phase = parse_finite(parts[1], "--guess", "PHASE");
  g.z.velocity = parse_finite(parts[2], "--guess", "VELOCITY");
  if (parts.size() == 5) {
    g.z.pitch = parse_finite(parts[3], "--guess", "PITCH");
    g.z.pitch_rate = parse_finite(parts[4], "--guess", "PITCH_RATE");
  }
  return g;
}

Design design_at(const Design& base, const std::string& key, double value) {
  Design d = base;
  set_key(d, key, format_double(value));
  validate(d);
  return d;
}

// The orbit to start from at KEY = FROM (see the top of the file).
PeriodicOrbit start_orbit(const ContinueArgs& a, const Design& d0, const Range& vary) {
  const BeamResponse beam = analyze(d0);
  const RigidEngine engine = make_rigid_engine(d0, beam);
  const TangentModel model = engine.linearisation();
  if (!a.guess.empty()) {
    // Newton from the given section point only: no simulation, no scan.
    const auto [want_p, want_k] = parse_orbit(a.orbit);
    const Guess g = parse_guess(a.guess);
    if (g.foot >= model.feet()) throw InputError("--guess", "FOOT " + std::to_string(g.foot) + ": the design has " +
                                                                std::to_string(model.feet()) + " foot/feet");
    const PeriodicOrbit o = solve_periodic_orbit(engine, model, g.foot, g.z, want_p, want_k);
    if (o.converged) return o;
    throw InputError("--guess", "Newton from " + a.guess + " does not converge on a " + a.orbit + " orbit at " +
                                    vary.key + " = " + format_double(vary.from) + " (" + o.failure + ")");
  }
  // The free impacts of the run's last stretch (every foot free): where Newton starts.
  std::deque<Event> recent;
  const SimulationSummary sum = simulate(d0, beam, a.run, [&recent](const Event& ev) {
    if (ev.kind == EventKind::impact && ev.state.contact[0] == FootContact::free &&
        ev.state.contact[1] == FootContact::free) {
      recent.push_back(ev);
      if (recent.size() > 64) recent.pop_front();
    }
  });
  const Classification& c = sum.equations;
  int want_p = 0;
  long long want_k = 0;
  if (!a.orbit.empty()) std::tie(want_p, want_k) = parse_orbit(a.orbit);
  const std::string at = vary.key + " = " + format_double(vary.from);
  if (c.motion == MotionClass::periodic && (a.orbit.empty() || (c.period == want_p && c.cycles == want_k)) &&
      !recent.empty()) {
    // The last impact first; on an orbit that chatters into sticking that one (the last
    // before the accumulation) may not survive a perturbation, so then the orbit's other
    // impacts, the fastest rebound first (the first after its lift-off).
    // The return map counts Newton impacts, the classifier section points (a sticking
    // orbit's stick or lift-off among them): P for Newton is the impacts of the last K periods.
    const Event& end = recent.back();
    int impacts = 0;
    for (auto it = recent.rbegin(); it != recent.rend(); ++it) {
      const double back = 2 * std::numbers::pi * static_cast<double>(end.time.cycle - it->time.cycle) +
                          (end.time.phase - it->time.phase);
      if (back > 2 * std::numbers::pi * static_cast<double>(c.cycles) - 1e-9) break;
      ++impacts;
    }
    const int newton_p = c.sticks && impacts > 0 ? impacts : c.period;
    std::vector<Event> tries{recent.back()};
    std::vector<Event> rest(recent.size() > static_cast<std::size_t>(newton_p) ? recent.end() - newton_p
                                                                                : recent.begin(),
                            recent.end() - 1);
    std::stable_sort(rest.begin(), rest.end(), [](const Event& x, const Event& y) {
      return std::fabs(x.state.body.velocity) > std::fabs(y.state.body.velocity);
    });
    tries.insert(tries.end(), rest.begin(), rest.end());
    for (const Event& ev : tries) {
      SectionState guess;
      guess.phase = ev.time.phase;
      guess.velocity = ev.state.body.velocity;
      guess.pitch = ev.state.body.pitch;
      guess.pitch_rate = ev.state.body.pitch_rate;
      const PeriodicOrbit o = solve_periodic_orbit(engine, model, ev.foot, guess, newton_p, c.cycles);
      if (o.converged) return o;
    }
    if (a.orbit.empty())
      throw InputError("--vary " + vary.key, "Newton does not converge on the periodic orbit simulated at " + at +
                                                 ": give --orbit P/K");
  }
  if (a.orbit.empty())
    throw InputError("--vary " + vary.key, "the motion simulated at " + at + " is " + to_string(c.motion) +
                                               ", not periodic: give --orbit P/K");
  // A scan of impact phases for the P/K orbit; a stable one first.
  const PeriodicOrbit found = scan_periodic_orbit(engine, model, want_p, want_k);
  if (found.converged) return found;
  throw InputError("--orbit", "no " + a.orbit + " orbit found at " + at);
}

nlohmann::json complex_list(const std::vector<std::complex<double>>& mu) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& m : mu) j.push_back({m.real(), m.imag()});
  return j;
}

// The arclength controls the command sets: --vary's interval, --max-steps and --step.
ArclengthOptions arclength_controls(const ContinueArgs& a, const Range& vary) {
  return ArclengthOptions{.from = vary.from, .to = vary.to, .max_steps = a.max_steps, .step = a.step};
}

// Provenance's `run`: the RUN options and continuation's own.
nlohmann::json provenance_run(const ContinueArgs& a) {
  nlohmann::json j = run_flags_json(a.run);
  j.update({{"max_steps", a.max_steps}, {"step", a.step}, {"switch", a.switch_depth}, {"orbit", a.orbit},
            {"follow", a.follow}, {"guess", a.guess}});
  return j;
}

nlohmann::json bifurcations_json(const ContinuationResult& r) {
  nlohmann::json bif = nlohmann::json::array();
  for (const Bifurcation& b : r.bifurcations) {
    const BranchPoint& p = r.points[b.point];
    bif.push_back({{"type", to_string(b.type)},
                   {"value", b.value},
                   {"branch", b.branch},
                   {"period", b.impacts},
                   {"cycles", b.cycles},
                   {"phase", p.z.phase},
                   {"velocity", p.z.velocity},
                   {"multipliers", complex_list(p.multipliers)}});
  }
  return bif;
}

// --vary2 / --follow: the curve of the first `follow` point of branch 0 of `r` (found at
// KEY2 = FROM2) in the (KEY, KEY2) plane.
int write_curve(const ContinueArgs& a, const Design& design, const Range& vary, const Range& vary2,
                SpecialPoint follow, const ContinuationResult& r) {
  const BranchPoint* start = nullptr;
  for (const BranchPoint& p : r.points)
    if (p.branch == 0 && p.special == follow) {
      start = &p;
      break;
    }
  if (!start)
    throw InputError("--follow", std::string("no ") + to_string(follow) + " on the branch over " + vary.key + " from " +
                                     format_double(vary.from) + " to " + format_double(vary.to) + " at " + vary2.key +
                                     " = " + format_double(vary2.from));
  CurveOptions o;
  static_cast<ArclengthOptions&>(o) = arclength_controls(a, vary);
  o.from2 = vary2.from;
  o.to2 = vary2.to;
  const std::string key = vary.key, key2 = vary2.key;
  const EngineFamily2<RigidEngine> family = [&design, key, key2](double value, double value2) {
    const Design d = design_at(design_at(design, key2, value2), key, value);
    return make_rigid_engine(d, analyze(d));
  };
  Progress progress("continue", "curve points", a.quiet);
  o.on_point = [&progress, &o](std::size_t points) {
    progress.update(static_cast<std::int64_t>(points), o.max_steps);
  };
  const SpecialPointCurve c = follow_special_point(family, *start, vary2.from, o);
  progress.clear();

  OutputFile out(a.out, "--out", made_by("continue", a.force));
  const nlohmann::json run = provenance_run(a);
  const std::vector<std::string> vary_line = {"vary=" + key + " from=" + format_double(vary.from) + " to=" +
                                              format_double(vary.to) + " vary2=" + key2 + " from=" +
                                              format_double(vary2.from) + " to=" + format_double(vary2.to) +
                                              " follow=" + a.follow};
  std::ostream& csv = out.stream();
  csv << provenance_comment("continue", &design, run, vary_line) << "value,value2,phase,velocity,pitch,pitch_rate,P,K";
  const std::size_t dim = start->multipliers.size();
  for (std::size_t i = 0; i < dim; ++i) csv << ",mult_re_" << i << ",mult_im_" << i;
  csv << "\n";
  for (const CurvePoint& p : c.points) {
    csv << format_double(p.value) << "," << format_double(p.value2) << "," << format_double(p.z.phase) << ","
        << format_double(p.z.velocity) << "," << format_double(p.z.pitch) << "," << format_double(p.z.pitch_rate)
        << "," << p.impacts << "," << p.cycles;
    for (std::size_t i = 0; i < dim; ++i)
      csv << "," << format_double(i < p.multipliers.size() ? p.multipliers[i].real() : 0) << ","
          << format_double(i < p.multipliers.size() ? p.multipliers[i].imag() : 0);
    csv << "\n";
  }
  out.commit();
  if (a.json) {
    nlohmann::json j{{"key", key},
                     {"key2", key2},
                     {"follow", a.follow},
                     {"points", c.points.size()},
                     {"end", c.end},
                     {"start", {{"value", start->value}, {"value2", vary2.from}}},
                     {"bifurcations", bifurcations_json(r)},
                     {"provenance", provenance_json(&design, run)}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("%s curve over (%s, %s) from (%.12g, %s): %zu points, ends: %s\n", a.follow.c_str(), key.c_str(),
              key2.c_str(), start->value, format_double(vary2.from).c_str(), c.points.size(), c.end.c_str());
  return 0;
}

// The options continue checks before it reads the design.
void check_continue_args(const ContinueArgs& a) {
  check_run_flags(a.run);
  check_count("--max-steps", a.max_steps, 10'000'000);
  if (a.max_steps < 2) throw InputError("--max-steps", "must be at least 2");
  if (!(a.step > 0 && a.step <= 1)) throw InputError("--step", "must be in (0, 1] (scaled arclength)");
  if (a.switch_depth < 0 || a.switch_depth > 12) throw InputError("--switch", "DEPTH must be in [0, 12]");
  if (!a.orbit.empty()) parse_orbit(a.orbit);
  if (!a.guess.empty()) {
    if (a.orbit.empty()) throw InputError("--guess", "needs --orbit P/K (the orbit Newton looks for)");
    parse_guess(a.guess);
  }
}

// --vary2 and --follow (two parameters: the special point found on the branch at
// KEY2 = FROM2, then its curve): the point followed, none without them.
SpecialPoint parse_follow(const ContinueArgs& a, const Design& design, const Range& vary, std::optional<Range>& vary2) {
  if (a.vary2.empty() != a.follow.empty())
    throw InputError(a.vary2.empty() ? "--follow" : "--vary2", "--vary2 KEY2=FROM:TO and --follow go together");
  if (a.vary2.empty()) return SpecialPoint::none;
  SpecialPoint follow = SpecialPoint::none;
  if (a.follow == "fold") follow = SpecialPoint::fold;
  else if (a.follow == "flip") follow = SpecialPoint::flip;
  else if (a.follow == "grazing") follow = SpecialPoint::grazing;
  else
    throw InputError("--follow", "'" + a.follow + "' is not fold, flip or grazing");
  vary2 = parse_range("--vary2", a.vary2, design);
  if (vary2->key == vary.key) throw InputError("--vary2 " + vary2->key, "is the key --vary varies already");
  if (a.switch_depth > 0) throw InputError("--switch", "branch switching and --vary2 do not combine");
  return follow;
}

// The outputs are refused before any work (the rule of check_replace: a file another
// kind of run made is replaced only with --force).
void refuse_foreign_out(const ContinueArgs& a) {
  check_replace(resolve_output(a.out, "--out " + a.out), "--out " + a.out, made_by("continue", a.force));
  if (!a.section.empty())
    check_replace(resolve_output(a.section, "--section " + a.section), "--section " + a.section,
                  made_by("continue section", a.force));
}

// The branches from `start` over vary.key on `base`, with progress.
ContinuationResult continue_branches(const ContinueArgs& a, const Design& base, const Range& vary,
                                     const PeriodicOrbit& start) {
  ContinuationOptions o;
  static_cast<ArclengthOptions&>(o) = arclength_controls(a, vary);
  o.switch_depth = a.switch_depth;
  const std::string key = vary.key;
  const EngineFamily<RigidEngine> family = [&base, key](double value) {
    const Design d = design_at(base, key, value);
    return make_rigid_engine(d, analyze(d));
  };
  // Progress: the points so far against the bound, max-steps per branch found so far.
  Progress progress("continue", "branch points", a.quiet);
  o.on_point = [&progress, &o](std::size_t points, std::size_t branches) {
    progress.update(static_cast<std::int64_t>(points), o.max_steps * static_cast<std::int64_t>(branches));
  };
  const ContinuationResult r = continue_orbit(family, start, vary.from, o);
  progress.clear();
  return r;
}

// --out (one row per branch point) and --section (every impact of every point's orbit).
void write_branches(const ContinueArgs& a, const Design& design, const Range& vary, const ContinuationResult& r) {
  OutputFile out(a.out, "--out", made_by("continue", a.force));
  OutputFile section;
  if (!a.section.empty()) section = OutputFile(a.section, "--section", made_by("continue section", a.force));
  const nlohmann::json run = provenance_run(a);
  const std::vector<std::string> vary_line = {"vary=" + vary.key + " from=" + format_double(vary.from) +
                                              " to=" + format_double(vary.to)};
  std::ostream& csv = out.stream();
  csv << provenance_comment("continue", &design, run, vary_line) << "value,phase,velocity,pitch,pitch_rate,P,K";
  const std::size_t dim = r.points.empty() ? 0 : r.points.front().multipliers.size();
  for (std::size_t i = 0; i < dim; ++i) csv << ",mult_re_" << i << ",mult_im_" << i;
  csv << ",stable,special,branch,foot";
  // The orbit's further section points, 1 .. P - 1 of the largest P in the file.
  int max_p = 1;
  for (const BranchPoint& p : r.points) max_p = std::max(max_p, p.impacts);
  for (int k = 1; k < max_p; ++k)
    csv << ",phase_" << k << ",velocity_" << k << ",pitch_" << k << ",pitch_rate_" << k << ",foot_" << k;
  csv << "\n";
  for (const BranchPoint& p : r.points) {
    csv << format_double(p.value) << "," << format_double(p.z.phase) << "," << format_double(p.z.velocity) << ","
        << format_double(p.z.pitch) << "," << format_double(p.z.pitch_rate) << "," << p.impacts << "," << p.cycles;
    for (std::size_t i = 0; i < dim; ++i)
      csv << "," << format_double(i < p.multipliers.size() ? p.multipliers[i].real() : 0) << ","
          << format_double(i < p.multipliers.size() ? p.multipliers[i].imag() : 0);
    csv << "," << (p.stable ? "true" : "false") << "," << to_string(p.special) << "," << p.branch << "," << p.foot;
    for (int k = 1; k < max_p; ++k) {
      const std::size_t i = static_cast<std::size_t>(k);
      if (k < p.impacts && i < p.orbit.size()) {
        const OrbitImpact& o = p.orbit[i];
        csv << "," << format_double(o.z.phase) << "," << format_double(o.z.velocity) << "," << format_double(o.z.pitch)
            << "," << format_double(o.z.pitch_rate) << "," << o.foot;
      } else {
        csv << ",,,,,";
      }
    }
    csv << "\n";
  }
  if (section.is_open()) {
    std::ostream& sec = section.stream();
    sec << provenance_comment("continue section", &design, run, vary_line)
        << "point,branch,value,impact,phase,velocity,pitch,pitch_rate,foot\n";
    for (std::size_t i = 0; i < r.points.size(); ++i) {
      const BranchPoint& p = r.points[i];
      for (std::size_t k = 0; k < p.orbit.size(); ++k) {
        const OrbitImpact& o = p.orbit[k];
        sec << i << "," << p.branch << "," << format_double(p.value) << "," << k << "," << format_double(o.z.phase) << ","
            << format_double(o.z.velocity) << "," << format_double(o.z.pitch) << "," << format_double(o.z.pitch_rate)
            << "," << o.foot << "\n";
      }
    }
    section.commit();
  }
  out.commit();
}

// --json, or the text summary: the branches, bifurcations and the Feigenbaum ratio.
int report_branches(const ContinueArgs& a, const Design& design, const Range& vary, const PeriodicOrbit& start,
                    const ContinuationResult& r) {
  const nlohmann::json run = provenance_run(a);
  const nlohmann::json bif = bifurcations_json(r);
  nlohmann::json branches = nlohmann::json::array();
  for (const Branch& b : r.branches)
    branches.push_back({{"parent", b.parent}, {"period", b.impacts}, {"cycles", b.cycles}, {"points", b.count},
                        {"end", b.end}});
  if (a.json) {
    nlohmann::json j{{"key", vary.key},
                     {"from", vary.from},
                     {"to", vary.to},
                     {"points", r.points.size()},
                     {"bifurcations", bif},
                     {"branches", branches},
                     {"start", {{"period", start.impacts}, {"cycles", start.cycles}, {"foot", start.foot},
                                {"phase", start.z.phase}, {"velocity", start.z.velocity},
                                {"stable", start.max_modulus < 1}}},
                     {"cascade", r.cascade},
                     {"feigenbaum_ratio", std::isfinite(r.feigenbaum_ratio) ? nlohmann::json(r.feigenbaum_ratio)
                                                                            : nlohmann::json(nullptr)},
                     {"provenance", provenance_json(&design, run)}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("continuation of the %d/%lld orbit over %s from %s to %s: %zu points on %zu branch%s\n", start.impacts,
              static_cast<long long>(start.cycles), vary.key.c_str(), format_double(vary.from).c_str(),
              format_double(vary.to).c_str(), r.points.size(), r.branches.size(), r.branches.size() == 1 ? "" : "es");
  for (std::size_t i = 0; i < r.branches.size(); ++i)
    std::printf("  branch %zu: P/K = %d/%lld, %zu points, ends: %s\n", i, r.branches[i].impacts,
                static_cast<long long>(r.branches[i].cycles), r.branches[i].count, r.branches[i].end.c_str());
  for (const Bifurcation& b : r.bifurcations)
    std::printf("  %-15s %s = %.12g  (branch %d, P/K = %d/%lld)\n", to_string(b.type), vary.key.c_str(), b.value,
                b.branch, b.impacts, static_cast<long long>(b.cycles));
  if (std::isfinite(r.feigenbaum_ratio))
    std::printf("  Feigenbaum ratio of the last three flips: %.6g (4.669 in the limit)\n", r.feigenbaum_ratio);
  return 0;
}

int run_continue(CLI::App* cmd, const ContinueArgs& a) {
  check_continue_args(a);
  const Design design = a.design.build(*cmd);
  if (design.contact.model != ContactModel::rigid)
    throw InputError("contact.model", "continuation needs the rigid engine (its linearisation)");
  const Range vary = parse_range("--vary", a.vary, design);
  std::optional<Range> vary2;
  const SpecialPoint follow = parse_follow(a, design, vary, vary2);
  const Design base = vary2 ? design_at(design, vary2->key, vary2->from) : design;
  refuse_foreign_out(a);
  const PeriodicOrbit start = start_orbit(a, design_at(base, vary.key, vary.from), vary);
  const ContinuationResult r = continue_branches(a, base, vary, start);
  if (vary2) return write_curve(a, design, vary, *vary2, follow, r);
  write_branches(a, design, vary, r);
  return report_branches(a, design, vary, start, r);
}

}  // namespace

void add_continue_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("continue", "pseudo-arclength continuation of a periodic orbit over one numeric key");
  static ContinueArgs args;
  args.design.add_to(*cmd);
  cmd->add_option("--vary", args.vary, "KEY=FROM:TO: the numeric design key and its interval")->required();
  cmd->add_option("--out", args.out,
                  "the branch CSV: value,phase,velocity,pitch,pitch_rate,P,K,mult_re_i,mult_im_i...,stable,special,branch,foot"
                  "[,phase_k,velocity_k,pitch_k,pitch_rate_k,foot_k for the orbit's section points k = 1 .. P - 1]")
      ->required();
  cmd->add_flag("--json", args.json, "one JSON object on standard output (bifurcations, points, branches)");
  cmd->add_option("--orbit", args.orbit, "P/K: start from the orbit of P impacts over K drive periods at FROM");
  cmd->add_option("--guess", args.guess,
                  "FOOT:PHASE:VELOCITY[:PITCH:PITCH_RATE]: with --orbit, Newton from this section point of FOOT at FROM "
                  "(phase rad, velocities just after its impact) instead of a simulation or a scan");
  cmd->add_option("--switch", args.switch_depth, "at each flip follow the doubled branch, recursively to DEPTH")
      ->transform(integer_in(0, 12))
      ->capture_default_str();
  cmd->add_option("--max-steps", args.max_steps, "points per branch")
      ->transform(integer_in(2, 10'000'000))
      ->capture_default_str();
  cmd->add_option("--step", args.step, "first step, scaled arclength (phase rad, velocity / speed scale, KEY / |TO - FROM|)")
      ->capture_default_str();
  cmd->add_option("--section", args.section,
                  "every impact of every branch point's orbit: point,branch,value,impact,phase,velocity,pitch,pitch_rate,foot");
  cmd->add_option("--vary2", args.vary2,
                  "KEY2=FROM:TO: follow the --follow point of the branch found at KEY2 = FROM in the (KEY, KEY2) plane");
  cmd->add_option("--follow", args.follow, "fold | flip | grazing: the special point --vary2 follows");
  add_force_flag(*cmd, args.force);
  cmd->add_flag("--quiet", args.quiet, "no progress on standard error");
  add_run_flags(*cmd, args.run, "the simulation at FROM that finds the start orbit");
  cmd->callback([&action, cmd] { action = [cmd] { return run_continue(cmd, args); }; });
}

}  // namespace gallop::cli
