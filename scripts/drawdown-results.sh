#!/usr/bin/env bash
# The full S = 1 draw-down for both materials, then the results page
# docs/results-drawdown.md from their traces. Takes tens of minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${THREADS:-2}
mkdir -p out
for m in pellets ore; do
    ./build/src/cli/demtrace run scenes/D-drawdown-$m.json --threads "$threads" \
        --trace out/D-$m.db --force --snapshot-every 25000
done
/usr/bin/python3 scripts/drawdown_report.py docs/results-drawdown.md --notes docs/results-drawdown-notes.md \
    out/D-pellets.db out/D-ore.db
