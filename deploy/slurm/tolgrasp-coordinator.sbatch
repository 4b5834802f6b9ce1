#!/bin/bash
# A long-lived tolgrasp coordinator as its own Slurm job, for clusters whose workers are
# scaled separately as job arrays (deploy/slurm/tolgrasp-workers.sbatch). RUN_DIR must be on a
# file system every node sees (your home or project directory): the coordinator keeps its
# database there (jobs survive a restart of this batch), reads the workers' registrations from
# RUN_DIR/workers/ every 5 s, and writes the address clients use to RUN_DIR/coordinator.addr.
# Tested by deploy/test/slurm-e2e.sh (ctest -L slurm) on a one-node Slurm 22.05.
#
#   mkdir -p ~/tolgrasp-run
#   sbatch deploy/slurm/tolgrasp-coordinator.sbatch ~/tolgrasp-run
#   sbatch --array=1-50 -c 8 deploy/slurm/tolgrasp-workers.sbatch ~/tolgrasp-run
#   tolgrasp submit part.json -c "$(cat ~/tolgrasp-run/coordinator.addr)" --wait
#   scancel <workers job>[_<task>]        # workers drain and deregister; add arrays to grow
#
# Environment: TOLGRASP_BIN (directory of the programs; default PATH), TOLGRASP_COORDINATOR_PORT
# (default 0: a port the OS picks, written to coordinator.addr). Extra arguments are passed to
# tolgrasp-coordinator (e.g. --tokens FILE, --retain 7d).
#SBATCH --job-name=tolgrasp-coordinator
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=7-00:00:00
#SBATCH --output=tolgrasp-coordinator-%j.log
set -euo pipefail

run="${1:?usage: sbatch tolgrasp-coordinator.sbatch RUN_DIR [coordinator options]}"
shift
run=$(cd "$run" && pwd)
bin="${TOLGRASP_BIN:-}"; [ -n "$bin" ] && bin="${bin%/}/"
port="${TOLGRASP_COORDINATOR_PORT:-0}"
mkdir -p "$run/workers"

"${bin}tolgrasp-coordinator" --listen "0.0.0.0:$port" --insecure --workers "file:$run/workers" \
  --resolve-interval 5 --db "$run/coordinator.db" "$@" > "$run/.coordinator.out" &
coordinator_pid=$!
stop() {
  rm -f "$run/coordinator.addr"
  kill -TERM "$coordinator_pid" 2>/dev/null || true
  wait "$coordinator_pid" 2>/dev/null || true
}
trap stop EXIT
trap 'exit 0' TERM INT

# Publish host:port once it is bound (written, then renamed: readers never see half a line).
for _ in $(seq 1 60); do
  bound=$(sed -n 's/.*listening on [^ ]*:\([0-9][0-9]*\).*/\1/p' "$run/.coordinator.out" 2>/dev/null | head -n1)
  [ -n "$bound" ] && break
  kill -0 "$coordinator_pid" 2>/dev/null || { echo "tolgrasp-coordinator.sbatch: the coordinator exited" >&2; exit 1; }
  sleep 1
done
[ -n "$bound" ] || { echo "tolgrasp-coordinator.sbatch: the coordinator did not bind in 60 s" >&2; exit 1; }
echo "$(hostname):$bound" > "$run/.coordinator.addr.tmp"
mv "$run/.coordinator.addr.tmp" "$run/coordinator.addr"
echo "coordinator: $(cat "$run/coordinator.addr") (workers from $run/workers)"
# Until the time limit or scancel (SIGTERM: the trap stops the coordinator; running jobs stay
# in the database and resume when the batch is started again).
wait "$coordinator_pid"
