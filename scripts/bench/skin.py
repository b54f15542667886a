"""The neighbour skin, tuned by measurement (issue 7): particle-steps per
second and neighbour-list builds of the benchmark bed for several skins,
in a flowing phase (the pour: the first steps of scenes/bench-bed.json,
14,080 pellets falling from a loose packing) and on the settled bed.

A larger skin lists more pairs that do not touch (each tested every step);
a smaller one rebuilds more often. The skin cannot change a bit: a touching
pair is always listed, and the order of a particle's sum is by partner id
whatever else is listed (docs/engine.md); the script checks that the last
state hash is the same for every skin.

Run: /usr/bin/python3 scripts/bench/skin.py [--skins 0.5,1,2,4] (mm)
Environment: DT_BENCH_REPEAT (default 3), DT_BENCH_STEPS (settled, 3000),
DT_SKIN_POUR_STEPS (6000)."""
import argparse
import os
import sqlite3
import statistics
import sys

sys.path.insert(0, os.path.dirname(__file__))
import bedlib  # noqa: E402

POUR_STEPS = int(os.environ.get("DT_SKIN_POUR_STEPS", "6000"))


def run_once(scene, steps, skin_mm):
    """(particle-steps/s, neighbour builds, last state hash) of one run."""
    trace = os.path.join(bedlib.WORK, "skin.db")
    # a trace for the counters, with one hash at the end and no snapshot
    # between: its cost is negligible
    out = bedlib.demtrace("run", scene, "--steps", str(steps), "--set", f"skin={skin_mm / 1000.0!r}",
                          "--threads", "1", "--trace", trace, "--force", "--hash-stride", str(steps),
                          "--snapshot-every", str(10 * steps))
    db = sqlite3.connect(f"file:{trace}?mode=ro", uri=True)
    try:
        builds = db.execute("SELECT value FROM stats WHERE name = 'neighbour_builds'").fetchone()[0]
        last = db.execute("SELECT state_hash FROM steps ORDER BY step DESC LIMIT 1").fetchone()[0]
    finally:
        db.close()
    return bedlib.rate_of(out), int(builds), last


def study(label, scene, steps, skins, repeat):
    print(f"{label}: {steps} steps, one thread, median of {repeat}", flush=True)
    rates = {skin: [] for skin in skins}
    builds, hashes = {}, set()
    for _ in range(repeat):  # the skins take turns: the machine drifts
        for skin in skins:
            rate, count, last = run_once(scene, steps, skin)
            rates[skin].append(rate)
            builds[skin] = count
            hashes.add(last)
    best = max(skins, key=lambda s: statistics.median(rates[s]))
    for skin in skins:
        median = statistics.median(rates[skin])
        print(f"  skin {skin:4.1f} mm  {median:10.4g} particle-steps/s  {builds[skin]:5d} builds  "
              f"{median / statistics.median(rates[best]):6.3f} of the best"
              f"  (runs: {', '.join(f'{r:.4g}' for r in rates[skin])})", flush=True)
    print(f"  last state hash the same for every skin: {'yes' if len(hashes) == 1 else 'NO'}", flush=True)
    if len(hashes) != 1:
        raise SystemExit("the skin changed the bits")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--skins", default="0.5,1,2,4", help="skins in mm (the pellets' radius is 5.5 mm)")
    args = parser.parse_args()
    skins = [float(s) for s in args.skins.split(",")]
    print(f"neighbour skin, benchmark bed of 14,080 pellets (R 5.5 mm) ({bedlib.now()})")
    pour = os.path.join(bedlib.ROOT, "scenes", "bench-bed.json")
    study("the pour (falling from the loose packing)", pour, POUR_STEPS, skins, bedlib.REPEAT)
    study("the settled bed", bedlib.settled_scene(bedlib.STEPS), bedlib.STEPS, skins, bedlib.REPEAT)


if __name__ == "__main__":
    main()
