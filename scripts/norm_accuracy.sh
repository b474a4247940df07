#!/usr/bin/env bash
# The homogeneous norm's randomized accuracy check at full size (CI runs 2·10⁴ inputs per order):
#   scripts/norm_accuracy.sh [inputs per order = 1e7] [first order = 1] [last order = 12] [seed = 1]
# Every answer, cold and warm, against an independent long-double solver: none may be off by more
# than 1e-12 relative, and evaluate_batch must reproduce each bit. ~25 min on one core at 1e7.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
[ -f "$build/build.ninja" ] || cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target dhosmc_norm_accuracy -j "${JOBS:-2}" >/dev/null
exe=$(find "$build" -name dhosmc_norm_accuracy -type f -perm -u+x | head -1)
"$exe" "$@"
