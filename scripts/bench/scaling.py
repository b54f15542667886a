"""The scaling study of the draw-down (issue: performance): S = 1, 2, 4, 8,
16, 32, minutes of computation per simulated second and per 1000 particles,
beside the source's figures.

Every scale starts from a settled bed: the S = 1 pellet draw-down's state at
t = 2.0 s (settled, slides still closed: the end of the settling phase)
repeated S times along x, which is what stretching the box by S does to the
upper compartment. Generating and settling 430,000 particles from a loose
packing would take hours on two cores; the settled tiles give the contact
count per particle of the real bed (about 4.5) at every scale. Each scale
runs a fixed number of steps (fewer at large S) and the rate is read from
demtrace's own summary; minutes per simulated second are
(1 / dt) * particles / rate / 60. The flowing phase (after the slides open)
costs more per step (more neighbour rebuilds); the full S = 1 run's own
figure is printed beside the study for comparison.

    /usr/bin/python3 scripts/bench/scaling.py [--scales 1,2,4,8,16,32] [--threads 1,2] [--repeat 3]

Writes out/scaling.csv (particles, threads, minutes per simulated second,
per 1000 particles, peak memory) for scripts/figures (the scaling figure).
Needs out/D-pellets.db (scripts/drawdown-results.sh) for the settled state;
set DT_SETTLED_TRACE to use another pellet draw-down trace."""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from bedlib import DEMTRACE, ROOT, rate_of  # noqa: E402

WORK = os.path.join(ROOT, "out", "scaling")
SETTLED_TRACE = os.environ.get("DT_SETTLED_TRACE", os.path.join(ROOT, "out", "D-pellets.db"))
SETTLED_STEP = 100000  # t = 2.0 s at dt = 2e-5 s
WIDTH = 0.5            # m, the box width at S = 1
# The source's figures (per simulated second, dt = 2e-5 s).
SOURCE = [
    ("commercial CPU code, 14k particles", 14000, 3.6),
    ("commercial CPU code, 430k particles", 430000, 172.0),
    ("GPU engine, 430k particles", 430000, 15.4),
]


def run(*args):
    proc = subprocess.run([DEMTRACE, *args], capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"demtrace {' '.join(args)} failed: {proc.stderr.strip()}")
    return proc.stdout


def settled_positions():
    """The settled S = 1 bed as a positions file (x,y,z,radius)."""
    os.makedirs(WORK, exist_ok=True)
    path = os.path.join(WORK, "settled-S1.csv")
    if os.path.exists(path):
        return path
    if not os.path.exists(SETTLED_TRACE):
        raise SystemExit(f"{SETTLED_TRACE}: missing; run scripts/drawdown-results.sh first "
                         "(or set DT_SETTLED_TRACE to a pellet draw-down trace)")
    state = os.path.join(WORK, "settled-state.csv")
    run("export", SETTLED_TRACE, "--step", str(SETTLED_STEP), "--output", state)
    with open(state) as src, open(path + ".partial", "w") as out:
        out.write("# demtrace positions v1\n")
        header = src.readline().strip().split(",")
        col = {name.split(" [", 1)[0]: k for k, name in enumerate(header)}  # "x [m]" -> "x"
        for line in src:
            f = line.strip().split(",")
            out.write(f"{f[col['x']]},{f[col['y']]},{f[col['z']]},{f[col['radius']]}\n")
    os.replace(path + ".partial", path)
    return path


