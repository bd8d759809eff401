#!/usr/bin/env bash
# Regenerate results/compliant/ (compliant Hertz contact, issue 7) with one command:
#   results/compliant/floors.csv             studies/compliant_floors.toml: the nominal
#                                            crawler on Delrin, Nylon, Plexiglas (thesis
#                                            Paper II, Tables 3 and 4)
#   results/compliant/voltage_stiffness.csv  studies/compliant_voltage_stiffness.toml:
#   results/compliant/voltage_stiffness.png  vertical class over drive voltage x Hertz K
#   results/compliant/floors_table.md        the floors table of results/compliant/README.md
#
#   tools/results_compliant.sh
#
# Environment:
#   GALLOP   the binary (default: build/gallop of this checkout)
#   THREADS  sweep threads (default: 2)
# About 3 minutes on 2 free cores. Both sweeps are recomputed from scratch.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
gallop="${GALLOP:-$root/build/gallop}"
threads="${THREADS:-2}"
if [ ! -x "$gallop" ]; then
  echo "results_compliant: $gallop: not an executable (build first, or set GALLOP)" >&2
  exit 2
fi
out="$root/results/compliant"
mkdir -p "$out"
for s in floors voltage_stiffness; do
  rm -f "$out/$s.csv.partial"  # start afresh; the old CSV is replaced only when the new one is complete
  echo "results_compliant: $s" >&2
  "$gallop" sweep "$root/studies/compliant_$s.toml" --threads "$threads" --out "$out/$s.csv" --force  # regenerating: replace the old map
done
# Marks: the nominal 30 V on the Delrin preset's K (Nylon and Plexiglas sit within 8 %)
# and on the steel preset's.
"$root/tools/plot" map "$out/voltage_stiffness.csv" --out "$out/voltage_stiffness.png" \
  --mark 30,1.034e8,"Delrin 30 V" --mark 30,3.0e9,"steel 30 V"
python3 "$root/tools/compliant_table.py" "$out/floors.csv" --out "$out/floors_table.md"
echo "results_compliant: wrote $out" >&2
