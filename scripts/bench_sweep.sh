#!/usr/bin/env bash
# Sweep benchmark of issue #4: RUNS runs (default 10^4) of the paper's scenario, examples/paper.toml.
# A run is one row of runs.csv: one controller on one noise realization, 2000 Euler steps. The
# scenario has 2 controllers in lockstep, so RUNS runs are RUNS/2 seeds and RUNS·2000 closed-loop
# steps (10^4 runs: 2·10^7 steps). Each configuration is timed REPS times (default 3; this is a
# shared virtual machine whose speed drifts by ±20 %): min and median wall time on 1 and on 2
# threads, steps per second per core and the parallel efficiency T1/(2 T2) of the minima.
# Usage: scripts/bench_sweep.sh [RUNS] [REPS]   (build first: scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-10000}
reps=${2:-3}
bin=${DHOSMC:-build/dhosmc}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
seeds=$(( runs / 2 ))
steps=$(( seeds * 2 * 2000 ))
once() {  # threads -> "wall cpu"
  local t0 t1 c
  rm -rf "$tmp/t$1"
  t0=$(date +%s.%N)
  c=$( { /usr/bin/env time -f "%U %S" "$bin" sweep examples/paper.toml --seeds "$seeds" \
          --out "$tmp/t$1" --threads "$1" --no-figures --quiet; } 2>&1 | tail -1)
  t1=$(date +%s.%N)
  echo "$(echo "$t1 - $t0" | bc -l) $(echo "$c" | awk '{print $1 + $2}')"
}
stats() {  # threads -> "min median cpu_of_min" over reps
  for _ in $(seq "$reps"); do once "$1"; done | sort -n |
    awk '{w[NR] = $1; c[NR] = $2} END {m = (NR % 2) ? w[(NR + 1) / 2] : (w[NR / 2] + w[NR / 2 + 1]) / 2; print w[1], m, c[1]}'
}
read -r w1 m1 c1 < <(stats 1)
cp "$tmp/t1/runs.csv" "$tmp/runs1.csv"
read -r w2 m2 c2 < <(stats 2)
cmp -s "$tmp/runs1.csv" "$tmp/t2/runs.csv" && same=yes || same=NO
awk -v r="$runs" -v sd="$seeds" -v s="$steps" -v n="$reps" -v w1="$w1" -v m1="$m1" -v c1="$c1" \
    -v w2="$w2" -v m2="$m2" -v c2="$c2" -v same="$same" 'BEGIN {
  printf "runs %d (%d seeds x 2 controllers), closed-loop steps %d, best of %d\n", r, sd, s, n
  printf "1 thread : wall %6.2f s (median %6.2f)  cpu %6.2f s  %.3g steps/s/core\n", w1, m1, c1, s / w1
  printf "2 threads: wall %6.2f s (median %6.2f)  cpu %6.2f s  %.3g steps/s/core\n", w2, m2, c2, s / w2 / 2
  printf "parallel efficiency T1/(2 T2) = %.1f %%\n", 100 * w1 / (2 * w2)
  printf "tables identical across thread counts: %s\n", same
}'
