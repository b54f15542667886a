#!/usr/bin/env bash
# The full S = 1 draw-down for both materials (and the ore with rolling
# resistance), then the results page
# docs/results-drawdown.md from their traces. Takes tens of minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${THREADS:-2}
mkdir -p out
for m in pellets ore; do
    ./build/src/cli/demtrace run scenes/D-drawdown-$m.json --threads "$threads" \
        --trace out/D-$m.db --force --snapshot-every 25000
done
# The ore with the pellets' rolling resistance (the spec's ore has none):
# the check that explains why the spec's ore heap is not the steeper one.
./build/src/cli/demtrace run scenes/D-drawdown-ore.json --threads "$threads" \
    --set 'interactions[0].rolling_friction=0.1' --set 'interactions[1].rolling_friction=0.1' \
    --trace out/D-ore-mur0.1.db --force --snapshot-every 25000
/usr/bin/python3 scripts/drawdown_report.py docs/results-drawdown.md --notes docs/results-drawdown-notes.md \
    out/D-pellets.db out/D-ore.db out/D-ore-mur0.1.db
