#!/usr/bin/env bash
# Regenerate results/, one part or all of them.
#
#   tools/results.sh [all | nominal | studies [NAME...] | basins | friction | compliant | speed | thesis | continuation | reclassified]
#
#   nominal       results/nominal/: the thesis' nominal crawler (model.md s.1: 30 V at mode 1,
#                 zeta = 0.001, feet at 8.0 and 23.1 mm) released at rest from 13.75 um at
#                 e = 0.3, 0.6, 0.9, heave-only and heave + pitch: per run NAME (heave_e0.3 ...
#                 pitch_e0.9) NAME.json (simulate summary), NAME_section.csv (2000 kept impacts),
#                 NAME.png; modes.json, sections.png, summary.csv, and for the heave-only runs
#                 NAME_lyapunov_check.json (tools/plot lyapunov-check). About 15 s on one core.
#   studies       results/NAME.csv and NAME.png of every shipped study below, the table limit's
#                 bifurcation diagram (orbit_table_e0.5), summary.md (class fractions) and
#                 timings.txt (wall and CPU seconds per study). About 1.7 minutes on 2 cores.
#                 `studies NAME...`: just those (no orbit; their timings lines replaced).
#                 A sweep that was interrupted (NAME.csv.partial left behind) continues where
#                 it stopped; the others are recomputed from scratch.
#   basins        results/basins/ (coexisting attractors, issue 11) and results/quickstart_basins.*
#                 (studies/quickstart_basins.toml). About 1 minute on 2 cores.
#   friction      results/friction/: the forward speed (model.md s.7), speed_feet (with its
#                 [tolerance]: speed_feet_tolerance.png), speed_voltage_mu, speed_voltage_mu_pitch
#                 .csv/.png, thesis_tables.csv/.md, pitch_speeds.md (results/friction/README.md's
#                 "With pitch" table) (tools/plot friction-tables) and timings.txt. About 20 CPU-s.
#   compliant     results/compliant/ (compliant Hertz contact, issue 7): floors.csv,
#                 voltage_stiffness.csv/.png and floors_table.md. About 9 minutes on 2 cores.
#   speed         results/speed/ (the forward speed at the operating point, compliant floors, issue 26):
#                 forward.csv (studies/speed_compliant.toml), pitch_{delrin,nylon,plexiglas}.csv
#                 (studies/speed_compliant_pitch_*.toml), doubled.csv and reverse.csv (tools/plot
#                 speed-runs), speed_table.md (tools/plot speed-table) and timings.txt.
#                 About 13 CPU-minutes (about 7 minutes on 2 free cores).
#   thesis        results/thesis/README.md: every measurement and FEA figure of the thesis beside
#                 gallop's, compliant (Mindlin) and rigid (tools/plot thesis-table; issue 27).
#                 About 3 minutes on 2 cores.
#   continuation  results/continuation/ (stable gaits near 30 V, issue 12): the branch CSV/JSON
#                 and simulate checks of results/continuation/commands.sh (about a minute).
#   reclassified  results/reclassified.md (issue 29): every sweep CSV of studies and friction in
#                 results/ against the same file under $OLD_RESULTS (made by an older binary):
#                 class shares moved in binomial standard errors, and every point whose class
#                 changed audited by a basin census (tools/plot reclassified). Needs OLD_RESULTS;
#                 not in `all`. About 7 minutes on 2 cores at issue 29's ~3500 changed points.
#   all           every part above but reclassified, in this order (the default).
#
#   quickstart        drive voltage x restitution over the device as measured (the README's default study)
#   thesis_model      drive voltage x restitution over the thesis' Paper I model
#   quickstart_pitch  the same map with a heave + pitch body
#   feet_nominal      trailing x leading foot position at 30 V
#   feet_low_drive    trailing x leading foot position at 10 mV
#   stator_length     stator length x drive voltage, feet fixed on the mode shape
#   table_limit       the bouncing ball over Gamma x e, closed-form windows drawn
#   thesis_calibrated drive voltage x restitution at the thesis' LDV-calibrated amplitude
#
# Environment:
#   GALLOP     the binary (default: build/gallop of this checkout)
#   THREADS    sweep threads (default: 2)
#   RESULTS    the folder written (default: results/ of this checkout), e.g. a scratch one to
#              compare with the shipped files
#   TRANSIENT, IMPACTS  the nominal runs' (default 2000 each)
#   PLOT_ONLY=1  studies: no sweeps, redraw the PNGs and summary.md from the CSVs already there
#   GALLOP_PYTHON  the Python for tools/plot and the crawler scripts (default: Debian's)
#   OLD_RESULTS  reclassified: the folder of the old CSVs (e.g. a copy of the shipped results/)
#   OLD_GALLOP   reclassified: the binary that made them (optional: its last-bits check, kind old_last_bits)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
gallop="${GALLOP:-$root/build/gallop}"
threads="${THREADS:-2}"
results="${RESULTS:-$root/results}"
plot="$root/tools/plot"
# The thesis' Paper I model (rigid floor, zeta 0.001, uncalibrated): the design of the
# nominal runs, the basins and continuation (the tool's default is the device).
paper1="$root/studies/designs/thesis_paper1.toml"
all_parts="nominal studies basins friction compliant speed thesis continuation"
all_studies="quickstart thesis_model quickstart_pitch feet_nominal feet_low_drive stator_length table_limit thesis_calibrated"
TIMEFORMAT='%R %U %S'

