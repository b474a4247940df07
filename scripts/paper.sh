#!/usr/bin/env bash
# Quick start (1): install what the paper run needs, build only the dhosmc program (the `paper`
# preset), and run Section 6 into out/paper/ (CSV, metrics.json, figures).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh paper
cmake --preset paper >/dev/null
cmake --build --preset paper
./build/dhosmc simulate examples/paper.toml --out out/paper
echo "paper: figures and metrics in out/paper/"
