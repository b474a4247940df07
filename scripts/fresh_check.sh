#!/usr/bin/env bash
# The honest test of the Quick start: a minimal Debian 12 root (debootstrap --variant=minbase),
# a clean clone of HEAD bind-mounted into it, and both Quick-start commands run there as a new
# user would. Not part of CI: it needs Debian's mirror and about 30 minutes. Run as root:
#   scripts/fresh_check.sh [WORKDIR]      (default: a new folder under /var/tmp)
# Prints the timings; the logs stay in WORKDIR/logs. Exit 0 when both commands passed.
set -euo pipefail
cd "$(dirname "$0")/.."
[ "$(id -u)" -eq 0 ] || { echo "fresh_check: run as root (debootstrap, chroot)" >&2; exit 2; }
command -v debootstrap >/dev/null || {
  echo "fresh_check: needs debootstrap (apt-get install debootstrap)" >&2; exit 2; }
work=${1:-$(mktemp -d /var/tmp/dhosmc-fresh.XXXXXX)}
root=$work/root logs=$work/logs
mkdir -p "$root" "$logs"
# The mirror this machine's apt uses (deb822 .sources or a classic sources.list).
mirror=$(grep -hs '^URIs:' /etc/apt/sources.list.d/*.sources | awk '{print $2}' | grep -v security | head -1)
[ -n "$mirror" ] || mirror=$(grep -hs '^deb ' /etc/apt/sources.list | awk '{print $2}' | head -1)
[ -n "$mirror" ] || { echo "fresh_check: no Debian mirror found in /etc/apt" >&2; exit 2; }

mounted=()
cleanup() {
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount -l "${mounted[$i]}" 2>/dev/null || true; done
}
trap cleanup EXIT
bind() { mkdir -p "$2"; mount --bind "$1" "$2"; mounted+=("$2"); }

seconds() { date +%s.%N; }
t0=$(seconds)
if [ ! -x "$root/usr/bin/apt-get" ]; then
  echo "fresh_check: debootstrap bookworm into $root from the system's mirror" >&2
  debootstrap --variant=minbase bookworm "$root" "$mirror" >"$logs/debootstrap.log" 2>&1
fi
t1=$(seconds)
cp /etc/resolv.conf "$root/etc/resolv.conf"
src=$work/clone
rm -rf "$src"
git clone -q "$(pwd)" "$src"  # what is committed, nothing else
bind /proc "$root/proc"; bind /sys "$root/sys"; bind /dev "$root/dev"
bind /dev/pts "$root/dev/pts"; bind "$src" "$root/src"
mkdir -p "$root/dev/shm"

run() {  # run NAME COMMAND: in the fresh root, timed, logged
  local name=$1; shift
  local start end rc=0
  start=$(seconds)
  chroot "$root" /usr/bin/env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    LANG=C.UTF-8 CI=true bash -c "cd /src && $*" >"$logs/$name.log" 2>&1 || rc=$?
  end=$(seconds)
  printf 'fresh_check: %-28s exit %d in %6.0f s (log %s)\n' "$name" "$rc" \
    "$(awk "BEGIN{print $end - $start}")" "$logs/$name.log"
  return $rc
}
status=0
printf 'fresh_check: debootstrap took %.0f s\n' "$(awk "BEGIN{print $t1 - $t0}")"
run paper-fresh-machine scripts/paper.sh || status=1
if [ $status -eq 0 ]; then
  ls "$src"/out/paper/*.png >/dev/null || { echo "fresh_check: no figures in out/paper" >&2; status=1; }
  # Quick start (1) again from a clean clone with the packages present (the 3-minute target).
  rm -rf "$src/build" "$src/out"
  run paper-packages-present scripts/paper.sh || status=1
fi
run test-all scripts/test.sh || status=1
tail -n 3 "$logs/test-all.log" | sed 's/^/fresh_check: | /'
[ $status -eq 0 ] && echo "fresh_check: both Quick-start commands passed in a fresh Debian 12 root"
exit $status