say() { echo "results.sh $part: $*" >&2; }

# `time` of a command, its stderr passed through: "wall user sys" into the file $1.
timed() {
  local file=$1
  shift
  { time "$@" 2>&3; } 3>&2 2>"$file"
}

# One timings line: NAME wall W s  cpu C s  threads T.
timing_line() {  # NAME TIMEFILE THREADS
  local wall user sys
  read -r wall user sys <"$2"
  rm -f "$2"
  awk -v s="$1" -v w="$wall" -v u="$user" -v y="$sys" -v t="$3" \
    'BEGIN { printf "%-18s wall %7.1f s  cpu %7.1f s  threads %s\n", s, w, u + y, t }'
}

nominal() {
  local out="$results/nominal" transient="${TRANSIENT:-2000}" impacts="${IMPACTS:-2000}"
  local csvs=() titles=() body pitch e name
  mkdir -p "$out"
  "$gallop" modes --config "$paper1" --json >"$out/modes.json"
  for body in heave pitch; do
    pitch=false
    [ $body = pitch ] && pitch=true
    for e in 0.3 0.6 0.9; do
      name="${body}_e$e"
      say "$name"
      "$gallop" simulate --config "$paper1" --set model.pitch=$pitch --set contact.restitution=$e --set init.height=13.75e-6 \
        --transient "$transient" --impacts "$impacts" --json --section "$out/${name}_section.csv" >"$out/$name.json"
      "$plot" section "$out/${name}_section.csv" --out "$out/$name.png" --title "nominal crawler, $body, e = $e"
      csvs+=("$out/${name}_section.csv")
      titles+=(--title "$body, e = $e")
      if [ $body = heave ]; then
        "$plot" lyapunov-check "$out/${name}_section.csv" "$out/modes.json" "$e" >"$out/${name}_lyapunov_check.json"
      fi
    done
  done
  "$plot" section "${csvs[@]}" "${titles[@]}" --columns 3 --out "$out/sections.png"
  "$plot" nominal-summary "$out" "$impacts"
  say "wrote $out"
}

