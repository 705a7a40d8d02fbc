#!/usr/bin/env bash
# `make demo` and `make test` on a fresh, minimal Debian 12 (debootstrap
# --variant=minbase, plus make), timed: what a new user's machine does,
# package installation included. Needs root and debootstrap; the chroot is
# removed at the end.
#   sudo bench/fresh_debian.sh REPO COMMIT
set -euo pipefail
repo=$(realpath "$1") commit=$2
root=$(mktemp -d /tmp/sera-debian.XXXXXX)
cleanup() {
  for m in dev sys proc; do umount -R "$root/$m" 2>/dev/null || true; done
  rm -rf --one-file-system "$root"
}
trap cleanup EXIT
stamp() { date +%s; }
t0=$(stamp)
debootstrap --variant=minbase bookworm "$root" http://deb.debian.org/debian > "$root.debootstrap.log" 2>&1
echo "debootstrap: $(( $(stamp) - t0 )) s (not part of the user's set-up)"
mount -t proc proc "$root/proc"; mount --rbind /sys "$root/sys"; mount --rbind /dev "$root/dev"
cp /etc/resolv.conf "$root/etc/resolv.conf"
git clone -q "$repo" "$root/root/sera"
git -C "$root/root/sera" checkout -q "$commit"
step() {  # name, command run in the chroot
  local t=$(stamp)
  chroot "$root" /bin/bash -c "$2" > "$root/root/$1.log" 2>&1 || { echo "$1 failed:"; tail -20 "$root/root/$1.log"; exit 1; }
  echo "$1: $(( $(stamp) - t )) s"
}
step make "export DEBIAN_FRONTEND=noninteractive; apt-get update -q && apt-get install -y -q --no-install-recommends make"
step deps "cd /root/sera && make deps"
step demo "cd /root/sera && make demo"
step test "cd /root/sera && make test"
grep -E "tests passed|failed out" "$root/root/test.log"
