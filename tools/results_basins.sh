#!/usr/bin/env bash
# Regenerate results/basins/ (coexisting attractors and their basins, issue 11):
#   table_census.csv/.png/.json   the table at e = 0.7, Gamma = 1.14 (the n = 1 and n = 2
#                                 period-1 windows overlap): 24 x 24 release velocity x phase
#   table_follow.csv/.png         the same grid (12 x 12) followed over Gamma = 1.0 .. 1.3
#   nominal_eE.csv/.json          the nominal crawler (30 V) at e = 0.3, 0.6, 0.9: 2000
#                                 random releases, heights 3-50 um and every drive phase
#   low_eE.csv/.json              the crawler at 3.5 mV: 2000 random releases (heights
#                                 1-50 nm, velocities 0-0.2 mm/s, every phase)
#   low_e0.6_map.csv/.png         at 3.5 mV, e = 0.6: 24 x 24 release height x velocity
#
#   tools/results_basins.sh
#
#   results/quickstart_basins.csv/.png  studies/quickstart_basins.toml: voltage x restitution,
#                                 share of 32 releases per point that reach a periodic motion
#
# Environment: GALLOP (default build/gallop), THREADS (default 2). About 1 minute on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
gallop="${GALLOP:-$root/build/gallop}"
threads="${THREADS:-2}"
if [ ! -x "$gallop" ]; then
  echo "results_basins: $gallop: not an executable (build first, or set GALLOP)" >&2
  exit 2
fi
out="$root/results/basins"
mkdir -p "$out"
two_pi=6.283185307179586
table=(--set model.kind=table --set table.frequency=50 --set contact.restitution=0.7)
b() { "$gallop" basins --threads "$threads" --quiet "$@"; }

b "${table[@]}" --set table.gamma=1.14 --set init.height=1.2e-4 \
  --grid init.velocity=0.02:0.3:24 --grid init.phase=0:6.2:24 --out "$out/table_census.csv" --json >"$out/table_census.json"
"$root/tools/plot" basins "$out/table_census.csv" --out "$out/table_census.png" \
  --title "table, e = 0.7, Gamma = 1.14: attractor of each release (height 120 um)"
b "${table[@]}" --set init.height=1.4e-4 --grid init.velocity=0.02:0.3:12 --grid init.phase=0:6.2:12 \
  --vary table.gamma=1.0:1.3:61 --out "$out/table_follow.csv" >/dev/null
"$root/tools/plot" basins "$out/table_follow.csv" --out "$out/table_follow.png" \
  --title "table, e = 0.7: basin fractions over Gamma (144 releases per step)"
for e in 0.3 0.6 0.9; do
  b --set contact.restitution=$e --samples 2000 --seed 1 --range init.height=3e-6:50e-6 \
    --range init.phase=0:$two_pi --out "$out/nominal_e$e.csv" --json >"$out/nominal_e$e.json"
  b --set contact.restitution=$e --set drive.voltage=3.5e-3 --samples 2000 --seed 1 \
    --range init.height=1e-9:5e-8 --range init.velocity=0:2e-4 --range init.phase=0:$two_pi \
    --out "$out/low_e$e.csv" --json >"$out/low_e$e.json"
done
b --set contact.restitution=0.6 --set drive.voltage=3.5e-3 --grid init.height=1e-9:5e-8:24 \
  --grid init.velocity=0:2e-4:24 --out "$out/low_e0.6_map.csv" --json >"$out/low_e0.6_map.json"
"$root/tools/plot" basins "$out/low_e0.6_map.csv" --out "$out/low_e0.6_map.png" \
  --title "crawler at 3.5 mV, e = 0.6: attractor of each release (phase 0)"
# The quickstart map over release states (studies/quickstart_basins.toml, about 30 s).
rm -f "$root/results/quickstart_basins.csv.partial"
"$gallop" sweep "$root/studies/quickstart_basins.toml" --threads "$threads" --force --quiet \
  --out "$root/results/quickstart_basins.csv"
"$root/tools/plot" basins "$root/results/quickstart_basins.csv" --out "$root/results/quickstart_basins.png" \
  --title "nominal crawler: share of 32 releases (3-50 um, any phase) reaching a periodic motion"
echo "results_basins: wrote $out and results/quickstart_basins.csv" >&2
