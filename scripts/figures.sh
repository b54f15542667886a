#!/usr/bin/env bash
# Regenerates every figure of docs/figures/ from traces (docs/figures.md says
# which command makes which). Scenes A, B, C and the bisect example are run
# here (seconds); the draw-downs, the audit and the scaling study are read
# from the traces their own scripts leave in out/:
#   D_PELLETS, D_ORE  out/D-pellets.db, out/D-ore.db  (bash scripts/drawdown-results.sh)
#   AUDIT             out/audit-reduced.db            (demtrace audit scenes/D-drawdown-reduced.json ...)
#   SCALING           out/scaling.csv                 (scripts/bench/scaling.py)
# A missing one is said and skipped; the others are still drawn.
set -euo pipefail
cd "$(dirname "$0")/.."
demtrace=${DEMTRACE:-build/src/cli/demtrace}
[ -x "$demtrace" ] || { echo "figures: $demtrace: not built; run meson setup build && ninja -C build" >&2; exit 2; }
export DEMTRACE=$(realpath "$demtrace") PYTHONPATH=scripts
fig() { /usr/bin/python3 -m figures "$@"; }
out=docs/figures
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"

for s in A-normal-collision B-shear-collision C-rolling-slope; do
    "$DEMTRACE" run scenes/$s.json --all-cases --trace "$work/$s.db" --quiet
done
fig collisions "$work/A-normal-collision.db" "$out/A-hertz.png" --cases hertz
fig collisions "$work/A-normal-collision.db" "$out/A-eepa.png" --cases eepa
fig collisions "$work/B-shear-collision.db" "$out/B-shear.png"
fig rolling "$work/C-rolling-slope.db" "$out/C-rolling.png"

# bisect in tolerance mode: the worked example of docs/bisect.md
for i in symplectic_euler velocity_verlet; do
    "$DEMTRACE" run scenes/C-rolling-slope.json --case mu_r0.1 --set integrator=$i --trace "$work/$i.db" --quiet
done
"$DEMTRACE" bisect "$work/symplectic_euler.db" "$work/velocity_verlet.db" --tol 1e-6 \
    --series "$work/growth.csv" >/dev/null || [ $? -eq 1 ]   # 1: beyond the tolerance, as expected
fig growth "$work/growth.csv" "$out/bisect-growth.png" --tol 1e-6

from_out() {  # NAME FILE FAMILY PNG: draw when the trace or CSV exists
    if [ -f "$2" ]; then fig "$3" "$2" "$out/$4"; else echo "figures: $2: missing, $4 not redrawn ($1)" >&2; fi
}
from_out "bash scripts/drawdown-results.sh makes it" "${D_PELLETS:-out/D-pellets.db}" drawdown D-pellets.png
from_out "bash scripts/drawdown-results.sh makes it" "${D_ORE:-out/D-ore.db}" drawdown D-ore.png
from_out "demtrace audit makes it" "${AUDIT:-out/audit-reduced.db}" audit audit.png
from_out "scripts/bench/scaling.py makes it" "${SCALING:-out/scaling.csv}" scaling scaling.png
ls -l "$out"
