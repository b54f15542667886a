"""Shared pieces of the bed benchmarks: settle the benchmark bed once,
export its settled positions, and time demtrace runs that start from them.

Every figure is a ratio or a rate measured in the same script run, on the
same machine, from the same positions; each configuration is run `repeat`
times and the median is kept (the spread is printed too)."""
import json
import os
import re
import sqlite3
import statistics
import subprocess
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEMTRACE = os.environ.get("DEMTRACE", os.path.join(ROOT, "build", "src", "cli", "demtrace"))
WORK = os.environ.get("DT_BENCH_DIR", os.path.join(ROOT, "out", "bench"))
SETTLE_STEPS = 15000
# steps per timed run and runs per configuration, for every bench script
STEPS = int(os.environ.get("DT_BENCH_STEPS", "3000"))
REPEAT = int(os.environ.get("DT_BENCH_REPEAT", "3"))


def demtrace(*args, cwd=WORK):
    proc = subprocess.run([DEMTRACE, *args], cwd=cwd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"demtrace {' '.join(args)} failed: {proc.stderr.strip()}")
    return proc.stdout


def settled_scene(steps):
    """A scene file that starts from the settled bed and runs `steps` steps."""
    os.makedirs(WORK, exist_ok=True)
    positions = os.path.join(WORK, "settled.csv")
    if not os.path.exists(positions):
        print(f"settling the benchmark bed ({SETTLE_STEPS} steps, once) ...", flush=True)
        demtrace("run", os.path.join(ROOT, "scenes", "bench-bed.json"), "--trace", "settle.db", "--force",
                 "--hash-stride", "1000", "--snapshot-every", str(SETTLE_STEPS), "--quiet")
        demtrace("export", "settle.db", "--step", str(SETTLE_STEPS), "--output", "settled-state.csv")
        with open(os.path.join(WORK, "settled-state.csv")) as src, open(positions + ".partial", "w") as out:
            out.write("# demtrace positions v1\n")
            src.readline()
            for line in src:
                f = line.strip().split(",")
                out.write(f"{f[1]},{f[2]},{f[3]},{f[10]}\n")
        os.replace(positions + ".partial", positions)
    scene = json.load(open(os.path.join(ROOT, "scenes", "bench-bed.json")))
    scene["name"] = "bench-bed-settled"
    scene["particles"] = {"file": "settled.csv", "material": "pellet"}
    scene["time_step"] = 2e-5
    scene["duration"] = steps * 2e-5
    path = os.path.join(WORK, f"bed-settled-{steps}.json")
    json.dump(scene, open(path, "w"), indent=1)
    return path


RATE = re.compile(r"([0-9.e+]+) particle-steps/s")


def rate_of(stdout):
    return float(RATE.search(stdout).group(1))


def measure(configs, repeat):
    """Median particle-steps/s of `repeat` runs of each `demtrace run args`.

    configs: [(label, args)]. The configurations take turns (A B C A B C ...)
    rather than running back to back: this machine's speed drifts by tens
    of per cent over minutes, and round-robin spreads the drift over all of
    them instead of biasing the ratios."""
    rates = {label: [] for label, _ in configs}
    for _ in range(repeat):
        for label, args in configs:
            rates[label].append(rate_of(demtrace("run", *args)))
    medians = {}
    for label, _ in configs:
        medians[label] = statistics.median(rates[label])
        print(f"  {label:48s} {medians[label]:11.4g} particle-steps/s  "
              f"(runs: {', '.join(f'{r:.4g}' for r in rates[label])})", flush=True)
    return medians


def live_contacts_per_particle(db):
    with sqlite3.connect(db) as c:
        row = c.execute("SELECT value FROM kpi_series WHERE name = 'contact_count' ORDER BY step DESC LIMIT 1")
        count = row.fetchone()
    return count[0] / 14080 if count else float("nan")


def now():
    return time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
