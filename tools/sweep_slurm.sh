#!/usr/bin/env bash
# Run a study on a Slurm cluster: a job array with one shard per task, and a merge job
# that starts when every task succeeded (afterok dependency).
#
#   tools/sweep_slurm.sh STUDY.toml N OUT.csv [extra sbatch options, e.g. -p short -A proj]
#
# Submits `sbatch --array=1-N` of this same script (shard mode), then the merge. The
# #SBATCH lines below are defaults for both; command-line options override them. Each
# task runs `gallop sweep --shard K/N --threads $SLURM_CPUS_PER_TASK --resume`:
# a task that hits its time limit or is preempted gets SIGTERM, writes what it finished
# and stops; --requeue puts it back in the queue and --resume continues it. Re-running
# this script after a failure resumes every unfinished shard and redoes nothing done.
# The study, the output folder and the binary must be on a file system all nodes share.
#
# Environment: GALLOP (the binary; default build/gallop of this checkout, else gallop on PATH).
#
#SBATCH --job-name=gallop-sweep
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=256M
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail

find_gallop() {
  local here
  here=$(cd "$(dirname "$1")/.." && pwd)
  if [ -n "${GALLOP:-}" ]; then echo "$GALLOP"
  elif [ -x "$here/build/gallop" ]; then echo "$here/build/gallop"
  else command -v gallop
  fi
}

mode=${1:-}
case $mode in
  __shard)  # inside an array task: __shard GALLOP STUDY N OUT
    gallop=$2 study=$3 n=$4 out=$5
    k=${SLURM_ARRAY_TASK_ID:?not inside a Slurm array task}
    # exec: gallop itself receives Slurm's SIGTERM and stops cleanly.
    exec "$gallop" sweep "$study" --shard "$k/$n" --threads "${SLURM_CPUS_PER_TASK:-1}" --resume \
      --out "$out.shard-$k-of-$n.csv"
    ;;
  __merge)  # after the array: __merge GALLOP N OUT
    gallop=$2 n=$3 out=$4
    shards=()
    for ((k = 1; k <= n; k++)); do shards+=("$out.shard-$k-of-$n.csv"); done
    "$gallop" merge "${shards[@]}" --out "$out"
    rm -f "${shards[@]}"
    echo "sweep_slurm: wrote $out"
    ;;
  "" | -h | --help)
    sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
    ;;
  *)
    [ $# -ge 3 ] || { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
    study=$1 n=$2 out=$3
    shift 3
    case $n in '' | *[!0-9]* | 0) echo "sweep_slurm: N must be a positive integer, got '$n'" >&2; exit 2 ;; esac
    command -v sbatch >/dev/null 2>&1 || { echo "sweep_slurm: sbatch not found (not a Slurm login node?)" >&2; exit 2; }
    gallop=$(find_gallop "$0") || true
    [ -n "$gallop" ] && [ -x "$gallop" ] || { echo "sweep_slurm: no gallop binary (set GALLOP=...)" >&2; exit 2; }
    # Absolute paths: the jobs may start in another working directory.
    abs() { case $1 in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac; }
    study=$(abs "$study") out=$(abs "$out") gallop=$(abs "$gallop") script=$(abs "$0")
    # A bad study fails every task at once with exit 2 (each validates every grid point
    # before computing), and the merge is then cancelled (afterok, kill-on-invalid-dep).
    logs=$(dirname "$out")
    array=$(sbatch --parsable --array="1-$n" --output="$logs/slurm-%A_%a.out" "$@" \
      "$script" __shard "$gallop" "$study" "$n" "$out")
    array=${array%%;*}
    merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes --cpus-per-task=1 \
      --time=01:00:00 --output="$logs/slurm-%j-merge.out" "$@" "$script" __merge "$gallop" "$n" "$out")
    echo "sweep_slurm: array job $array ($n shards), merge job ${merge%%;*} -> $out"
    ;;
esac
