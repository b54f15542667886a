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
DEMTRACE = os.path.abspath(os.environ.get("DEMTRACE", os.path.join(ROOT, "build", "src", "cli", "demtrace")))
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


# The flowing bed: the settled bed discharging through a slot 0.1 m wide
# across the middle of the floor (the draw-down's opening), falling onto a
# catch floor 0.5 m below. The discharge is run for FLOW_WARMUP steps once
# (0.2 s: the flow through the slot is established, the catch floor not yet
# reached), with a snapshot there; the benchmarks replay STEPS steps from
# that snapshot (`demtrace replay`, which re-executes and checks every
# state hash: the cost of a traced step without the SQLite writes).
FLOW_WARMUP = 10000


def flowing_trace(steps):
    """The discharge's trace with a snapshot at FLOW_WARMUP and the hashes
    of `steps` steps after it; returns (trace, first step, last step)."""
    settled_scene(steps)
    scene = json.load(open(os.path.join(ROOT, "scenes", "bench-bed.json")))
    scene["name"] = "bench-bed-flowing"
    scene["particles"] = {"file": "settled.csv", "material": "pellet"}
    scene["duration"] = (FLOW_WARMUP + steps) * 2e-5
    floor = {"type": "rectangle", "normal": [0, 0, 1], "axis_u": [1, 0, 0], "half_u": 0.1, "half_v": 0.1,
             "material": "geometry"}
    scene["walls"] = [dict(floor, name="floor_left", center=[0.1, 0.1, 0]),
                      dict(floor, name="floor_right", center=[0.4, 0.1, 0]),
                      {"name": "catch", "type": "plane", "point": [0, 0, -0.5], "normal": [0, 0, 1],
                       "material": "geometry"}] + [w for w in scene["walls"] if w["name"] != "floor"]
    path = os.path.join(WORK, f"bed-flowing-{steps}.json")
    trace = os.path.join(WORK, f"bed-flowing-{steps}.db")
    if not os.path.exists(trace):
        json.dump(scene, open(path, "w"), indent=1)
        print(f"running the discharge once ({FLOW_WARMUP + steps} steps) ...", flush=True)
        demtrace("run", path, "--threads", "2", "--trace", trace + ".partial", "--force",
                 "--snapshot-every", str(FLOW_WARMUP), "--quiet")
        os.replace(trace + ".partial", trace)
    return trace, FLOW_WARMUP, FLOW_WARMUP + steps
