#!/usr/bin/env bash
# Tests `cmake --install` and the Debian package: cpack builds tolgrasp_<version>_amd64.deb
# from the install rules (cmake/install.cmake); its Depends must be runtime library packages
# only (computed by dpkg-shlibdeps: libgrpc++1.51, libprotobuf32, ..., no -dev), and its files
# the install layout. Then the .deb is installed with apt into a fresh Debian 12 container
# (the base image of the container tests, nothing else in it), which must pull in exactly what
# it needs; there `tolgrasp plan` on an installed example part must give the same result as
# the host's build, and the installed --help texts and sbatch script must be there.
#   deploy/test/deb-install.sh BUILD_DIR      (ctest -L deb; ~1-2 min)
set -euo pipefail
source "$(dirname "$0")/common.sh"
build_dir="$(cd "${1:?usage: deb-install.sh BUILD_DIR}" && pwd)"
require_root
require_cmd cpack dpkg-deb dpkg-shlibdeps podman python3
"$deploy_test_dir/base-image.sh" --check \
  || skip "no Debian base image cached in $cache_dir (run deploy/test/base-image.sh once, ~10 min, or scripts/test --slow)"
"$deploy_test_dir/base-image.sh" > /dev/null
cli="$build_dir/client/tolgrasp"
work=$(mktemp -d /tmp/tolgrasp-deb.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

log "cmake --install into a staging prefix"
DESTDIR="$work/stage" cmake --install "$build_dir" --prefix /usr > "$work/install.log"
for f in usr/bin/tolgrasp usr/bin/tolgrasp-worker usr/bin/tolgrasp-coordinator \
    usr/share/doc/tolgrasp/README.md usr/share/doc/tolgrasp/operations.md \
    usr/share/doc/tolgrasp/help/tolgrasp-plan.txt usr/share/doc/tolgrasp/help/tolgrasp-worker.txt \
    usr/share/doc/tolgrasp/examples/parts/l_bracket.json \
    usr/share/tolgrasp/deploy/slurm/tolgrasp.sbatch usr/share/tolgrasp/deploy/k8s/worker.yaml; do
  [ -e "$work/stage/$f" ] || fail "cmake --install did not install /$f"
done
grep -q -- "--perturbations" "$work/stage/usr/share/doc/tolgrasp/help/tolgrasp-plan.txt" \
  || fail "help/tolgrasp-plan.txt is not plan's --help"

log "cpack -G DEB"
(cd "$work" && cpack -G DEB --config "$build_dir/CPackConfig.cmake" -B "$work/pkg" > "$work/cpack.log" 2>&1) \
  || { tail -20 "$work/cpack.log"; fail "cpack failed"; }
deb=$(ls "$work"/pkg/tolgrasp_*.deb)
depends=$(dpkg-deb -f "$deb" Depends)
echo "$(basename "$deb"): $(du -k "$deb" | cut -f1) KiB, Depends: $depends"
for lib in libc6 libstdc++6 libgrpc++1.51 libprotobuf32 libsqlite3-0 libcairo2; do
  echo "$depends" | grep -q "\b$lib\b" || fail "Depends lacks $lib"
done
if echo "$depends" | grep -q -- "-dev\b"; then fail "Depends names a -dev package"; fi
dpkg-deb -c "$deb" > "$work/contents"
grep -q '\./usr/bin/tolgrasp-worker$' "$work/contents" || fail "the .deb has no /usr/bin/tolgrasp-worker"

log "apt-get install the .deb in a fresh debian:bookworm container"
part=/usr/share/doc/tolgrasp/examples/parts/l_bracket.json
job=(--perturbations 2000 --seed 31)
"$cli" plan "$repo_root/examples/parts/l_bracket.json" "${job[@]}" --threads 2 --quiet --out "$work/host.json"
mkdir -p "$work/out"
cp "$deb" "$work/out/"
podman run --rm --network host -v "$work/out:/out" localhost/debian:bookworm bash -c "
  set -e
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends /out/$(basename "$deb") > /out/apt.log
  tolgrasp --version
  tolgrasp plan $part ${job[*]} --threads 2 --quiet --out /out/deb.json
  tolgrasp-worker --help > /dev/null && tolgrasp-coordinator --help > /dev/null
  test -x /usr/share/tolgrasp/deploy/slurm/tolgrasp.sbatch
  ! command -v c++ > /dev/null
" > "$work/container.log" 2>&1 || { tail -20 "$work/container.log" "$work/out/apt.log"; fail "install or plan in the container failed"; }
python3 "$deploy_test_dir/same_result.py" "$work/host.json" "$work/out/deb.json" \
  || fail "the installed tolgrasp gives another result"
log "PASS"
