# Shared by the deploy tests (sourced): where the caches live, how podman is run, and the
# one-line skip convention. A test that cannot run here prints "SKIP: <reason>" and exits 77,
# which ctest reports as skipped (SKIP_RETURN_CODE 77 in tests/deploy/CMakeLists.txt).
deploy_test_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo_root="$(cd "$deploy_test_dir/../.." && pwd)"
# Caches that survive between runs (the base image is rebuilt once a day at most).
if [ "$(id -u)" -eq 0 ]; then default_cache=/var/cache/tolgrasp; else default_cache="${XDG_CACHE_HOME:-$HOME/.cache}/tolgrasp"; fi
cache_dir="${TOLGRASP_CACHE_DIR:-$default_cache}"
export CONTAINERS_CONF="$deploy_test_dir/containers.conf"

skip() { echo "SKIP: $*"; exit 77; }
log() { echo "[$(date +%H:%M:%S)] $*"; }

require_root() { [ "$(id -u)" -eq 0 ] || skip "needs root (podman, chroot and Slurm tests run as root)"; }
require_cmd() {
  local c
  for c in "$@"; do
    command -v "$c" > /dev/null 2>&1 || skip "$c is not installed (scripts/setup --deploy installs it)"
  done
}
# The Debian mirror apt already uses on this machine (the first deb822 or one-line source).
debian_mirror() {
  local m
  m=$(grep -hE '^URIs:' /etc/apt/sources.list.d/*.sources 2>/dev/null | awk '{print $2}' | grep -v security | head -n1)
  [ -n "$m" ] || m=$(grep -hE '^deb ' /etc/apt/sources.list 2>/dev/null | awk '{print $2}' | head -n1)
  echo "$m"
}
# A free TCP port on loopback (bound by nothing at the time of the call).
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
