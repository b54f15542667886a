"""Threads on a loaded machine: N threads must never be much slower than one,
whatever else runs (CI machines and laptops are shared).

The case that once went wrong: 10,000 steps of a 900-sphere bed with one
other CPU-bound job beside it; `--threads 2` on the two cores then took
10-70x the time of one thread (the workers spun on the core the other job
held). This runs that bed at 1, 2 and 3 threads, alone and beside a
CPU-bound busy loop per core given (--hogs, default 1), the configurations
in turns, and prints each time against one thread's under the same load.

Run: /usr/bin/python3 scripts/bench/loaded.py [--hogs 1] [--repeat 3]"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
import bedlib  # noqa: E402

STEPS = 10000


def bed_scene():
    """900 spheres of 1 mm poured into a 3 x 3 cm box, dt 5 us."""
    os.makedirs(bedlib.WORK, exist_ok=True)
    scene = {
        "name": "loaded-bed", "time_step": 5e-6, "duration": STEPS * 5e-6, "seed": 5,
        "integrator": "velocity_verlet", "gravity": [0, 0, -9.81],
        "materials": {"grain": {"shear_modulus": 1e7, "poisson": 0.25, "density": 2500}},
        "interactions": [{"materials": ["grain", "grain"], "model": "hertz_mindlin", "restitution": 0.5,
                          "friction": 0.5}],
        "particles": {"generate": {"count": 900, "material": "grain", "radius": 0.001,
                                   "region": {"min": [0, 0, 0], "max": [0.03, 0.03, 0.015]}}},
        "walls": [{"name": n, "type": "plane", "point": p, "normal": v} for n, p, v in (
            ("floor", [0, 0, 0], [0, 0, 1]), ("x0", [0, 0, 0], [1, 0, 0]), ("x1", [0.03, 0, 0], [-1, 0, 0]),
            ("y0", [0, 0, 0], [0, 1, 0]), ("y1", [0, 0.03, 0], [0, -1, 0]))],
        "output": {"kpi_every": 1000, "kpis": ["contact_count"]},
    }
    path = os.path.join(bedlib.WORK, "loaded-bed.json")
    json.dump(scene, open(path, "w"), indent=1)
    return path


def seconds(scene, threads):
    started = time.monotonic()
    subprocess.run([bedlib.DEMTRACE, "run", scene, "--no-trace", "--quiet", "--threads", str(threads)],
                   check=True, cwd=bedlib.WORK)
    return time.monotonic() - started


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--hogs", type=int, default=1, help="CPU-bound busy loops beside the loaded runs")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    scene = bed_scene()
    times = {}
    for _ in range(args.repeat):
        for loaded in (False, True):
            hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(args.hogs)] \
                if loaded else []
            try:
                for threads in (1, 2, 3):
                    times.setdefault((loaded, threads), []).append(seconds(scene, threads))
            finally:
                for h in hogs:
                    h.kill()
                    h.wait()
    print(f"threads on a loaded machine: 900 spheres, {STEPS} steps, no trace, median of {args.repeat} "
          f"({bedlib.now()}; {os.cpu_count()} cores)")
    for loaded in (False, True):
        one = statistics.median(times[loaded, 1])
        what = f"beside {args.hogs} busy loop{'s' if args.hogs > 1 else ''}" if loaded else "alone"
        for threads in (1, 2, 3):
            t = statistics.median(times[loaded, threads])
            print(f"  {what:18s} {threads} thread{'s' if threads > 1 else ' '}  {t:7.3f} s  "
                  f"({t / one:.2f}x one thread's time; runs {', '.join(f'{x:.3f}' for x in times[loaded, threads])})")


if __name__ == "__main__":
    main()
