#!/usr/bin/env bash
# Quick start (1): set up, build, and run the paper's Section 6 experiment into out/paper/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
./build/dhosmc simulate examples/paper.toml --out out/paper
echo "paper: figures and metrics in out/paper/"
