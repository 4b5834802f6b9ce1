#!/usr/bin/env bash
# End-to-end test of deploy/slurm/tolgrasp.sbatch on a one-node Slurm started here: munged,
# slurmctld and slurmd on localhost with their config, keys, state and logs in a temp dir
# (proctrack/linuxproc, task/none, no accounting, free ports: nothing of the machine's own
# Slurm or munge is used or changed). Submits the batch script with `sbatch --wait` and checks:
# the job ends COMPLETED, its result is identical to a local `tolgrasp plan`, the worker step
# was given the allocation's CPUs (every CPU of the node, or -c 1 when asked) as --threads, files are per job (two batches from
# one directory do not clash), the shutdown is clean (no "error:" lines in the job's log), and
# nothing of the job is left running.
#   deploy/test/slurm-e2e.sh BUILD_DIR      (ctest -L slurm; ~30-40 s)
set -euo pipefail
source "$(dirname "$0")/common.sh"
build_dir="$(cd "${1:?usage: slurm-e2e.sh BUILD_DIR}" && pwd)"
require_root
require_cmd munged slurmctld slurmd sbatch sinfo scontrol python3
cli="$build_dir/client/tolgrasp"

work=$(mktemp -d /tmp/tolgrasp-slurm.XXXXXX)
chmod 0755 "$work"
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  if [ "${TOLGRASP_KEEP:-0}" = "1" ]; then echo "kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  for f in "$work"/log/*.log "$work"/submit/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -25 "$f"; }; done
  exit 1
}

mkdir -p "$work"/{munge,state,spool,log,run,bin,submit}
chmod 0700 "$work/munge"
# The programs as one directory (TOLGRASP_BIN), as an installed tree would have them.
ln -s "$build_dir/client/tolgrasp" "$build_dir/worker/tolgrasp-worker" \
  "$build_dir/coordinator/tolgrasp-coordinator" "$work/bin/"

log "munged"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --foreground --force --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/run/munged.pid" --seed-file="$work/munge/seed" \
  --log-file="$work/log/munged.log" > /dev/null 2>&1 &
