#!/usr/bin/env bash
# Many hosts on one machine: each worker in its own network namespace behind a veth pair, the
# coordinator in the root namespace reaching them over those links only (10.213.<i>.0/24; the
# workers listen on their namespace's loopback, in front of which a delay relay listens on the
# namespace's veth address). Checks, with every job's result compared with a local
# `tolgrasp plan`:
#   1. a job over the bare links (relays at 0 ms) is identical;
#   2. at cloud-region latency (20 +- 5 ms each way) the same job is identical; it prints the
#      per-job and per-shard overhead at 0 and 20 ms (a job of one shard per worker slot, and a
#      job of 240 small shards);
#   3. a partition: one worker's link goes down for 4 s mid-job, then comes back: identical;
#   4. a partition of every worker for 3 s mid-job, healed: the job still finishes, identical.
# Latency comes from deploy/test/delay_proxy.py, a userspace relay: this kernel has no netem qdisc
# (`tc qdisc add ... netem` says "Specified qdisc kind is unknown"), so `tc netem` delay, jitter and
# loss cannot be set here. Loss is not emulated (see delay_proxy.py). A partition is a real one:
# `ip link set ... down` on the veth, so the coordinator's TCP connections see silence, not resets.
#   deploy/test/netns-cluster.sh BUILD_DIR      (ctest -L netns; ~60-90 s)
# Prints "SKIP: <reason>" and exits 77 where it cannot run (not root, no `ip`, no netns support).
set -euo pipefail
source "$(dirname "$0")/common.sh"
build_dir="$(cd "${1:?usage: netns-cluster.sh BUILD_DIR}" && pwd)"
require_root
require_cmd ip python3
cli="$build_dir/client/tolgrasp"
worker_bin="$build_dir/worker/tolgrasp-worker"
coordinator_bin="$build_dir/coordinator/tolgrasp-coordinator"
workers=3
delay_ms=${TOLGRASP_NETNS_DELAY_MS:-20}
jitter_ms=${TOLGRASP_NETNS_JITTER_MS:-5}

run_id="tgns$$"
work=$(mktemp -d /tmp/tolgrasp-netns.XXXXXX)
pids=()
relay_pids=()
namespaces=()
cleanup() {
  local p
  for p in "${pids[@]}" "${relay_pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}" "${relay_pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  for ns in "${namespaces[@]}"; do ip netns del "$ns" 2>/dev/null || true; done
  if [ "${TOLGRASP_KEEP:-0}" = "1" ]; then echo "kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  for f in "$work"/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }; done
  exit 1
}

# Fails early, as a skip, where namespaces cannot be made (an unprivileged container, say).
ip netns add "$run_id-probe" 2>/dev/null || skip "cannot create network namespaces here (ip netns add failed)"
ip netns del "$run_id-probe"
# The subnet must be free on this machine.
if ip -4 addr show | grep -q "inet 10\.213\."; then skip "10.213.0.0/16 is already in use on this machine"; fi

log "$workers namespaces, each a worker behind a veth pair"
for i in $(seq 1 "$workers"); do
  ns="$run_id-w$i"
  host_if="tgh$$-$i"; ns_if="tgw$$-$i"
  # Interface names are at most 15 characters.
  host_if=${host_if:0:15}; ns_if=${ns_if:0:15}
  ip netns add "$ns"; namespaces+=("$ns")
  ip link add "$host_if" type veth peer name "$ns_if"
  ip link set "$ns_if" netns "$ns"
  ip addr add "10.213.$i.1/24" dev "$host_if"
  ip link set "$host_if" up
  ip netns exec "$ns" ip addr add "10.213.$i.2/24" dev "$ns_if"
  ip netns exec "$ns" ip link set "$ns_if" up
  ip netns exec "$ns" ip link set lo up
  echo "$host_if" > "$work/link$i"
  # The worker only on its namespace's loopback (each namespace has its own): reachable from
  # the coordinator through the relay alone.
  ip netns exec "$ns" "$worker_bin" --listen 127.0.0.1:50051 --threads 1 > "$work/worker$i.log" 2>&1 &
  pids+=($!)
done

start_relays() {  # DELAY_MS JITTER_MS
  local i p
  for p in "${relay_pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${relay_pids[@]}"; do wait "$p" 2>/dev/null || true; done
  relay_pids=()
  for i in $(seq 1 "$workers"); do
    ip netns exec "$run_id-w$i" python3 "$deploy_test_dir/delay_proxy.py" "10.213.$i.2:50052" \
      127.0.0.1:50051 --delay-ms "$1" --jitter-ms "$2" --seed "$i" > "$work/relay$i.log" 2>&1 &
    relay_pids+=($!)
  done
  for i in $(seq 1 "$workers"); do
    for _ in $(seq 1 50); do grep -q delay_proxy "$work/relay$i.log" 2>/dev/null && break; sleep 0.1; done
    grep -q delay_proxy "$work/relay$i.log" || fail "relay $i did not start"
  done
}
start_relays 0 0

