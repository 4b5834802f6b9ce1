#!/usr/bin/env bash
# Builds the project image for the tests: deploy/Dockerfile's `prebuilt` target, i.e. the
# same slim runtime stage as the default target, with the three programs COPIED from a host
# build tree instead of compiled in a build stage (the host is Debian 12 too, so the binaries
# load the same runtime libraries; seconds instead of a ~20 min compile on 2 cores).
#   deploy/test/build-image.sh BUILD_DIR [TAG]     (TAG default: tolgrasp:test)
# Needs the base image (deploy/test/base-image.sh). Cost: ~30-60 s (apt-get of the runtime
# libraries from the Debian mirror; cached by podman afterwards: ~3 s).
set -euo pipefail
source "$(dirname "$0")/common.sh"
require_root
require_cmd podman
build_dir="$(cd "${1:?usage: build-image.sh BUILD_DIR [TAG]}" && pwd)"
tag="${2:-tolgrasp:test}"
ctx=$(mktemp -d /tmp/tolgrasp-image-ctx.XXXXXX)
trap 'rm -rf "$ctx"' EXIT
mkdir -p "$ctx/prebuilt"
for b in client/tolgrasp worker/tolgrasp-worker coordinator/tolgrasp-coordinator; do
  [ -x "$build_dir/$b" ] || { echo "build-image: $build_dir/$b is not built" >&2; exit 1; }
  install -m 0755 -s "$build_dir/$b" "$ctx/prebuilt/"
done
cp -r "$repo_root/examples" "$ctx/examples"
# The runtime stage without binaries keeps a tag of its own, so its layers (the apt-get of the
# runtime libraries) stay cached when per-run images are removed.
log "podman build --target runtime-base -t tolgrasp:runtime-base"
podman build --format docker --network host --target runtime-base -t tolgrasp:runtime-base \
  -f "$repo_root/deploy/Dockerfile" "$ctx" > "$ctx/build.log" 2>&1 \
  || { tail -30 "$ctx/build.log" >&2; exit 1; }
log "podman build --target prebuilt -t $tag"
podman build --format docker --network host --target prebuilt -t "$tag" \
  -f "$repo_root/deploy/Dockerfile" "$ctx" > "$ctx/build.log" 2>&1 \
  || { tail -30 "$ctx/build.log" >&2; exit 1; }
size=$(podman image inspect --format '{{.Size}}' "$tag")
echo "image $tag: $((size / 1000000)) MB"
