#!/usr/bin/env bash
# Run a study as N shards with GNU parallel, then merge them into one CSV that is
# byte-identical to `gallop sweep STUDY --out OUT`.
#
#   tools/sweep_parallel.sh STUDY.toml N OUT.csv
#
# Environment:
#   GALLOP        the binary (default: build/gallop of this checkout, else gallop on PATH)
#   JOBS          shards run at once (default: N)
#   THREADS       threads per shard (default: 1; JOBS x THREADS ~ cores)
#   PARALLEL_OPTS extra GNU parallel options, e.g. "--sshloginfile nodes.txt --workdir ."
#                 to spread the shards over machines that share this folder
#   KEEP_SHARDS=1 keep the shard files after the merge
#
# Checked before anything runs (exit 2, one line): N, JOBS and THREADS positive decimal
# integers (010 is 10; N and JOBS at most 10000, THREADS 4096), the study a readable file
# that `gallop columns` parses, OUT not empty and in an existing writable folder, and no
# '{...}' in STUDY, OUT or the binary's path (GNU parallel would replace it).
#
# Every shard runs with --resume: if the script is interrupted (or a machine dies),
# running it again continues each shard where it stopped and redoes nothing finished.
# Shard K holds the points with index % N == K-1 (interleaved, so slow regions of the
# map spread over all shards); its file is OUT.shard-K-of-N.csv.
set -euo pipefail

if [ $# -ne 3 ]; then
  sed -n '2,23p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
fi
study=$1
n=$2
out=$3
here=$(cd "$(dirname "$0")/.." && pwd)
prog=sweep_parallel
# shellcheck source=tools/sweep_args.sh
. "$here/tools/sweep_args.sh"
say() { echo "$prog: $*" >&2; exit 2; }
n=$(count_arg N "$n" "$max_shards") || exit 2
jobs=$(count_arg JOBS "${JOBS:-$n}" "$max_shards") || exit 2
threads=$(count_arg THREADS "${THREADS:-1}" 4096) || exit 2
check_paths "$study" "$out" || exit 2
no_parallel_braces STUDY "$study" || exit 2
no_parallel_braces OUT "$out" || exit 2
if ! command -v parallel >/dev/null 2>&1; then
  say "GNU parallel is not installed (Debian: apt-get install parallel)"
fi
gallop=${GALLOP:-}
if [ -z "$gallop" ]; then
  if [ -x "$here/build/gallop" ]; then gallop=$here/build/gallop; else gallop=$(command -v gallop || true); fi
fi
if [ -z "$gallop" ] || [ ! -x "$gallop" ]; then
  say "no gallop binary (build it, or set GALLOP=/path/to/gallop)"
fi
no_parallel_braces GALLOP "$gallop" || exit 2
check_study "$gallop" "$study" || exit 2

shards=()
for ((k = 1; k <= n; k++)); do shards+=("$out.shard-$k-of-$n.csv"); done

# --halt now,fail=1: the first failing shard stops the others (their partial files stay
# resumable); the merge only runs when every shard finished.
# shellcheck disable=SC2086
# -q: parallel passes each word as it is (paths with spaces), no second shell parsing.
seq 1 "$n" | parallel -q --halt now,fail=1 -j "$jobs" ${PARALLEL_OPTS:-} \
  "$gallop" sweep "$study" --shard "{}/$n" --threads "$threads" --resume --out "$out.shard-{}-of-$n.csv"

"$gallop" merge "${shards[@]}" --study "$study" --out "$out"
if [ "${KEEP_SHARDS:-0}" != 1 ]; then rm -f "${shards[@]}"; fi
echo "sweep_parallel: wrote $out" >&2
