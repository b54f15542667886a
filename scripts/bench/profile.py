"""Where a step's time goes (issue 7): the settled 14,080-pellet bench bed on
one thread, in demtrace's default mode (deterministic, a hash every step),
profiled two ways and summed by stage of the step pipeline:

  - callgrind: instructions (exact, do not drift with the machine). Valgrind
    has no AVX-512, so the vector loops run their AVX2 clones here.
  - perf (cpu-clock samples): time, with the clones the machine picks.

Run: /usr/bin/python3 scripts/bench/profile.py
Environment: DT_PROFILE_STEPS (callgrind, default 100), DT_PROFILE_PERF_STEPS
(perf, default 2000)."""
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
import bedlib  # noqa: E402

CALLGRIND_STEPS = int(os.environ.get("DT_PROFILE_STEPS", "100"))
PERF_STEPS = int(os.environ.get("DT_PROFILE_PERF_STEPS", "2000"))

# (stage, pattern on the function name), first match wins
STAGES = [
    ("contact law (vector loop over a batch)", r"^(edem|pfc|liggghts)_(hertz|eepa)"),
    ("pair geometry (vector loop over a batch)", r"^dt_batch_pair_geometry"),
    ("force kernel: collect, scatter, sum in order (forces.c)",
     r"_(owned|outgoing|schedule)$|^dt_gravity_only_range|^dt_wall_nearest_point|^dt_contact_clear"),
    ("integrator (kick, drift)", r"kick|drift|velocity_verlet|symplectic_euler|explicit_euler"),
    ("neighbour search", r"neighbour|collect_candidates|particle_pass|cell"),
    ("trace: hashes, snapshots, SQLite", r"XXH|xxh|hash|snapshot|canonical|ZSTD|zstd|sqlite|store_"),
    ("step: validity, non-finite check, pool", r"phase_|first_nonfinite|validity|dt_pool|spin"),
    ("start-up: reading the scene and positions", r"strtod|str_to_mpn|positions|dt_quote|json|scene_"),
]


# libraries whose functions (often without symbols) belong to one stage
LIBRARIES = [
    ("trace: hashes, snapshots, SQLite", r"libxxhash|libzstd|libsqlite3"),
    ("C library: memset, memcpy, allocation", r"libc\.so|libc-"),
    ("kernel: page faults, scheduling", r"kernel"),
]


def stage_of(name, library=""):
    base = name.split(".")[0]
    for stage, pattern in STAGES:
        if re.search(pattern, base):
            return stage
    for stage, pattern in LIBRARIES:
        if re.search(pattern, library):
            return stage
    return "other"


def print_table(title, shares, unit=None):
    """Each stage's share; with `unit`, its count too."""
    print(title)
    total = sum(shares.values())
    for stage, value in sorted(shares.items(), key=lambda kv: -kv[1]):
        count = f"   {value:14,.0f} {unit}" if unit else ""
        print(f"  {stage:58s} {100 * value / total:5.1f} %{count}", flush=True)


def scene_and_args(steps, workdir):
    return [bedlib.settled_scene(steps), "--threads", "1", "--trace", os.path.join(workdir, "profile.db"),
            "--force", "--quiet"]


def callgrind(workdir):
    if not shutil.which("valgrind"):
        print("callgrind: valgrind is not installed (apt-get install valgrind)")
        return
    out = os.path.join(workdir, "callgrind.out")
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", bedlib.DEMTRACE, "run",
                    *scene_and_args(CALLGRIND_STEPS, workdir)], cwd=bedlib.WORK, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    text = subprocess.run(["callgrind_annotate", out], capture_output=True, text=True, check=True).stdout
    shares, total = {}, 0
    for line in text.splitlines():
        found = re.match(r"\s*([0-9,]+) \(\s*[0-9.]+%\)\s+\S*?:([^\s\[]+)\s*(\[[^\]]*\])?", line)
        if found:
            count = int(found[1].replace(",", ""))
            stage = stage_of(found[2], found[3] or "")
            shares[stage] = shares.get(stage, 0) + count
        elif "PROGRAM TOTALS" in line:
            total = int(line.split()[0].replace(",", ""))
    print_table(f"callgrind, {CALLGRIND_STEPS} steps, {total:,} instructions "
                f"({total / CALLGRIND_STEPS / 1e6:.2f} M per step, start-up included)", shares, "instructions")


def perf(workdir):
    if not shutil.which("perf"):
        print("perf: not installed (apt-get install linux-perf)")
        return
    data = os.path.join(workdir, "perf.data")
    run = subprocess.run(["perf", "record", "-e", "cpu-clock", "-F", "1999", "-o", data, "--", bedlib.DEMTRACE,
                          "run", *scene_and_args(PERF_STEPS, workdir)], cwd=bedlib.WORK, capture_output=True,
                         text=True)
    if run.returncode != 0:
        print(f"perf: record failed: {run.stderr.strip()[-300:]}")
        return
    text = subprocess.run(["perf", "report", "-i", data, "--stdio", "--no-children", "--sort", "dso,symbol"],
                          capture_output=True, text=True).stdout
    shares = {}
    for line in text.splitlines():
        found = re.match(r"\s*([0-9.]+)%\s+(\S+)\s+\[[.k]\]\s+(\S+)", line)
        if found:
            stage = stage_of(found[3], found[2])
            shares[stage] = shares.get(stage, 0) + float(found[1])
    print_table(f"perf (cpu-clock samples of time), {PERF_STEPS} steps", shares)


def main():
    with tempfile.TemporaryDirectory() as workdir:
        print("profile of the settled bench bed, one thread, deterministic, a hash every step", flush=True)
        callgrind(workdir)
        perf(workdir)


if __name__ == "__main__":
    main()
