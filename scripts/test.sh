#!/usr/bin/env bash
# Quick start (2): set up, build, and run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
export OPENBLAS_NUM_THREADS=1
# Besides the C++ tests: python.* (pytest under /usr/bin/python3, examples/paper.py), octave.*
# (the MEX gateway under octave-cli, examples/paper.m) and package.consumer (cmake --install
# into a temporary prefix, find_package and pkg-config consumers). They must not be missing.
for t in python.pytest python.example_paper octave.mex octave.example_paper package.consumer; do
  ctest --test-dir build -N -R "^$t\$" | grep -q "Total Tests: 1" || {
    echo "test.sh: the test $t is not configured" >&2
    exit 1
  }
done
ctest --test-dir build --output-on-failure -j 2
# Benchmarks are not tests; a short smoke run proves the target works.
./build/dhosmc_bench --benchmark_min_time=0.01 >/dev/null
# The C++ suite again under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/; the
# malloc-counting test is left out: it replaces malloc itself).
BUILD_DIR=build-asan scripts/build.sh -DDHOSMC_SANITIZE=address,undefined -DDHOSMC_BUILD_BENCH=OFF \
  -DDHOSMC_BUILD_PYTHON=OFF -DDHOSMC_BUILD_MEX=OFF
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j 2
# Fuzzing smoke run: every libFuzzer target for a bounded time (longer: scripts/fuzz.sh 600).
scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
