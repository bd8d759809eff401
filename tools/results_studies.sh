#!/usr/bin/env bash
# Regenerate the shipped studies' maps: results/NAME.csv and results/NAME.png for every
# study below, then results/summary.md (class fractions of each CSV) and
# results/timings.txt (wall and CPU seconds per study).
#
#   tools/results_studies.sh [NAME...]      (default: all of them, in this order)
#
#   quickstart        drive voltage x restitution (the README's default study)
#   quickstart_pitch  the same map with a heave + pitch body
#   feet_nominal      front x rear foot position at 30 V
#   feet_low_drive    front x rear foot position at 10 mV
#   stator_length     stator length x drive voltage, feet fixed on the mode shape
#   table_limit       the bouncing ball over Gamma x e, closed-form windows drawn
#   thesis_calibrated drive voltage x restitution at the thesis' LDV-calibrated amplitude
#
# Environment:
#   GALLOP   the binary (default: build/gallop of this checkout)
#   THREADS  sweep threads (default: 2)
#   PLOT_ONLY=1  no sweeps: redraw the PNGs and summary.md from the CSVs already there
# About 1.7 minutes on 2 cores (3 CPU-minutes; results/timings.txt) for all of them. A sweep that was
# interrupted (results/NAME.csv.partial left behind) continues where it stopped; the
# others are recomputed from scratch. The thesis' nominal
# runs (results/nominal/) are made by tools/results_nominal.sh, not here.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
gallop="${GALLOP:-$root/build/gallop}"
threads="${THREADS:-2}"
all="quickstart quickstart_pitch feet_nominal feet_low_drive stator_length table_limit thesis_calibrated"
if [ -z "${PLOT_ONLY:-}" ] && [ ! -x "$gallop" ]; then
  echo "results_studies: $gallop: not an executable (build first, or set GALLOP)" >&2
  exit 2
fi
studies="${*:-$all}"
for s in $studies; do
  case " $all " in *" $s "*) ;; *) echo "results_studies: $s: unknown study (one of: $all)" >&2; exit 2 ;; esac
done

plot_args() {
  case $1 in
    quickstart | quickstart_pitch | thesis_calibrated) echo "--mark 30,0.6,nominal" ;;
    feet_nominal) echo "--mark 0.008,0.0231,nominal --period-by p" ;;
    feet_low_drive) echo "--mark 0.008,0.0231,nominal" ;;
    stator_length) echo "--mark 0.028,30,nominal" ;;
    table_limit) echo "--table-windows" ;;
  esac
}
title() {
  case $1 in
    quickstart) echo "drive voltage x restitution, nominal crawler, heave only (studies/quickstart.toml)" ;;
    quickstart_pitch) echo "drive voltage x restitution, nominal crawler, heave + pitch (studies/quickstart_pitch.toml)" ;;
    feet_nominal) echo "front x rear foot position at 30 V, e = 0.6, heave only (studies/feet_nominal.toml)" ;;
    feet_low_drive) echo "front x rear foot position at 10 mV, e = 0.6, heave only (studies/feet_low_drive.toml)" ;;
    stator_length) echo "stator length x drive voltage, feet on the mode shape, e = 0.6 (studies/stator_length.toml)" ;;
    table_limit) echo "table limit (bouncing ball) with the closed-form windows of model.md s.4 (studies/table_limit.toml)" ;;
    thesis_calibrated) echo "drive voltage x restitution at the LDV-calibrated amplitude, heave only (studies/thesis_calibrated.toml)" ;;
  esac
}

mkdir -p "$root/results"
timings="$root/results/timings.txt"
[ $# -eq 0 ] && [ -z "${PLOT_ONLY:-}" ] && : > "$timings"
for s in $studies; do
  csv="$root/results/$s.csv"
  echo "== $s" >&2
  if [ -n "${PLOT_ONLY:-}" ]; then
    [ -f "$csv" ] || { echo "results_studies: $csv: missing (run without PLOT_ONLY first)" >&2; exit 2; }
  else
    TIMEFORMAT='%R %U %S'
    resume=()
    [ -f "$csv.partial" ] && resume=(--resume)  # an interrupted run: continue it; else start afresh
    { time "$gallop" sweep "$root/studies/$s.toml" --threads "$threads" --out "$csv" --force "${resume[@]}" 2>&3; } 3>&2 2> "$root/results/.time.$s"
    read -r wall user sys < "$root/results/.time.$s"
    rm -f "$root/results/.time.$s"
    # One line per study: a rerun of one study replaces its line.
    touch "$timings"
    { grep -v "^$s " "$timings" || true
      awk -v s="$s" -v w="$wall" -v u="$user" -v y="$sys" -v t="$threads" \
        'BEGIN { printf "%-18s wall %7.1f s  cpu %7.1f s  threads %s\n", s, w, u + y, t }'
    } > "$timings.tmp" && mv "$timings.tmp" "$timings"
  fi
  # shellcheck disable=SC2046
  "$root/tools/plot" map "$csv" --out "$root/results/$s.png" --title "$(title "$s")" $(plot_args "$s")
done
# The bifurcation diagram of the table limit across its period-doubling cascade
# (e = 0.5: Gamma_1,PD = 1.5268), started on the period-1 orbit and continued upwards.
if [ $# -eq 0 ]; then
  orbit="$root/results/orbit_table_e0.5"
  echo "== orbit_table_e0.5" >&2
  if [ -z "${PLOT_ONLY:-}" ]; then
    "$gallop" orbit --set model.kind=table --set contact.restitution=0.5 --set init.height=1e-10 \
      --set init.velocity=1.6e-4 --vary table.gamma=1.45:1.75:301 --transient 2000 --impacts 64 --out "$orbit.csv"
  fi
  "$root/tools/plot" orbit "$orbit.csv" --key table.gamma --out "$orbit.png"
fi
summary="$root/results/summary.md"
# Written to a temporary and moved into place only when every part succeeded (a
# failing summary must stop the script, not leave a half summary behind).
summarize() {
  echo "# Class fractions of the shipped studies"
  echo
  echo "Generated by tools/results_studies.sh (tools/summarize_sweep.py); see results/README.md."
  echo
  for s in $all; do
    if [ -f "$root/results/$s.csv" ]; then python3 "$root/tools/summarize_sweep.py" "$root/results/$s.csv" || return 1; fi
  done
}
if ! summarize > "$summary.tmp"; then
  rm -f "$summary.tmp"
  echo "results_studies: tools/summarize_sweep.py failed; $summary left as it was" >&2
  exit 1
fi
mv "$summary.tmp" "$summary"
echo "results_studies: wrote results/{$(echo $studies | tr ' ' ',')}.{csv,png}, results/summary.md, results/timings.txt" >&2
