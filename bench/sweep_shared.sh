#!/usr/bin/env bash
# Sweep work proportional to the touched controllers (issue 18): a χ grid over the delayed law of
# examples/paper.toml, the ILF law untouched (run once per seed), against the same sweep with the
# ILF law also on the grid at its file value (controller.hosmc.v_min=0.1: run at every point).
# Both tables must be byte-identical; prints the minimum user CPU time of each over REPS.
# Usage: bench/sweep_shared.sh [SEEDS] [REPS] [POINTS]   (build first: scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-64}
reps=${2:-3}
points=${3:-5}
bin=${DHOSMC:-build/dhosmc}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
chi=$(awk -v n="$points" 'BEGIN { for (i = 0; i < n; i++) printf "%s%g", i ? "," : "", 1.02 + 0.5 * i }')
common=(sweep examples/paper.toml --grid "controller.delayed.chi=$chi" --seeds "$seeds"
        --set simulation.step=1e-3 --threads 1 --no-figures --quiet)
once() {  # name extra-args... -> user+sys seconds
  local name=$1
  shift
  rm -rf "$tmp/$name"
  { /usr/bin/env time -f "%U %S" "$bin" "${common[@]}" "$@" --out "$tmp/$name"; } 2>&1 |
    tail -1 | awk '{print $1 + $2}'
}
best() { for _ in $(seq "$reps"); do once "$@"; done | sort -n | head -1; }
shared=$(best shared)
per_point=$(best per_point --grid controller.hosmc.v_min=0.1)
# The per-point table has the extra grid column: compare the metric columns.
cut -d, -f1-5,7- "$tmp/per_point/runs.csv" >"$tmp/pp.csv"
if cmp -s "$tmp/shared/runs.csv" "$tmp/pp.csv"; then same=identical; else same=DIFFERENT; fi
echo "points $points x seeds $seeds x 2 controllers, 10^4 steps a run, 1 thread"
echo "ILF law untouched (once per seed): $shared s CPU"
echo "ILF law on the grid (every point): $per_point s CPU"
echo "runs.csv metric columns: $same"
