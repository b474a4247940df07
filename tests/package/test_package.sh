#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, then builds and runs a consumer against it
# with find_package(dhosmc) and with pkg-config, and imports the installed Python package.
# Usage: test_package.sh BUILD_DIR SOURCE_DIR [PYTHON]
set -euo pipefail
build=$1 src=$2 python=${3:-/usr/bin/python3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null
test -x "$prefix/bin/dhosmc"
test -f "$prefix/include/dhosmc/model/homogeneous_norm.hpp"

cmake -S "$src/tests/package/consumer" -B "$tmp/cmake" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$tmp/cmake" >/dev/null
echo "find_package: $("$tmp/cmake/consumer")"
echo "find_package: $("$tmp/cmake/core_consumer")"
# dhosmc::core links Eigen alone: no library of another layer or dependency on its link line.
link=$(ninja -C "$tmp/cmake" -t commands core_consumer | tail -1)
grep -q 'libdhosmc_core\.a' <<<"$link" || { echo "core_consumer: not linked with dhosmc_core: $link" >&2; exit 1; }
if grep -E 'dhosmc_(sim|design|analysis|io)|toml|muparser|sdp|lapack' <<<"$link"; then
  echo "dhosmc::core pulls in more than Eigen" >&2
  exit 1
fi

# As a subproject (add_subdirectory): the libraries only, none of dhosmc's tests, benchmarks,
# bindings, CLI or install rules; dhosmc::core builds and links on its own.
cmake -S "$src/tests/package/consumer" -B "$tmp/sub" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DDHOSMC_SOURCE_DIR="$(realpath "$src")" >/dev/null
targets=$(ninja -C "$tmp/sub" -t targets all)
for t in dhosmc_tests dhosmc_bench dhosmc_python dhosmc_mex dhosmc_cli; do
  if grep -q "^$t:" <<<"$targets"; then
    echo "add_subdirectory(dhosmc) builds $t: a front-end option is not off in a subproject" >&2
    exit 1
  fi
done
if grep -q "^install:" <<<"$targets"; then
  echo "add_subdirectory(dhosmc) adds install rules" >&2
  exit 1
fi
cmake --build "$tmp/sub" --target core_consumer >/dev/null
echo "add_subdirectory: $("$tmp/sub/core_consumer")"

export PKG_CONFIG_PATH=$(dirname "$(find "$prefix" -name dhosmc.pc)")
# shellcheck disable=SC2046
g++ -std=c++20 -O1 "$src/tests/package/consumer/main.cpp" -o "$tmp/pc_consumer" \
  $(pkg-config --cflags --libs dhosmc)
echo "pkg-config: $("$tmp/pc_consumer")"

site=$(find "$prefix" -type d -name dhosmc -path '*-packages/*' | head -1)
if [ -n "$site" ]; then
  PYTHONPATH=$(dirname "$site") "$python" -c \
    'import dhosmc, sys; d = dhosmc.design_homogeneous(3, 2.0); print("python:", dhosmc.__file__, d["K"][0])'
fi
"$prefix/bin/dhosmc" design homogeneous --order 3 --rho 2 >/dev/null
echo "package test passed"
