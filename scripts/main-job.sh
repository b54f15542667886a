#!/usr/bin/env bash
# The main job: install what is needed, build demtrace, and run the pellet
# draw-down test (scene D, S = 1) writing its trace to out/D-drawdown-pellets.db
# (replaced if it exists), on every core of the machine (the bits do not
# depend on the thread count; the closing line says how many it used).
# Extra arguments go to `demtrace run` (e.g. --threads 1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --all
[ -d build ] || meson setup build >/dev/null
ninja -C build
mkdir -p out
threads=(--threads "$(nproc)")
for arg in "$@"; do [ "$arg" = --threads ] && threads=(); done
exec ./build/src/cli/demtrace run scenes/D-drawdown-pellets.json --trace out/D-drawdown-pellets.db --force \
    "${threads[@]}" "$@"
