#!/usr/bin/env bash
# Validates deploy/k8s without a cluster (k8s-validator/validate.mjs says how: the Kubernetes
# 1.27 API schema through kubernetes-models' validators, strict unknown-field checks through
# TypeScript on the same schema's interfaces, and the cross-object settings), then shows the
# validator can fail: a broken copy (an unknown field, a wrong type, threads that differ from
# the CPU request, a drain longer than the grace period) must be refused naming all four. The npm packages (pinned in k8s-validator/package.json) are installed once
# into $TOLGRASP_CACHE_DIR. Cost: ~10 s idle, ~40 s on a loaded machine (plus ~60 s for the first npm install).
#   deploy/test/k8s-validate.sh          (ctest -L k8s)
set -euo pipefail
source "$(dirname "$0")/common.sh"
require_cmd node npm
src="$deploy_test_dir/k8s-validator"
key=$(cat "$src/package.json" | md5sum | cut -c1-12)
tool="$cache_dir/k8s-validator-$key"
if [ ! -d "$tool/node_modules/kubernetes-models" ] || [ ! -d "$tool/node_modules/typescript" ]; then
  mkdir -p "$tool" 2> /dev/null || skip "cannot write the cache $cache_dir (set TOLGRASP_CACHE_DIR)"
  export npm_config_cache="$tool/.npm"   # npm's own cache too: no writable HOME needed
  cp "$src/package.json" "$tool/"
  log "npm install (kubernetes-models, yaml, typescript) into $tool"
  if ! npm install --prefix "$tool" --no-audit --no-fund --no-package-lock --silent > "$tool/npm.log" 2>&1; then
    tail -5 "$tool/npm.log"
    rm -rf "$tool/node_modules"
    skip "npm install of the validator failed (no npm registry reachable?)"
  fi
fi
cp "$src/validate.mjs" "$tool/validate.mjs"
node "$tool/validate.mjs" "$repo_root/deploy/k8s"

# A broken copy must be refused, naming each of four independent problems (one run: tsc is
# the slow part).
work=$(mktemp -d /tmp/tolgrasp-k8s.XXXXXX)
trap 'rm -rf "$work"' EXIT
cp -r "$repo_root/deploy/k8s" "$work/k8s"
sed -i -e 's/publishNotReadyAddresses/publishNotReadyAdresses/' -e 's/replicas: 4/replicas: four/' \
  -e 's/--threads=$(TOLGRASP_THREADS)/--threads=8/' -e 's/--grace=5/--grace=12/' "$work/k8s/worker.yaml"
if node "$tool/validate.mjs" "$work/k8s" > "$work/out" 2>&1; then
  echo "FAIL: the broken copy was accepted"; cat "$work/out"; exit 1
fi
for expected in "known properties, and '\"publishNotReadyAdresses\"'" "/spec/replicas must be integer" \
    "--threads 8 differs from the CPU request 2" "terminationGracePeriodSeconds 15 < preStop 6 + --grace 12"; do
  grep -qF -- "$expected" "$work/out" || { echo "FAIL: no '$expected' in"; cat "$work/out"; exit 1; }
  echo "refused as expected: $expected"
done
log "PASS"
