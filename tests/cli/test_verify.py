"""demtrace verify (docs/trace-schema.md, "Verify"): every golden trace
verifies, replay included, and is left unchanged; copies damaged one way
each (bytes overwritten inside a snapshot blob, a deleted steps row, a
tampered group hash, a snapshot of another particle count, ...) fail with
the damage named, exit status 1, and are left unchanged too. A killed run,
a run the validity checks stopped and a non-deterministic run verify as
what they are.

The expected verdicts of the goldens are counted here from their tables
with Python's sqlite3, not taken from demtrace."""
import hashlib
import json
import os
import shutil
import sqlite3
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import SOURCE, main, report, run  # noqa: E402

GOLDEN = os.path.join(SOURCE, "golden")
CORPUS = os.path.join(SOURCE, "tests", "fuzz", "corpus", "trace")
B = "B-shear-collision-mu0.3-e1.db"


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def verify(path, *args):
    """(exit status, stdout lines, stderr), checking that the file is unchanged."""
    before = digest(path)
    code, out, err = run("verify", path, *args, check=False)
    assert digest(path) == before, f"demtrace verify {path} changed the file"
    return code, out.strip().splitlines(), err.strip()


def expected_verdict(path):
    db = sqlite3.connect(path)
    try:
        stride, every = db.execute("SELECT hash_stride, snapshot_every FROM runs").fetchone()
        rows, last = db.execute("SELECT count(*), max(step) FROM steps").fetchone()
        snapshots = db.execute("SELECT count(*) FROM snapshots").fetchone()[0]
        # each snapshot's replay checks its interval's hashes, both ends included
        bounds = [s for (s,) in db.execute("SELECT step FROM snapshots ORDER BY step")] + [last]
        checks = sum(db.execute("SELECT count(*) FROM steps WHERE step BETWEEN ? AND ?", (a, b)).fetchone()[0]
                     for a, b in zip(bounds, bounds[1:]))
    finally:
        db.close()
    return (f"run 1: verified: every row well-formed; {rows} steps rows (every {stride} step{'' if stride == 1 else 's'}, "
            f"0 to {last}, no gap); {snapshots} snapshots (every {every} steps) restored, {snapshots} hashing to "
            f"their step's recorded hash; replayed from each of its snapshots: {checks} hash checks agree")


def test_every_golden_verifies_with_replay(tmp):
    names = sorted(f for f in os.listdir(GOLDEN) if f.endswith(".db"))
    assert len(names) >= 5, names
    for name in names:
        path = os.path.join(GOLDEN, name)
        code, lines, err = verify(path, "--replay")
        assert code == 0, (name, lines, err)
        assert lines == [f"{path}: SQLite's integrity check: ok", expected_verdict(path)], lines
        report(f"{name}: {lines[1][len('run 1: '):80]}...")


def damaged(tmp, name, change, source=B):
    """A copy of golden `source` in tmp, changed by `change` (SQL, or a
    function of the connection)."""
    path = os.path.join(tmp, name)
    shutil.copy(os.path.join(GOLDEN, source), path)
    db = sqlite3.connect(path)
    if callable(change):
        change(db)
    else:
        db.executescript(change)
    db.commit()
    db.close()
    return path


def overwrite_16_bytes(step, at):
    """16 bytes of the snapshot blob at `step` replaced, from `at` (a
    fraction of the blob's length) on."""
    def change(db):
        data = bytearray(db.execute("SELECT data FROM snapshots WHERE step = ?", (step,)).fetchone()[0])
        start = int(len(data) * at)
        data[start:start + 16] = bytes(range(16))
        db.execute("UPDATE snapshots SET data = ? WHERE step = ?", (bytes(data), step))
    return change


def expect_fail(path, verdict, *args):
    code, lines, err = verify(path, *args)
    assert code == 1 and lines[-1] == "run 1: " + verdict, (code, lines, err)
    report(lines[-1])


