"""Side by side on this machine (issue 22): demtrace on 2 MPI ranks, on 2
threads and on 1, and LIGGGHTS on 2 MPI ranks and on 1, on the settled
14,080-pellet bed and on the flowing bed (bedlib), STEPS steps each; and
the halo and migration volume per step the MPI run measured. Run:

    DT_BENCH_REPEAT=3 /usr/bin/python3 scripts/bench/mpi_side_by_side.py

demtrace runs traced (a hash every step) in its deterministic mode; on the
flowing bed every demtrace configuration resumes the same snapshot (0.2 s
into the discharge) and is timed by the wall clock around the command."""
import os
import re
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
import bedlib  # noqa: E402
sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from killed_copy import killed_copy  # noqa: E402
import liggghts  # noqa: E402
import targets  # noqa: E402

STEPS, REPEAT = bedlib.STEPS, bedlib.REPEAT
PARTICLES = 14080
MPI_ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
VOLUME = re.compile(r"(?:MPI|parallel_volume): (\d+ ranks, .*)")


def mpirun(ranks, *cmd, cwd=bedlib.WORK):
    proc = subprocess.run(["mpirun", "--oversubscribe", "-np", str(ranks), *cmd], cwd=cwd, capture_output=True,
                          text=True, env=MPI_ENV)
    if proc.returncode != 0:
        raise SystemExit(f"mpirun {' '.join(cmd)} failed: {proc.stderr[-3000:]}")
    return proc


volumes = {}


def demtrace_settled(scene, ranks, threads):
    args = ["run", scene, "--threads", str(threads), "--trace", f"mpi-{ranks}-{threads}.db", "--force"]
    if ranks == 0:
        return bedlib.rate_of(bedlib.demtrace(*args))
    proc = mpirun(ranks, bedlib.DEMTRACE, *args)
    found = VOLUME.search(proc.stderr)
    if found:
        volumes["settled", ranks] = found[1]
    return bedlib.rate_of(proc.stdout)


def liggghts_settled(deck, ranks):
    cmd = ["liggghts", "-in", os.path.basename(deck), "-log", "none", "-echo", "none"]
    if ranks == 0:
        proc = subprocess.run(cmd, cwd=os.path.dirname(deck), capture_output=True, text=True)
    else:
        proc = mpirun(ranks, *cmd, cwd=os.path.dirname(deck))
    found = liggghts.LOOP.search(proc.stdout)
    if not found:
        raise SystemExit(f"LIGGGHTS did not finish: {proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    return int(found[3]) * int(found[4]) / float(found[1])


def demtrace_flowing(trace, first, ranks, threads):
    # the flowing trace as a run killed just after its snapshot at `first`
    path = killed_copy(trace, os.path.join(bedlib.WORK, f"flow-{ranks}-{threads}.db"), first, threads=threads)
    started = time.monotonic()
    if ranks == 0:
        bedlib.demtrace("resume", path, "--quiet")
    else:
        proc = mpirun(ranks, bedlib.DEMTRACE, "resume", path)
        found = VOLUME.search(proc.stderr)
        if found:
            volumes["flowing", ranks] = found[1]
    return STEPS * PARTICLES / (time.monotonic() - started)


def main():
    liggghts.ensure_liggghts()
    settled = bedlib.settled_scene(STEPS)
    trace, first, _ = bedlib.flowing_trace(STEPS)
    decks = {"settled": targets.settled_liggghts_deck(), "flowing": targets.flowing_liggghts_deck(trace, first)}
    runs = {}
    for label, ranks, threads in (("demtrace, 1 thread", 0, 1), ("demtrace, 2 threads", 0, 2),
                                  ("demtrace, 2 MPI ranks", 2, 1)):
        runs["settled", label] = lambda r=ranks, t=threads: demtrace_settled(settled, r, t)
        runs["flowing", label] = lambda r=ranks, t=threads: demtrace_flowing(trace, first, r, t)
    for label, ranks in (("LIGGGHTS, 1 process", 0), ("LIGGGHTS, 2 MPI ranks", 2)):
        for bed in ("settled", "flowing"):
            runs[bed, label] = lambda d=decks[bed], r=ranks: liggghts_settled(d, r)
    print(f"MPI side by side: {PARTICLES} pellets, {STEPS} steps, median of {REPEAT} ({bedlib.now()}, "
          f"{os.cpu_count()} cores)", flush=True)
    rates = {key: [] for key in runs}
    for _ in range(REPEAT):
        for key, run in runs.items():
            rates[key].append(run())
    for key, r in rates.items():
        print(f"  {key[0]:8s} {key[1]:24s} {statistics.median(r):11.4g} particle-steps/s  "
              f"(runs: {', '.join(f'{x:.4g}' for x in r)})")
    for key, line in volumes.items():
        print(f"  {key[0]:8s} volume, {key[1]} ranks: {line}")


if __name__ == "__main__":
    main()
