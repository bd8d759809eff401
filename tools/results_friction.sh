#!/usr/bin/env bash
# Regenerate results/friction/: the forward speed (model.md s.7).
#
#   tools/results_friction.sh
#
#   speed_feet         front x rear foot position, calibrated amplitude, 30 V, e = 0.6, Delrin
#   speed_voltage_mu   drive voltage x friction coefficient, calibrated amplitude, e = 0.6
#   speed_voltage_mu_pitch  the same with heave + pitch (the friction moment coupled in)
#   thesis_tables      the thesis' Tables 3 and 4 side by side, rigid and compliant, and the
#                      reverse drive (tools/friction_tables.py)
#
# Environment: GALLOP (the binary, default build/gallop), THREADS (default 2).
# About 15 s on 2 cores (results/friction/timings.txt).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
gallop="${GALLOP:-$root/build/gallop}"
threads="${THREADS:-2}"
if [ ! -x "$gallop" ]; then
  echo "results_friction: $gallop: not an executable (build first, or set GALLOP)" >&2
  exit 2
fi
out="$root/results/friction"
mkdir -p "$out"
timings="$out/timings.txt"
: > "$timings"
TIMEFORMAT='%R %U %S'
for s in speed_feet speed_voltage_mu speed_voltage_mu_pitch; do
  echo "== $s" >&2
  { time "$gallop" sweep "$root/studies/$s.toml" --threads "$threads" --out "$out/$s.csv" --force 2>&3; } 3>&2 2> "$out/.time"
  read -r wall user sys < "$out/.time"
  rm -f "$out/.time"
  awk -v s="$s" -v w="$wall" -v u="$user" -v y="$sys" -v t="$threads" \
    'BEGIN { printf "%-18s wall %7.1f s  cpu %7.1f s  threads %s\n", s, w, u + y, t }' >> "$timings"
done
"$root/tools/plot" speed "$out/speed_feet.csv" --out "$out/speed_feet.png" \
  --title "forward speed over foot positions, calibrated amplitude, 30 V, e = 0.6, Delrin (studies/speed_feet.toml)" \
  --mark 0.008,0.0231,nominal
"$root/tools/plot" speed "$out/speed_voltage_mu.csv" --out "$out/speed_voltage_mu.png" \
  --title "forward speed over drive voltage x friction, calibrated amplitude, e = 0.6 (studies/speed_voltage_mu.toml)" \
  --mark 30,0.25,Delrin
"$root/tools/plot" speed "$out/speed_voltage_mu_pitch.csv" --out "$out/speed_voltage_mu_pitch.png" \
  --title "forward speed over drive voltage x friction with pitch, calibrated amplitude, e = 0.6 (studies/speed_voltage_mu_pitch.toml)" \
  --mark 30,0.25,Delrin
echo "== thesis_tables" >&2
{ time GALLOP="$gallop" python3 "$root/tools/friction_tables.py" --out-dir "$out" 2>&3; } 3>&2 2> "$out/.time"
read -r wall user sys < "$out/.time"
rm -f "$out/.time"
awk -v w="$wall" -v u="$user" -v y="$sys" \
  'BEGIN { printf "%-18s wall %7.1f s  cpu %7.1f s  threads 1\n", "thesis_tables", w, u + y }' >> "$timings"
echo "results_friction: wrote results/friction/{speed_feet,speed_voltage_mu,speed_voltage_mu_pitch}.{csv,png}, thesis_tables.{csv,md}, timings.txt" >&2
