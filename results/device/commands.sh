#!/usr/bin/env bash
# The verdict at the device (issue 27): a census of 64 release states (height 0.5-20 um above
# rest, any drive phase) at the default design, 30 V, on each of the thesis' polymer floors.
# The default window (it ends on its own: docs/windows.md).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
gallop="${GALLOP:-$root/build/gallop}"
for floor in delrin nylon plexiglas; do
  "$gallop" basins --set floor.material=$floor --samples 64 --seed 1 --range init.height=0.5e-6:20e-6 \
    --range init.phase=0:6.283185307179586 --quiet --force \
    --out "$root/results/device/basins_$floor.csv" --json >"$root/results/device/basins_$floor.json"
done
