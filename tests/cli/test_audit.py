"""demtrace audit: every combination of threads and modes into one trace,
hash agreement, KPI spread, the cost of determinism, and the report stored
in the trace; the ranks axis (--ranks: runs under mpirun in the same trace,
held to the serial bits, a run that differs or fails reported as such);
and `run --append`, with which those runs join the trace. The tests that
start mpirun skip when the build has no MPI."""
import json
import math
import os
import shutil
import sqlite3
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
import clitest  # noqa: E402
from clitest import SOURCE, main, report, run, scene  # noqa: E402
from test_mpi import MPI_ENV, need_mpi  # noqa: E402

sys.path.insert(0, os.path.join(SOURCE, "python"))
import demtrace  # noqa: E402

# a 2000-particle layer dropped 6 cm onto the floor: many contacts per
# particle within 2000 steps
BED = ["--set", "particles.generate.count=2000", "--set", "particles.generate.region.max=[0.5,0.2,0.06]",
       "--steps", "2000"]


def rows(out):
    """The hash agreement table: (run, ranks, threads, mode, verdict) per
    row, run as printed ("-" for a run on ranks that recorded none)."""
    table = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 7 and parts[1].isdigit() and parts[2].isdigit() and parts[3] in ("det", "nondet"):
            table.append((parts[0], int(parts[1]), int(parts[2]), parts[3], " ".join(parts[6:])))
    return table


def test_audit_detects_the_nondeterministic_mode(tmp):
    _, out, _ = run("audit", scene("bench-bed.json"), *BED, "--threads", "1,2,3", "--trace", "audit.db", cwd=tmp)
    for line in out.splitlines()[:10]:
        report(line)
    table = rows(out)
    assert len(table) == 6
    for run_id, ranks, threads, mode, verdict in table:
        assert ranks == 1, table
        if mode == "det" or threads == 1:
            # one thread of the non-deterministic mode adds in the canonical order
            assert verdict.startswith("all 2001 equal"), (run_id, verdict)
    differing = [v for (_, _, t, m, v) in table if m == "nondet" and t > 1 and v.startswith("differ")]
    assert differing, "the non-deterministic runs on 2 and 3 threads should part from the deterministic bits"
    assert "cost of determinism" in out and "kinetic_energy" in out
    with sqlite3.connect(os.path.join(tmp, "audit.db")) as c:
        modes = c.execute("SELECT COUNT(*) FROM runs WHERE mode = 'nondet'").fetchone()[0]
        stored = c.execute("SELECT text FROM reports WHERE kind = 'audit'").fetchone()[0]
    assert modes == 3, f"{modes} runs recorded as nondeterministic"
    assert stored == out


def test_a_deterministic_run_that_differs_fails_the_audit(tmp):
    audit = ["audit", scene("C-rolling-slope.json"), "--steps", "200", "--threads", "1", "--repeat", "2",
             "--modes", "det"]
    _, out, _ = run(*audit, "--trace", "same.db", cwd=tmp)
    assert out.strip().splitlines()[-1] == ("PASS: the 2 deterministic runs have run 1's state hash at every "
                                            "step both recorded"), out
    # one bit flipped after step 100 in the second run: determinism broken, as far as the audit can tell
    code, out, err = run(*audit, "--perturb", "100:0:vx", "--trace", "flipped.db", cwd=tmp, check=False)
    assert code == 1, f"exit status {code}: {err.strip()}"
    assert rows(out)[1] == ("2", 1, 1, "det", "differ first at step 100"), rows(out)
    verdict = out.strip().splitlines()[-1]
    assert verdict == ("FAIL: deterministic run 2 (1 thread, repetition 2) differs from run 1 first at step "
                       "100: the deterministic mode did not repeat its bits"), out
    with sqlite3.connect(os.path.join(tmp, "flipped.db")) as c:
        assert c.execute("SELECT text FROM reports WHERE kind = 'audit'").fetchone()[0] == out
    report(verdict)


def shell_scene(tmp):
    """A sphere of R 30 mm with 200 pellets (r 4 mm) touching its surface
    (Fibonacci points, overlap 0.08 mm): particle 0's row holds 200 touching
    pairs, more than a contact batch's 128 lanes (engine/contact_batch.h),
    so its row is evaluated in several batches and summed after the last."""
    big, small, count = 0.03, 0.004, 200
    with open(os.path.join(tmp, "shell.csv"), "w") as f:
        f.write("# demtrace positions v1\n")
        f.write(f"0.06,0.06,0.06,{big!r}\n")
        for k in range(count):
            z = 1 - 2 * (k + 0.5) / count
            ring, turn = math.sqrt(1 - z * z), math.pi * (3 - math.sqrt(5)) * k
            d = big + 0.98 * small
            f.write(f"{0.06 + d * ring * math.cos(turn)!r},{0.06 + d * ring * math.sin(turn)!r},"
                    f"{0.06 + d * z!r},{small!r}\n")
    bed = json.load(open(scene("bench-bed.json")))
    bed.update(name="shell", skin=0.001, particles={"file": "shell.csv", "material": "pellet"})
    bed["walls"] = [w for w in bed["walls"] if w["name"] == "floor"]
    bed.pop("output", None)
    path = os.path.join(tmp, "shell.json")
    json.dump(bed, open(path, "w"))
    return path


