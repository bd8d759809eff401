#!/usr/bin/env bash
# The compliant engine's drive periods per second in gallop bench's compliant_regimes,
# for two gallop binaries in one run (issue 26's "today's against the new one"):
#
#   tools/bench_compliant_binaries.sh OLD NEW [RUNS]      (default: 5 runs, alternating)
#
# Per regime (its design keys: src/bench/compliant_regime_bench.cpp's, checked by
# tests/test_regime_bench.cpp) and binary, `gallop simulate --json --set KEYS...
# --transient 1000000000 --impacts 1 --max-periods N` at N = N1, (N1 + N2) / 2 and N2:
# every run ends on its period bound (no kept window, no Lyapunov exponents: the engine
# and the run loop), and the rate is (N2 - N1) simulated drive periods (simulated_s x
# drive_frequency_hz) over the difference of the processes' CPU time (user + sys), so
# start-up (the beam's modes) cancels. N2 stays below where simulate's steady skip (no
# option turns it off) jumps over a steady contact's periods: a second half more than 3x
# faster than the first is flagged "skip?". Prints each binary's best
# and median over the runs and NEW / OLD; a binary refusing a regime's keys (exit 2:
# an older one without them) shows n/a.
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
for b in "$1" "$2"; do [ -x "$b" ] || { echo "bench_compliant_binaries: $b: not an executable" >&2; exit 2; }; done
case ${3:-5} in '' | *[!0-9]* | 0) echo "bench_compliant_binaries: RUNS must be a positive integer" >&2; exit 2 ;; esac
command -v python3 >/dev/null || { echo "bench_compliant_binaries: needs python3" >&2; exit 2; }
exec python3 - "$1" "$2" "${3:-5}" <<'PY'
import json, resource, statistics, subprocess, sys

old, new, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])
regimes = []
def regime(name, keys, n1, n2):
    regimes.append((name, keys.split(), n1, n2))
# The calibrated amplitude (drive.amplitude_scale 0.17454867847972394 at 30 V) as its drive
# voltage. Permanent contact settles in some 400 periods (then the steady skip): 100-360.
regime("delrin heave-only", "contact.model=compliant floor.material=delrin drive.voltage=5.236460354391718", 500, 4000)
regime("delrin heave-only rigid tangential", "contact.model=compliant floor.material=delrin drive.voltage=5.236460354391718 contact.tangential=rigid", 500, 4000)
regime("delrin pitch+friction+mindlin", "contact.model=compliant floor.material=delrin drive.voltage=5.236460354391718 model.pitch=true friction.coefficient=0.25 contact.tangential=mindlin", 500, 4000)
regime("steel permanent contact heave-only", "contact.model=compliant floor.material=steel drive.voltage=0.17454867847972394 init.height=3e-8", 100, 360)
regime("reverse drive heave-only", "contact.model=compliant floor.material=delrin drive.voltage=5.236460354391718 model.beam=fe drive.mode=3 damping.zeta=0.000466 contact.restitution=0.6 init.height=1e-8", 100, 360)

def cpu_run(binary, keys, periods):
    """(CPU seconds, simulated drive periods) of one simulate, or None if refused."""
    cmd = [binary, "simulate", "--json", "--transient", "1000000000", "--impacts", "1", "--max-periods", str(periods)]
    for k in keys:
        cmd += ["--set", k]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        return None
    j = json.loads(p.stdout)
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    return cpu, j["simulated_s"] * j["drive_frequency_hz"]

def rate(binary, keys, n1, n2):
    """Drive periods per CPU second between N1 and N2, and whether its halves agree."""
    pts = [cpu_run(binary, keys, n) for n in (n1, (n1 + n2) // 2, n2)]
    if None in pts:
        return None
    (c1, p1), (cm, pm), (c2, p2) = pts
    if c2 <= c1 or cm <= c1 or c2 <= cm:
        return float("inf"), False  # below the clock's resolution, or skipped
    # A skip makes the second half's rate run away; a chaotic run's halves differ by less.
    halves = ((p2 - pm) / (c2 - cm)) / ((pm - p1) / (cm - c1))
    return (p2 - p1) / (c2 - c1), halves <= 3

def fmt(x):
    return "n/a" if x is None else f"{x:.4g}"

print(f"drive periods per CPU second (best / median of {runs} runs, alternating); NEW / OLD of both")
print(f"{'regime':36} {'OLD best':>10} {'median':>10} {'NEW best':>10} {'median':>10} {'NEW/OLD':>8} {'median':>8}")
for name, keys, n1, n2 in regimes:
    got = {old: [], new: []}
    steady = True
    for _ in range(runs):
        for b in (old, new):
            r = rate(b, keys, n1, n2)
            if r is not None:
                got[b].append(r[0])
                steady &= r[1]
    best = {b: max(v) if v else None for b, v in got.items()}
    med = {b: statistics.median(v) if v else None for b, v in got.items()}
    ratio = lambda a, b: None if a is None or b is None else a / b
    print(f"{name:36} {fmt(best[old]):>10} {fmt(med[old]):>10} {fmt(best[new]):>10} {fmt(med[new]):>10} "
          f"{fmt(ratio(best[new], best[old])):>8} {fmt(ratio(med[new], med[old])):>8}" + ("" if steady else "  skip?"))
PY
