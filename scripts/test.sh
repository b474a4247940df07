#!/usr/bin/env bash
# Quick start (2): set up, build, and run every test (what CI runs).
set -euo pipefail
cd "$(dirname "$0")/.."
# Elapsed time per stage (CI has a time budget: this shows where it goes).
stage() { echo "test.sh: $1 done at ${SECONDS}s" >&2; }
# Installs what is missing and checks that everything scripts/requirements.txt lists is there,
# before anything is built (a missing program is named with its Debian package).
scripts/setup.sh test
stage setup
scripts/build.sh
stage build
export OPENBLAS_NUM_THREADS=1
# Besides the C++ tests: python.* (pytest under /usr/bin/python3, examples/paper.py), octave.*
# (the MEX gateway under octave-cli, examples/paper.m), package.consumer (cmake --install into a
# temporary prefix, find_package and pkg-config consumers) and setup.requirements (the programs
# and modules the sources call are all in scripts/requirements.txt). They must not be missing.
for t in python.pytest python.example_paper octave.mex octave.example_paper package.consumer \
         setup.requirements; do
  ctest --test-dir build -N -R "^$t\$" | grep -q "Total Tests: 1" || {
    echo "test.sh: the test $t is not configured" >&2
    exit 1
  }
done
# Every program the tests execute is recorded (execve only: seccomp-filtered, cheap) and must come
# from a package that scripts/setup.sh installs: what the sources call implicitly (Octave's print
# runs Ghostscript) cannot hide behind a package this machine happens to have.
trace=build/exec-trace.txt
strace -f --seccomp-bpf -qq -e trace=execve -e signal=none -o "$trace" \
  ctest --test-dir build --output-on-failure -j 2
scripts/check_setup.sh --trace "$trace"
stage "traced ctest"
# dhosmc::core on 64-bit ARM: cross-compiled (Eigen only) and its tests run under qemu-aarch64.
scripts/cross_check.sh build-aarch64
stage "aarch64 cross check"
# Benchmarks are not tests; a short smoke run proves the target works.
./build/dhosmc_bench --benchmark_min_time=0.01 >/dev/null
stage "benchmark smoke"
# The C++ suite again under AddressSanitizer + UndefinedBehaviorSanitizer, built by clang (a
# second compiler; it builds this tree ~3x faster than GCC does with the sanitizers) with the
# libFuzzer coverage hooks, so the same build/asan tree also holds the fuzz targets. The
# malloc-counting test is left out: it replaces malloc itself. Not traced: LeakSanitizer cannot
# run under ptrace.
BUILD_DIR=build-asan scripts/sanitizer_build.sh
stage "sanitizer build"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j 2
stage "sanitizer ctest"
# Fuzzing smoke run: every libFuzzer target for a bounded time (longer: scripts/fuzz.sh 600).
FUZZ_BUILD_DIR=build-asan scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
stage fuzz
