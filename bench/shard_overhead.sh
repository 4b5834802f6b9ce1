#!/usr/bin/env bash
# The cluster's per-shard and per-job overhead (docs/results.md "Cluster overhead"), for one or
# two builds in the same run so their figures compare under the same load:
#   bench/shard_overhead.sh BUILD_DIR[::COORDINATOR FLAGS] [BUILD_DIR[::FLAGS]...]
# e.g. bench/shard_overhead.sh build-before build/ci "build/ci::--max-shards-per-call 1": the
# flags after '::' go to that run's coordinator (here: this build with one shard per call).
# For each build: 2 single-threaded workers and a coordinator (--worker-slots 16) on loopback,
#   tiny     SHARDS one-perturbation shards of three_vertex (7 candidates): completions/s
#            (shards / the job's wall time) and the coordinator's CPU per shard (its
#            user + system time from /proc/PID/stat over the job, Submit included);
#   big      a 4,096-vertex part (bench/make_big_part.py; 896 candidates at density 0.02,
#            1 angle), N = BIG_N in BIG_N / 2 shards, a new seed (a job no worker holds) each of
#            3 times: the job's wall time against the local plan's (2 threads), and CPU: the
#            coordinator's and the workers' for the job against the local CLI's for the same
#            plan (user + system); their difference is the cluster's CPU overhead per job.
# SHARDS (default 20000) and BIG_N (default 64) come from the environment. Prints one line per
# build and figure; the coordinator's CPU is the figure to read on a loaded machine.
set -euo pipefail
shards=${SHARDS:-20000}
big_n=${BIG_N:-64}
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$tmp"; }
trap cleanup EXIT
python3 "$root/bench/make_big_part.py" 4096 > "$tmp/big.json"

# utime + stime of every thread of the process, live or exited, in ns (ticks of 1/CLK_TCK s).
tick_ns=$((1000000000 / $(getconf CLK_TCK)))
cpu_ns() { sed 's/.*) //' "/proc/$1/stat" | awk -v t=$tick_ns '{printf "%.0f\n", ($12 + $13) * t}'; }
field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }

for spec in "$@"; do
  build=${spec%%::*}
  flags=()
  if [[ "$spec" == *::* ]]; then read -r -a flags <<< "${spec#*::}"; fi
  run="$tmp/$(basename "$(dirname "$build")")-$(basename "$build")-$RANDOM"
  mkdir -p "$run"
  workers=""
  for i in 0 1; do
    "$build/worker/tolgrasp-worker" --listen 127.0.0.1:0 --threads 1 > "$run/w$i.out" 2>/dev/null &
    pids+=($!)
    until grep -qs "listening on" "$run/w$i.out"; do sleep 0.05; done
    workers="$workers${workers:+,}$(sed -n 's/.*listening on \([^ ]*\).*/\1/p' "$run/w$i.out")"
  done
  "$build/coordinator/tolgrasp-coordinator" --listen 127.0.0.1:0 --workers "$workers" \
    --db "$run/c.db" --worker-slots 16 "${flags[@]}" > "$run/c.out" 2> "$run/c.log" &
  coord_pid=$!
  pids+=($coord_pid)
  until grep -qs "listening on" "$run/c.out"; do sleep 0.05; done
  coord=$(sed -n 's/.*listening on \([^ ]*\).*/\1/p' "$run/c.out")
  cli="$build/client/tolgrasp"
  sleep 0.5  # first health probes

  before=$(cpu_ns $coord_pid)
  "$cli" submit "$root/examples/parts/three_vertex.json" -c "$coord" --perturbations "$shards" \
    --density 0.5 --angles 1 --shard-size 1 --wait --quiet --out "$run/tiny.json" > /dev/null
  after=$(cpu_ns $coord_pid)
  wall=$(field "$run/tiny.json" wall_time_seconds)
  python3 - "$spec" "$shards" "$wall" "$before" "$after" <<'PY'
import sys
build, shards, wall, before, after = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
cpu = (after - before) / 1e9
print(f"{build}: tiny: {shards} shards in {wall:.3f} s = {shards / wall:,.0f} completions/s; "
      f"coordinator CPU {cpu:.3f} s = {cpu / shards * 1e6:.1f} us per shard")
PY

  w0_pid=${pids[0]}; w1_pid=${pids[1]}
  for rep in 1 2 3; do
    # A new seed each time: a new job, which no worker holds yet (as every job is at first).
    local_cpu=$( { /usr/bin/time -f "%U %S %e" "$cli" plan "$tmp/big.json" --perturbations "$big_n" \
      --density 0.02 --angles 1 --seed "$rep" --threads 2 --quiet --out "$run/big-local.json" \
      > /dev/null; } 2>&1 | tail -1)
    before=$(cpu_ns $coord_pid); wb=$(( $(cpu_ns $w0_pid) + $(cpu_ns $w1_pid) ))
    start=$(date +%s.%N)
    "$cli" submit "$tmp/big.json" -c "$coord" --perturbations "$big_n" --density 0.02 --angles 1 \
      --seed "$rep" --shard-size 2 --wait --quiet --out "$run/big.json" > /dev/null
    end=$(date +%s.%N)
    after=$(cpu_ns $coord_pid); wa=$(( $(cpu_ns $w0_pid) + $(cpu_ns $w1_pid) ))
    python3 - "$spec" "$run/big.json" "$run/big-local.json" "$before" "$after" "$start" "$end" \
      "$big_n" "$rep" "$wb" "$wa" $local_cpu <<'PY'
import json, sys
a = sys.argv
build, path, local_path = a[1], a[2], a[3]
before, after, start, end, n, rep, wb, wa = int(a[4]), int(a[5]), float(a[6]), float(a[7]), int(a[8]), a[9], int(a[10]), int(a[11])
local_cpu, local_wall = float(a[12]) + float(a[13]), float(a[14])
r = json.load(open(path))
local = json.load(open(local_path))["wall_time_seconds"]
cpu, wcpu = (after - before) / 1e9, (wa - wb) / 1e9
wall = r["wall_time_seconds"]
print(f"{build}: big #{rep}: 4096 vertices, {len(r['candidates'])} candidates, N {n} in {n // 2} shards: "
      f"job wall {wall * 1e3:.0f} ms (local plan, 2 threads: {local * 1e3:.0f} ms; overhead {(wall - local) * 1e3:.0f} ms); "
      f"submit-to-result {(end - start) * 1e3:.0f} ms vs local CLI {local_wall * 1e3:.0f} ms; "
      f"CPU: coordinator {cpu * 1e3:.0f} ms ({cpu / (n // 2) * 1e3:.2f} ms per shard), workers {wcpu * 1e3:.0f} ms, "
      f"local CLI {local_cpu * 1e3:.0f} ms: cluster CPU overhead {(cpu + wcpu - local_cpu) * 1e3:.0f} ms")
PY
  done
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  pids=()
done
