#!/usr/bin/env bash
# Install or remove the vehicle graph's boot service: the buoy system user, the systemd unit
# and the udev rules of the serial adapters. Run through `./buoy install-service [--dry-run]`
# and `./buoy remove-service [--dry-run]`; --dry-run prints what would be done and changes
# nothing. See deploy/README.md.
set -euo pipefail

DEPLOY=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=$(dirname "$DEPLOY")
UNIT=/etc/systemd/system/buoy.service
RULES=/etc/udev/rules.d/99-buoy-devices.rules
SYSUSERS=/etc/sysusers.d/buoy.conf

die() { echo "buoy: $*" >&2; exit 1; }

usage() { die "usage: deploy/service.sh install|remove [--dry-run]"; }
[ $# -ge 1 ] && [ $# -le 2 ] || usage
action=$1
dry_run=false
if [ $# -eq 2 ]; then [ "$2" = --dry-run ] && dry_run=true || usage; fi
[ "$dry_run" = true ] || [ "$(id -u)" = 0 ] || die "$action-service needs root (sudo), or --dry-run"

run() {  # CMD...: run it, or in a dry run print it
  if [ "$dry_run" = true ]; then echo "would run: $*"; else "$@"; fi
}

write() {  # DEST MODE: standard input into DEST, or in a dry run print what DEST would hold
  if [ "$dry_run" = true ]; then
    echo "would write $1:"
    sed 's/^/    /'
  else
    install -D -m "$2" /dev/stdin "$1"
  fi
}

install_service() {
  write "$SYSUSERS" 0644 <"$DEPLOY/buoy.sysusers"
  run systemd-sysusers "$SYSUSERS"
  write "$RULES" 0644 <"$DEPLOY/99-buoy-devices.rules"
  run udevadm control --reload-rules
  run udevadm trigger --subsystem-match=tty
  sed "s|@REPO@|$REPO|g" "$DEPLOY/buoy.service.in" | write "$UNIT" 0644
  run systemctl daemon-reload
  run systemctl enable --now buoy.service
  if grep -q FILL_ME "$DEPLOY/99-buoy-devices.rules"; then
    echo "buoy: the udev rules still hold FILL_ME: no /dev/buoy/* until the adapters' IDs are" \
      "filled in (deploy/README.md) and install-service is run again" >&2
  fi
  [ "$dry_run" = true ] || echo "buoy: the vehicle graph runs as user buoy in /var/lib/buoy:" \
    "journalctl -u buoy -f" >&2
}

remove_service() {
  if [ -f "$UNIT" ] || [ "$dry_run" = true ]; then run systemctl disable --now buoy.service; fi
  run rm -f "$UNIT" "$RULES" "$SYSUSERS"
  run systemctl daemon-reload
  run udevadm control --reload-rules
  echo "buoy: the user buoy and /var/lib/buoy (the bags) stay; userdel buoy removes the user" >&2
}

case "$action" in
  install) install_service ;;
  remove) remove_service ;;
  *) usage ;;
esac
