#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) into build-fuzz/ and runs each for SECONDS
# (default 20) on a scratch copy of its seed corpus (tests/fuzz/corpus/<target>). Any crash,
# sanitizer report, trap or timeout fails. Usage: scripts/fuzz.sh [SECONDS] [target…]
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-20}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(norm expression scenario design c_api)
CC=clang CXX=clang++ BUILD_DIR=build-fuzz BUILD_TYPE=RelWithDebInfo scripts/build.sh \
  -DDHOSMC_BUILD_FUZZERS=ON -DDHOSMC_BUILD_TESTS=OFF -DDHOSMC_BUILD_BENCH=OFF \
  -DDHOSMC_WITH_MPI=OFF -DDHOSMC_BUILD_PYTHON=OFF -DDHOSMC_BUILD_MEX=OFF \
  -DDHOSMC_SANITIZE=address,undefined,fuzzer-no-link >/dev/null
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for t in "${targets[@]}"; do
  mkdir -p "$scratch/$t"
  echo "fuzz: $t for ${secs}s" >&2
  (cd "$scratch" && "$OLDPWD/build-fuzz/fuzz_$t" -max_total_time="$secs" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 "$scratch/$t" "$OLDPWD/tests/fuzz/corpus/$t" \
      2>"$scratch/$t.log") || { tail -40 "$scratch/$t.log" >&2; echo "fuzz: $t FAILED" >&2; exit 1; }
  grep -E "stat::number_of_executed_units" "$scratch/$t.log" | sed "s/^/fuzz: $t: /" >&2
done
echo "fuzz: all targets ran ${secs}s without a finding" >&2