def tiled_scene(scale, steps):
    """A pellet draw-down at scale S starting from S copies of the settled bed."""
    settled = settled_positions()
    rows = [line for line in open(settled) if not line.startswith("#")]
    positions = os.path.join(WORK, f"settled-S{scale}.csv")
    if not os.path.exists(positions):
        with open(positions + ".partial", "w") as out:
            out.write("# demtrace positions v1\n")
            for tile in range(scale):
                for line in rows:
                    x, y, z, r = line.strip().split(",")
                    out.write(f"{float(x) + tile * WIDTH!r},{y},{z},{r}\n")
        os.replace(positions + ".partial", positions)
    scene = json.load(open(os.path.join(ROOT, "scenes", "D-drawdown-pellets.json")))
    scene["name"] = f"D-drawdown-pellets-S{scale}-settled"
    scene["drawdown"]["scale"] = scale
    scene["particles"] = {"file": os.path.basename(positions), "material": "pellet"}
    scene["duration"] = steps * scene["time_step"]
    scene.pop("output", None)
    path = os.path.join(WORK, f"scene-S{scale}.json")
    json.dump(scene, open(path, "w"), indent=1)
    return path, len(rows) * scale, scene["time_step"]


def timed(scene, threads, trace):
    """(particle-steps/s, peak resident memory in bytes) of one run."""
    args = ["run", scene, "--threads", str(threads)]
    args += ["--trace", os.path.join(WORK, "scaling.db"), "--force"] if trace else ["--no-trace"]
    with open(os.path.join(WORK, "run.out"), "w+") as out, open(os.path.join(WORK, "run.err"), "w+") as err:
        proc = subprocess.Popen([DEMTRACE, *args], stdout=out, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)  # this child's own peak memory
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        if proc.returncode != 0:
            raise SystemExit(f"demtrace {' '.join(args)} failed: {err.read().strip()}")
        return rate_of(out.read()), usage.ru_maxrss * 1024


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scales", default="1,2,4,8,16,32")
    parser.add_argument("--threads", default="1,2")
    parser.add_argument("--steps", type=int, default=2000, help="steps at S = 1 (S > 1: steps / S, at least 100)")
    parser.add_argument("--trace", action="store_true", help="with the default trace (hash every step)")
    parser.add_argument("--repeat", type=int, default=int(os.environ.get("DT_BENCH_REPEAT", "3")),
                        help="runs per scale and thread count, taking turns; the median rate is kept")
    args = parser.parse_args()
    scales = [int(s) for s in args.scales.split(",")]
    thread_counts = [int(t) for t in args.threads.split(",")]
    print(f"scaling study, pellet draw-down from the settled bed, {'trace on' if args.trace else 'no trace'}, "
          f"median of {args.repeat} ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())})")
    print(f"  {'S':>3} {'particles':>10} {'threads':>7} {'steps':>6} {'particle-steps/s':>17} "
          f"{'min/sim-s':>10} {'min/sim-s/1000':>15} {'peak MB':>8}")
    rows = []
    for scale in scales:
        steps = max(100, args.steps // scale)
        scene, particles, dt = tiled_scene(scale, steps)
        runs = {threads: [] for threads in thread_counts}
        for _ in range(args.repeat):  # the thread counts take turns (the machine drifts)
            for threads in thread_counts:
                runs[threads].append(timed(scene, threads, args.trace))
        for threads in thread_counts:
            rate = statistics.median(r for r, _ in runs[threads])
            peak = max(m for _, m in runs[threads])
            minutes = particles / dt / rate / 60.0
            rows.append((particles, threads, minutes, minutes / (particles / 1000.0), peak))
            print(f"  {scale:3d} {particles:10d} {threads:7d} {steps:6d} {rate:17.4g} {minutes:10.3f} "
                  f"{minutes / (particles / 1000.0):15.4f} {peak / 1e6:8.1f}", flush=True)
    print("  the source (per simulated second):")
    for label, n, minutes in SOURCE:
        print(f"    {label:40s} {minutes:8.1f} min  ({minutes / (n / 1000.0):.3f} min per 1000 particles)")
    print("    CPU codes, per 1000 particles: 0.25-0.46 min")
    with open(os.path.join(ROOT, "out", "scaling.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["particles", "threads", "minutes_per_sim_second", "minutes_per_sim_second_per_1000",
                    "peak_bytes"])
        w.writerows(rows)


if __name__ == "__main__":
    main()
