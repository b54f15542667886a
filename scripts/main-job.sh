#!/usr/bin/env bash
# The main job: install what is needed, build demtrace, and run the pellet
# draw-down test (scene D, S = 1) writing its trace to out/D-drawdown-pellets.db
# (replaced if it exists). Extra arguments go to
# `demtrace run` (e.g. --threads 2).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --all
[ -d build ] || meson setup build >/dev/null
ninja -C build
mkdir -p out
exec ./build/src/cli/demtrace run scenes/D-drawdown-pellets.json --trace out/D-drawdown-pellets.db --force "$@"
