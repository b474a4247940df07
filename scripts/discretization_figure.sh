#!/usr/bin/env bash
# Chattering and ultimate bound of the ILF controllers against the sampling step h, explicit vs
# semi-implicit, noise-free (examples/discretization.toml), for the paper's explicit Euler plant
# and for the exact plant under zero-order hold (RK4, 4 substeps). Needs build/dhosmc, jq and
# gnuplot. Writes docs/figures/discretization.{dat,png}.
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
dat=docs/figures/discretization.dat
names=(delayed-explicit delayed-semi-implicit hosmc-explicit hosmc-semi-implicit)
{
  echo "# method h, then chattering and max|x3| on t >= 5 for: ${names[*]}"
  for method in euler rk4; do
    for h in 1e-2 5e-3 2e-3 1e-3 5e-4 2e-4; do
      rc=0
      build/dhosmc simulate examples/discretization.toml --out "$out/run" --quiet \
        --set "simulation.step=$h" --set "simulation.method=\"$method\"" \
        --set "simulation.substeps=$([ $method = rk4 ] && echo 4 || echo 1)" || rc=$?
      [ "$rc" -le 3 ] || exit "$rc"  # 3: a loop diverged (its metrics say so)
      line="$method $h"
      for n in "${names[@]}"; do
        line+=" $(jq -r --arg n "$n" '.controllers[$n] |
          if .diverged then "NaN NaN" else "\(.chattering) \(.ultimate[2])" end' \
          "$out/run/metrics.json")"
      done
      echo "$line"
    done
    echo; echo
  done
} >"$dat"
gnuplot <<GP
set terminal pngcairo size 1200,500 noenhanced
set output 'docs/figures/discretization.png'
set multiplot layout 1,2 title 'ILF controllers, no noise/d/delta: explicit vs semi-implicit (solid: Euler plant as in Sec. 6, dashed: exact plant, ZOH)'
set logscale xy
set grid
set key left top
set xlabel 'sampling step h'
set ylabel 'chattering: total variation of u per second, t >= 5'
plot '$dat' index 0 using 2:3 with linespoints dt 1 lc 1 pt 7 title 'delayed explicit', \
     '$dat' index 1 using 2:3 with linespoints dt 2 lc 1 pt 7 notitle, \
     '$dat' index 0 using 2:5 with linespoints dt 1 lc 2 pt 5 title 'delayed semi-implicit', \
     '$dat' index 1 using 2:5 with linespoints dt 2 lc 2 pt 5 notitle, \
     '$dat' index 0 using 2:7 with linespoints dt 1 lc 3 pt 9 title 'hosmc explicit', \
     '$dat' index 1 using 2:7 with linespoints dt 2 lc 3 pt 9 notitle, \
     '$dat' index 0 using 2:9 with linespoints dt 1 lc 4 pt 11 title 'hosmc semi-implicit', \
     '$dat' index 1 using 2:9 with linespoints dt 2 lc 4 pt 11 notitle
set ylabel 'ultimate bound max |x3|, t >= 5'
plot '$dat' index 0 using 2:4 with linespoints dt 1 lc 1 pt 7 title 'delayed explicit', \
     '$dat' index 1 using 2:4 with linespoints dt 2 lc 1 pt 7 notitle, \
     '$dat' index 0 using 2:6 with linespoints dt 1 lc 2 pt 5 title 'delayed semi-implicit', \
     '$dat' index 1 using 2:6 with linespoints dt 2 lc 2 pt 5 notitle, \
     '$dat' index 0 using 2:8 with linespoints dt 1 lc 3 pt 9 title 'hosmc explicit', \
     '$dat' index 1 using 2:8 with linespoints dt 2 lc 3 pt 9 notitle, \
     '$dat' index 0 using 2:10 with linespoints dt 1 lc 4 pt 11 title 'hosmc semi-implicit', \
     '$dat' index 1 using 2:10 with linespoints dt 2 lc 4 pt 11 notitle
unset multiplot
GP
echo "wrote $dat and docs/figures/discretization.png"