plot_args() {
  case $1 in
    quickstart) echo "--mark 30,0.6,device" ;;
    thesis_model | quickstart_pitch | thesis_calibrated) echo "--mark 30,0.6,nominal --log-x" ;;
    feet_nominal) echo "--mark 0.008,0.0231,nominal --period-by p" ;;
    feet_low_drive) echo "--mark 0.008,0.0231,nominal" ;;
    stator_length) echo "--mark 0.028,30,nominal --log-y" ;;
    table_limit) echo "--table-windows" ;;
  esac
}
title() {
  case $1 in
    quickstart) echo "drive voltage x restitution, the device as measured: compliant Delrin, LDV amplitude (studies/quickstart.toml)" ;;
    thesis_model) echo "drive voltage x restitution, Paper I model (rigid, uncalibrated), heave only (studies/thesis_model.toml)" ;;
    quickstart_pitch) echo "drive voltage x restitution, nominal crawler, heave + pitch (studies/quickstart_pitch.toml)" ;;
    feet_nominal) echo "trailing x leading foot position at 30 V, e = 0.6, heave only (studies/feet_nominal.toml)" ;;
    feet_low_drive) echo "trailing x leading foot position at 10 mV, e = 0.6, heave only (studies/feet_low_drive.toml)" ;;
    stator_length) echo "stator length x drive voltage, feet on the mode shape, e = 0.6 (studies/stator_length.toml)" ;;
    table_limit) echo "table limit (bouncing ball) with the closed-form windows of model.md s.4 (studies/table_limit.toml)" ;;
    thesis_calibrated) echo "drive voltage x restitution at the LDV-calibrated amplitude, heave only (studies/thesis_calibrated.toml)" ;;
  esac
}

