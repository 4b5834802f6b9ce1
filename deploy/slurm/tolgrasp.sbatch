#!/bin/bash
# One tolgrasp batch on a Slurm allocation: a worker on every node (all its CPUs), the
# coordinator on the first node, one job submitted and waited for; everything is stopped when
# the job ends or the allocation does. UNTESTED (no Slurm where this was written).
#
#   sbatch --nodes=8 deploy/slurm/tolgrasp.sbatch examples/parts/l_bracket.json --perturbations 100000
#
# Every argument is passed to `tolgrasp submit` (part file and plan options). Environment:
#   TOLGRASP_BIN   directory with tolgrasp, tolgrasp-worker, tolgrasp-coordinator (default: PATH)
#   TOLGRASP_OUT   result file (default: tolgrasp-$SLURM_JOB_ID.json in the submit directory)
#SBATCH --job-name=tolgrasp
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --exclusive
#SBATCH --time=01:00:00
#SBATCH --output=tolgrasp-%j.log
set -euo pipefail

bin="${TOLGRASP_BIN:-}"; [ -n "$bin" ] && bin="${bin%/}/"
out="${TOLGRASP_OUT:-$SLURM_SUBMIT_DIR/tolgrasp-$SLURM_JOB_ID.json}"
worker_port=50051
coordinator_port=50050
db="${TMPDIR:-/tmp}/tolgrasp-$SLURM_JOB_ID.db"
head_node=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n1)

# Workers: one per node, every CPU of the node. srun keeps them running in the background.
srun --nodes="$SLURM_JOB_NUM_NODES" --ntasks-per-node=1 --kill-on-bad-exit=0 \
  bash -c "exec ${bin}tolgrasp-worker --listen 0.0.0.0:$worker_port --insecure --threads \${SLURM_CPUS_ON_NODE:-\$(nproc)}" &
workers_step=$!

worker_list=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | sed "s/\$/:$worker_port/" | paste -sd, -)

# The coordinator runs in this batch step, on the first node.
"${bin}tolgrasp-coordinator" --listen "0.0.0.0:$coordinator_port" --insecure --workers "$worker_list" \
  --db "$db" > coordinator.addr 2> "coordinator-$SLURM_JOB_ID.log" &
coordinator_pid=$!

cleanup() {
  kill -TERM "$coordinator_pid" 2>/dev/null || true
  kill -TERM "$workers_step" 2>/dev/null || true   # srun forwards SIGTERM to the workers
  wait || true
  rm -f "$db" "$db-wal" "$db-shm" coordinator.addr
}
trap cleanup EXIT

# Wait (bounded) for the coordinator to bind and for every worker to be healthy.
for _ in $(seq 1 60); do
  grep -q "listening on" coordinator.addr 2>/dev/null && break
  sleep 1
done
for _ in $(seq 1 60); do
  down=$("${bin}tolgrasp" workers -c "$head_node:$coordinator_port" 2>/dev/null | grep -c DOWN || true)
  [ "$down" = "0" ] && break
  sleep 1
done

"${bin}tolgrasp" submit "$@" -c "$head_node:$coordinator_port" --wait --out "$out"
echo "result: $out"
