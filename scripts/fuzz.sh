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
# FUZZ_BUILD_DIR: a tree scripts/sanitizer_build.sh already built (test.sh's build-asan/).
build=${FUZZ_BUILD_DIR:-}
if [ -z "$build" ]; then
  build=build-fuzz
  BUILD_DIR=$build scripts/sanitizer_build.sh -DDHOSMC_BUILD_TESTS=OFF -DDHOSMC_WITH_MPI=OFF >/dev/null
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for t in "${targets[@]}"; do
  mkdir -p "$scratch/$t"
  echo "fuzz: $t for ${secs}s" >&2
  (cd "$scratch" && "$OLDPWD/$build/fuzz_$t" -max_total_time="$secs" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 "$scratch/$t" "$OLDPWD/tests/fuzz/corpus/$t" \
      2>"$scratch/$t.log") || { tail -40 "$scratch/$t.log" >&2; echo "fuzz: $t FAILED" >&2; exit 1; }
  grep -E "stat::number_of_executed_units" "$scratch/$t.log" | sed "s/^/fuzz: $t: /" >&2
done
echo "fuzz: all targets ran ${secs}s without a finding" >&2
