"""The first step at which demtrace's liggghts convention and LIGGGHTS part,
and the particles where they part (docs/peers.md, "Beds").

Both codes start from the same bits (the deck's data file). LIGGGHTS dumps
every K steps; demtrace runs the scene in the liggghts convention into a
trace with a snapshot every K steps, and each dump step's state is exported
from it. The first dump at which any position, velocity or angular velocity
differs by more than the tolerance brackets the divergence; LIGGGHTS is then
run again to the bracket's start and dumps every step through it, which
names the step and the particles. The ids printed are demtrace's (LIGGGHTS'
are one more).

Run: /usr/bin/python3 scripts/peer/trace-against-liggghts.py SCENE.json --steps N
         [--case NAME] [--set PATH=VALUE]... [--every K] [--tolerance T] [--work DIR]
(DEMTRACE names the binary, default build/src/cli/demtrace.) The reduced
draw-down at mu_r = 0.8 (docs/conventions.md) was traced by
  scenes/D-drawdown-reduced.json --steps 5000 --every 250
    --set interactions[0].rolling_friction=0.8 --set interactions[1].rolling_friction=0.8
Standard library only; Debian's /usr/bin/python3."""
import argparse
import os
import re
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peerlib  # noqa: E402  (decks, runs)

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.path.abspath(os.environ.get("DEMTRACE", os.path.join(ROOT, "build/src/cli/demtrace")))
FIELDS = ("x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz")
DUMP_FIELDS = ("x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz")


def dump_frames(path):
    """{step: {demtrace id: [the nine fields]}} of a LIGGGHTS dump."""
    frames = {}
    with open(path) as f:
        while True:
            line = f.readline()
            if not line:
                return frames
            if not line.startswith("ITEM: TIMESTEP"):
                continue
            step = int(f.readline())
            f.readline()
            count = int(f.readline())
            for _ in range(4):
                f.readline()
            columns = f.readline().split()[2:]
            at = [columns.index(name) for name in DUMP_FIELDS]
            atoms = {}
            for _ in range(count):
                values = f.readline().split()
                atoms[int(values[columns.index("id")]) - 1] = [float(values[k]) for k in at]
            frames[step] = atoms


def rewritten_deck(text, stop, dump_every, start=0):
    """The deck run to step `stop`, dumping at step 0 and every `dump_every`
    steps from step `start` on. The runs are the deck's own, cut at `stop`:
    splitting one would change LIGGGHTS' physics, as each run begins with a
    neighbour-list build (and a parted pair's history does not survive one,
    docs/conventions.md)."""
    lines = text.splitlines()
    out, done = [], 0
    for line in lines:
        if line.startswith("dump out "):
            line = re.sub(r" custom \d+ ", f" custom {dump_every} ", line)
        match = re.match(r"run (\d+)$", line)
        if match:
            line = f"run {min(int(match.group(1)), stop - done)}"
            done += int(line.split()[1])
        out.append(line)
        if line.startswith("dump_modify out ") and start > 0:
            # the next step to write: `start` until it is reached, then every `dump_every`
            out += [f'variable next_dump equal "(step < {start}) * {start} + (step >= {start}) * '
                    f'(step + {dump_every})"', "dump_modify out every v_next_dump"]
        if done >= stop:
            break
    if done < stop:
        raise SystemExit(f"the deck runs {done} steps, fewer than --steps {stop}")
    return "\n".join(out) + "\n"


def liggghts(folder, text, name):
    with open(os.path.join(folder, name), "w") as f:
        f.write(text)
    if os.path.exists(os.path.join(folder, "out.dump")):
        os.remove(os.path.join(folder, "out.dump"))
    peerlib.run_deck("liggghts", folder, name)
    return dump_frames(os.path.join(folder, "out.dump"))


def demtrace_state(trace, step, work):
    rows = peerlib.export_state(BINARY, trace, step, os.path.join(work, f"state-{step}.csv"))
    return {int(r["id"]): [float(r[name]) for name in FIELDS] for r in rows}


def differences(ours, theirs):
    """[(largest field difference, id, [per-field differences])], largest first."""
    found = []
    for pid, values in ours.items():
        d = [abs(a - b) for a, b in zip(values, theirs[pid])]
        found.append((max(d), pid, d))
    return sorted(found, reverse=True)


def summary(found):
    worst = [max(d[k] for _, _, d in found) for k in range(9)]
    return f"|dx| {max(worst[:3]):.2e} m, |dv| {max(worst[3:6]):.2e} m/s, |dw| {max(worst[6:]):.2e} rad/s"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scene")
    parser.add_argument("--steps", type=int, required=True)
    parser.add_argument("--case")
    parser.add_argument("--set", action="append", default=[], dest="sets")
    parser.add_argument("--every", type=int, default=250)
    parser.add_argument("--tolerance", type=float, default=1e-9)
    parser.add_argument("--work", default="/tmp/demtrace-trace-liggghts")
    a = parser.parse_args()
    os.makedirs(a.work, exist_ok=True)
    settings = [x for s in a.sets for x in ("--set", s)] + (["--case", a.case] if a.case else [])
    folder = os.path.join(a.work, "liggghts")
    shutil.rmtree(folder, ignore_errors=True)
    peerlib.demtrace(BINARY, "deck", a.scene, "--code", "liggghts", "--output", folder, *settings)
    deck = open(os.path.join(folder, "in.deck")).read()
    trace = os.path.join(a.work, "demtrace.db")
    peerlib.demtrace(BINARY, "run", a.scene, *settings, "--set", "convention=liggghts", "--steps", str(a.steps),
                     "--trace", trace, "--force", "--snapshot-every", str(a.every), "--quiet")
    frames = liggghts(folder, rewritten_deck(deck, a.steps, a.every), "coarse.deck")
    previous = 0
    for step in sorted(s for s in frames if s > 0):
        found = differences(demtrace_state(trace, step, a.work), frames[step])
        print(f"step {step}: {summary(found)}", flush=True)
        if found[0][0] > a.tolerance:
            break
        previous = step
    else:
        print(f"no difference beyond {a.tolerance:g} in {a.steps} steps")
        return
    fine = liggghts(folder, rewritten_deck(deck, step, 1, start=previous), "fine.deck")
    for s in range(previous + 1, step + 1):
        found = differences(demtrace_state(trace, s, a.work), fine[s])
        if found[0][0] > a.tolerance:
            break
    print(f"first step beyond {a.tolerance:g}: {s} ({summary(found)})")
    for worst, pid, d in found[:4]:
        if worst <= a.tolerance:
            break
        print(f"  particle {pid}: " + ", ".join(f"d{name} {v:.2e}" for name, v in zip(FIELDS, d) if v > 0))


if __name__ == "__main__":
    main()
