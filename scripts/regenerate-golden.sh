#!/bin/bash
# Regenerate every golden trace in golden/ with the built demtrace, write the
# tolerances each states (its golden table) and golden/README.md.
#
#   bash scripts/regenerate-golden.sh [path/to/demtrace]   (default build/src/cli/demtrace)
#   ONLY=D-drawdown-reduced bash scripts/regenerate-golden.sh   (one golden; README still rewritten)
#
# Run it in the commit that moves the physics bits, on the reference
# toolchain (Debian 12, gcc 12.2, x86-64, the meson build's flags), and say
# in the commit message why the bits moved. Each golden's command is recorded
# in its runs row; tests/cli/test_golden.py re-runs exactly that command.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
demtrace=${1:-${DEMTRACE:-$root/build/src/cli/demtrace}}
[ -x "$demtrace" ] || { echo "regenerate-golden: no demtrace at $demtrace; build it first (meson setup build && ninja -C build)" >&2; exit 2; }
demtrace=$(realpath "$demtrace")
python=/usr/bin/python3
cd "$root"   # scene paths in the recorded commands are relative to the tree
mkdir -p golden

# golden NAME "NOTE" KPI_REL KPI_ABS POSITION_ABS VELOCITY_ABS [KPI=REL | band:KPI=CENTRE:HALF ...] -- RUN ARGS...
golden() {
    local name=$1 note=$2 kpi_rel=$3 kpi_abs=$4 position=$5 velocity=$6
    shift 6
    local overrides=()
    while [ "$1" != "--" ]; do overrides+=("$1"); shift; done
    shift
    if [ -n "${ONLY:-}" ] && [ "$ONLY" != "$name" ]; then return; fi
    echo "golden/$name.db: demtrace run $*" >&2
    "$demtrace" run "$@" --trace "golden/$name.db" --force --quiet
    "$python" - "golden/$name.db" "$note" "$kpi_rel" "$kpi_abs" "$position" "$velocity" \
        "${overrides[@]+"${overrides[@]}"}" <<'EOF'
import platform, sqlite3, sys
path, note, kpi_rel, kpi_abs, position, velocity, *overrides = sys.argv[1:]
os_name = "unknown"
try:
    for line in open("/etc/os-release"):
        if line.startswith("PRETTY_NAME="):
            os_name = line.split("=", 1)[1].strip().strip('"')
except OSError:
    pass
db = sqlite3.connect(path)
(compiler, build_type, flags, cpu, command) = db.execute(
    "SELECT build_compiler, build_type, build_flags, cpu_model, command_line FROM runs ORDER BY id DESC").fetchone()
db.execute("CREATE TABLE IF NOT EXISTS golden (name TEXT PRIMARY KEY, value REAL, text TEXT)")
db.execute("DELETE FROM golden")
rows = [("kpi_rel_tol", float(kpi_rel), None), ("kpi_abs_tol", float(kpi_abs), None),
        ("position_abs_tol", float(position), None), ("velocity_abs_tol", float(velocity), None),
        ("toolchain", None, f"{os_name}, {platform.machine()}, {compiler}, {build_type}, flags \"{flags}\", cpu {cpu}"),
        ("command", None, command), ("note", None, note)]
for item in overrides:
    kpi, value = item.rsplit("=", 1)
    if kpi.startswith("band:"):
        centre, half = value.split(":")
        rows += [(f"kpi_band_centre:{kpi[5:]}", float(centre), None), (f"kpi_band_half:{kpi[5:]}", float(half), None)]
    else:
        rows.append((f"kpi_rel_tol:{kpi}", float(value), None))
db.executemany("INSERT INTO golden VALUES (?, ?, ?)", rows)
db.commit()
db.close()
EOF
}

# The bands of a chaotic golden's final KPIs, from their spread over other
# starting beds (golden/spread-NAME.json: ten generator seeds, measured by
# scripts/golden_spread.py, which a change of the physics re-runs): the
# mean of the ten runs +- SPREAD_SIGMAS of their standard deviations. A
# band, not a tolerance around the golden's value: the golden is one bed of
# the ten's kind and may lie far out (its top-left angle does, by 3.0 of them).
# Three: a doubled rolling limit puts the voidage and the bulk density 4.8
# of them from the mean and fails; another seed, or an FMA build, passes
# (golden/README.md, "Tolerances"). A KPI without spread (0 before the
# slides open) is left to kpi_abs_tol.
SPREAD_SIGMAS=3
spread_tolerances() {
    "$python" - "$1" "$SPREAD_SIGMAS" <<'EOF'
import json, sys
spread = json.load(open(sys.argv[1]))
sigmas = float(sys.argv[2])
for name, k in sorted(spread["kpis"].items()):
    if k["sd"] == 0:
        continue
    print(f"band:{name}={k['mean']!r}:{sigmas * k['sd']:.6g}")
EOF
}

