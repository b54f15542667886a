"""The issue's speed targets in one run, on a quiet machine: demtrace against
LIGGGHTS on one core (demtrace deterministic and traced), and demtrace on
two threads against one, on the settled bed and on the flowing bed.

  settled: the settled 14,080-pellet bed (bedlib.settled_scene); demtrace
           `run` with the default trace (a hash every step, a snapshot every
           1000), LIGGGHTS with scripts/bench/liggghts-bed.in.
  flowing: the same bed discharging through a slot in the floor
           (bedlib.flowing_trace), STEPS steps from 0.2 s into the
           discharge; demtrace `replay` from the snapshot there (it
           re-executes and hashes every step: a traced step without the
           trace's SQLite rows), LIGGGHTS a deck of the same scene
           (`demtrace deck`, the floor's two halves as meshes) from the
           same state (positions, velocities, angular velocities; the
           springs start at zero there).

The configurations take turns, REPEAT times (bedlib.measure's reason: the
machine's speed drifts), and medians are compared. Installs Debian's
liggghts when missing (liggghts.py).

Run: /usr/bin/python3 scripts/bench/targets.py   (DT_BENCH_STEPS, DT_BENCH_REPEAT)"""
import json
import os
import re
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
import bedlib  # noqa: E402
import liggghts  # noqa: E402

STEPS, REPEAT = bedlib.STEPS, bedlib.REPEAT
PARTICLES = 14080
REPLAYED = re.compile(r"steps (\d+) to (\d+) \(from the snapshot at step \d+\) in ([0-9.]+) s")


def settled_liggghts_deck():
    liggghts.write_data(os.path.join(bedlib.WORK, "settled.csv"), os.path.join(bedlib.WORK, "bed.data"))
    template = open(os.path.join(os.path.dirname(__file__), "liggghts-bed.in")).read()
    deck = os.path.join(bedlib.WORK, "bed.in")
    open(deck, "w").write(template.replace("@DATA@", "bed.data").replace("@STEPS@", str(STEPS)))
    return deck


def flowing_liggghts_deck(trace, first):
    """LIGGGHTS' deck of the flowing bed, from demtrace's state at `first`."""
    folder = os.path.join(bedlib.WORK, "flowing-liggghts")
    scene = json.load(open(os.path.join(bedlib.WORK, f"bed-flowing-{STEPS}.json")))
    scene["duration"] = STEPS * 2e-5
    path = os.path.join(bedlib.WORK, "flowing-deck-scene.json")
    json.dump(scene, open(path, "w"))
    bedlib.demtrace("deck", path, "--code", "liggghts", "--output", folder)
    bedlib.demtrace("export", trace, "--step", str(first), "--output", "flowing-state.csv")
    with open(os.path.join(bedlib.WORK, "flowing-state.csv")) as f:
        f.readline()
        state = [line.strip().split(",") for line in f if line.strip()]
    # the box holds the catch floor 0.5 m below: LIGGGHTS loses an atom that leaves it
    with open(os.path.join(folder, "data.txt"), "w") as out:
        out.write(f"demtrace {scene['name']} at step {first}\n\n{len(state)} atoms\n2 atom types\n\n")
        out.write("-0.02 0.52 xlo xhi\n-0.02 0.22 ylo yhi\n-0.52 0.4 zlo zhi\n\nAtoms\n\n")
        for s in state:
            out.write(f"{int(s[0]) + 1} 1 {2 * float(s[10])!r} 3700 {s[1]} {s[2]} {s[3]}\n")
        out.write("\nVelocities\n\n")
        for s in state:
            out.write(f"{int(s[0]) + 1} {s[4]} {s[5]} {s[6]} {s[7]} {s[8]} {s[9]}\n")
    deck = os.path.join(folder, "in.deck")
    lines = [line for line in open(deck) if not line.startswith(("dump", "thermo "))]
    open(deck, "w").writelines(lines)
    return deck


def liggghts_rate(deck):
    proc = subprocess.run(["liggghts", "-in", os.path.basename(deck), "-log", "none", "-echo", "none"],
                          cwd=os.path.dirname(deck), capture_output=True, text=True)
    found = liggghts.LOOP.search(proc.stdout)
    if not found:
        raise SystemExit(f"LIGGGHTS did not finish: {proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    return int(found[3]) * int(found[4]) / float(found[1])


def replay_rate(trace, first, threads):
    out = bedlib.demtrace("replay", trace, "--from", str(first), "--to", str(first + STEPS),
                          "--threads", str(threads))
    found = REPLAYED.search(out)
    return (int(found[2]) - int(found[1])) * PARTICLES / float(found[3])


def main():
    liggghts.ensure_liggghts()
    settled = bedlib.settled_scene(STEPS)
    trace, first, _ = bedlib.flowing_trace(STEPS)
    decks = {"settled": settled_liggghts_deck(), "flowing": flowing_liggghts_deck(trace, first)}
    runs = {
        ("settled", "LIGGGHTS"): lambda: liggghts_rate(decks["settled"]),
        ("flowing", "LIGGGHTS"): lambda: liggghts_rate(decks["flowing"]),
    }
    for threads in (1, 2):
        runs["settled", threads] = lambda t=threads: bedlib.rate_of(bedlib.demtrace(
            "run", settled, "--threads", str(t), "--trace", "targets.db", "--force"))
        runs["flowing", threads] = lambda t=threads: replay_rate(trace, first, t)
    rates = {key: [] for key in runs}
    print(f"targets: {PARTICLES} pellets, {STEPS} steps, demtrace deterministic and traced, "
          f"median of {REPEAT} ({bedlib.now()})", flush=True)
    for _ in range(REPEAT):
        for key, run in runs.items():
            rates[key].append(run())
    median = {key: statistics.median(r) for key, r in rates.items()}
    for key, r in rates.items():
        who = key[1] if key[1] == "LIGGGHTS" else f"demtrace, {key[1]} thread{'s' if key[1] > 1 else ''}"
        print(f"  {key[0]:8s} {who:22s} {median[key]:11.4g} particle-steps/s  "
              f"(runs: {', '.join(f'{x:.4g}' for x in r)})")
    for bed in ("settled", "flowing"):
        print(f"  {bed:8s} 1 thread / LIGGGHTS: {median[bed, 1] / median[bed, 'LIGGGHTS']:.3f}  (target >= 3)   "
              f"2 threads / 1 thread: {median[bed, 2] / median[bed, 1]:.3f}  (target >= 1.9)")


if __name__ == "__main__":
    main()