port=$(free_port)
targets=$(for i in $(seq 1 "$workers"); do printf '10.213.%d.2:50052,' "$i"; done)
"$coordinator_bin" --listen "127.0.0.1:$port" --workers "${targets%,}" --db "$work/coordinator.db" \
  --health-interval 0.5 > "$work/coordinator.log" 2>&1 &
pids+=($!)
coordinator="127.0.0.1:$port"
wait_healthy() {  # N: how many workers must be healthy
  local up=0
  for _ in $(seq 1 60); do
    up=$("$cli" workers -c "$coordinator" 2>/dev/null | grep -c healthy || true)
    [ "$up" = "$1" ] && return 0
    sleep 0.5
  done
  fail "the coordinator sees $up of $1 workers healthy"
}
wait_healthy "$workers"

part="$repo_root/examples/parts/l_bracket.json"
now() { date +%s.%N; }
elapsed() { python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.3f}')" "$1" "$2"; }

# Job A: small (one shard per worker) and job B: the same perturbations in 240 shards.
jobA=(--perturbations 3000 --seed 31)
"$cli" plan "$part" "${jobA[@]}" --threads 2 --quiet --out "$work/localA.json"
run_job() {  # NAME SHARDS -> wall seconds on stdout; result in $work/NAME.json
  local t0 t1
  t0=$(now)
  "$cli" submit "$part" "${jobA[@]}" --shards "$2" -c "$coordinator" --wait --quiet --out "$work/$1.json" \
    > "$work/$1.submit.log" 2>&1 || fail "job $1 failed: $(tail -3 "$work/$1.submit.log")"
  t1=$(now)
  python3 "$deploy_test_dir/same_result.py" "$work/localA.json" "$work/$1.json" >&2 || fail "job $1 differs from the local plan"
  elapsed "$t0" "$t1"
}
log "1. bare links"
a0=$(run_job a0 "$workers"); b0=$(run_job b0 240)
log "2. latency $delay_ms +- $jitter_ms ms each way"
start_relays "$delay_ms" "$jitter_ms"
wait_healthy "$workers"
a1=$(run_job a1 "$workers"); b1=$(run_job b1 240)
python3 - "$a0" "$b0" "$a1" "$b1" "$delay_ms" "$workers" <<'PY'
import sys
a0, b0, a1, b1, d, w = map(float, sys.argv[1:])
print(f"overhead: job of {int(w)} shards {a0:.3f} s at 0 ms, {a1:.3f} s at {d:g} ms "
      f"(+{a1 - a0:.3f} s per job); 240 shards {b0:.3f} s vs {b1:.3f} s: "
      f"+{(b1 - b0) / (240 / w) * 1000:.1f} ms per shard per worker slot")
PY

# A job long enough to be cut in the middle: ~10-20 s on 3 single-thread workers sharing 2 cores.
jobC=(--perturbations 120000 --density 4 --seed 32)
"$cli" plan "$part" "${jobC[@]}" --threads 2 --quiet --out "$work/localC.json"
partition_job() {  # NAME SECONDS LINK_INDEX...
  local name=$1 seconds=$2 id state i
  shift 2
  id=$("$cli" submit "$part" "${jobC[@]}" --shards 60 -c "$coordinator" --quiet)
  for _ in $(seq 1 100); do
    "$cli" jobs -c "$coordinator" | grep -q "^$id .*RUNNING" && break
    sleep 0.1
  done
  sleep 1
  for i in "$@"; do ip link set "$(cat "$work/link$i")" down; done
  state=$("$cli" jobs -c "$coordinator" | awk -v id="$id" '$1 == id {print $2}')
  [ "$state" = "RUNNING" ] || fail "job $name was $state, not RUNNING, at the partition (make it longer)"
  sleep "$seconds"
  for i in "$@"; do ip link set "$(cat "$work/link$i")" up; done
  timeout 300 "$cli" watch "$id" -c "$coordinator" --quiet > /dev/null || fail "job $name failed after the partition"
  "$cli" result "$id" -c "$coordinator" --quiet --out "$work/$name.json"
  python3 "$deploy_test_dir/same_result.py" "$work/localC.json" "$work/$name.json" || fail "job $name differs"
}
log "3. partition: worker 2's link down for 4 s mid-job"
t0=$(now); partition_job c2 4 2; t1=$(now)
log "   finished $(elapsed "$t0" "$t1") s after submission, identical"
wait_healthy "$workers"
log "4. partition: every worker's link down for 3 s mid-job"
t0=$(now); partition_job call 3 $(seq 1 "$workers"); t1=$(now)
log "   finished $(elapsed "$t0" "$t1") s after submission, identical"
log "PASS"