# Tolerances for a run made by a build with other floating-point flags (the
# bits are promised across every other part of the build), chosen from what an FMA build (-Dc_args="-ffp-contract=fast -mfma")
# shows against these goldens, with a wide margin: scenes A-C move by
# rounding only (KPIs 3e-14 relative, positions 2e-16 m, velocities 2e-15
# m/s); the draw-down's particles part within the settling (positions 0.16 m
# apart at 0.8 s), its bulk density and voidage by 0.5 %, its contact count
# by 3 %, the residual kinetic energy of the settled bed by a factor 3.
golden A-normal-collision-hertz-e0.1 "scene A, Hertz-Mindlin e = 0.1: the whole collision and rebound" \
    1e-9 1e-12 1e-12 1e-9 -- \
    scenes/A-normal-collision.json --case hertz-e0.1 --set duration=0.1 --hash-stride 1 --snapshot-every 500
golden A-normal-collision-eepa-F0-1250-e0.1 "scene A, EEPA with pull-off force -1250 N: adhesion branch" \
    1e-9 1e-12 1e-12 1e-9 -- \
    scenes/A-normal-collision.json --case eepa-F0-1250-e0.1 --set duration=0.1 --hash-stride 1 --snapshot-every 500
golden B-shear-collision-mu0.3-e1 "scene B, mu_s 0.3, e = 1: the tangential spring on the Coulomb limit" \
    1e-9 1e-12 1e-12 1e-9 -- \
    scenes/B-shear-collision.json --case mu0.3-e1 --set duration=0.1 --hash-stride 1 --snapshot-every 500
golden C-rolling-slope-mu_r0.1 "scene C, mu_r 0.1: drop, settle, tilt at 0.3 s, 0.02 s of rolling" \
    1e-9 1e-12 1e-12 1e-9 -- \
    scenes/C-rolling-slope.json --case mu_r0.1 --set duration=0.32 --set output.kpi_every=50 \
    --hash-stride 1 --snapshot-every 5000
golden D-drawdown-reduced "the whole reduced draw-down (1.6 s): generation, settling, the slides opening, the flow and the heaps, with every final KPI (tests/cli/test_drawdown.py reads them here instead of running the scene again); the flow is chaotic, so another build is judged on its bulk KPIs, and the field bounds only say the particles stayed in the box" \
    0.1 1e-9 1.12 5.0 max_overlap_ratio=1 $(spread_tolerances golden/spread-D-drawdown-reduced.json) -- \
    scenes/D-drawdown-reduced.json --hash-stride 10 --snapshot-every 20000

"$python" - "$demtrace" <<'EOF'
import os, sqlite3, sys
demtrace = sys.argv[1]
names = sorted(f for f in os.listdir("golden") if f.endswith(".db"))
def rows(path, sql):
    db = sqlite3.connect(path)
    try:
        return db.execute(sql).fetchall()
    finally:
        db.close()
lines = []
toolchain = None
for name in names:
    path = os.path.join("golden", name)
    ((command, steps, stride, snaps, every, last),) = rows(path,
        "SELECT command_line, (SELECT count(*) FROM steps), hash_stride, (SELECT count(*) FROM snapshots),"
        " snapshot_every, (SELECT max(step) FROM steps) FROM runs")
    golden = rows(path, "SELECT name, value, text FROM golden ORDER BY name")
    tol = {n: v for n, v, _ in golden if v is not None}
    text = {n: t for n, _, t in golden if t is not None}
    toolchain, note = text["toolchain"], text["note"]
    size = os.path.getsize(path)
    tolerances = ", ".join(f"{k} {v:g}" for k, v in sorted(tol.items()))
    lines.append(f"### `{name}`\n\n{note}.\n\n    {command}\n\n"
                 f"{last} steps; {steps} hashes (stride {stride}); {snaps} snapshots (every {every} steps); "
                 f"{size / 1e6:.2f} MB. Tolerances: {tolerances}.\n")
