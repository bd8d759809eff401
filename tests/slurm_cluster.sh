#!/usr/bin/env bash
# tools/sweep_slurm.sh on a real single-node Slurm (issue 14): brings up munged,
# slurmctld and slurmd with a private configuration (temp dir, free ports; /etc/slurm and
# /etc/munge untouched), runs a 3-shard study with no -c (so the default must fit this
# node), requeues one task mid-run (Slurm sends it SIGTERM, as on preemption: gallop writes
# what it finished, the task reruns and --resume continues it), and compares the merged
# CSV byte for byte with a local `gallop sweep`. Stops what it started and removes its
# temp dir on any exit.
#
#   tests/slurm_cluster.sh GALLOP    exit 0 passed, 1 failed, 77 skipped (Slurm cannot run here)
#
# Needs root (slurmd) and Debian's slurm-wlm and munge (tools/setup.sh installs them as root).
set -euo pipefail
gallop=${1:?usage: tests/slurm_cluster.sh GALLOP_BINARY}
gallop=$(cd "$(dirname "$gallop")" && pwd)/$(basename "$gallop")
root=$(cd "$(dirname "$0")/.." && pwd)
start=$(date +%s)
deadline=$((start + 240))  # below the CTest TIMEOUT, so the cleanup below always runs

skip() { echo "slurm_real_cluster: skipped: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "not root (slurmd has to run as root)"
for c in munged slurmctld slurmd sbatch sinfo squeue scontrol scancel; do
  command -v "$c" >/dev/null 2>&1 || skip "$c not on PATH (Debian packages slurm-wlm and munge; tools/setup.sh installs them as root)"
done
[ -x "$gallop" ] || { echo "slurm_real_cluster: no gallop binary at $gallop" >&2; exit 1; }

tmp=$(mktemp -d "${TMPDIR:-/tmp}/gallop-slurm.XXXXXX")
chmod 755 "$tmp"  # munged checks the socket's folder
mkdir -p "$tmp"/{key,run,state,spool,log,work}
chmod 700 "$tmp/key"
export SLURM_CONF=$tmp/slurm.conf
unset SBATCH_PARTITION SBATCH_MEM_PER_CPU SBATCH_MEM_PER_NODE SLURM_JOB_ID SLURM_ARRAY_JOB_ID
pids=()  # daemons, stopped last-started first
declare -A names
jobs_submitted=()

cleanup() {
  local rc=$? p i
  set +e
  cd /
  if ((${#jobs_submitted[@]})); then
    scancel --quiet "${jobs_submitted[@]}" 2>/dev/null
    for ((i = 0; i < 50; i++)); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[i]}" 2>/dev/null; done
  for p in "${pids[@]}"; do
    for ((i = 0; i < 50; i++)); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null
    wait "$p" 2>/dev/null
  done
  # Anything of a job still running (slurmd gone before its job ended): its cwd is ours.
  for p in /proc/[0-9]*; do
    [ "${p#/proc/}" != $$ ] || continue
    case $(readlink "$p/cwd" 2>/dev/null) in "$tmp" | "$tmp"/*) kill -9 "${p#/proc/}" 2>/dev/null ;; esac
  done
  rm -rf "$tmp"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP

fail() {
  echo "slurm_real_cluster: FAILED: $*" >&2
  for f in "$tmp"/work/slurm-*.out "$tmp"/log/slurmctld.log "$tmp"/log/slurmd.log; do
    [ -e "$f" ] && { echo "--- $f (tail)" >&2; tail -n 15 "$f" >&2; }
  done
  exit 1
}
# Why a daemon did not come up, for a skip message: its fatal line, else its last error.
first_error() {
  grep -h -m1 'fatal' "$tmp"/log/* 2>/dev/null | head -n1 | grep . ||
    grep -h 'error' "$tmp"/log/* 2>/dev/null | grep -v 'mpi\|MPI\|state file' | tail -n1
}

# Two free TCP ports next to each other (a second run, another cluster: no clash).
port_free() { ! (echo >"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
for ((i = 0; i < 20; i++)); do
  port=$((20000 + RANDOM % 20000))
  port_free "$port" && port_free $((port + 1)) && break
done

# The study: 3 x 120 table-limit points, about 4 s a shard on 2 CPUs.
cat >"$tmp/work/study.toml" <<'EOF'
axes = [ {key = "table.gamma", from = 1.2, to = 5, steps = 120},
         {key = "contact.restitution", values = [0.3, 0.5, 0.8]} ]
[fixed]
model.kind = "table"
init.height = 1e-7
[run]
transient = 20000
impacts = 20000
EOF

node=$(hostname -s)
cpus=$(nproc)
mem_mb=$(awk '/^MemTotal:/ {print int($2 / 1024)}' /proc/meminfo)
dd if=/dev/urandom of="$tmp/key/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/key/munge.key"
sock=$tmp/run/munge.sock
# cred_expire: a requeued job waits this long before it may start again (default 120 s).
cat >"$SLURM_CONF" <<EOF
ClusterName=gallop-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock,cred_expire=10
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmdTimeout=30
KillWait=30
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF

# In the foreground (-F, -D) as our children: their pids are ours to stop.
munged -F --force --key-file="$tmp/key/munge.key" --socket="$sock" --pid-file="$tmp/run/munged.pid" \
  --seed-file="$tmp/key/munged.seed" --log-file="$tmp/log/munged.log" >"$tmp/log/munged.err" 2>&1 &
pids+=($!) names[$!]=munged
for ((i = 0; i < 50; i++)); do [ -S "$sock" ] && break; sleep 0.1; done
[ -S "$sock" ] || skip "munged did not start: $(first_error)"
slurmctld -D -c >"$tmp/log/slurmctld.err" 2>&1 &
pids+=($!) names[$!]=slurmctld
slurmd -D -N "$node" >"$tmp/log/slurmd.err" 2>&1 &
pids+=($!) names[$!]=slurmd
for ((i = 0; i < 120; i++)); do
  [ "$(sinfo -h -n "$node" -o %T 2>/dev/null)" = idle ] && break
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null || skip "${names[$p]} exited at start: $(first_error)"; done
  sleep 0.5
done
[ "$(sinfo -h -n "$node" -o %T 2>/dev/null)" = idle ] || skip "node $node not idle after 60 s: $(first_error)"
echo "slurm_real_cluster: cluster up in $(($(date +%s) - start)) s (node $node, $cpus CPUs, $mem_mb MB)"

cd "$tmp/work"
t=$(date +%s)
"$gallop" sweep study.toml --out ref.csv --quiet || fail "the local reference sweep failed"
echo "slurm_real_cluster: local sweep in $(($(date +%s) - t)) s"

submitted=$(GALLOP=$gallop "$root/tools/sweep_slurm.sh" study.toml 3 out.csv) || fail "sweep_slurm.sh refused: $submitted"
echo "$submitted"
array=$(sed -n 's/.*array job \([0-9]*\) .*/\1/p' <<<"$submitted")
merge=$(sed -n 's/.*merge job \([0-9]*\) .*/\1/p' <<<"$submitted")
[ -n "$array" ] && [ -n "$merge" ] || fail "no job IDs in: $submitted"
jobs_submitted=("$array" "$merge")
want=$((cpus < 4 ? cpus : 4))
grep -q ", $want CPUs each)" <<<"$submitted" || fail "expected $want CPUs per task on this $cpus-CPU node: $submitted"

# Task 1 running with some rows written: requeue it (SIGTERM to gallop, then back in the queue).
partial=out.csv.shard-1-of-3.csv.partial
until [ "$(squeue -h -j "${array}_1" -o %T 2>/dev/null)" = RUNNING ] && [ -e "$partial" ] &&
  [ "$(grep -c '^[0-9]' "$partial")" -ge 10 ]; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "task ${array}_1 never ran with rows written"
  [ ! -e out.csv.shard-1-of-3.csv ] || fail "task ${array}_1 finished before it could be requeued"
  sleep 0.1
done
scontrol requeue "${array}_1" || fail "scontrol requeue ${array}_1 failed"

until [ -z "$(squeue -h 2>/dev/null)" ]; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "the jobs did not finish in time: $(squeue -h -o '%i %T %r' | tr '\n' ' ')"
  sleep 0.5
done
[ -e out.csv ] || fail "no merged out.csv (the merge job did not run)"

log=slurm-${array}_1.out
# Its log (appended across runs): stopped with K of T points kept, then computed only T - K.
read -r kept total < <(sed -n 's/^gallop: interrupted after \([0-9]*\) of \([0-9]*\) points.*/\1 \2/p' "$log") ||
  fail "task ${array}_1 did not stop on SIGTERM with its rows kept"
grep -q "^gallop sweep: $total points ($((total - kept)) computed)" "$log" ||
  fail "task ${array}_1 did not resume from the $kept points it kept"
scontrol show job "${array}_1" | grep -q 'Restarts=1' || fail "task ${array}_1 was not requeued once"
cmp ref.csv out.csv || fail "the merged CSV differs from the local sweep's"
for k in 1 2 3; do [ ! -e "out.csv.shard-$k-of-3.csv" ] || fail "shard $k was not removed by the merge"; done
echo "slurm_real_cluster: passed in $(($(date +%s) - start)) s: task ${array}_1 requeued after $kept of $total points" \
  "and resumed, merged CSV identical to the local sweep's"
