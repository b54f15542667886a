"""demtrace audit: every combination of threads and modes into one trace,
hash agreement, KPI spread, the cost of determinism, and the report stored
in the trace; and `run --append`, with which the audit's MPI runs join its
trace."""
import json
import math
import os
import sqlite3
import sys

sys.path.insert(0, os.path.dirname(__file__))
import clitest  # noqa: E402
from clitest import SOURCE, main, report, run, scene  # noqa: E402

sys.path.insert(0, os.path.join(SOURCE, "python"))
import demtrace  # noqa: E402

# a 2000-particle layer dropped 6 cm onto the floor: many contacts per
# particle within 2000 steps
BED = ["--set", "particles.generate.count=2000", "--set", "particles.generate.region.max=[0.5,0.2,0.06]",
       "--steps", "2000"]


def rows(out):
    table = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 6 and parts[0].isdigit() and parts[1].isdigit() and parts[2] in ("det", "nondet"):
            table[int(parts[0])] = (int(parts[1]), parts[2], " ".join(parts[5:]))
    return table


def test_audit_detects_the_nondeterministic_mode(tmp):
    _, out, _ = run("audit", scene("bench-bed.json"), *BED, "--threads", "1,2,3", "--trace", "audit.db", cwd=tmp)
    for line in out.splitlines()[:10]:
        report(line)
    table = rows(out)
    assert len(table) == 6
    for run_id, (threads, mode, verdict) in table.items():
        if mode == "det" or threads == 1:
            # one thread of the non-deterministic mode adds in the canonical order
            assert verdict.startswith("all 2001 equal"), (run_id, verdict)
    differing = [v for (t, m, v) in table.values() if m == "nondet" and t > 1 and v.startswith("differ")]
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
    assert rows(out)[2] == (1, "det", "differ first at step 100"), rows(out)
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
    for run_id, (threads, mode, verdict) in table.items():
        assert verdict.startswith("all 51 equal"), (run_id, threads, verdict)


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
