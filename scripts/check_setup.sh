#!/usr/bin/env bash
# Checks that everything a profile of scripts/requirements.txt provides is present, naming the
# Debian package of whatever is missing (exit 1).
#   scripts/check_setup.sh [paper|test]
#   scripts/check_setup.sh --trace FILE   every program FILE (strace -f -e trace=execve output)
#       shows executed comes from a listed package, one of their dependencies, or the base
#       system (priority required); anything else is a missing line in requirements.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
req=scripts/requirements.txt
python=/usr/bin/python3

if [ "${1:-}" = --trace ]; then
  trace=${2:?"check_setup: --trace needs the trace file"}
  root=$(pwd -P)
  mapfile -t listed < <(awk '!/^#/ && NF >= 2 {print $2}' "$req")
  # Allowed: the listed packages, what they depend on, and the base system.
  declare -A allowed=()
  while read -r p; do allowed[$p]=1; done < <(
    apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks \
      --no-replaces --no-enhances "${listed[@]}" 2>/dev/null | grep -v '^ ' | sed 's/:.*//'
    dpkg-query -W -f='${Package} ${Priority} ${Essential}\n' |
      awk '$2 == "required" || $3 == "yes" {print $1}')
  bad=0
  # Programs that ran (an execve that did not fail with ENOENT: "<unfinished ...>" lines count),
  # and names that were looked for on PATH and never found.
  mapfile -t ran < <(awk '/execve\("/ && !/= -1 ENOENT/ {
      match($0, /execve\("[^"]*"/); print substr($0, RSTART + 8, RLENGTH - 9) }' "$trace" |
    sort -u)
  while read -r name; do
    echo "check_setup: the tests looked for the program $name and it is not installed:" \
         "add its package to scripts/requirements.txt" >&2; bad=1
  done < <(awk '/execve\("/ { match($0, /execve\("[^"]*"/); p = substr($0, RSTART + 8, RLENGTH - 9)
      n = p; sub(/.*\//, "", n); seen[n] = 1; if ($0 !~ /= -1 ENOENT/) found[n] = 1 }
      END { for (n in seen) if (!(n in found)) print n }' "$trace" | sort)
  declare -A owner_of=()
  count=0
  for path in "${ran[@]}"; do
    real=$(readlink -f "$path" 2>/dev/null || echo "$path")
    case "$real" in "$root"/* | /tmp/* | /work/*) continue ;; esac  # our own programs
    [ -e "$real" ] || continue  # a test's temporary program, gone since
    count=$((count + 1))
    owner=""
    for cand in "$real" "$path" "${real#/usr}" "${path#/usr}"; do  # usrmerge: /usr/bin = /bin
      owner=$(dpkg-query -S "$cand" 2>/dev/null | grep -v '^diversion by' | head -1 |
                sed 's/:.*//; s/, .*//') || true
      [ -n "$owner" ] && break
    done
    if [ -z "$owner" ]; then
      echo "check_setup: the tests ran $path ($real), which belongs to no Debian package" >&2
      bad=1
    elif [ -z "${allowed[$owner]:-}" ]; then
      echo "check_setup: the tests ran $path from the package $owner, which" \
           "scripts/requirements.txt does not bring: add it there" >&2; bad=1
    fi
  done
  [ $bad -eq 0 ] && echo "check_setup: every program the tests ran ($count) is installed by scripts/requirements.txt"
  exit $bad
fi

profile=${1:-test}
case "$profile" in
  paper | test) ;;
  *) echo "check_setup: unknown profile '$profile' (paper or test)" >&2; exit 2 ;;
esac
missing=0
while read -r prof pkg what; do
  case "$prof" in '#'* | '') continue ;; esac
  [ "$prof" = paper ] || [ "$profile" = test ] || continue
  kind=${what%%:*} name=${what#*:}
  case "$kind" in
    program) command -v "$name" >/dev/null ;;
    python) [ -x "$python" ] && "$python" -c "import $name" 2>/dev/null ;;
    file) compgen -G "$name" >/dev/null ;;
    *) echo "check_setup: $req: unknown kind '$kind'" >&2; false ;;
  esac || {
    echo "check_setup: missing $kind $name: install the Debian package $pkg" \
         "(scripts/setup.sh $profile)" >&2
    missing=1
  }
done < "$req"
exit $missing
