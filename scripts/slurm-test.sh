#!/bin/bash
# The sharded run on a real Slurm: a throwaway single-node cluster on this machine.
# Needs Debian 12 and root. Installs slurm-wlm and munge when missing, starts munged, slurmctld
# and slurmd with everything (key, sockets, state, spool, logs) under a temporary folder, submits
# scripts/slurm/submit.sh CONFIG N (an array of N shards, an array of N collection tasks and the
# merge after them), waits, and
# checks the merged outputs against a single-process run with the same rules as the e2e tests:
# every file byte for byte except summary.json, whose figures (all but timings, threads and
# cache use) must be equal. Stops the daemons it started on exit.
#
#   scripts/slurm-test.sh [--config FILE] [--shards N] [--timeout SECONDS] [--keep]
#
# Default: configs/zoo.json (11 models, 24 pairs; meshes from scripts/fetch-zoo-meshes.sh), 3
# shards. EVBATCH selects the binary (default: build/pipeline/evbatch).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
config=$repo/configs/zoo.json
shards=3
timeout=600
keep=0
while [[ $# -gt 0 ]]; do
  case $1 in
    --config) config=$(realpath "$2"); shift 2 ;;
    --shards) shards=$2; shift 2 ;;
    --timeout) timeout=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "usage: $0 [--config FILE] [--shards N] [--timeout SECONDS] [--keep]" >&2; exit 2 ;;
  esac
done
evbatch=$(realpath "${EVBATCH:-$repo/build/pipeline/evbatch}")
say() { echo "slurm-test: $*" >&2; }
fail() { say "FAIL: $*"; exit 1; }
[[ $(id -u) -eq 0 ]] || fail "run as root (it installs packages and starts daemons)"
[[ -x $evbatch ]] || fail "no evbatch binary at $evbatch (scripts/build.sh, or set EVBATCH)"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  say "installing slurm-wlm and munge"
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null
fi

work=$(mktemp -d /tmp/evbatch-slurm.XXXXXX)
chmod 755 "$work"
pids=()
cleanup() {
  local rc=$?
  set +e
  if [[ ${#pids[@]} -gt 0 ]]; then
    SLURM_CONF=$work/etc/slurm.conf scancel --quiet --user=root 2>/dev/null
    for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
    for pid in "${pids[@]}"; do
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null
    done
  fi
  if [[ $rc -ne 0 ]]; then
    for log in "$work"/log/*.log "$work"/jobs/*.log; do
      [[ -f $log ]] && { echo "--- $log (tail)" >&2; tail -n 15 "$log" >&2; }
    done
  fi
  if [[ $keep -eq 1 || $rc -ne 0 ]]; then say "kept $work"; else rm -rf "$work"; fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM
mkdir -p "$work"/{munge,etc,state,spool,log,jobs,out}
chmod 755 "$work/munge"

# munge: our own key and socket, so an existing munged (if any) is left alone.
say "work folder $work"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
socket=$work/munge/munge.socket.2
munged --foreground --force --socket="$socket" --key-file="$work/munge/munge.key" \
  --log-file="$work/log/munged.log" --pid-file="$work/munge/munged.pid" \
  --seed-file="$work/munge/munged.seed" >>"$work/log/munged.log" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [[ -S $socket ]] && break; sleep 0.1; done
munge -S "$socket" -n | unmunge -S "$socket" >/dev/null || fail "munged does not answer on $socket"

# A single-node cluster: this host, all its CPUs, most of its memory; no cgroups, no accounting.
node=$(hostname -s)
cpus=$(nproc)
memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 9 / 10 ))
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
ctld_port=$(free_port)
slurmd_port=$(free_port)
export SLURM_CONF=$work/etc/slurm.conf
cat >"$SLURM_CONF" <<CONF
ClusterName=evbatchtest
SlurmctldHost=$node
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MinJobAge=3600
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$node CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -i -f "$SLURM_CONF" >>"$work/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >>"$work/log/slurmd.out" 2>&1 &
pids+=($!)
say "slurmctld and slurmd started (node $node, $cpus CPUs, ${memory} MB)"
for _ in $(seq 60); do
  state=$(sinfo -h -n "$node" -o %T 2>/dev/null || true)
  [[ $state == idle* || $state == mix* ]] && break
  sleep 1
done
[[ $state == idle* || $state == mix* ]] || fail "node $node not idle after 60 s (state '${state:-none}')"
say "node $node is $state"

# The reference: one process, its own cache.
say "single-process reference run of $config"
"$evbatch" --config "$config" --out "$work/reference" --cache "$work/reference-cache" --quiet
# The cluster run: N shards sharing one (cold) cache, then the merge.
submitted=$(EVBATCH=$evbatch EVBATCH_OUT=$work/out EVBATCH_CACHE=$work/cache \
  EVBATCH_LOG_DIR=$work/jobs EVBATCH_SHARD_ARGS="--cpus-per-task=1 --mem=2G" \
  EVBATCH_MERGE_ARGS="--mem=2G" "$repo/scripts/slurm/submit.sh" "$config" "$shards")
echo "$submitted" >&2
eval "$(tail -n 1 <<<"$submitted")"  # ARRAY_JOB=... COLLECT_JOB=... MERGE_JOB=...
start=$SECONDS
while squeue -h -j "$ARRAY_JOB,$COLLECT_JOB,$MERGE_JOB" 2>/dev/null | grep -q .; do
  (( SECONDS - start < timeout )) || fail "jobs still queued or running after $timeout s: $(squeue -h)"
  sleep 2
done
say "jobs done after $((SECONDS - start)) s"
job_state() { scontrol -o show job "$1" 2>/dev/null | tr ' ' '\n' | awk -F= '$1=="JobState" {print $2}' | sort | uniq -c | xargs; }
say "array: $(job_state "$ARRAY_JOB"); collect: $(job_state "$COLLECT_JOB"); merge: $(job_state "$MERGE_JOB")"
[[ $(job_state "$MERGE_JOB") == "1 COMPLETED" ]] || fail "merge job $MERGE_JOB did not complete"
[[ $(job_state "$ARRAY_JOB") == "$shards COMPLETED" ]] || fail "not every shard completed"
[[ $(job_state "$COLLECT_JOB") == "$shards COMPLETED" ]] || fail "not every collection task completed"

# Same rules as tests/e2e: bytes, except summary.json (figures compared) and the merge's inputs.
diff -r -q -x shards -x summary.json "$work/reference" "$work/out" || fail "merged outputs differ from the single run"
python3 - "$work/reference/summary.json" "$work/out/summary.json" <<'PY' || fail "summary.json figures differ"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for s in (a, b):
    for key in ("timings_seconds", "extractions", "cache_hits", "threads"):
        s.pop(key, None)
sys.exit(0 if a == b else 1)
PY
files=$(find "$work/reference" -type f | wc -l)
pairs=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["pairs"])' "$work/out/summary.json")
say "PASS: $shards shard tasks + $shards collect tasks + merge == single run ($pairs pairs, $files files) in $((SECONDS - start)) s"