def test_damage_is_named(tmp):
    a_hertz = os.path.join(GOLDEN, "A-normal-collision-hertz-e0.1.db")
    c_rolling = os.path.join(GOLDEN, "C-rolling-slope-mu_r0.1.db")
    cases = [
        ("blob.db", overwrite_16_bytes(40000, 0.5), "D-drawdown-reduced.db",
         "FAIL: snapshot at step 40000: the body is corrupt (checksum mismatch)"),
        ("no-row.db", "DELETE FROM steps WHERE step = 1234", B,
         "FAIL: no steps row at step 1234: a gap in the record (a hash every 1 step from 0 to 2000)"),
        ("no-last-row.db", "DELETE FROM steps WHERE step = 2000", B,
         "FAIL: no steps row at step 2000: a gap in the record (a hash every 1 step from 0 to 2000)"),
        ("group.db", "UPDATE steps SET velocities_hash = velocities_hash + 1 WHERE step = 1000", B,
         "FAIL: snapshot at step 1000: the restored state disagrees with the record, whose velocities hash "
         "disagrees with the state (its step hash agrees): the record is damaged"),
        ("state.db", "UPDATE steps SET state_hash = state_hash + 1 WHERE step = 1500", B,
         "FAIL: snapshot at step 1500: the restored state disagrees with the record, whose step hash disagrees "
         "with its own group hashes (they all agree with the state): the record is damaged"),
        ("count.db", f"ATTACH '{c_rolling}' AS c; UPDATE snapshots SET data = "
         "(SELECT data FROM c.snapshots WHERE step = 0) WHERE step = 1000", B,
         "FAIL: snapshot at step 1000: 1 particles, the world has 2"),
        ("other-run.db", f"ATTACH '{a_hertz}' AS a; UPDATE snapshots SET data = "
         "(SELECT data FROM a.snapshots WHERE step = 1000) WHERE step = 1000", B,
         "FAIL: snapshot at step 1000: the restored state differs from the recorded hash (positions, velocities, "
         "contacts differ)"),
        ("moved.db", "UPDATE snapshots SET data = (SELECT data FROM snapshots WHERE step = 1500) WHERE step = 1000", B,
         "FAIL: snapshot at step 1000 holds the state of step 1500"),
        ("no-snapshot.db", "DELETE FROM snapshots WHERE step = 1500", B,
         "FAIL: no snapshot at step 1500: a gap in the record (a snapshot every 500 steps from 0 to 2000 and at "
         "the last step)"),
        ("text-hash.db", "UPDATE steps SET contacts_hash = 'x' WHERE step = 7", B,
         "FAIL: steps row at step 7: contacts_hash is text, expected an integer"),
        ("text-blob.db", "UPDATE snapshots SET data = CAST(data AS TEXT) WHERE step = 500", B,
         "FAIL: snapshots row at step 500: data is text, expected blob"),
        ("kpi.db", "UPDATE kpi_series SET value = 'n/a' WHERE step = 40 AND name = 'contact.normal_force'", B,
         "FAIL: kpi_series row at step 40: value is text, expected real"),
        ("threads.db", "UPDATE runs SET threads = 0", B, "FAIL: runs row: threads is 0, expected at least 1"),
        ("ended.db", "UPDATE runs SET ended_utc = NULL", B, "FAIL: runs row: status completed without an end time"),
    ]
    for name, change, source, verdict in cases:
        expect_fail(damaged(tmp, name, change, source), verdict)


def test_replay_finds_what_only_re_execution_can(tmp):
    # a group hash between snapshots: nothing but a re-execution knows it
    path = damaged(tmp, "between.db", "UPDATE steps SET velocities_hash = velocities_hash + 1 WHERE step = 1234")
    code, lines, err = verify(path)
    assert code == 0 and lines[-1].startswith("run 1: verified: ") and lines[-1].endswith("; not replayed"), lines
    expect_fail(path, "FAIL: replay: step 1234 disagrees with the record, whose velocities hash disagrees with "
                "the state (its step hash agrees): the record is damaged (replayed from the snapshot at step 1000)",
                "--replay", "--threads", "2")


def test_a_non_deterministic_run_is_not_replayed(tmp):
    # its bits need not repeat: its record is checked, its re-execution is not judged
    path = os.path.join(tmp, "nondet.db")
    run("run", os.path.join(SOURCE, "scenes", "B-shear-collision.json"), "--case", "mu0.3-e1", "--steps", "300",
        "--nondeterministic", "--threads", "2", "--hash-stride", "7", "--snapshot-every", "100", "--trace", path,
        "--quiet")
    code, lines, err = verify(path, "--replay")
    assert code == 0 and lines[-1] == "run 1: verified: every row well-formed; 44 steps rows (every 7 steps, 0 to 300, " \
        "no gap); 4 snapshots (every 100 steps) restored, 2 hashing to their step's recorded hash; not replayed: " \
        "a non-deterministic run does not repeat its bits", (code, lines, err)