studies() {  # [NAME...]
  local names="${*:-$all_studies}" timings="$results/timings.txt" s csv resume orbit
  for s in $names; do
    case " $all_studies " in *" $s "*) ;; *) say "$s: unknown study (one of: $all_studies)"; exit 2 ;; esac
  done
  mkdir -p "$results"
  [ $# -eq 0 ] && [ -z "${PLOT_ONLY:-}" ] && : >"$timings"
  for s in $names; do
    csv="$results/$s.csv"
    echo "== $s" >&2
    if [ -n "${PLOT_ONLY:-}" ]; then
      [ -f "$csv" ] || { say "$csv: missing (run without PLOT_ONLY first)"; exit 2; }
    else
      resume=()
      [ -f "$csv.partial" ] && resume=(--resume)  # an interrupted run: continue it; else start afresh
      timed "$results/.time.$s" "$gallop" sweep "$root/studies/$s.toml" --threads "$threads" --out "$csv" --force "${resume[@]}"
      # One line per study: a rerun of one study replaces its line.
      touch "$timings"
      { grep -v "^$s " "$timings" || true; timing_line "$s" "$results/.time.$s" "$threads"; } >"$timings.tmp"
      mv "$timings.tmp" "$timings"
    fi
    # shellcheck disable=SC2046
    "$plot" map "$csv" --out "$results/$s.png" --title "$(title "$s")" $(plot_args "$s")
  done
  # The bifurcation diagram of the table limit across its period-doubling cascade
  # (e = 0.5: Gamma_1,PD = 1.5268), started on the period-1 orbit and continued upwards.
  if [ $# -eq 0 ]; then
    orbit="$results/orbit_table_e0.5"
    echo "== orbit_table_e0.5" >&2
    if [ -z "${PLOT_ONLY:-}" ]; then
      "$gallop" orbit --set model.kind=table --set contact.model=rigid --set contact.restitution=0.5 --set init.height=1e-10 \
        --set init.velocity=1.6e-4 --vary table.gamma=1.45:1.75:301 --transient 2000 --impacts 64 --out "$orbit.csv"
    fi
    "$plot" orbit "$orbit.csv" --key table.gamma --out "$orbit.png"
  fi
  # Written to a temporary and moved into place only when every part succeeded (a failing
  # summary must stop the script, not leave a half summary behind).
  local summary="$results/summary.md"
  if ! summarize >"$summary.tmp"; then
    rm -f "$summary.tmp"
    say "tools/plot summary failed; $summary left as it was"
    exit 1
  fi
  mv "$summary.tmp" "$summary"
  say "wrote $results/{$(echo $names | tr ' ' ',')}.{csv,png}, summary.md, timings.txt"
}
summarize() {
  local s csvs=()
  echo "# Class fractions of the shipped studies"
  echo
  echo "Generated by tools/results.sh studies (tools/plot summary); see results/README.md."
  echo
  for s in $all_studies; do
    if [ -f "$results/$s.csv" ]; then csvs+=("$results/$s.csv"); fi
  done
  [ ${#csvs[@]} -eq 0 ] || "$plot" summary "${csvs[@]}"
}

basins() {
  local out="$results/basins" two_pi=6.283185307179586 e
  local table=(--set model.kind=table --set table.frequency=50 --set contact.restitution=0.7)
  mkdir -p "$out"
  b() { "$gallop" basins --config "$paper1" --threads "$threads" --quiet "$@"; }
  # The table at e = 0.7, Gamma = 1.14 (the n = 1 and n = 2 period-1 windows overlap):
  # 24 x 24 release velocity x phase, then the same grid (12 x 12) over Gamma = 1.0 .. 1.3.
  b "${table[@]}" --set table.gamma=1.14 --set init.height=1.2e-4 \
    --grid init.velocity=0.02:0.3:24 --grid init.phase=0:6.2:24 --out "$out/table_census.csv" --json >"$out/table_census.json"
  "$plot" basins "$out/table_census.csv" --out "$out/table_census.png" \
    --title "table, e = 0.7, Gamma = 1.14: attractor of each release (height 120 um)"
  b "${table[@]}" --set init.height=1.4e-4 --grid init.velocity=0.02:0.3:12 --grid init.phase=0:6.2:12 \
    --vary table.gamma=1.0:1.3:61 --out "$out/table_follow.csv" >/dev/null
  "$plot" basins "$out/table_follow.csv" --out "$out/table_follow.png" \
    --title "table, e = 0.7: basin fractions over Gamma (144 releases per step)"
  # The nominal crawler (30 V) at e = 0.3, 0.6, 0.9: 2000 random releases, heights 3-50 um
  # and every phase; and at 3.5 mV: heights 1-50 nm, velocities 0-0.2 mm/s.
  for e in 0.3 0.6 0.9; do
    b --set contact.restitution=$e --samples 2000 --seed 1 --range init.height=3e-6:50e-6 \
      --range init.phase=0:$two_pi --out "$out/nominal_e$e.csv" --json >"$out/nominal_e$e.json"
    b --set contact.restitution=$e --set drive.voltage=3.5e-3 --samples 2000 --seed 1 \
      --range init.height=1e-9:5e-8 --range init.velocity=0:2e-4 --range init.phase=0:$two_pi \
      --out "$out/low_e$e.csv" --json >"$out/low_e$e.json"
  done
  # At 3.5 mV, e = 0.6: 24 x 24 release height x velocity.
  b --set contact.restitution=0.6 --set drive.voltage=3.5e-3 --grid init.height=1e-9:5e-8:24 \
    --grid init.velocity=0:2e-4:24 --out "$out/low_e0.6_map.csv" --json >"$out/low_e0.6_map.json"
  "$plot" basins "$out/low_e0.6_map.csv" --out "$out/low_e0.6_map.png" \
    --title "crawler at 3.5 mV, e = 0.6: attractor of each release (phase 0)"
  # The quickstart map over release states (studies/quickstart_basins.toml: voltage x
  # restitution, the share of 32 releases per point that reach a periodic motion; about 30 s).
  rm -f "$results/quickstart_basins.csv.partial"
  "$gallop" sweep "$root/studies/quickstart_basins.toml" --threads "$threads" --force --quiet \
    --out "$results/quickstart_basins.csv"
  "$plot" basins "$results/quickstart_basins.csv" --out "$results/quickstart_basins.png" --log-x \
    --title "nominal crawler: share of 32 releases (3-50 um, any phase) reaching a periodic motion"
  say "wrote $out and $results/quickstart_basins.csv"
}

friction() {
  local out="$results/friction" s
  local timings="$out/timings.txt"
  mkdir -p "$out"
  : >"$timings"
  # speed_feet: trailing x leading foot position, calibrated amplitude, 30 V, e = 0.6, Delrin;
  # speed_voltage_mu: drive voltage x friction coefficient, calibrated amplitude, e = 0.6;
  # speed_voltage_mu_pitch: the same with heave + pitch (the friction moment coupled in).
  for s in speed_feet speed_voltage_mu speed_voltage_mu_pitch; do
    echo "== $s" >&2
    timed "$out/.time" "$gallop" sweep "$root/studies/$s.toml" --threads "$threads" --out "$out/$s.csv" --force
    timing_line "$s" "$out/.time" "$threads" >>"$timings"
  done
  "$plot" speed "$out/speed_feet.csv" --out "$out/speed_feet.png" \
    --title "forward speed over foot positions, calibrated amplitude, 30 V, e = 0.6, Delrin (studies/speed_feet.toml)" \
    --mark 0.008,0.0231,nominal
  # speed_feet's [tolerance] (each foot +/- 0.5 mm, e +/- 0.05): the speed range and the
  # share of perturbed designs keeping the class at each placement.
  "$plot" tolerance "$out/speed_feet.csv" --out "$out/speed_feet_tolerance.png" --mark 0.008,0.0231,nominal
  "$plot" speed "$out/speed_voltage_mu.csv" --out "$out/speed_voltage_mu.png" \
    --title "forward speed over drive voltage x friction, calibrated amplitude, e = 0.6 (studies/speed_voltage_mu.toml)" \
    --mark 30,0.25,Delrin
  "$plot" speed "$out/speed_voltage_mu_pitch.csv" --out "$out/speed_voltage_mu_pitch.png" \
    --title "forward speed over drive voltage x friction with pitch, calibrated amplitude, e = 0.6 (studies/speed_voltage_mu_pitch.toml)" \
    --mark 30,0.25,Delrin
  # The thesis' Tables 3 and 4 side by side, rigid and compliant, and the reverse drive.
  echo "== thesis_tables" >&2
  timed "$out/.time" env GALLOP="$gallop" "$plot" friction-tables --out-dir "$out"
  timing_line thesis_tables "$out/.time" 1 >>"$timings"
  say "wrote $out/{speed_feet,speed_voltage_mu,speed_voltage_mu_pitch}.{csv,png}, speed_feet_tolerance.png, thesis_tables.{csv,md}, timings.txt"
}

compliant() {
  local out="$results/compliant" s
  mkdir -p "$out"
  # floors: the nominal crawler on Delrin, Nylon, Plexiglas (thesis Paper II, Tables 3 and 4);
  # voltage_stiffness: the vertical class over drive voltage x Hertz K.
  for s in floors voltage_stiffness; do
    rm -f "$out/$s.csv.partial"  # start afresh; the old CSV is replaced only when the new one is complete
    say "$s"
    "$gallop" sweep "$root/studies/compliant_$s.toml" --threads "$threads" --out "$out/$s.csv" --force
  done
  # Marks: the nominal 30 V on the Delrin preset's K (Nylon and Plexiglas sit within 8 %)
  # and on the steel preset's.
  "$plot" map "$out/voltage_stiffness.csv" --out "$out/voltage_stiffness.png" --log-x --log-y \
    --mark 30,1.034e8,"Delrin 30 V" --mark 30,3.0e9,"steel 30 V"
  "$plot" compliant-table "$out/floors.csv" --out "$out/floors_table.md"
  say "wrote $out"
}

speed() {
  local out="$results/speed" s
  local timings="$out/timings.txt"
  mkdir -p "$out"
  : >"$timings"
  # forward: heave-only, Mindlin or rigid tangential; pitch_FLOOR: heave + pitch, Mindlin,
  # friction.coefficient = the floor's mu (one study per floor: mu follows the floor).
  for s in speed_compliant speed_compliant_pitch_delrin speed_compliant_pitch_nylon speed_compliant_pitch_plexiglas; do
    local csv="$out/${s#speed_compliant_}.csv"
    [ $s = speed_compliant ] && csv="$out/forward.csv"
    rm -f "$csv.partial"  # start afresh; the old CSV is replaced only when the new one is complete
    echo "== $s" >&2
    timed "$out/.time" "$gallop" sweep "$root/studies/$s.toml" --threads "$threads" --out "$csv" --force
    timing_line "$s" "$out/.time" "$threads" >>"$timings"
  done
  echo "== speed-runs" >&2
  timed "$out/.time" env GALLOP="$gallop" "$plot" speed-runs --out-dir "$out" --threads "$threads"
  timing_line speed_runs "$out/.time" "$threads" >>"$timings"
  "$plot" speed-table "$out" --out "$out/speed_table.md"
  say "wrote $out"
}

thesis() {
  mkdir -p "$results/thesis"
  echo "== thesis" >&2
  env GALLOP="$gallop" "$plot" thesis-table --out "$results/thesis/README.md" --threads "$threads"
  say "wrote $results/thesis/README.md"
}

continuation() {
  local out="$results/continuation"
  mkdir -p "$out"
  [ "$out" -ef "$root/results/continuation" ] || cp "$root/results/continuation/commands.sh" "$out/"
  say "windows and alternating gaits (commands.sh)"
  local g=$gallop  # as given (each file records it); a relative one is from the working folder
  case $g in /*) ;; *) g=$(realpath --relative-to="$out" "$g") ;; esac
  (cd "$out" && g="$g" cfg="$paper1" sh ./commands.sh)
  say "wrote $out"
}

reclassified() {
  local old="${OLD_RESULTS:-}" s names=()
  [ -n "$old" ] && [ -d "$old" ] || { say "set OLD_RESULTS to the folder of the old CSVs"; exit 2; }
  for s in $all_studies friction/speed_feet friction/speed_voltage_mu friction/speed_voltage_mu_pitch; do
    if [ -f "$old/$s.csv" ] && [ -f "$results/$s.csv" ]; then names+=("$s"); else say "$s: not in both, left out"; fi
  done
  [ ${#names[@]} -gt 0 ] || { say "no sweep CSV in both $old and $results"; exit 2; }
  local old_binary=()
  [ -n "${OLD_GALLOP:-}" ] && old_binary=(--old-gallop "$OLD_GALLOP")
  nice "$plot" reclassified --old-dir "$old" --new-dir "$results" --gallop "$gallop" --threads "$threads" \
    "${old_binary[@]}" --out "$results/reclassified.md.tmp" "${names[@]}"
  mv "$results/reclassified.md.tmp" "$results/reclassified.md"
  say "wrote $results/reclassified.md"
}

part="${1:-all}"
[ $# -eq 0 ] || shift
case " $all_parts reclassified all " in
  *" $part "*) ;;
  *) echo "results.sh: $part: no such part (all, ${all_parts// /, }, reclassified)" >&2; exit 2 ;;
esac
if [ "$part" != studies ] && [ $# -gt 0 ]; then
  echo "results.sh $part: takes no arguments (only studies takes study names)" >&2
  exit 2
fi
if ! { [ "$part" = studies ] && [ -n "${PLOT_ONLY:-}" ]; } && [ ! -x "$gallop" ]; then
  echo "results.sh: $gallop: not an executable (build first, or set GALLOP)" >&2
  exit 2
fi
if [ "$part" = all ]; then
  for part in $all_parts; do "$part"; done
else
  "$part" "$@"
fi
