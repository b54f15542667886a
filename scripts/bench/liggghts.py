"""demtrace against LIGGGHTS on the same bed (issue 7): the settled
14,080-pellet bed of scenes/bench-bed.json, the same positions, material,
time step (2e-5 s), skin (2 mm) and walls, each code on one core; prints
particle-steps per second of each and the ratio. demtrace runs in its
default mode: deterministic, trace on (hash every step, snapshot every 1000
steps). Installs Debian's liggghts when missing.
Run: /usr/bin/python3 scripts/bench/liggghts.py"""
import os
import re
import shutil
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
import bedlib  # noqa: E402

STEPS, REPEAT = bedlib.STEPS, bedlib.REPEAT


def ensure_liggghts():
    if shutil.which("liggghts"):
        return
    print("installing Debian's liggghts ...", flush=True)
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    subprocess.run(["apt-get", "install", "-y", "-qq", "liggghts"], check=True, env=env,
                   stdout=subprocess.DEVNULL)


def write_data(positions, path):
    rows = []
    with open(positions) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            x, y, z, r = map(float, line.split(","))
            rows.append((x, y, z, r))
    with open(path, "w") as out:
        out.write("demtrace settled bench bed\n\n")
        out.write(f"{len(rows)} atoms\n2 atom types\n\n")
        out.write("0 0.5 xlo xhi\n0 0.2 ylo yhi\n0 0.5 zlo zhi\n\nAtoms\n\n")
        for k, (x, y, z, r) in enumerate(rows, 1):
            out.write(f"{k} 1 {2 * r!r} 3700 {x!r} {y!r} {z!r}\n")
    return len(rows)


LOOP = re.compile(r"Loop time of ([0-9.e+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def liggghts_rate(deck):
    proc = subprocess.run(["liggghts", "-in", deck, "-log", "none", "-echo", "none"], cwd=bedlib.WORK,
                          capture_output=True, text=True)
    found = LOOP.search(proc.stdout)
    if not found:
        raise SystemExit(f"LIGGGHTS did not finish: {proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    seconds, _, steps, atoms = float(found[1]), int(found[2]), int(found[3]), int(found[4])
    return steps * atoms / seconds


def main():
    ensure_liggghts()
    scene = bedlib.settled_scene(STEPS)
    atoms = write_data(os.path.join(bedlib.WORK, "settled.csv"), os.path.join(bedlib.WORK, "bed.data"))
    template = open(os.path.join(os.path.dirname(__file__), "liggghts-bed.in")).read()
    deck = os.path.join(bedlib.WORK, "bed.in")
    open(deck, "w").write(template.replace("@DATA@", "bed.data").replace("@STEPS@", str(STEPS)))
    print(f"demtrace vs LIGGGHTS, settled bed of {atoms} particles, {STEPS} steps, one core, "
          f"median of {REPEAT} ({bedlib.now()})")
    label = "demtrace, 1 thread, deterministic, trace on"
    rates, ours = [], []
    for _ in range(REPEAT):  # taking turns: the machine's speed drifts
        rates.append(liggghts_rate(deck))
        ours.append(bedlib.rate_of(bedlib.demtrace("run", scene, "--trace", "vs-liggghts.db", "--force")))
    lig, dem = statistics.median(rates), statistics.median(ours)
    print(f"  {'LIGGGHTS 3.8 (Debian), 1 MPI rank':48s} {lig:11.4g} particle-steps/s  "
          f"(runs: {', '.join(f'{r:.4g}' for r in rates)})")
    print(f"  {label:48s} {dem:11.4g} particle-steps/s  (runs: {', '.join(f'{r:.4g}' for r in ours)})")
    print(f"  ratio demtrace / LIGGGHTS: {dem / lig:.3f}  (target >= 3)")


if __name__ == "__main__":
    main()