def test_a_stopped_run_verifies(tmp):
    # a run the validity checks stopped: its last good state's snapshot is off
    # the interval, and its final state (not worth resuming) has none
    from test_robustness import BLOW_UP
    with open(os.path.join(tmp, "blow.json"), "w") as f:
        json.dump(BLOW_UP, f)
    code, out, err = run("run", "blow.json", "--trace", "blow.db", "--quiet", cwd=tmp, check=False)
    assert code == 1, (code, err)
    code, lines, err = verify(os.path.join(tmp, "blow.db"), "--replay")
    assert code == 0 and lines[-1] == "run 1: verified: every row well-formed; 641 steps rows (every 1 step, 0 to 640, " \
        "no gap); 2 snapshots (every 1000 steps) restored, 2 hashing to their step's recorded hash; replayed from " \
        "each of its snapshots: 642 hash checks agree", (code, lines, err)


def test_a_killed_run_verifies(tmp):
    # as a kill leaves it: no end, no counters (the wall time, written with
    # every commit, is the one stats row a kill leaves; an older build's
    # kill left none, as here), rows up to the last commit; its last step is
    # its last row, and it needs no final snapshot
    path = damaged(tmp, "killed.db", "UPDATE runs SET status = 'running', ended_utc = NULL; DELETE FROM stats; "
                   "DELETE FROM steps WHERE step > 1234; DELETE FROM snapshots WHERE step > 1000")
    code, lines, err = verify(path)
    assert code == 0 and lines[-1] == "run 1: verified: every row well-formed; 1235 steps rows (every 1 step, 0 to 1234, " \
        "no gap); 3 snapshots (every 500 steps) restored, 3 hashing to their step's recorded hash; not replayed", \
        (code, lines, err)
    # the same rows with an end recorded lack the final step's row and snapshot
    path = damaged(tmp, "ended.db", "DELETE FROM steps WHERE step > 1234; DELETE FROM snapshots WHERE step > 1000")
    expect_fail(path, "FAIL: no steps row at step 1235: a gap in the record (a hash every 1 step from 0 to 2000)")


def test_integrity_check_is_the_full_one(tmp):
    # an index out of order that PRAGMA quick_check does not look for
    path = os.path.join(tmp, "index.db")
    shutil.copy(os.path.join(CORPUS, "regression-runs-id-not-rowid.db"), path)
    code, lines, err = verify(path)
    assert code == 1 and lines == [f"{path}: FAIL: SQLite's integrity check: row not in PRIMARY KEY order for "
                                   "kpi_series"], (code, lines, err)
    report(lines[0])


def test_a_trace_of_another_hash_version_is_refused_not_misjudged(tmp):
    # written before the state hash's version 2 (2026-12-18): its meta has no state_hash_version
    old = os.path.join(tmp, "old.db")
    shutil.copy(os.path.join(SOURCE, "tests", "fuzz", "corpus", "trace", "valid-A-hertz.db"), old)
    db = sqlite3.connect(old)
    assert db.execute("SELECT count(*) FROM meta WHERE key = 'state_hash_version'").fetchone()[0] == 0
    db.close()
    expected = "its state hashes are version 1 (a trace written before 2026-12-18), this demtrace computes version 2"
    golden = os.path.join(SOURCE, "golden", "A-normal-collision-hertz-e0.1.db")
    for command in (["replay", old], ["verify", old], ["resume", old], ["diff", old, golden],
                    ["bisect", golden, old]):
        status, out, err = run(*command, check=False)
        assert status in (1, 2) and expected in out + err, (command, status, out, err)
    status, out, err = run("export", old, "--step", "0", "--output", os.path.join(tmp, "s.csv"), check=False)
    assert status == 0, err
    report("replay, verify, resume, diff and bisect of a version-1 trace say so; export still reads its snapshots")


def test_what_cannot_be_verified(tmp):
    code, lines, err = verify(os.path.join(GOLDEN, B), "--run", "2")
    assert code == 2 and lines == [] and err == f"{os.path.join(GOLDEN, B)}: no run 2; the trace holds 1 run " \
                                                "(ids 1 to 1)", (code, lines, err)
    missing = os.path.join(tmp, "missing.db")
    code, out, err = run("verify", missing, check=False)
    assert code == 2 and err.strip() == f"{missing}: cannot open the trace: No such file or directory", err
    path = damaged(tmp, "in-code.db", "UPDATE runs SET scene_text = NULL")
    code, lines, err = verify(path)
    assert code == 2 and lines[-1] == "run 1: NOT VERIFIED: the scene was built in code and its text is not " \
                                      "recorded; the snapshots cannot be checked without it", (code, lines, err)
    code, out, err = run("verify", check=False)
    assert code == 2 and err.strip() == "demtrace verify: expected a trace file; see demtrace verify --help", err


if __name__ == "__main__":
    sys.exit(main(globals()))
