#!/usr/bin/env bash
# Builds dhosmc with clang under AddressSanitizer + UndefinedBehaviorSanitizer, with libFuzzer's
# coverage hooks and the fuzz targets (tests/fuzz/), into ${BUILD_DIR:-build-asan}: the tree
# scripts/test.sh runs the C++ suite in and scripts/fuzz.sh fuzzes. Options after it go to cmake.
# -O2 with line tables only: sanitizer reports name the line, at a fraction of -g's build time.
set -euo pipefail
cd "$(dirname "$0")/.."
flags="-O2 -gline-tables-only -DNDEBUG"
CC=clang CXX=clang++ BUILD_DIR=${BUILD_DIR:-build-asan} BUILD_TYPE=RelWithDebInfo scripts/build.sh \
  -DDHOSMC_SANITIZE=address,undefined,fuzzer-no-link -DDHOSMC_BUILD_FUZZERS=ON \
  -DDHOSMC_BUILD_BENCH=OFF -DDHOSMC_BUILD_PYTHON=OFF -DDHOSMC_BUILD_MEX=OFF \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$flags" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=$flags" "$@"
