#!/usr/bin/env bash
# Configures and builds dhosmc (Release) into ${BUILD_DIR:-build}: everything (the `full`
# preset of CMakePresets.json) unless options after it switch parts off.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
# Explicit ONs: a folder configured by the `paper` preset (all OFF) gets every part back.
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} \
  -DDHOSMC_BUILD_TESTS=ON -DDHOSMC_BUILD_BENCH=ON -DDHOSMC_BUILD_PYTHON=ON -DDHOSMC_BUILD_MEX=ON \
  -DDHOSMC_WITH_MATIO=ON -DDHOSMC_WITH_MPI=ON "$@" >/dev/null
cmake --build "$build" -j "${JOBS:-2}"
