"""Threads and determinism (issue 5): particle-steps per second of the
settled 14,080-particle bed at 1 and 2 threads in the deterministic and the
non-deterministic mode, the parallel speed-up and the cost of determinism,
all in one run. Run: /usr/bin/python3 scripts/bench/threads.py"""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
import bedlib  # noqa: E402

STEPS, REPEAT = bedlib.STEPS, bedlib.REPEAT


def main():
    scene = bedlib.settled_scene(STEPS)
    print(f"threads, settled bed of 14,080 particles, {STEPS} steps, no trace, median of {REPEAT} ({bedlib.now()})")
    configs, keys = [], {}
    for threads in (1, 2):
        for mode in ("det", "nondet"):
            extra = ["--nondeterministic"] if mode == "nondet" else []
            label = f"{threads} thread{'s' if threads > 1 else ''}, {mode}"
            configs.append((label, [scene, "--no-trace", "--threads", str(threads), *extra]))
            keys[threads, mode] = label
    medians = bedlib.measure(configs, REPEAT)
    r = {key: medians[label] for key, label in keys.items()}
    print(f"  speed-up 2 vs 1 thread, deterministic:        {r[2, 'det'] / r[1, 'det']:.3f}x  (target >= 1.8)")
    print(f"  speed-up 2 vs 1 thread, non-deterministic:    {r[2, 'nondet'] / r[1, 'nondet']:.3f}x")
    print(f"  determinism cost, 1 thread (nondet/det - 1):  {r[1, 'nondet'] / r[1, 'det'] - 1:+.1%}")
    print(f"  determinism cost, 2 threads (nondet/det - 1): {r[2, 'nondet'] / r[2, 'det'] - 1:+.1%}  (target <= 10 %)")


if __name__ == "__main__":
    main()
