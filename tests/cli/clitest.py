"""A small harness for the command-line tests: each test is a function
named test_*; the runner prints PASS/FAIL per test and closes with
"N passed, N failed" like the C harness.

The demtrace binary and the source tree come from the environment that
meson sets (DEMTRACE, DEMTRACE_SOURCE)."""
import csv
import sqlite3
import os
import subprocess
import sys
import tempfile
import traceback

DEMTRACE = os.path.abspath(os.environ.get("DEMTRACE", "build/src/cli/demtrace"))
SOURCE = os.path.abspath(os.environ.get("DEMTRACE_SOURCE", "."))


def scene(name):
    return os.path.join(SOURCE, "scenes", name)


def run(*args, cwd=None, check=True, env=None):
    """Run demtrace; returns (exit status, stdout, stderr). `env`: variables
    added to this process's environment for the run."""
    proc = subprocess.run([DEMTRACE, *args], cwd=cwd, capture_output=True, text=True, timeout=600,
                          env=None if env is None else dict(os.environ, **env))
    if check and proc.returncode != 0:
        raise AssertionError(f"demtrace {' '.join(args)} exited {proc.returncode}: {proc.stderr.strip()}")
    return proc.returncode, proc.stdout, proc.stderr


def column_name(header):
    """A CSV column's name without its unit: "time [s]" -> "time" (docs/cli.md)."""
    return header.split(" [", 1)[0]


def read_csv(path):
    """{column name without its unit: [float]} of a CSV demtrace wrote."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {column_name(key): [float(r[key]) for r in rows] for key in rows[0]}


def summary(stdout):
    """The "  name value [unit]" rows that run and kpi print, as a dict."""
    values = {}
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) >= 3 and "." in parts[0] and parts[2].startswith("["):
            values[parts[0]] = float(parts[1])
    return values


def rows(path, sql, *args):
    """Every row of a query on the SQLite file `path` (a trace)."""
    db = sqlite3.connect(path)
    try:
        return db.execute(sql, args).fetchall()
    finally:
        db.close()


def first_differing_recorded_step(a, b):
    """The first step both traces recorded whose state hashes differ (None: none)."""
    db = sqlite3.connect(a)
    try:
        db.execute("ATTACH DATABASE ? AS b", (b,))
        return db.execute("SELECT min(x.step) FROM steps x JOIN b.steps y ON x.step = y.step"
                          " WHERE x.state_hash <> y.state_hash").fetchone()[0]
    finally:
        db.close()


def grain_box(name, duration, interaction):
    """700 grains of 1 mm poured into an open 3 x 3 cm box: a small dense bed
    for tests that need many contacts (bisect, CPU dispatch)."""
    return {
        "name": name, "time_step": 5e-6, "duration": duration, "seed": 5,
        "integrator": "velocity_verlet", "gravity": [0, 0, -9.81],
        "materials": {"grain": {"shear_modulus": 1e7, "poisson": 0.25, "density": 2500}},
        "interactions": [dict(materials=["grain", "grain"], **interaction)],
        "particles": {"generate": {"count": 700, "material": "grain", "radius": 0.001,
                                   "region": {"min": [0, 0, 0], "max": [0.03, 0.03, 0.012]}}},
        "walls": [{"name": n, "type": "plane", "point": p, "normal": v} for n, p, v in (
            ("floor", [0, 0, 0], [0, 0, 1]), ("x0", [0, 0, 0], [1, 0, 0]), ("x1", [0.03, 0, 0], [-1, 0, 0]),
            ("y0", [0, 0, 0], [0, 1, 0]), ("y1", [0, 0.03, 0], [0, -1, 0]))],
        "output": {"kpi_every": 100, "kpis": ["contact_count"]},
    }


def report(text):
    print("  " + text, flush=True)


def near(actual, expected, rel, what):
    if not abs(actual - expected) <= rel * abs(expected):
        raise AssertionError(f"{what} = {actual!r}, expected {expected!r} within {rel} relative "
                             f"(off by {abs(actual - expected) / abs(expected):.3g})")


class Skip(Exception):
    """Raised by skip(): the test could not run here (a tool is missing)."""


def skip(reason):
    """Skip the running test. Under DT_REQUIRE_TOOLS=1 (scripts/test.sh, so
    CI) a skip is a failure: there the tools are installed by
    scripts/setup.sh, and a test that silently did not run proves nothing."""
    if os.environ.get("DT_REQUIRE_TOOLS") == "1":
        raise AssertionError(f"required but missing: {reason}")
    raise Skip(reason)


def main(namespace):
    """Runs the test_* functions; closes with "N passed, N failed[, N
    skipped]" and returns the exit status for sys.exit: 1 when any failed,
    77 (meson's "skipped") when every selected test was skipped, else 0."""
    tests = [(name, fn) for name, fn in namespace.items() if name.startswith("test_") and callable(fn)]
    selected = sys.argv[1:]
    passed = failed = skipped = 0
    for name, fn in tests:
        if selected and name not in selected:
            continue
        print(f"RUN  {name}", flush=True)
        try:
            with tempfile.TemporaryDirectory() as tmp:
                fn(tmp)
            print(f"PASS {name}", flush=True)
            passed += 1
        except Skip as why:
            print(f"SKIP {name}: {why}", flush=True)
            skipped += 1
        except Exception as e:  # a failed assertion or a crash of the tool
            print(f"FAIL {name}: {e}", flush=True)
            traceback.print_exc(limit=-2, file=sys.stdout)
            failed += 1
    print(f"{passed} passed, {failed} failed" + (f", {skipped} skipped" if skipped else ""))
    if failed:
        return 1
    return 77 if skipped and not passed else 0
