"""What the machine's second core gives at all: the settled bed on one
thread, once alone and once as two independent processes side by side
(each one thread, no trace, nothing shared but the machine), against
`--threads 2` of one process.

If two independent processes each run at a fraction f of the lone one, no
division of one run's work can give two threads more than 2 f: a 2-thread
speed-up below 1.9 is then the machine's (shared caches, memory bandwidth,
or two virtual CPUs on one physical core), not the engine's split.

Run: /usr/bin/python3 scripts/bench/two_cores.py   (DT_BENCH_STEPS, DT_BENCH_REPEAT)"""
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
import bedlib  # noqa: E402

STEPS, REPEAT = bedlib.STEPS, bedlib.REPEAT


def start(scene, threads):
    return subprocess.Popen([bedlib.DEMTRACE, "run", scene, "--no-trace", "--threads", str(threads)],
                            cwd=bedlib.WORK, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def rate(proc):
    out, err = proc.communicate()
    if proc.returncode != 0:
        raise SystemExit(f"demtrace failed: {err.strip()}")
    return bedlib.rate_of(out)


def main():
    scene = bedlib.settled_scene(STEPS)
    alone, pair, threads = [], [], []
    for _ in range(REPEAT):
        alone.append(rate(start(scene, 1)))
        both = [start(scene, 1), start(scene, 1)]
        pair.append(statistics.mean(rate(p) for p in both))
        threads.append(rate(start(scene, 2)))
    a, p, t = statistics.median(alone), statistics.median(pair), statistics.median(threads)
    print(f"two cores, settled bed of 14,080 particles, {STEPS} steps, no trace, median of {REPEAT} ({bedlib.now()})")
    print(f"  one process, one thread, alone          {a:11.4g} particle-steps/s  (runs: {', '.join(f'{x:.4g}' for x in alone)})")
    print(f"  two processes side by side, each        {p:11.4g} particle-steps/s  (runs: {', '.join(f'{x:.4g}' for x in pair)})")
    print(f"  one process, two threads                {t:11.4g} particle-steps/s  (runs: {', '.join(f'{x:.4g}' for x in threads)})")
    print(f"  each of two processes / alone: {p / a:.3f}; the machine's ceiling for 2 threads: {2 * p / a:.3f}x")
    print(f"  two threads / one thread: {t / a:.3f}x, {t / (2 * p):.1%} of that ceiling")


if __name__ == "__main__":
    main()
