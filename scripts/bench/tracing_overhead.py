"""Tracing overhead (issue 3): the same run of the settled 14,080-particle
bed with tracing off, with a state hash every step, and with a hash every
step plus a snapshot every 1000 steps; prints the ratios and the trace size
per 1000 steps. Run: /usr/bin/python3 scripts/bench/tracing_overhead.py"""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
import bedlib  # noqa: E402

STEPS, REPEAT = bedlib.STEPS, bedlib.REPEAT


def main():
    scene = bedlib.settled_scene(STEPS)
    print(f"tracing overhead, settled bed of 14,080 particles, {STEPS} steps, median of {REPEAT} ({bedlib.now()})")
    r = bedlib.measure([
        ("no trace", [scene, "--no-trace"]),
        ("hash every step (snapshots only at start/end)",
         [scene, "--trace", "h.db", "--force", "--snapshot-every", str(10 * STEPS)]),
        ("hash every step + snapshot every 1000 steps",
         [scene, "--trace", "hs.db", "--force", "--snapshot-every", "1000"]),
    ], REPEAT)
    off, hashes, full = r["no trace"], r["hash every step (snapshots only at start/end)"], \
        r["hash every step + snapshot every 1000 steps"]
    size_h = os.path.getsize(os.path.join(bedlib.WORK, "h.db"))
    size_hs = os.path.getsize(os.path.join(bedlib.WORK, "hs.db"))
    print(f"  overhead, hashes every step:                  {off / hashes - 1:+.1%}")
    print(f"  overhead, hashes + snapshots every 1000:      {off / full - 1:+.1%}  (target <= 5 %)")
    print(f"  trace size per 1000 steps: hashes {size_h / STEPS:.4g} kB, "
          f"hashes + snapshots {size_hs / STEPS:.4g} kB")


if __name__ == "__main__":
    main()
