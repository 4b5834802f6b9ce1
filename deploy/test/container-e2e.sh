#!/usr/bin/env bash
# End-to-end test of the container image: a coordinator and three worker containers on a
# podman network (names resolved by podman's DNS), a job submitted from the host to the
# coordinator's port published on 127.0.0.1, the result identical to a local `tolgrasp plan`;
# then a second job during which one worker container is killed, still identical. Also checks
# the image: non-root (uid 999), every library the programs load is present (ldd), no
# compiler, the HEALTHCHECK (`podman healthcheck run`) healthy for workers and coordinator, and
# the coordinator's database created on a named volume (the compose.yaml ownership fix); then
# deploy/compose.yaml itself with podman-compose (2 workers via dns:///worker, loopback port).
#   deploy/test/container-e2e.sh BUILD_DIR      (ctest -L container; ~2 min, see operations.md)
set -euo pipefail
source "$(dirname "$0")/common.sh"
build_dir="$(cd "${1:?usage: container-e2e.sh BUILD_DIR}" && pwd)"
require_root
require_cmd podman python3
"$deploy_test_dir/base-image.sh" --check \
  || skip "no Debian base image cached in $cache_dir (run deploy/test/base-image.sh once, ~10 min, or scripts/test --slow)"
"$deploy_test_dir/base-image.sh" > /dev/null
cli="$build_dir/client/tolgrasp"
run_id="tolgrasp-e2e-$$"
tag="tolgrasp:test-$$"   # per run; the layers below the binaries stay cached by podman
"$deploy_test_dir/build-image.sh" "$build_dir" "$tag"

work=$(mktemp -d "/tmp/$run_id.XXXXXX")
net="$run_id"
containers=()
cleanup() {
  local c
  for c in "${containers[@]}"; do podman rm -f -t 0 "$c" > /dev/null 2>&1 || true; done
  podman network rm -f "$net" > /dev/null 2>&1 || true
  podman rmi -f "$tag" > /dev/null 2>&1 || true
  podman volume rm -f "$run_id-data" > /dev/null 2>&1 || true
  if [ -n "${compose_up:-}" ]; then
    podman-compose -p "$run_id" -f "$repo_root/deploy/compose.yaml" down -v > /dev/null 2>&1 || true
    podman network rm -f "${run_id}_default" > /dev/null 2>&1 || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for c in "${containers[@]}"; do echo "--- logs of $c"; podman logs "$c" 2>&1 | tail -20; done; exit 1; }

podman network create "$net" > /dev/null
# Workers run with a read-only root file system, as deploy/k8s/worker.yaml has them.
# podman (without systemd) cannot schedule its periodic health checks and says so on stderr
# at every start; the checks are run explicitly below with `podman healthcheck run`.
start() {  # NAME ARGS... : a detached container on the test network
  local name="$1"; shift
  containers+=("$name")
  podman run -d --name "$name" --network "$net" --network-alias "${name#"$run_id"-}" "$@" \
    > /dev/null 2>> "$work/podman.log"
}
healthy() {  # CONTAINER : waits (bounded) until its HEALTHCHECK passes
  local i
  for i in $(seq 1 30); do
    # Exit 0 (and no output) when healthy; "unhealthy" and exit 1 otherwise.
    podman healthcheck run "$1" >> "$work/podman.log" 2>&1 && return 0
    sleep 1
  done
  return 1
}

log "image checks"
[ "$(podman run --rm "$tag" id -u 2>> "$work/podman.log")" = "999" ] || fail "image does not run as uid 999"
missing=$(podman run --rm "$tag" sh -c 'for b in /usr/local/bin/tolgrasp*; do ldd "$b"; done' 2>> "$work/podman.log" | grep -c "not found" || true)
[ "$missing" = "0" ] || fail "$missing libraries missing in the image"
if podman run --rm "$tag" sh -c 'command -v c++ || command -v gcc || command -v cmake' 2>> "$work/podman.log"; then
  fail "the runtime image holds build tools"
fi

log "three workers and a coordinator"
for w in w1 w2 w3; do
  start "$run_id-$w" --read-only "$tag" tolgrasp-worker --listen 0.0.0.0:50051 --insecure --threads 1
done
port=$(free_port)
podman volume create "$run_id-data" > /dev/null
start "$run_id-coordinator" -p "127.0.0.1:$port:50050" -e TOLGRASP_HEALTH_PORT=50050 \
  -v "$run_id-data:/var/lib/tolgrasp/data" "$tag" \
  tolgrasp-coordinator --listen 0.0.0.0:50050 --insecure --workers w1:50051,w2:50051,w3:50051 \
  --db /var/lib/tolgrasp/data/coordinator.db --health-interval 0.5