def test_a_row_with_more_contacts_than_a_batch_holds(tmp):
    shell = shell_scene(tmp)
    run("run", shell, "--steps", "5", "--trace", "shell.db", "--quiet", cwd=tmp)
    # particle 0's live contacts in the last snapshot (the Python package's decoding)
    with demtrace.Trace(os.path.join(tmp, "shell.db")) as trace:
        snap = trace.snapshot(1, 5)
    pairs = snap.pair_contacts
    contacts = int((pairs["i"] == 0).sum() + (pairs["j"] == 0).sum() + (snap.wall_contacts["i"] == 0).sum())
    report(f"particle 0: {contacts} contacts at step 5")
    assert contacts > 128, contacts
    _, out, _ = run("audit", shell, "--steps", "50", "--threads", "1,2,3", "--modes", "det",
                    "--trace", "audit.db", cwd=tmp)
    table = rows(out)
    assert len(table) == 3, out
    for run_id, _, threads, _, verdict in table:
        assert verdict.startswith("all 51 equal"), (run_id, threads, verdict)


STEP_COLUMNS = "step, state_hash, positions_hash, velocities_hash, rotations_hash, walls_hash, contacts_hash"


def test_audit_on_1_2_3_ranks_has_the_serial_runs_bits(tmp):
    need_mpi()
    # the reference, made apart from the audit
    run("run", scene("bench-bed.json"), *BED, "--trace", "serial.db", "--quiet", cwd=tmp)
    serial = os.path.join(tmp, "serial.db")
    expected = clitest.rows(serial, f"SELECT {STEP_COLUMNS} FROM steps ORDER BY step")
    series = clitest.rows(serial, "SELECT name, step, value FROM kpi_series ORDER BY name, step")
    contacts = max(v for name, _, v in series if name == "contact_count")
    assert len(expected) == 2001 and contacts > 300, (len(expected), contacts)
    _, out, _ = run("audit", scene("bench-bed.json"), *BED, "--ranks", "1,2,3", "--threads", "1,2", "--modes", "det",
                    "--trace", "audit.db", cwd=tmp, env=MPI_ENV)
    for line in out.splitlines()[:10]:
        report(line)
    assert rows(out) == [(str(k + 1), ranks, threads, "det", "all 2001 equal")
                         for k, (ranks, threads) in enumerate([(1, 1), (1, 2), (2, 1), (2, 2), (3, 1), (3, 2)])], out
    assert out.strip().splitlines()[-1] == ("PASS: the 6 deterministic runs (4 of them on MPI ranks) have run 1's "
                                            "state hash at every step both recorded"), out
    for name in ("kinetic_energy", "contact_count"):
        assert any(line.split()[:3] == [name, "det", "n=6"] and line.endswith("std 0          range 0")
                   for line in out.splitlines()), (name, out)
    path = os.path.join(tmp, "audit.db")
    for run_id in range(1, 7):
        assert clitest.rows(path, f"SELECT {STEP_COLUMNS} FROM steps WHERE run = ? ORDER BY step", run_id) == expected, \
            f"run {run_id}'s hashes are not the serial run's"
        assert clitest.rows(path, "SELECT name, step, value FROM kpi_series WHERE run = ? ORDER BY name, step",
                            run_id) == series, f"run {run_id}'s KPI series are not the serial run's"
    events = clitest.rows(path, "SELECT run, message FROM events WHERE kind = 'parallel' ORDER BY run")
    assert [(r, m.split(",")[0]) for r, m in events] == [
        (3, "2 MPI ranks x 1 threads"), (4, "2 MPI ranks x 2 threads"),
        (5, "3 MPI ranks x 1 threads"), (6, "3 MPI ranks x 2 threads")], events
    assert clitest.rows(path, "SELECT text FROM reports WHERE kind = 'audit'")[0][0] == out


def launcher(tmp, name, body):
    """An mpirun stand-in at tmp/name: a shell script around the real one."""
    path = os.path.join(tmp, name)
    with open(path, "w") as f:
        f.write(f"#!/bin/sh\n{body}\n")
    os.chmod(path, 0o755)
    return path


