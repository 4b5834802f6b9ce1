#!/usr/bin/env bash
# Load figures of docs/results.md ("Coordinator under load"): a coordinator and one worker on
# loopback, CLIENTS concurrent gRPC clients submitting tiny jobs (t_bracket, 20 perturbations,
# density 2; bench/coordinator_load_bench), then the time of a full paged ListJobs over
# everything stored and the coordinator's RSS. Usage: bench/cluster_load.sh BUILD_DIR [JOBS] [CLIENTS] [RETAIN]
#   JOBS    total jobs submitted (default 10000)
#   CLIENTS concurrent submitting clients (default 8)
#   RETAIN  coordinator --retain (default 7d; e.g. 5s to measure RSS with retention deleting)
set -euo pipefail
build=${1:?usage: bench/cluster_load.sh BUILD_DIR [JOBS] [CLIENTS] [RETAIN]}
jobs=${2:-10000}
clients=${3:-8}
retain=${4:-7d}
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"' EXIT

"$build/worker/tolgrasp-worker" --listen 127.0.0.1:0 --threads 1 > "$tmp/worker.out" 2>/dev/null &
until grep -q "listening on" "$tmp/worker.out"; do sleep 0.05; done
worker=$(sed -n 's/.*listening on \([^ ]*\).*/\1/p' "$tmp/worker.out")
"$build/coordinator/tolgrasp-coordinator" --listen 127.0.0.1:0 --workers "$worker" \
  --db "$tmp/c.db" --retain "$retain" --max-jobs 100000 > "$tmp/coord.out" 2>"$tmp/coord.log" &
coord_pid=$!
until grep -q "listening on" "$tmp/coord.out"; do sleep 0.05; done
coord=$(sed -n 's/.*listening on \([^ ]*\).*/\1/p' "$tmp/coord.out")
part="$root/examples/parts/t_bracket.json"

"$build/bench/coordinator_load_bench" "$coord" "$part" "$jobs" "$clients"
echo "retain $retain: coordinator RSS $(awk '/VmRSS/ {printf "%.1f MiB", $2 / 1024}' "/proc/$coord_pid/status")"
