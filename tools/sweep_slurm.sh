#!/usr/bin/env bash
# Run a study on a Slurm cluster: a job array with one shard per task, and a merge job
# that starts when every task succeeded (afterok dependency).
#
#   tools/sweep_slurm.sh STUDY.toml N OUT.csv [extra sbatch options, e.g. -p short -A proj]
#
# Submits `sbatch --array=1-N` of this same script (shard mode), then the merge. The
# #SBATCH lines below are defaults for both; command-line options override them. Each
# task runs `gallop sweep --shard K/N --threads $SLURM_CPUS_PER_TASK --resume`. Without
# -c/--cpus-per-task a task asks for 4 CPUs, or fewer: the most that one node of the
# partition (-p, else the default one) has and holds at 256M each, as sinfo reports; when
# no node holds one CPU's 256M, or sinfo fails, nothing is submitted (exit 2). A task
# Slurm requeues (preemption with PreemptMode=REQUEUE, `scontrol requeue`) gets SIGTERM,
# writes what it finished and stops; --requeue lets it back into the queue and --resume
# continues it. Re-running this script after a failure (a time limit, a cancel) resumes
# every unfinished shard and redoes nothing done. The study, the output folder and the
# binary must be on a file system all nodes share.
#
# Checked before anything is submitted (exit 2, one line): N a positive decimal integer
# (010 is 10) at most 10000, the study a readable file that `gallop columns` parses, OUT
# not empty and in an existing writable folder, no -a/--array or -d/--dependency among the
# options (the script sets both).
#
# Environment: GALLOP (the binary; default build/gallop of this checkout, else gallop on PATH).
#
#SBATCH --job-name=gallop-sweep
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

