// gallop simulate: one trajectory from init.height / init.velocity, summarised and classified.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <utility>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "cli_stability.hpp"
#include "commands.hpp"
#include "provenance.hpp"
#include "run_flags.hpp"
#include "simulate_json.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/analysis/simulate.hpp"
#include "gallop/sweep/sweep_point.hpp"
#include "gallop/design/design_keys.hpp"

namespace gallop::cli {
namespace {

// What to change when a run is unsettled (UnsettledReason).
std::string unsettled_hint(const SimulationSummary& s) {
  const std::string longest = "no repeat of at most " + std::to_string(s.classification.options.max_period) +
                              " points (a study's [run] max_period) was seen";
  switch (s.classification.unsettled) {
    case UnsettledReason::run_ended: return "a bound ended the run before the kept window filled; raise it";
    case UnsettledReason::few_points: return "too few points kept to see a repeat; raise --impacts";
    case UnsettledReason::contracting: return "still converging onto an orbit, " + longest + "; raise --transient";
    case UnsettledReason::superstable:
      return "a sticking phase in the window collapsed the tangent map, but " + longest + "; raise --impacts";
    case UnsettledReason::slow:
      return "the section's distance to its own repeat decays geometrically (a multiplier near modulus 1) but did "
             "not reach the tolerance by --max-impacts; raise it";
    case UnsettledReason::none: break;
  }
  return "";
}


struct SimulateArgs {
  DesignOptions design;
  SimulateOptions run;
  std::string events_path, section_path;
  bool json = false, force = false;
};

// simulate without --json: the summary as a table.
void print_summary(const Design& design, const BeamResponse& beam, const SimulationSummary& s) {
  const Classification& c = s.classification;
  const Classification& q = s.equations;
  std::printf("class          %s", to_string(c.motion));
  if (c.motion == MotionClass::periodic)
    std::printf(" (P = %d impacts over K = %lld drive periods, %s)", c.period, static_cast<long long>(c.cycles),
                c.sticks ? "a foot sticks on the orbit" : "pure flight and impacts");
  if (c.motion == MotionClass::unsettled) std::printf(" (%s: %s)", unsettled_reason(s).c_str(), unsettled_hint(s).c_str());
  if (c.motion == MotionClass::out_of_model) {
    std::printf(" (the pitch reached %.3g rad, beyond the small-angle bound %.3g rad: not a crawler's motion)",
                s.max_pitch_run_rad, c.options.small_angle_limit_rad);
    std::printf("\nequations      %s", to_string(q.motion));
    if (q.motion == MotionClass::periodic)
      std::printf(", P = %d impacts over K = %lld drive periods", q.period, static_cast<long long>(q.cycles));
    std::printf(": the small-angle equations' motion (lyapunov and floquet below are of it)");
  }
  std::printf("\nimpacts        %lld (+%lld summed in chatter), %lld events, %lld section points kept\n",
              static_cast<long long>(s.impacts), static_cast<long long>(s.chatter_impacts),
              static_cast<long long>(s.events), static_cast<long long>(s.kept));
  const WindowReport& w = s.window;
  std::printf("window         transient %lld points (%.6g drive periods, %s), kept %lld points (%.6g drive periods, "
              "%s)\n",
              static_cast<long long>(w.transient_points), w.transient_periods, to_string(w.transient_rule),
              static_cast<long long>(w.kept_points), w.kept_periods, to_string(w.kept_rule));
  if (c.motion == MotionClass::periodic && c.sticks)
    std::printf("sticking       %d stick%s and %d resolved impact%s per pattern (chatter runs summed: independent "
                "of the solver's chatter count)\n",
                c.sticks_per_pattern, c.sticks_per_pattern == 1 ? "" : "s", c.resolved_impacts,
                c.resolved_impacts == 1 ? "" : "s");
  std::printf("simulated      %.6g s at %.3f kHz (run ended: %s)\n", s.simulated_s, beam.drive_frequency_hz / 1e3,
              to_string(s.end));
  std::printf("max height     %.6g m (kept window, above the resting height on a rigid floor)\n", s.max_height_m);
  if (!s.mean_indentation_m.empty()) {
    std::printf("indentation    ");
    for (size_t i = 0; i < s.mean_indentation_m.size(); ++i) std::printf("foot %zu: %.4g m  ", i, s.mean_indentation_m[i]);
    std::printf("(mean over the kept window)\n");
  }
  if (design.model.pitch)
    std::printf("max pitch      %.6g rad (kept window), %.6g rad (whole run; small-angle bound %.3g rad)\n",
                s.max_pitch_rad, s.max_pitch_run_rad, c.options.small_angle_limit_rad);
  std::printf("contact        ");
  for (size_t i = 0; i < s.contact_fraction.size(); ++i) std::printf("foot %zu: %.4f  ", i, s.contact_fraction[i]);
  std::printf("(fraction of the kept window stuck)\n");
  // Rigid contact: the peak is of the sticking force (an impact is an impulse, with no
  // finite peak), so a foot that never sticks in the window has none to show.
  const bool rigid = design.contact.model == ContactModel::rigid;
  std::printf("contact force  ");
  for (size_t i = 0; i < s.contact_force_mean_n.size(); ++i) {
    std::printf("foot %zu: mean %.4g N, ", i, s.contact_force_mean_n[i]);
    if (rigid && !(s.contact_fraction[i] > 0)) std::printf("impacts only  ");
    else std::printf("peak %.4g N  ", s.contact_force_peak_n[i]);
  }
  std::printf(rigid ? "(mean: impulses included; peak: of the sticking force)\n" : "\n");
  if (std::isfinite(s.speed_m_s)) {
    std::printf("speed          %.6g m/s +/- %.2g (kept window, along +x; mu = %.3g)\n", s.speed_m_s,
                std::isfinite(s.speed_stderr_m_s) ? s.speed_stderr_m_s : 0.0, friction_coefficient(design));
    if (design.load.force != 0)
      std::printf("load           %.6g N against +x: output power %.6g W +/- %.2g (load x speed)\n", design.load.force,
                  s.output_power_w, std::isfinite(s.output_power_stderr_w) ? s.output_power_stderr_w : 0.0);
    if (friction_coefficient(design) == 0) {
      std::printf("sliding        no friction (mu = 0): the feet slide freely\n");
    } else {
      std::printf("sliding        ");
      for (size_t i = 0; i < s.slip_fraction.size(); ++i) {
        if (std::isnan(s.slip_fraction[i])) std::printf("foot %zu: no persistent contact  ", i);
        else std::printf("foot %zu: %.4f  ", i, s.slip_fraction[i]);
      }
      std::printf("(share of each foot's persistent contact spent sliding)\n");
    }
  } else {
    std::printf("speed          not modelled (%s)\n", friction_note(design).c_str());
  }
  std::printf("tolerance      phase %.1e rad, velocity %.1e relative\n", c.options.phase_tolerance,
              c.options.velocity_tolerance);
  const ModelValidity v = model_validity(design, beam);
  std::printf("validity       static Hertz sink / vibration %.3g (a rigid floor holds below %.2g; %s contact here), "
              "feet at 30 V %s the LDV's 0.3-0.6 um\n",
              v.rigid_sink_ratio, rigid_sink_limit, v.rigid_contact ? "rigid" : "compliant",
              v.amplitude_calibrated ? "within" : "outside");
  print_stability(s);
}

int run_simulate(CLI::App* cmd, const SimulateArgs& a) {
  check_run_flags(a.run);
  Design design = a.design.build(*cmd);
  // Output files are opened (as temporaries) before any work, so a bad path fails fast.
  OutputFile events, section;
  if (!a.events_path.empty()) events = OutputFile(a.events_path, "--events", made_by("simulate events", a.force));
  if (!a.section_path.empty()) section = OutputFile(a.section_path, "--section", made_by("simulate section", a.force));

  BeamResponse beam = analyze(design);
  warn_outside_validity(design, beam);
  const double omega = beam.plant.omega_rad_s;
  const nlohmann::json run = run_flags_json(a.run);
  EventTap tap;
  if (events.is_open()) {
    events.stream() << provenance_comment("simulate events", &design, run) << event_csv_header << "\n";
    tap = [&events, omega](const Event& ev) { events.stream() << event_csv_row(ev, omega) << "\n"; };
  }
  SimulationSummary s = simulate(design, beam, a.run, tap);
  if (section.is_open()) {
    section.stream() << provenance_comment("simulate section", &design, run) << section_csv_header << "\n";
    for (const auto& p : s.section) section.stream() << section_csv_row(p) << "\n";
  }
  if (events.is_open()) events.commit();
  if (section.is_open()) section.commit();

  if (a.json) std::cout << simulate_json(design, beam, point_result(std::move(s), design, beam), run).dump(2) << "\n";
  else print_summary(design, beam, s);
  return 0;
}

}  // namespace

void add_simulate_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("simulate", "run one trajectory and classify its vertical motion");
  static SimulateArgs args;
  args.design.add_to(*cmd);
  add_run_flags(*cmd, args.run, "the simulation");
  cmd->add_option("--events", args.events_path, "write every event to this CSV file");
  cmd->add_option("--section", args.section_path, "write the kept impact map to this CSV file");
  cmd->add_flag("--json", args.json, "one JSON object instead of the table");
  add_force_flag(*cmd, args.force);
  cmd->callback([&action, cmd] { action = [cmd] { return run_simulate(cmd, args); }; });
}

}  // namespace gallop::cli