def test_audit_reports_a_run_on_ranks_that_differs(tmp):
    need_mpi()
    # the run on 2 ranks gets another gravity: its bits must part from step 1
    heavier = launcher(tmp, "heavier", f'exec {shutil.which("mpirun")} "$@" --set "gravity=[0,0,-9.9]"')
    code, out, err = run("audit", scene("bench-bed.json"), *BED, "--steps", "50", "--ranks", "2", "--threads", "1",
                         "--modes", "det", "--trace", "audit.db", cwd=tmp, check=False,
                         env=dict(MPI_ENV, DEMTRACE_MPIRUN=heavier))
    assert code == 1, f"exit status {code}: {err.strip()}"
    path = os.path.join(tmp, "audit.db")
    first = clitest.rows(path, "SELECT min(a.step) FROM steps a JOIN steps b ON a.step = b.step"
                               " WHERE a.run = 1 AND b.run = 2 AND a.state_hash <> b.state_hash")[0][0]
    assert first == 1, first
    assert rows(out) == [("1", 1, 1, "det", "all 51 equal"), ("2", 2, 1, "det", "differ first at step 1")], out
    verdict = out.strip().splitlines()[-1]
    assert verdict == ("FAIL: deterministic run 2 (2 ranks x 1 thread, repetition 1) differs from run 1 first at "
                       "step 1: the deterministic mode did not repeat its bits"), out
    report(verdict)


def test_audit_reports_a_run_on_ranks_that_fails(tmp):
    need_mpi()
    audit = ["audit", scene("bench-bed.json"), *BED, "--steps", "20", "--ranks", "1,2", "--threads", "1",
             "--modes", "det"]
    refusal = ("command line: --set nosuch.key: no such key; the top level has name, description, time_step, "
               "duration, integrator, convention, seed, skin, gravity, materials, interactions, walls, particles, "
               "output")
    # rank 0 refuses its command line: mpirun ends the job with status 2
    broken = launcher(tmp, "broken", f'exec {shutil.which("mpirun")} "$@" --set nosuch.key=1')
    code, out, err = run(*audit, "--trace", "broken.db", cwd=tmp, check=False, env=dict(MPI_ENV, DEMTRACE_MPIRUN=broken))
    assert code == 1, f"exit status {code}: {err.strip()}"
    assert rows(out) == [("1", 1, 1, "det", "all 21 equal"),
                         ("-", 2, 1, "det", f"failed: mpirun exited with status 2: {refusal}")], out
    assert out.strip().splitlines()[-1] == ("FAIL: the run on 2 ranks x 1 thread (repetition 1) failed (its row says "
                                            "why), so it could not be held to run 1's bits"), out
    assert err.startswith("demtrace audit: the run on 2 ranks x 1 thread failed (mpirun exited with status 2: "), err
    assert refusal in err.splitlines()[1:] and "mpirun detected that one or more processes exited" in err, err
    assert clitest.rows(os.path.join(tmp, "broken.db"), "SELECT text FROM reports WHERE kind = 'audit'")[0][0] == out
    # a launcher that makes no MPI job: one demtrace in one process, whose bits
    # would agree with the serial run's for the wrong reason
    alone = launcher(tmp, "alone", 'shift 3\nexec "$@"')
    code, out, err = run(*audit, "--trace", "alone.db", cwd=tmp, check=False, env=dict(MPI_ENV, DEMTRACE_MPIRUN=alone))
    assert code == 1, f"exit status {code}: {err.strip()}"
    assert rows(out)[1] == ("2", 2, 1, "det", 'failed: run 2 records no MPI ranks (no event "parallel"): mpirun did '
                            "not make its copies of demtrace one MPI job; expected Open MPI's mpirun, the MPI this "
                            "build has"), out
    report(rows(out)[1][4])


def test_audit_stops_a_run_on_ranks_that_does_not_end(tmp):
    # a hung mpirun must not hold the audit for ever: at --ranks-timeout it
    # is sent SIGTERM, and SIGKILL 10 s later if it ignores that
    need_mpi()
    audit = ["audit", scene("bench-bed.json"), *BED, "--steps", "20", "--ranks", "1,2", "--threads", "1",
             "--modes", "det", "--ranks-timeout", "1"]
    stopped = "failed: mpirun had not ended after 1 s (--ranks-timeout), so it was stopped"
    for name, body, longest in (("hangs", "exec sleep 300", 8), ("deaf", "trap '' TERM\nwhile :; do sleep 1; done", 20)):
        hung = launcher(tmp, name, body)
        started = time.monotonic()
        code, out, err = run(*audit, "--trace", f"{name}.db", cwd=tmp, check=False,
                             env=dict(MPI_ENV, DEMTRACE_MPIRUN=hung))
        seconds = time.monotonic() - started
        report(f"{name}: the audit ended after {seconds:.1f} s")
        assert code == 1, f"exit status {code}: {err.strip()}"
        assert rows(out) == [("1", 1, 1, "det", "all 21 equal"), ("-", 2, 1, "det", stopped)], out
        assert err.startswith("demtrace audit: the run on 2 ranks x 1 thread failed (mpirun had not ended"), err
        assert seconds < longest, seconds


