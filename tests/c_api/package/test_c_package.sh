#!/usr/bin/env bash
# Installs the build tree into a temporary prefix and builds a C-only consumer of the C API with
# find_package(dhosmc) (target dhosmc::c) and with a plain cc command line.
# Usage: test_c_package.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null
test -f "$prefix/include/dhosmc.h"
lib=$(find "$prefix" -name libdhosmc_c.a | head -1)
test -n "$lib"
cmake -S "$src/tests/c_api/package" -B "$tmp/cmake" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$tmp/cmake" >/dev/null
echo "find_package: $("$tmp/cmake/c_consumer")"
# The C library needs libm alone: no C++ runtime, no other dhosmc library.
link=$(ninja -C "$tmp/cmake" -t commands c_consumer | tail -1)
if grep -E 'stdc\+\+|dhosmc_(core|sim|design|analysis|io)' <<<"$link"; then
  echo "dhosmc::c pulls in more than libm: $link" >&2
  exit 1
fi
cc -std=c99 -Wall -Wextra -Werror -pedantic -I"$prefix/include" "$src/tests/c_api/package/main.c" \
  "$lib" -lm -o "$tmp/cc_consumer"
echo "cc: $("$tmp/cc_consumer")"
