"""demtrace bisect through the command line: a flipped bit named to its step,
particle and field (run --perturb); two integrators compared within a
tolerance with their growth series; 1 thread against 2 non-deterministic
threads on a dense bed. Steps are checked against the traces themselves
(sqlite3), so the tests hold when the physics bits move.

"The first differing step" is the first step whose recorded state differs:
--perturb STEP:P:F flips the bit in the state after step STEP, before the
trace records it, so bisect must name STEP itself."""
import csv
import json
import os
import re
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import first_differing_recorded_step, grain_box, main, report, run, scene  # noqa: E402


def bisect(*args):
    code, out, err = run("bisect", *args, check=False)
    assert code in (0, 1), f"demtrace bisect {' '.join(args)} exited {code}: {err.strip()}"
    return code, out


B_RUN = ["--case", "mu0.3-e1", "--set", "duration=0.1", "--snapshot-every", "600", "--quiet", "--force"]


def test_perturbed_bit_is_named_to_step_particle_and_field(tmp):
    base = os.path.join(tmp, "base.db")
    run("run", scene("B-shear-collision.json"), *B_RUN, "--trace", base)
    strided = os.path.join(tmp, "strided.db")
    run("run", scene("B-shear-collision.json"), *B_RUN, "--hash-stride", "10", "--trace", strided)
    cases = [("600:1:vx", "at a snapshot step", base, []),
             ("617:0:y", "between snapshots", base, []),
             ("1199:1:vy", "far from snapshots (599 steps after one)", base, []),
             ("617:0:vx", "hash stride 10", strided, ["--hash-stride", "10"])]
    for spec, what, against, extra in cases:
        step, particle, field = spec.split(":")
        path = os.path.join(tmp, "perturbed.db")
        run("run", scene("B-shear-collision.json"), *B_RUN, *extra, "--perturb", spec, "--trace", path)
        code, out = bisect(against, path)
        assert code == 1, out
        assert f"FIRST DIFFERING STEP: {step} " in out, out
        line = re.search(rf"^    particle {particle} {field}: .*; diff .*, 1 ULP$", out, re.M)
        assert line, out
        assert "values" not in out.split("FIRST DIFFERING STEP")[1].split("live contacts")[0], \
            f"more than the flipped value differs:\n{out}"
        report(f"{what}: {spec} -> step {step}, {line.group(0).strip()}")
        if extra:
            assert "re-executed both runs from their common snapshot at step 600" in out, out


def test_integrators_beyond_a_tolerance_with_growth_series(tmp):
    se, vv = os.path.join(tmp, "se.db"), os.path.join(tmp, "vv.db")
    for integrator, path in (("symplectic_euler", se), ("velocity_verlet", vv)):
        run("run", scene("C-rolling-slope.json"), "--case", "mu_r0.1", "--set", f"integrator={integrator}",
            "--set", "duration=0.1", "--trace", path, "--quiet")
    series = os.path.join(tmp, "growth.csv")
    code, out = bisect(se, vv, "--tol", "1e-6", "--norm", "max", "--series", series)
    assert code == 1, out
    m = re.search(r"^BEYOND TOLERANCE from step (\d+) \(t = ([0-9.e-]+) s\): position max ([0-9.e+-]+) m > 1e-06 m",
                  out, re.M)
    assert m, out
    step = int(m.group(1))
    with open(series, newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["step_a", "step_b", "time_s", "position_max_m", "velocity_max_m_per_s"]
    beyond = [r for r in rows if float(r["position_max_m"]) > 1e-6]
    assert int(beyond[0]["step_a"]) == step, (beyond[0], step)
    assert all(float(r["position_max_m"]) <= 1e-6 for r in rows if int(r["step_a"]) < step)
    assert abs(float(m.group(3)) - float(beyond[0]["position_max_m"])) <= 1e-5 * float(m.group(3))  # %.6g
    # a row every 10 steps (kpi_every of scene C), plus the first step beyond
    assert int(rows[-1]["step_a"]) == 10000 and len(rows) == 1001 + (step % 10 != 0), len(rows)
    assert re.search(r"^  1e-06 m +%d " % step, out, re.M), out
    report(f"symplectic Euler vs velocity Verlet, scene C: beyond 1e-6 m from step {step} "
           f"(t = {m.group(2)} s); {len(rows)} series rows")
    # a wide tolerance holds; rms agrees with max for one particle
    code, out = bisect(se, vv, "--tol", "1", "--norm", "rms")
    assert code == 0 and "WITHIN TOLERANCE: the position rms stays <= 1 m" in out, out
    # the same run against itself is bitwise identical
    code, out = bisect(se, se)
    assert code == 0 and "IDENTICAL: every common recorded step has the same state hash" in out, out


DENSE_BED = grain_box("dense-bed", 0.02, {"model": "hertz_mindlin", "restitution": 0.3, "friction": 0.4})


def test_one_thread_against_two_nondeterministic_threads(tmp):
    bed = os.path.join(tmp, "bed.json")
    with open(bed, "w") as f:
        json.dump(DENSE_BED, f)
    det, nondet = os.path.join(tmp, "det.db"), os.path.join(tmp, "nondet.db")
    run("run", bed, "--trace", det, "--snapshot-every", "1000", "--quiet")
    run("run", bed, "--nondeterministic", "--threads", "2", "--trace", nondet, "--snapshot-every", "1000",
        "--quiet")
    expected = first_differing_recorded_step(det, nondet)
    code, out = bisect(det, nondet)
    if expected is None:  # the schedule happened to add in canonical order throughout
        assert code == 0 and "IDENTICAL" in out, out
        report("the non-deterministic run matched the deterministic one at every step this time")
        return
    assert code == 1, out
    assert "2 threads, non-deterministic" in out, out
    assert f"FIRST DIFFERING STEP: {expected} " in out, out
    assert re.search(r"^fields at step \d+", out, re.M), out
    first = re.search(r"^    ((particle|contact) .*ULPs?)$", out, re.M)
    report(f"700-particle bed, 1 thread vs 2 non-deterministic threads: first differing step {expected}; "
           f"{first.group(1) if first else 'no field listed'}")


def test_bad_input_exits_2(tmp):
    code, _, err = run("bisect", os.path.join(tmp, "missing.db"), os.path.join(tmp, "missing.db"), check=False)
    assert code == 2 and "missing.db: cannot open the trace: No such file or directory" in err, err
    code, _, err = run("bisect", "a.db", check=False)
    assert code == 2 and "expected two traces" in err, err
    code, _, err = run("bisect", "a.db", "b.db", "--tol", "-1", check=False)
    assert code == 2 and "--tol: expected a length > 0 in m" in err, err
    code, _, err = run("bisect", "a.db", "b.db", "--norm", "rms", check=False)
    assert code == 2 and "need --tol" in err, err
    a, c = os.path.join(tmp, "a.db"), os.path.join(tmp, "c.db")
    run("run", scene("A-normal-collision.json"), "--set", "duration=0.01", "--trace", a, "--quiet")
    run("run", scene("C-rolling-slope.json"), "--set", "duration=0.01", "--trace", c, "--quiet")
    code, _, err = run("bisect", a, c, check=False)
    assert code == 2 and "has 2 particles and" in err and "expected two runs of the same particles" in err, err


if __name__ == "__main__":
    sys.exit(main(globals()))
