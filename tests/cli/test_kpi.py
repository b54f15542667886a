"""Identical post-processing: `demtrace kpi` measures a trace's step and a
positions file with the same procedures the run used, and a positions file
written by `demtrace positions` starts a run from exactly the same state."""
import json
import os
import sqlite3
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import main, report, run, scene, summary  # noqa: E402


def test_kpi_of_a_trace_step_equals_the_run(tmp):
    _, out, _ = run("run", scene("D-drawdown-reduced.json"), "--set", "duration=0.52", "--trace", "r.db",
                    "--snapshot-every", "5000", cwd=tmp)
    during = summary(out)
    _, out, _ = run("kpi", "r.db", "--step", "25000", cwd=tmp)
    after = summary(out)
    for name in ("voidage", "kinetic_energy_density", "bulk_density", "mass_lower_compartment"):
        report(f"{name}: run {during[name + '.before_opening']!r}, kpi {after[name + '.state']!r}")
        assert during[name + ".before_opening"] == after[name + ".state"]


def last_hash(db):
    with sqlite3.connect(db) as c:
        return c.execute("SELECT step, state_hash FROM steps ORDER BY step DESC LIMIT 1").fetchone()


def test_positions_file_starts_the_same_run(tmp):
    src = scene("D-drawdown-reduced.json")
    run("positions", src, "--output", "start.csv", cwd=tmp)
    with open(os.path.join(tmp, "start.csv")) as f:
        assert f.readline().strip() == "# demtrace positions v1"
    s = json.load(open(src))
    s["particles"] = {"file": "start.csv", "material": "pellet"}
    json.dump(s, open(os.path.join(tmp, "from-file.json"), "w"))
    run("run", src, "--steps", "300", "--trace", "generated.db", "--quiet", cwd=tmp)
    run("run", "from-file.json", "--steps", "300", "--trace", "imported.db", "--quiet", cwd=tmp)
    a, b = last_hash(os.path.join(tmp, "generated.db")), last_hash(os.path.join(tmp, "imported.db"))
    report(f"step {a[0]}: generated {a[1] & (2**64 - 1):016x}, imported {b[1] & (2**64 - 1):016x}")
    assert a == b
    _, out, _ = run("kpi", "--positions", "start.csv", "--scene", src, cwd=tmp)
    assert "voidage.state" in out


def test_kpi_bad_input(tmp):
    code, _, err = run("kpi", "--positions", "missing.csv", "--scene", scene("D-drawdown-reduced.json"),
                       cwd=tmp, check=False)
    assert code == 2 and err.strip().startswith("missing.csv"), err
    code, _, err = run("kpi", "x.db", cwd=tmp, check=False)
    assert code == 2 and err.strip() == "demtrace kpi: --step: expected the step to measure; see demtrace kpi --help"
    # runs are numbered from 1: the message said "run 0" (the default --run)
    run("run", scene("A-normal-collision.json"), "--steps", "10", "--trace", "a.db", "--quiet", cwd=tmp)
    code, out, err = run("kpi", "a.db", "--step", "10", cwd=tmp, check=False)
    assert code == 2 and out == "" and err.strip() == ('a.db: run 1: scene "A-normal-collision" is not a '
                                                       'draw-down; expected a trace of scene D'), err
    # a step after the run's end was re-executed past it and measured
    run("run", scene("D-drawdown-reduced.json"), "--steps", "5", "--trace", "d.db", "--quiet", cwd=tmp)
    code, out, err = run("kpi", "d.db", "--step", "6", cwd=tmp, check=False)
    assert code == 2 and out == "" and err.strip() == ("d.db: run 1: step 6 is after the last recorded step 5; "
                                                       "expected a step from 0 to 5"), err


if __name__ == "__main__":
    sys.exit(main(dict(globals())))
