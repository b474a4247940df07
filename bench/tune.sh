#!/usr/bin/env bash
# The performance goal of dhosmc tune (issue 18): 2 parameters (χ, η), 8 seeds, 200 evaluations
# of examples/paper.toml. Prints wall, user and system time of each of REPS fresh runs (the
# other engineers' load on this machine shows in wall − CPU/cores), then checks that a rerun into
# the same folder reuses the journal and gives byte-identical outputs.
# Usage: bench/tune.sh [REPS] [THREADS] [GLOBAL] [RANKS]   (build first: scripts/build.sh)
# GLOBAL = 199 spends the whole budget (100 Halton points + BOBYQA converge after ~120).
# RANKS > 0 runs it under mpirun -np RANKS (wall and CPU then include MPI's start; the CPU of
# the ranks is counted in mpirun's children).
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-3}
threads=${2:-0}
global=${3:-0}
ranks=${4:-0}
bin=${DHOSMC:-build/dhosmc}
launch=()
[ "$ranks" != 0 ] && launch=(mpirun --allow-run-as-root --oversubscribe -np "$ranks")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
args=(tune examples/paper.toml --vary controller.delayed.chi=1.001:3
      --vary controller.delayed.eta=0.005:1:log --minimize chattering --minimize ultimate_bound
      --seeds 8 --evaluations 200 --quiet)
[ "$threads" != 0 ] && args+=(--threads "$threads")
[ "$global" != 0 ] && args+=(--global "$global")
echo "dhosmc tune, 2 parameters, 8 seeds, 200 evaluations ($(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg)${launch:+, ${launch[*]}})"
for i in $(seq "$reps"); do
  rm -rf "$tmp/run"
  /usr/bin/env time -f "run $i: wall %e s, user %U s, sys %S s" "${launch[@]}" "$bin" "${args[@]}" --out "$tmp/run"
done
python3 -c "import json,sys; e=json.load(open(sys.argv[1]))['evaluations']; print('evaluations:', e)" "$tmp/run/tune.json"
cp -r "$tmp/run" "$tmp/first"
/usr/bin/env time -f "rerun from the journal: wall %e s" "${launch[@]}" "$bin" "${args[@]}" --out "$tmp/run"
for f in evaluations.csv pareto.csv best.toml; do
  cmp -s "$tmp/first/$f" "$tmp/run/$f" || { echo "rerun: $f differs"; exit 1; }
done
echo "rerun: evaluations.csv, pareto.csv, best.toml identical"
