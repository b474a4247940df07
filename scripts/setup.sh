#!/usr/bin/env bash
# Installs the Debian packages dhosmc needs (only those missing). Debian 12.
set -euo pipefail
pkgs=(cmake g++ ninja-build libeigen3-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
      libmuparser-dev gnuplot-nox libgtest-dev libgmock-dev libbenchmark-dev libsdp-dev
      liblapack-dev libblas-dev libopenmpi-dev openmpi-bin clang libclang-rt-14-dev
      python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib
      octave liboctave-dev fonts-freefont-otf pkg-config libmatio-dev)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
