#!/usr/bin/env bash
# The full S = 1 draw-down of both materials as the scene files ship them
# (the pellets' calibrated opening, the ore's calibrated rolling friction)
# and the ore without its rolling friction, then the results page
# docs/results-drawdown.md from their traces. Takes about two hours on one
# core a run; THREADS=2 shares the machine's two.
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${THREADS:-2}
mkdir -p out
for m in pellets ore; do
    ./build/src/cli/demtrace run scenes/D-drawdown-$m.json --threads "$threads" \
        --trace out/D-$m.db --force --snapshot-every 25000
done
# The ore as an earlier spec read the source (no rolling resistance): the
# check that shows why its heap would not be the steeper one.
./build/src/cli/demtrace run scenes/D-drawdown-ore.json --threads "$threads" \
    --set 'interactions[0].rolling_friction=0' --set 'interactions[1].rolling_friction=0' \
    --trace out/D-ore-mur0.db --force --snapshot-every 25000
/usr/bin/python3 scripts/drawdown_report.py docs/results-drawdown.md --notes docs/results-drawdown-notes.md \
    out/D-pellets.db out/D-ore.db out/D-ore-mur0.db