def test_audit_ranks_bad_arguments(tmp):
    def refused(args, message, env=None):
        code, _, err = run("audit", scene("C-rolling-slope.json"), "--steps", "10", *args, "--trace", "t.db", cwd=tmp,
                           check=False, env=env)
        assert code == 2 and err.strip() == message, (args, code, err)

    listed = "demtrace audit: --ranks: expected up to 16 whole numbers from 1 to 1024 separated by commas, got"
    for value in ("0", "-2", "x", "2.5", "1,1025", ",".join(str(k) for k in range(1, 18))):
        refused(["--ranks", value], f'{listed} "{value}"')
    refused(["--ranks", ""], 'demtrace audit: --ranks: expected a list, got ""')
    refused(["--ranks-timeout", "0"], 'demtrace audit: --ranks-timeout: expected a whole number >= 1, got "0"')
    refused(["--ranks", "1,2,2"], 'demtrace audit: --ranks: 2 is listed twice in "1,2,2"; expected each rank count '
                                  "once (--repeat K makes K runs of each)")
    refused(["--ranks", "2", "--perturb", "5:0:x"], "demtrace audit: --perturb: not with runs on 2 ranks (demtrace run "
            "refuses --perturb under mpirun: it would flip a bit of the state gathered on rank 0, which no rank "
            "steps); expected --perturb or --ranks above 1, not both")
    refused(["--ranks", "1,3", "--modes", "nondet"], "demtrace audit: --ranks: runs on 3 ranks are deterministic, held "
            "to the serial deterministic run's bits; expected --modes det or det,nondet")
    _, version, _ = run("--version")
    if "mpi: built in" not in version:
        refused(["--ranks", "1,2"], "demtrace audit: --ranks: runs on 2 ranks need MPI, and this build has none; "
                "expected a build with it (meson setup -Dmpi=enabled, libopenmpi-dev installed)")
    else:
        refused(["--ranks", "1,2"], "demtrace audit: --ranks: runs on 2 ranks need mpirun, which is not in PATH; "
                "expected Open MPI's mpirun (openmpi-bin) in PATH, or its path in DEMTRACE_MPIRUN",
                env={"PATH": tmp})
        for given, why in (("/no/such/mpirun", "not an executable file"), ("no-such-mpirun", "not in PATH")):
            refused(["--ranks", "2"], f"demtrace audit: --ranks: DEMTRACE_MPIRUN={given}: {why}; expected the path "
                    "of an mpirun, or its name in PATH", env={"DEMTRACE_MPIRUN": given})
    assert not os.path.exists(os.path.join(tmp, "t.db")), "a refused audit created its trace"


def test_run_append_adds_a_run_to_an_existing_trace(tmp):
    slope = ["run", scene("C-rolling-slope.json"), "--steps", "30", "--trace", "study.db", "--quiet"]
    run(*slope, cwd=tmp)
    run(*slope, "--append", "--threads", "2", cwd=tmp)
    path = os.path.join(tmp, "study.db")
    runs = clitest.rows(path, "SELECT id, threads FROM runs ORDER BY id")
    assert runs == [(1, 1), (2, 2)], runs
    first, second = (clitest.rows(path, "SELECT step, state_hash FROM steps WHERE run = ? ORDER BY step", r) for r in (1, 2))
    assert len(first) == 31 and first == second
    code, _, err = run(*slope, "--append", "--force", cwd=tmp, check=False)
    assert code == 2 and err.strip() == "demtrace run: --append and --force exclude each other", err
    code, _, err = run("run", scene("C-rolling-slope.json"), "--append", "--trace", "none.db", cwd=tmp, check=False)
    assert code == 2 and err.strip() == "none.db: cannot open the trace: No such file or directory", err


def test_audit_bad_arguments(tmp):
    code, _, err = run("audit", scene("bench-bed.json"), "--threads", "1,x", cwd=tmp, check=False)
    assert code == 2 and err.strip() == ('demtrace audit: --threads: expected up to 16 whole numbers from 1 to '
                                         '1024 separated by commas, got "1,x"'), err
    code, _, err = run("audit", scene("bench-bed.json"), "--threads", "1,1025", cwd=tmp, check=False)
    assert code == 2 and err.strip() == ('demtrace audit: --threads: expected up to 16 whole numbers from 1 to '
                                         '1024 separated by commas, got "1,1025"'), err
    code, _, err = run("audit", scene("bench-bed.json"), "--modes", "fast", cwd=tmp, check=False)
    assert code == 2 and err.strip() == 'demtrace audit: --modes: expected det, nondet or det,nondet, got "fast"'


if __name__ == "__main__":
    sys.exit(main(dict(globals())))