# CPUs per task when the user chose none: 4, or the most that one node of partition $1
# (empty: the default one) has and holds at 256M each (the #SBATCH --mem-per-cpu above;
# $2 non-empty: the user set the memory), so the array never pends for good with
# Reason=PartitionConfig. Prints the count, or one line why none fits and returns 1.
fit_cpus() {
  local part=$1 user_mem=$2 nodes fit where="the default partition"
  [ -z "$part" ] || where="partition '$part'"
  if [ -n "$part" ]; then nodes=$(sinfo -h -N -p "$part" -o '%c %m' 2>&1)
  else nodes=$(sinfo -h -N -o '%P %c %m' 2>&1) && nodes=$(awk '$1 ~ /[*]$/ {print $2, $3}' <<<"$nodes")
  fi || { echo "sweep_slurm: cannot ask Slurm what $where offers (sinfo: ${nodes//$'\n'/ }); pass --cpus-per-task=N" >&2; return 1; }
  [ -n "$nodes" ] || { echo "sweep_slurm: sinfo lists no nodes in $where; pass -p PARTITION" >&2; return 1; }
  # Per node: min(4, its CPUs, its RealMemory MB / 256); the best node's count.
  fit=$(awk -v mem="$user_mem" '{ c = $1 + 0; if (c > 4) c = 4; if (mem == "" && int($2 / 256) < c) c = int($2 / 256)
                                   if (c > best) best = c; if ($2 + 0 > most) most = $2 + 0 }
                                 END { print best + 0, most + 0 }' <<<"$nodes")
  if [ "${fit% *}" -ge 1 ]; then echo "${fit% *}"; return 0; fi
  if [ -n "$user_mem" ]; then echo "sweep_slurm: sinfo reports no CPUs in $where; pass --cpus-per-task=N" >&2
  else echo "sweep_slurm: no node in $where has 256M of memory for one CPU (the most: ${fit#* }M); pass --mem-per-cpu=SIZE" >&2
  fi
  return 1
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
  __merge)  # after the array: __merge GALLOP N OUT STUDY
    gallop=$2 n=$3 out=$4 study=$5
    shards=()
    for ((k = 1; k <= n; k++)); do shards+=("$out.shard-$k-of-$n.csv"); done
    "$gallop" merge "${shards[@]}" --study "$study" --out "$out"
    rm -f "${shards[@]}"
    echo "sweep_slurm: wrote $out"
    ;;
  -h | --help)
    sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
    ;;
  *)
    [ $# -ge 3 ] || { sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
    study=$1 n=$2 out=$3
    shift 3
    prog=sweep_slurm
    # shellcheck source=tools/sweep_args.sh
    case $0 in */*) tools=${0%/*} ;; *) tools=. ;; esac
    . "$tools/sweep_args.sh"
    n=$(count_arg N "$n" "$max_shards") || exit 2
    check_paths "$study" "$out" || exit 2
    # The script sets the array (1-N) and the merge's afterok dependency itself; sbatch
    # takes the last of repeated options (and unambiguous prefixes: --arr), so a user's would win.
    for o in "$@"; do
      case $o in
        -a | -a?* | --ar | --ar[r=]*)
          echo "$prog: '$(shown "$o")': the array is this script's (1-N, from N); pass N instead" >&2; exit 2 ;;
        -d | -d?* | --dep | --dep[e=]*)
          echo "$prog: '$(shown "$o")': the merge job's dependency is this script's (afterok on the array)" >&2; exit 2 ;;
      esac
    done
    command -v sbatch >/dev/null 2>&1 || { echo "sweep_slurm: sbatch not found (not a Slurm login node?)" >&2; exit 2; }
    gallop=$(find_gallop "$0") || true
    [ -n "$gallop" ] && [ -x "$gallop" ] || { echo "sweep_slurm: no gallop binary (set GALLOP=...)" >&2; exit 2; }
    check_study "$gallop" "$study" || exit 2
    # Absolute paths: the jobs may start in another working directory.
    abs() { case $1 in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac; }
    study=$(abs "$study") out=$(abs "$out") gallop=$(abs "$gallop") script=$(abs "$0")
    # What the extra options ask for: the partition, CPUs per task, memory (later wins, as in sbatch).
    part=${SBATCH_PARTITION:-} cpus="" user_mem=${SBATCH_MEM_PER_CPU:-${SBATCH_MEM_PER_NODE:-}} prev=""
    for o in "$@"; do
      case $prev in
        -p | --partition) part=$o ;;
        -c | --cpus-per-task) cpus=$o ;;
        --mem | --mem-per-cpu | --mem-per-gpu) user_mem=$o ;;
      esac
      case $o in
        --partition=*) part=${o#*=} ;;
        -p?*) part=${o#-p} ;;
        --cpus-per-task=*) cpus=${o#*=} ;;
        -c?*) cpus=${o#-c} ;;
        --mem=* | --mem-per-cpu=* | --mem-per-gpu=*) user_mem=${o#*=} ;;
      esac
      prev=$o
    done
    fit=()
    if [ -z "$cpus" ]; then cpus=$(fit_cpus "$part" "$user_mem") || exit 2; fit=(--cpus-per-task="$cpus"); fi
    # A bad study fails every task at once with exit 2 (each validates every grid point
    # before computing), and the merge is then cancelled (afterok, kill-on-invalid-dep).
    # The logs beside OUT; a % in its folder doubled (sbatch reads %A, %j, ... in --output).
    logs=$(dirname "$out")
    logs=${logs//%/%%}
    array=$(sbatch --parsable --array="1-$n" --output="$logs/slurm-%A_%a.out" "${fit[@]}" "$@" \
      "$script" __shard "$gallop" "$study" "$n" "$out")
    array=${array%%;*}
    merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes --cpus-per-task=1 \
      --time=01:00:00 --output="$logs/slurm-%j-merge.out" "$@" "$script" __merge "$gallop" "$n" "$out" "$study")
    echo "sweep_slurm: array job $array ($n shards, $cpus CPUs each), merge job ${merge%%;*} -> $out"
    ;;
esac
