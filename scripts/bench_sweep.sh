#!/usr/bin/env bash
# Sweep benchmark: RUNS runs (default 10^4) of the paper's scenario (examples/paper.toml, 2000
# Euler steps of 2 lockstep controllers each: 2·10^7 closed-loop steps for 10^4 runs) on 1 and on
# 2 threads. Prints wall and CPU time, steps per second per core and the parallel efficiency
# T1 / (2 T2). Usage: scripts/bench_sweep.sh [RUNS]   (build first: scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-10000}
bin=${DHOSMC:-build/dhosmc}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
steps=$(( runs * 2000 ))
run() {  # threads -> "wall cpu"
  local t0 t1 c
  t0=$(date +%s.%N)
  c=$( { /usr/bin/env time -f "%U %S" "$bin" sweep examples/paper.toml --seeds "$runs" \
          --out "$tmp/t$1" --threads "$1" --no-figures --quiet; } 2>&1 | tail -1)
  t1=$(date +%s.%N)
  echo "$(echo "$t1 - $t0" | bc -l) $(echo "$c" | awk '{print $1 + $2}')"
}
read -r w1 c1 < <(run 1)
read -r w2 c2 < <(run 2)
cmp -s "$tmp/t1/runs.csv" "$tmp/t2/runs.csv" && same=yes || same=NO
awk -v r="$runs" -v s="$steps" -v w1="$w1" -v c1="$c1" -v w2="$w2" -v c2="$c2" -v same="$same" 'BEGIN {
  printf "runs %d, closed-loop steps %d (lockstep steps of 2 controllers)\n", r, s
  printf "1 thread : wall %6.2f s  cpu %6.2f s  %.3g steps/s/core (wall)\n", w1, c1, s / w1
  printf "2 threads: wall %6.2f s  cpu %6.2f s  %.3g steps/s/core (wall)\n", w2, c2, s / w2 / 2
  printf "parallel efficiency T1/(2 T2) = %.1f %%   (cpu-time ratio c1/c2 = %.1f %%)\n", 100 * w1 / (2 * w2), 100 * c1 / c2
  printf "tables identical across thread counts: %s\n", same
}'
