#!/usr/bin/env bash
# Does `./buoy demo` work on a really fresh Debian 12? Make a minimal root (debootstrap
# --variant=minbase bookworm, with python3, git and ca-certificates only, as the debian:12
# image or a minimal server has), clone this repository's HEAD into it and run `./buoy demo`
# there as root in a chroot: the first run must install every Debian package it needs.
#
#   sudo tools/fresh_debian_check.sh [--keep] [DIR]
#
# DIR (new or empty; default: a new directory under /var/tmp) is the root; it is removed
# afterwards unless --keep. Needs root, debootstrap (apt-get install debootstrap), Debian's
# mirror and PyPI: about 2 GB and 8 to 10 minutes on two cores, most of it downloads. The
# host's CA bundle is copied in, so a network that inspects TLS with its own certificate
# authority works as on the host. Exit status:
# the demo's (0 when the mission completes).
set -euo pipefail

MIRROR=${DEBIAN_MIRROR:-http://deb.debian.org/debian}
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
die() { echo "fresh_debian_check: $*" >&2; exit 2; }

keep=false
[ "${1:-}" = --keep ] && { keep=true; shift; }
[ "$(id -u)" = 0 ] || die "run it as root (debootstrap and chroot need it)"
command -v debootstrap >/dev/null || die "debootstrap not found: apt-get install debootstrap"
root=${1:-$(mktemp -d /var/tmp/buoy-fresh-debian-XXXXXX)}
[ ! -e "$root" ] || [ -z "$(ls -A "$root")" ] || die "$root is not empty: give a new or an empty directory"

mounted=()
cleanup() {
  local i
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount "${mounted[$i]}" || true; done
  if [ "$keep" = false ]; then rm -rf --one-file-system "$root"; else echo "root kept: $root"; fi
}
trap cleanup EXIT

debootstrap --variant=minbase --include=python3,git,ca-certificates bookworm "$root" "$MIRROR"
cp /etc/ssl/certs/ca-certificates.crt "$root/etc/ssl/certs/ca-certificates.crt"
cp /etc/resolv.conf "$root/etc/resolv.conf"
git clone --quiet --no-local "$REPO" "$root/buoy"
# ptys for the emulated devices, shared memory for DDS, /proc for everything
for dir in proc sys dev dev/pts; do
  mount --bind "/$dir" "$root/$dir"
  mounted+=("$root/$dir")
done

passed=()
for name in http_proxy https_proxy no_proxy HTTP_PROXY HTTPS_PROXY NO_PROXY PIP_INDEX_URL; do
  [ -n "${!name:-}" ] && passed+=("$name=${!name}")
done
chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 PATH=/usr/sbin:/usr/bin:/sbin:/bin \
  PIP_CERT=/etc/ssl/certs/ca-certificates.crt "${passed[@]}" \
  /bin/bash -c 'cd /buoy && ./buoy demo'
