#!/usr/bin/env bash
# Quick start (2): set up, build, and run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
export OPENBLAS_NUM_THREADS=1
ctest --test-dir build --output-on-failure -j 2
# Benchmarks are not tests; a short smoke run proves the target works.
./build/dhosmc_bench --benchmark_min_time=0.01 >/dev/null
