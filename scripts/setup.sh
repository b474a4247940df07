#!/usr/bin/env bash
# Installs the Debian 12 packages of a profile of scripts/requirements.txt (only those missing),
# then checks that everything the profile provides is there (scripts/check_setup.sh).
#   scripts/setup.sh paper   what Quick start (1) needs: build the dhosmc program, run Section 6
#   scripts/setup.sh [test]  everything: full build, tests, benchmarks, bindings, fuzzers
set -euo pipefail
cd "$(dirname "$0")/.."
profile=${1:-test}
case "$profile" in
  paper | test) ;;
  *) echo "setup: unknown profile '$profile' (paper or test)" >&2; exit 2 ;;
esac
pkgs=()
while read -r prof pkg _; do
  case "$prof" in '#'* | '') continue ;; esac
  [ "$prof" = paper ] || [ "$profile" = test ] && pkgs+=("$pkg")
done < scripts/requirements.txt
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  # No recommends: what a recommended package would bring (Ghostscript for Octave's print,
  # fonts) is named in requirements.txt, so a fresh machine gets exactly what this one has.
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi
scripts/check_setup.sh "$profile"
