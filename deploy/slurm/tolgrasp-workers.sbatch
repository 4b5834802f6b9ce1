#!/bin/bash
# tolgrasp workers as a Slurm job array, scaled separately from the coordinator
# (deploy/slurm/tolgrasp-coordinator.sbatch, whose RUN_DIR this is). Each array task runs one
# worker with the task's CPUs (-c) as its threads, on a port the OS picks (several tasks can
# share a node), and registers it as RUN_DIR/workers/<job>_<task> = host:port; the coordinator
# re-reads that directory every 5 s. On scancel (SIGTERM to the task) or 60 s before the time
# limit (SIGINT) the registration is removed and the worker drains for --grace seconds. Tested by deploy/test/slurm-e2e.sh (ctest -L slurm).
#
#   sbatch --array=1-50 -c 8 deploy/slurm/tolgrasp-workers.sbatch ~/tolgrasp-run
#
# Environment: TOLGRASP_BIN (directory of the programs; default PATH). Extra arguments are
# passed to tolgrasp-worker (e.g. --max-candidates N).
#SBATCH --job-name=tolgrasp-workers
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=4
#SBATCH --time=1-00:00:00
#SBATCH --signal=B:INT@60
#SBATCH --output=tolgrasp-workers-%A_%a.log
set -euo pipefail

run="${1:?usage: sbatch --array=1-N tolgrasp-workers.sbatch RUN_DIR [worker options]}"
shift
run=$(cd "$run" && pwd)
bin="${TOLGRASP_BIN:-}"; [ -n "$bin" ] && bin="${bin%/}/"
cpus="${SLURM_CPUS_PER_TASK:-${SLURM_CPUS_ON_NODE:-1}}"
name="${SLURM_ARRAY_JOB_ID:-$SLURM_JOB_ID}_${SLURM_ARRAY_TASK_ID:-0}"
mkdir -p "$run/workers"
out=$(mktemp "${TMPDIR:-/tmp}/tolgrasp-worker-$name.XXXXXX")

"${bin}tolgrasp-worker" --listen "0.0.0.0:0" --insecure --threads "$cpus" --grace 2 "$@" > "$out" &
worker_pid=$!
stop() {
  # Deregister first, so the coordinator sends nothing new while the worker drains.
  rm -f "$run/workers/$name"
  kill -TERM "$worker_pid" 2>/dev/null || true
  wait "$worker_pid" 2>/dev/null || true
  rm -f "$out"
}
trap stop EXIT
trap 'exit 0' TERM INT

for _ in $(seq 1 60); do
  port=$(sed -n 's/.*listening on [^ ]*:\([0-9][0-9]*\).*/\1/p' "$out" | head -n1)
  [ -n "$port" ] && break
  kill -0 "$worker_pid" 2>/dev/null || { echo "tolgrasp-workers.sbatch: the worker exited" >&2; exit 1; }
  sleep 1
done
[ -n "$port" ] || { echo "tolgrasp-workers.sbatch: the worker did not bind in 60 s" >&2; exit 1; }
echo "$(hostname):$port" > "$run/workers/.$name.tmp"
mv "$run/workers/.$name.tmp" "$run/workers/$name"
echo "worker $name: $(cat "$run/workers/$name") (threads $cpus)"
wait "$worker_pid"
