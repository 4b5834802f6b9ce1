#!/bin/bash
# One tolgrasp batch on a Slurm allocation: a worker on every node (every CPU the allocation
# has there), the coordinator on the first node, one job submitted and waited for; everything
# is stopped when the job ends or the allocation does. Tested by deploy/test/slurm-e2e.sh
# (ctest -L slurm) on a one-node Slurm 22.05.
#
#   sbatch --nodes=8 deploy/slurm/tolgrasp.sbatch examples/parts/l_bracket.json --perturbations 100000
#
# Every argument is passed to `tolgrasp submit` (part file and plan options). Environment:
#   TOLGRASP_BIN          directory with tolgrasp, tolgrasp-worker, tolgrasp-coordinator
#                         (default: PATH, e.g. /usr/bin after installing the .deb)
#   TOLGRASP_OUT          result file (default: tolgrasp-$SLURM_JOB_ID.json in the submit directory)
#   TOLGRASP_WORKER_PORT  port of the workers (default 50051; --exclusive gives the batch whole nodes)
# Files: the job's log tolgrasp-<job>.log and the coordinator's tolgrasp-<job>-coordinator.log
# in the submit directory; the coordinator's database and address file in a per-job directory
# under $TMPDIR that is removed at the end. Two batches started from one directory share nothing.
#SBATCH --job-name=tolgrasp
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --exclusive
#SBATCH --time=01:00:00
#SBATCH --output=tolgrasp-%j.log
set -euo pipefail

bin="${TOLGRASP_BIN:-}"; [ -n "$bin" ] && bin="${bin%/}/"
out="${TOLGRASP_OUT:-$SLURM_SUBMIT_DIR/tolgrasp-$SLURM_JOB_ID.json}"
worker_port="${TOLGRASP_WORKER_PORT:-50051}"
run_dir=$(mktemp -d "${TMPDIR:-/tmp}/tolgrasp-$SLURM_JOB_ID.XXXXXX")
coordinator_log="$SLURM_SUBMIT_DIR/tolgrasp-$SLURM_JOB_ID-coordinator.log"
head_node=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n1)
# CPUs per worker: what the allocation gives one task on a node. With --exclusive and one task
# per node that is the whole node; -c/--cpus-per-task given to sbatch is honoured (srun in
# Slurm 22.05 does not inherit it, so it is passed on explicitly below).
cpus="${SLURM_CPUS_PER_TASK:-${SLURM_CPUS_ON_NODE:-1}}"

# Workers: one task per node, bound to $cpus CPUs, with as many evaluation threads. srun runs
# them as this job's first step (<job>.0) in the background.
srun --nodes="$SLURM_JOB_NUM_NODES" --ntasks-per-node=1 --cpus-per-task="$cpus" \
  --kill-on-bad-exit=0 \
  "${bin}tolgrasp-worker" --listen "0.0.0.0:$worker_port" --insecure --threads "$cpus" --grace 2 &
workers_step=$!

worker_list=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | sed "s/\$/:$worker_port/" | paste -sd, -)

# The coordinator runs in the batch step, on the first node, on a port the OS picks (so two
# batches on one node cannot clash); it prints the address it bound.
"${bin}tolgrasp-coordinator" --listen "0.0.0.0:0" --insecure --workers "$worker_list" \
  --db "$run_dir/coordinator.db" > "$run_dir/coordinator.addr" 2> "$coordinator_log" &
coordinator_pid=$!

cleanup() {
  # SIGINT to the worker tasks only (not SIGTERM or a signal to srun: Slurm reports those as a
  # cancelled or killed step, "error: *** STEP CANCELLED"). Workers treat SIGINT as SIGTERM: they drain
  # for --grace seconds and exit 0, so the step ends cleanly.
  scancel --quiet --signal=INT "$SLURM_JOB_ID.0" 2>/dev/null || true
  kill -TERM "$coordinator_pid" 2>/dev/null || true
  wait "$coordinator_pid" 2>/dev/null || true
  wait "$workers_step" 2>/dev/null || true
  rm -rf "$run_dir"
}
trap cleanup EXIT

# Wait (bounded) for the coordinator to bind and for every worker to be healthy.
coordinator=""
for _ in $(seq 1 60); do
  port=$(sed -n 's/.*listening on [^ ]*:\([0-9][0-9]*\).*/\1/p' "$run_dir/coordinator.addr" 2>/dev/null | head -n1)
  if [ -n "$port" ]; then coordinator="$head_node:$port"; break; fi
  kill -0 "$coordinator_pid" 2>/dev/null || break
  sleep 1
done
if [ -z "$coordinator" ]; then
  echo "tolgrasp.sbatch: the coordinator did not start; see $coordinator_log" >&2
  exit 1
fi
for _ in $(seq 1 60); do
  down=$("${bin}tolgrasp" workers -c "$coordinator" 2>/dev/null | grep -c DOWN || true)
  [ "$down" = "0" ] && break
  sleep 1
done

"${bin}tolgrasp" submit "$@" -c "$coordinator" --wait --quiet --out "$out"
echo "result: $out (workers: $SLURM_JOB_NUM_NODES x $cpus threads)"
