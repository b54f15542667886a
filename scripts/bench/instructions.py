"""Instructions per step (callgrind) on the settled and the flowing bed: the
figure that does not drift with the machine's load, for comparing commits.

Each configuration runs twice under callgrind, for SHORT and LONG steps;
the difference divided by LONG - SHORT is the cost of one step, start-up,
the trace's first and last snapshots and the replay's snapshot read
cancelling out. Valgrind has no AVX-512: the vector loops run their AVX2
clones here. With two threads callgrind counts each thread apart
(--separate-threads); valgrind runs the threads one at a time, so the
forces' time-based split of the rows sees equal times and stays at its
start, equal shares of the listed pairs, and the per-thread counts show
how uneven that split is in instructions. They include the pool's spinning
while a thread waits for the other (about 1.6 M per step on the flowing
bed), so a two-thread total is not one thread's work.

Run: /usr/bin/python3 scripts/bench/instructions.py [--threads 1,2] [--beds settled,flowing]
Environment: DT_IR_SHORT, DT_IR_LONG (steps, default 20 and 120);
DEMTRACE (the binary: another build's, to compare commits)."""
import argparse
import glob
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
import bedlib  # noqa: E402

SHORT = int(os.environ.get("DT_IR_SHORT", "20"))
LONG = int(os.environ.get("DT_IR_LONG", "120"))


def callgrind(args, threads, workdir, tag):
    """Instructions of `demtrace args`, per thread (a list, main thread first)."""
    out = os.path.join(workdir, f"cg-{tag}")
    subprocess.run(["valgrind", "--tool=callgrind", "--separate-threads=yes", f"--callgrind-out-file={out}",
                    bedlib.DEMTRACE, *args], cwd=bedlib.WORK, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    counts = []
    for path in sorted(glob.glob(out + "-*"), key=lambda p: int(re.search(r"-(\d+)$", p)[1])):
        counts.append(int(re.search(r"^summary: (\d+)", open(path).read(), re.M)[1]))
    for path in glob.glob(out + "*"):
        os.remove(path)
    return counts


def bed_args(bed, steps, threads, workdir):
    if bed == "settled":
        return [bedlib.settled_scene(LONG), "--steps", str(steps), "--threads", str(threads),
                "--trace", os.path.join(workdir, "t.db"), "--force", "--quiet"]
    trace, first, _ = bedlib.flowing_trace(bedlib.STEPS)
    return [trace, "--from", str(first), "--to", str(first + steps), "--threads", str(threads)]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--threads", default="1,2")
    parser.add_argument("--beds", default="settled,flowing")
    o = parser.parse_args()
    print(f"instructions per step (callgrind, ({LONG} - {SHORT} steps) difference, AVX2 clones); "
          f"settled: run with a hash every step; flowing: replay from step {bedlib.FLOW_WARMUP} of the discharge")
    with tempfile.TemporaryDirectory() as workdir:
        for bed in o.beds.split(","):
            for threads in map(int, o.threads.split(",")):
                command = "run" if bed == "settled" else "replay"
                counts = {}
                for steps in (SHORT, LONG):
                    counts[steps] = callgrind([command, *bed_args(bed, steps, threads, workdir)], threads,
                                              workdir, f"{bed}-{threads}-{steps}")
                per_thread = [(b - a) / (LONG - SHORT) for a, b in zip(counts[SHORT], counts[LONG])]
                split = "" if threads == 1 else "  per thread: " + ", ".join(f"{c / 1e6:.2f} M" for c in per_thread)
                print(f"  {bed:8s} {threads} thread{'s' if threads > 1 else ' '}  "
                      f"{sum(per_thread) / 1e6:7.2f} M instructions per step{split}", flush=True)


if __name__ == "__main__":
    main()