for c in w1 w2 w3 coordinator; do healthy "$run_id-$c" || fail "$c never became healthy"; done
podman exec "$run_id-coordinator" test -s /var/lib/tolgrasp/data/coordinator.db \
  || fail "the coordinator's database is not on the volume"
coordinator="127.0.0.1:$port"
for i in $(seq 1 30); do
  up=$("$cli" workers -c "$coordinator" 2>/dev/null | grep -c healthy || true)
  [ "$up" = "3" ] && break
  sleep 1
done
[ "$up" = "3" ] || fail "the coordinator sees $up of 3 workers healthy"

part="$repo_root/examples/parts/l_bracket.json"
log "job 1: submitted from the host, compared with a local plan"
job1=(--perturbations 3000 --seed 11)
"$cli" plan "$part" "${job1[@]}" --threads 2 --quiet --out "$work/local1.json"
"$cli" submit "$part" "${job1[@]}" --shards 12 -c "$coordinator" --wait --quiet --out "$work/cluster1.json" \
  || fail "job 1 failed"
python3 "$deploy_test_dir/same_result.py" "$work/local1.json" "$work/cluster1.json" || fail "job 1 differs"

log "job 2: worker w2 killed mid-job"
job2=(--perturbations 200000 --density 4 --seed 12)
"$cli" plan "$part" "${job2[@]}" --threads 2 --quiet --out "$work/local2.json"
id=$("$cli" submit "$part" "${job2[@]}" --shards 40 -c "$coordinator" --quiet)
# Kill once the job has started, and check it is still running when the worker is gone.
for i in $(seq 1 100); do
  "$cli" jobs -c "$coordinator" | grep -q "^$id .*RUNNING" && break
  sleep 0.1
done
sleep 0.5
podman kill "$run_id-w2" > /dev/null
state=$("$cli" jobs -c "$coordinator" | awk -v id="$id" '$1 == id {print $2}')
[ "$state" = "RUNNING" ] || fail "job 2 was $state, not RUNNING, when w2 was killed (make it longer)"
"$cli" watch "$id" -c "$coordinator" --quiet > /dev/null || fail "job 2 failed after w2 was killed"
"$cli" result "$id" -c "$coordinator" --quiet --out "$work/cluster2.json"
python3 "$deploy_test_dir/same_result.py" "$work/local2.json" "$work/cluster2.json" || fail "job 2 differs"
"$cli" workers -c "$coordinator" | grep -q DOWN || fail "the coordinator did not notice w2 is gone"

# deploy/compose.yaml with podman-compose: two worker replicas found by the coordinator through
# the service name (dns:///worker), the port published on 127.0.0.1, the named volume.
if command -v podman-compose > /dev/null 2>&1; then
  log "compose.yaml with podman-compose"
  compose_port=$(free_port)
  compose_up=1
  TOLGRASP_IMAGE="localhost/$tag" TOLGRASP_PORT="$compose_port" \
    podman-compose -p "$run_id" -f "$repo_root/deploy/compose.yaml" up -d > "$work/compose.log" 2>&1 \
    || { tail -20 "$work/compose.log"; fail "podman-compose up failed"; }
  containers+=("${run_id}_coordinator_1" "${run_id}_worker_1" "${run_id}_worker_2")
  for i in $(seq 1 40); do
    up=$("$cli" workers -c "127.0.0.1:$compose_port" 2>/dev/null | grep -c healthy || true)
    [ "$up" = "2" ] && break
    sleep 0.5
  done
  [ "$up" = "2" ] || fail "the compose coordinator sees $up of 2 workers through dns:///worker"
  published=$(podman port "${run_id}_coordinator_1" | sed -n 's|^50050/tcp -> ||p')
  [ "$published" = "127.0.0.1:$compose_port" ] || fail "compose publishes the coordinator on '$published', not 127.0.0.1 only"
  "$cli" submit "$part" "${job1[@]}" -c "127.0.0.1:$compose_port" --wait --quiet --out "$work/compose1.json" \
    || fail "the compose job failed"
  python3 "$deploy_test_dir/same_result.py" "$work/local1.json" "$work/compose1.json" || fail "the compose job differs"
  [ "$(podman exec "${run_id}_coordinator_1" stat -c %u /var/lib/tolgrasp/data/coordinator.db)" = "999" ] \
    || fail "the compose coordinator's database is not its own"
else
  echo "note: podman-compose not installed: deploy/compose.yaml not run (scripts/setup --deploy installs it)"
fi
log "PASS"
