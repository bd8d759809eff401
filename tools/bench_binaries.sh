#!/usr/bin/env bash
# Time one study with two gallop binaries in one run, alternating, several runs each:
# the wall-time ratio of an engine change measured on the same machine at the same time.
#
#   tools/bench_binaries.sh OLD NEW [STUDY [RUNS [THREADS]]]
#       (defaults: studies/quickstart.toml, 3 runs each, 2 threads)
#
# Prints each run's wall time, then min and median per binary and their ratios. The
# CSVs go to a temporary folder (and are compared: same bytes, else the change altered
# the results; the version lines apart).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
[ $# -ge 2 ] || { sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
old=$1 new=$2 study=${3:-$root/studies/quickstart.toml} runs=${4:-3} threads=${5:-2}
for b in "$old" "$new"; do [ -x "$b" ] || { echo "bench_binaries: $b: not an executable" >&2; exit 2; }; done
[ -f "$study" ] || { echo "bench_binaries: $study: no such study" >&2; exit 2; }
case $runs in '' | *[!0-9]* | 0) echo "bench_binaries: RUNS must be a positive integer" >&2; exit 2 ;; esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
declare -a t_old t_new
for ((i = 1; i <= runs; i++)); do
  for which in old new; do
    bin=$old; [ $which = new ] && bin=$new
    start=$(date +%s.%N)
    "$bin" sweep "$study" --threads "$threads" --quiet --force --out "$tmp/$which.csv"
    t=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')
    printf 'run %d %s %.2f s\n' "$i" "$which" "$t"
    if [ $which = old ]; then t_old+=("$t"); else t_new+=("$t"); fi
  done
done
stats() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {m = NR % 2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2; printf "%.3f %.3f", a[1], m}'; }
read -r min_old med_old <<<"$(stats "${t_old[@]}")"
read -r min_new med_new <<<"$(stats "${t_new[@]}")"
printf 'old: min %.2f s, median %.2f s\nnew: min %.2f s, median %.2f s\n' "$min_old" "$med_old" "$min_new" "$med_new"
awk -v a="$min_new" -v b="$min_old" -v c="$med_new" -v d="$med_old" 'BEGIN {printf "new / old: %.3f (min), %.3f (median)\n", a / b, c / d}'
if cmp -s <(grep -v '^# \(version\|command\)' "$tmp/old.csv") <(grep -v '^# \(version\|command\)' "$tmp/new.csv"); then
  echo "CSV: the same bytes (version and command lines apart)"
else
  echo "CSV: DIFFERENT results"
fi
