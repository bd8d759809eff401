#!/usr/bin/env bash
# The rigid engine's regimes (gallop bench's `regimes`) for two gallop binaries in one run
# (issue 29's "old against new", machine noise cancelled by alternating):
#
#   tools/bench_rigid_binaries.sh OLD NEW [ROUNDS [REGIME_SECONDS]]
#       (defaults: 3 rounds, 0.5 s per measurement)
#
# Each round runs `gallop bench --json --no-compliant-regimes --regime-seconds S` on OLD,
# then on NEW. Prints per regime each binary's engine and simulate impacts/s (median over
# the rounds), NEW / OLD of both (min and median over the rounds' ratios, each round's
# ratio from its own pair of runs), and the largest phase error against the Odeint peer
# (rad, worst over the rounds) of each binary; simulate is with every event integrated, and
# where NEW has it (issue 29) also as a user runs it, a periodic orbit replayed.
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
for b in "$1" "$2"; do [ -x "$b" ] || { echo "bench_rigid_binaries: $b: not an executable" >&2; exit 2; }; done
case ${3:-3} in '' | *[!0-9]* | 0) echo "bench_rigid_binaries: ROUNDS must be a positive integer" >&2; exit 2 ;; esac
command -v python3 >/dev/null || { echo "bench_rigid_binaries: needs python3" >&2; exit 2; }
exec python3 - "$1" "$2" "${3:-3}" "${4:-0.5}" <<'PY'
import json, statistics, subprocess, sys

old, new, rounds, seconds = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]

def bench(binary):
    cmd = [binary, "bench", "--json", "--no-compliant-regimes", "--regime-seconds", seconds]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    if p.returncode != 0:
        sys.exit(f"bench_rigid_binaries: {binary} bench failed (exit {p.returncode})")
    return {r["regime"]: r for r in json.loads(p.stdout)["regimes"]}

runs = {old: [], new: []}
for i in range(rounds):
    for b in (old, new):
        runs[b].append(bench(b))
        print(f"round {i + 1} {'old' if b == old else 'new'} done", file=sys.stderr)

def fmt(x):
    return f"{x:.3g}"

keys = [("engine", "engine_impacts_per_second"), ("simulate", "simulate_impacts_per_second")]
print(f"impacts/s, median of {rounds} rounds (alternating); NEW / OLD min and median of the rounds' ratios")
print(f"{'regime':24} {'quantity':9} {'OLD':>9} {'NEW':>9} {'min':>6} {'median':>6}")
for name in runs[old][0]:
    for label, key in keys:
        o = [r[name][key] for r in runs[old]]
        n = [r[name][key] for r in runs[new] if name in r]
        ratios = [b / a for a, b in zip(o, n) if a > 0]
        print(f"{name:24} {label:9} {fmt(statistics.median(o)):>9} {fmt(statistics.median(n)):>9} "
              f"{min(ratios):6.2f} {statistics.median(ratios):6.2f}")
    err = lambda b: max(r[name]["peer_max_phase_error_rad"] for r in runs[b] if name in r)
    ratio = [r[name]["peer_ratio"] for r in runs[new] if name in r]
    print(f"{name:24} {'peer':9} phase error old {err(old):.1e} new {err(new):.1e} rad; "
          f"new peer_ratio median {statistics.median(ratio):.3g}")
    # A binary with the periodic replay (issue 29) also times simulate as a user runs it.
    rep = [r[name]["simulate_replaying_impacts_per_second"] for r in runs[new]
           if "simulate_replaying_impacts_per_second" in r.get(name, {})]
    if rep:
        share = statistics.median(r[name]["replayed_share"] for r in runs[new])
        print(f"{name:24} {'replaying':9} {'':>9} {fmt(statistics.median(rep)):>9}  "
              f"(new, replay on: {100 * share:.0f} % of the events replayed)")
PY
