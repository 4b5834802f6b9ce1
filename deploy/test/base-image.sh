#!/usr/bin/env bash
# Builds the Debian 12 base images the container tests use, since no container registry is
# reachable from this machine: `debootstrap --variant=minbase bookworm` from the Debian mirror
# apt already uses, imported with `podman import` and tagged debian:bookworm and
# debian:bookworm-slim (one image, both tags: minbase is already slim). The rootfs tarball is
# cached by date under $TOLGRASP_CACHE_DIR (default /var/cache/tolgrasp) and rebuilt when it is
# older than $TOLGRASP_BASE_MAX_AGE_DAYS (default 7, so security updates arrive weekly); the
# image is re-imported when its date label differs from the tarball's.
# Cost: ~10 min when debootstrap runs (measured on this 2-core machine, under load), ~5 s otherwise.
#   deploy/test/base-image.sh            # makes sure of the images, prints the tag
#   deploy/test/base-image.sh --rootfs   # ... of the tarball only, prints its path (for chroots)
#   deploy/test/base-image.sh --check    # exit 0 if a usable tarball is cached, 1 if not (no work)
set -euo pipefail
source "$(dirname "$0")/common.sh"
require_root
require_cmd debootstrap
max_age="${TOLGRASP_BASE_MAX_AGE_DAYS:-7}"
mkdir -p "$cache_dir"
# The newest cached tarball, if it is young enough.
tarball=$(find "$cache_dir" -maxdepth 1 -name 'debian-bookworm-minbase-*.tar' -mtime "-$max_age" \
  2>/dev/null | sort | tail -n1)
if [ "${1:-}" = "--check" ]; then [ -n "$tarball" ]; exit; fi
if [ -z "$tarball" ]; then
  tarball="$cache_dir/debian-bookworm-minbase-$(date +%Y%m%d).tar"
  mirror=$(debian_mirror)
  [ -n "$mirror" ] || { echo "base-image: no Debian mirror in /etc/apt sources" >&2; exit 1; }
  log "debootstrap bookworm from $mirror (cached as $tarball)"
  root=$(mktemp -d "$cache_dir/rootfs.XXXXXX")
  trap 'rm -rf "$root"' EXIT
  debootstrap --variant=minbase bookworm "$root" "$mirror" > "$cache_dir/debootstrap.log" 2>&1 \
    || { tail -20 "$cache_dir/debootstrap.log" >&2; exit 1; }
  # Smaller and reproducible: no package lists or apt caches in the image.
  rm -rf "$root"/var/lib/apt/lists/* "$root"/var/cache/apt/*.bin "$root"/var/cache/apt/archives/*.deb
  tar -C "$root" --numeric-owner -cf "$tarball.part" .
  mv "$tarball.part" "$tarball"
  # Older days' tarballs are not needed any more.
  find "$cache_dir" -maxdepth 1 -name 'debian-bookworm-minbase-*.tar' ! -name "$(basename "$tarball")" -delete
fi
if [ "${1:-}" = "--rootfs" ]; then echo "$tarball"; exit 0; fi

if command -v podman > /dev/null 2>&1; then
  date_label=$(basename "$tarball" .tar); date_label=${date_label##*-}
  made=$(podman image inspect --format '{{index .Labels "org.tolgrasp.base-date"}}' debian:bookworm 2>/dev/null || true)
  if [ "$made" != "$date_label" ]; then
    log "podman import $tarball as debian:bookworm, debian:bookworm-slim"
    podman import --change "LABEL org.tolgrasp.base-date=$date_label" --change 'CMD ["/bin/bash"]' \
      "$tarball" localhost/debian:bookworm > /dev/null 2>&1
    podman tag localhost/debian:bookworm localhost/debian:bookworm-slim
  fi
  echo "debian:bookworm"
fi