total = sum(os.path.getsize(os.path.join("golden", n)) for n in names)
with open("golden/README.md", "w") as out:
    out.write(f"""# Golden traces

Small traces of the particle-level scenes and a reduced draw-down, made by the
reference build. `tests/cli/test_golden.py` re-runs each with exactly its
recorded command (`runs.command_line`, trace path aside) and `demtrace diff`s
it against the golden. The bits are promised across every part of the
build but its floating-point flags: the source revision (a commit that
moves them regenerates the goldens), the compiler, the architecture, the
build type, the value-neutral flags (`-O`, `-march`, ...) and the CPU
(docs/determinism.md, "What the bits hold across"); so a run by any such
build must be bit-identical, and diff judges it by bits. A run whose
floating-point flags differ (`-ffp-contract=fast`, `-ffast-math`; compared
from the runs rows) is judged by the tolerances the golden states in its
`golden` table (docs/trace-schema.md, "golden"), and diff says which part
of the build differs. `tests/cli/test_portable.py` holds clang, `-O0` and
aarch64 builds to the goldens' bits and an FMA build to their tolerances;
`tests/cli/test_vector_clones.py` holds each vector clone to their hashes.
`tests/cli/test_verify.py` runs `demtrace verify --replay` on each: the file
intact, every row well-formed, no gap, every snapshot restored to its
recorded hash and every snapshot interval replayed (docs/trace-schema.md,
"Verify").

Made with: {toolchain}
(`demtrace info golden/NAME.db` shows the same build fields).

## Regenerating

A change that moves the physics bits regenerates every golden in the same
commit, and the commit message says why the bits moved:

    bash scripts/regenerate-golden.sh            # uses build/src/cli/demtrace
    bash scripts/regenerate-golden.sh path/to/demtrace

The script re-runs each command below with `--trace golden/NAME.db --force`,
writes the tolerances into the golden table and rewrites this file.

## Tolerances

For a run made by a build with other floating-point flags: a KPI passes when its difference is within
`kpi_rel_tol` relative (final KPIs: to the golden's value; series: the largest
difference at a common step over the series' largest |value|) or within
`kpi_abs_tol`; the fields pass when the max over particles of the position
difference at the last common snapshot is within `position_abs_tol` (m) and of
the velocity difference within `velocity_abs_tol` (m/s). A final KPI with a
band (`kpi_band_centre:NAME`, `kpi_band_half:NAME`) passes instead when it
lies within centre ± half.

The values come from a second build of the same tree with FMA contraction
(`meson setup B -Dc_args="-ffp-contract=fast -mfma"`), diffed against these
goldens. Scenes A-C are smooth: that build differs from the first few steps
on (scene A at step 3, C at step 4, B at step 590 when the spring reaches the
Coulomb limit), but only by rounding: KPIs by at most 3e-14 relative,
positions by 2e-16 m, velocities by 2e-15 m/s; the tolerances (1e-9 relative,
1e-12 m, 1e-9 m/s) leave a wide margin and still catch any change of the
physics. The draw-down is chaotic: the FMA build's generator already places
714 particles 1 ULP apart, and at the end particles are up to 0.55 m apart.
Its final KPIs are judged by bands measured on the physics itself: the mean
± 3 standard deviations of each KPI over ten runs from other starting beds
(generator seeds 2 to 11; `scripts/golden_spread.py`, its data in
`golden/spread-D-drawdown-reduced.json`, re-measured by a change of the
physics). Other beds, not one bit flipped in the golden's own: flipping a
last bit at step 0 spreads the settled bed's voidage 13 times less (sd
0.00025 against 0.0033) because the bed keeps the memory of its pour, and
the FMA build lies 9.4 of those narrow deviations from the golden but 1.5
of the seeds' from their mean. Bands, not tolerances around the golden's
value: the golden is one bed of that kind and may lie far out (its top-left
angle, 66°, is 3.0 deviations above the seeds' mean of 49°). Measured with
them (tests/cli/test_golden.py): the rolling limit doubled (μ_r 0.1 → 0.2)
puts the voidage and the bulk density 4.8 deviations from the mean and
fails; seed 2 passes, and so does the FMA build. The angles of 1,750
pellets are too noisy to tell much (bands of ±17° to ±31°); the series keep
a plain 10 % (the largest overlap 100 %), and the field bounds only say
that no particle left the box (1.12 m, its diagonal).

## The traces ({total / 1e6:.1f} MB in all)

""")
    out.write("\n".join(lines))
EOF
echo "golden/: $(ls golden/*.db | wc -l) traces, $(du -ch golden/*.db | tail -1 | cut -f1)" >&2
