#!/usr/bin/env bash
# dhosmc::core on 64-bit ARM: cross-compiles the core (Eigen only) and its tests with Debian's
# g++-aarch64-linux-gnu and runs them under qemu-aarch64, then the same core without exceptions
# (CI runs this from scripts/test.sh).
#   scripts/cross_check.sh [build dir = build-aarch64]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-aarch64}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDHOSMC_CORE_ONLY=ON \
  -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/aarch64-linux-gnu.cmake" >/dev/null
cmake --build "$build" -j "${JOBS:-2}"
aarch64-linux-gnu-readelf -h "$build/dhosmc_core_tests" | grep -q "Machine: *AArch64" || {
  echo "cross_check.sh: $build/dhosmc_core_tests is not an aarch64 program" >&2
  exit 1
}
ctest --test-dir "$build" --output-on-failure -j "${JOBS:-2}"
# The documented embedded configuration: the core without exceptions (docs/embedded.md). Its
# library must not throw (no __cxa_throw), and the paper's loop and a refusal run under qemu.
cmake -S . -B "$build-noexcept" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDHOSMC_CORE_ONLY=ON \
  -DDHOSMC_NO_EXCEPTIONS=ON -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/aarch64-linux-gnu.cmake" >/dev/null
cmake --build "$build-noexcept" -j "${JOBS:-2}"
if aarch64-linux-gnu-nm -C "$build-noexcept/libdhosmc_core.a" | grep -q "__cxa_throw"; then
  echo "cross_check.sh: dhosmc::core built with -fno-exceptions still throws" >&2
  exit 1
fi
ctest --test-dir "$build-noexcept" --output-on-failure