pids+=($!)
for _ in $(seq 1 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || fail "munged did not start"

host=$(hostname -s)
# The node offers at least 4 CPUs (SlurmdParameters=config_overrides lets it claim more than the
# machine has), so the job-array phase fits: a coordinator batch (-c 1) and two worker tasks
# (-c 1 each) at once on a 2-core machine.
cpus=$(( $(nproc) < 4 ? 4 : $(nproc) ))
ctld_port=$(free_port); slurmd_port=$(free_port)
export SLURM_CONF="$work/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=tolgrasptest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmdParameters=config_overrides
SlurmdTimeout=30
InactiveLimit=0
KillWait=10
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=30 State=UP
CONF

log "slurmctld and slurmd (ports $ctld_port, $slurmd_port)"
slurmctld -D -i -f "$SLURM_CONF" > "$work/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$host" > "$work/log/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 1 100); do
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
  [ "$state" = "idle" ] && break
  sleep 0.2
done
[ "$state" = "idle" ] || fail "the node is '$state', not idle"

part="$repo_root/examples/parts/t_bracket.json"
job=(--perturbations 4000 --seed 21)
"$cli" plan "$part" "${job[@]}" --threads 2 --quiet --out "$work/local.json"

log "sbatch --wait deploy/slurm/tolgrasp.sbatch (two batches from one directory at once)"
# A free worker port: other tests on this machine may hold the default 50051.
export TOLGRASP_BIN="$work/bin" TOLGRASP_WORKER_PORT
TOLGRASP_WORKER_PORT=$(free_port)
cd "$work/submit"
TOLGRASP_OUT="$work/submit/a.json" sbatch --wait --nodes=1 --time=5 --parsable \
  "$repo_root/deploy/slurm/tolgrasp.sbatch" "$part" "${job[@]}" > a.id 2> a.err &
a=$!
# The second batch queues behind the first (--exclusive) and reuses the same directory.
sleep 1
# It asks for one CPU per task (-c 1): its worker must get --threads 1.
TOLGRASP_OUT="$work/submit/b.json" sbatch --wait --nodes=1 --cpus-per-task=1 --time=5 --parsable \
  "$repo_root/deploy/slurm/tolgrasp.sbatch" "$part" "${job[@]}" > b.id 2> b.err &
b=$!
wait "$a" || fail "batch a failed: $(cat a.err)"
wait "$b" || fail "batch b failed: $(cat b.err)"
for x in a b; do
  id=$(cut -d';' -f1 < "$x.id")
  want=$cpus; [ "$x" = "b" ] && want=1
  log="$work/submit/tolgrasp-$id.log"
  [ -f "$log" ] || fail "no job log $log"
  python3 "$deploy_test_dir/same_result.py" "$work/local.json" "$work/submit/$x.json" \
    || fail "batch $x differs from the local plan"
  if grep -iE "error|killed" "$log"; then fail "noise in the log of job $id (shutdown not clean)"; fi
  grep -Eq "listening on .*\(threads $want[,)]" "$log" || fail "the worker of job $id did not get $want threads"
done
# Per-job files only: nothing shared between batches is left in the submit directory.
leftover=$(ls "$work/submit" | grep -vE '^(a|b)\.(id|err|json)$|^tolgrasp-[0-9]+(-coordinator)?\.log$' || true)
[ -z "$leftover" ] || fail "files left in the submit directory: $leftover"
# Nothing of the jobs is still running.
if pgrep -f "$work/bin/tolgrasp-" > /dev/null; then fail "tolgrasp processes still running after the jobs"; fi

log "job-array variant: a coordinator batch, then workers as an array of 2 tasks that register"
run="$work/run"; mkdir -p "$run"
cd "$work/submit"
cjob=$(sbatch --parsable --time=5 "$repo_root/deploy/slurm/tolgrasp-coordinator.sbatch" "$run")
for _ in $(seq 1 100); do [ -s "$run/coordinator.addr" ] && break; sleep 0.2; done
[ -s "$run/coordinator.addr" ] || fail "the coordinator batch wrote no address"
coordinator=$(cat "$run/coordinator.addr")
wjob=$(sbatch --parsable --time=5 --array=1-2 --cpus-per-task=1 \
  "$repo_root/deploy/slurm/tolgrasp-workers.sbatch" "$run")
for _ in $(seq 1 150); do
  up=$("$cli" workers -c "$coordinator" 2>/dev/null | grep -c healthy || true)
  [ "$up" = "2" ] && break
  sleep 0.2
done
[ "$up" = "2" ] || fail "the coordinator sees $up of the array's 2 workers"
[ "$(ls "$run/workers" | wc -l)" = "2" ] || fail "registrations: $(ls -A "$run/workers")"
"$cli" submit "$part" "${job[@]}" -c "$coordinator" --wait --quiet --out "$work/submit/array.json" \
  || fail "the job on the array's workers failed"
python3 "$deploy_test_dir/same_result.py" "$work/local.json" "$work/submit/array.json" \
  || fail "the array's result differs from the local plan"
# Scale down: one task cancelled (it drains and deregisters), the coordinator lets it go.
scancel "${wjob}_1"
for _ in $(seq 1 150); do
  up=$("$cli" workers -c "$coordinator" 2>/dev/null | grep -c healthy || true)
  [ "$up" = "1" ] && [ ! -e "$run/workers/${wjob}_1" ] && break
  sleep 0.2
done
[ "$up" = "1" ] || fail "after scancel of task 1 the coordinator sees $up workers"
[ ! -e "$run/workers/${wjob}_1" ] || fail "task 1 did not deregister"
scancel "$wjob"
scancel "$cjob"
for _ in $(seq 1 150); do
  [ -z "$(squeue -h -j "$cjob,$wjob" 2>/dev/null)" ] && break
  sleep 0.2
done
[ -z "$(squeue -h -j "$cjob,$wjob" 2>/dev/null)" ] || fail "array or coordinator batch still queued: $(squeue -h -j "$cjob,$wjob")"
[ -z "$(ls -A "$run/workers")" ] || fail "registrations left: $(ls -A "$run/workers")"
[ ! -e "$run/coordinator.addr" ] || fail "coordinator.addr left after the coordinator batch ended"
if pgrep -f "$work/bin/tolgrasp-" > /dev/null; then fail "tolgrasp processes still running after the array"; fi
log "PASS"
