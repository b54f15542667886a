"""demtrace calibrate (docs/calibrate.md): it finds a parameter's value from
a target KPI with a coarse stage that is biased on purpose, it reuses the
runs of its trace when run again, and it refuses bad study files with
exact messages."""
import json
import os
import re
import signal
import sqlite3
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from clitest import DEMTRACE, main, read_csv, report, rows, run  # noqa: E402

# Two spheres meet head-on at 1 m/s each (scene A without its cases): sphere
# 1 rebounds at the realized restitution, which the edem convention makes
# the typed one within 0.2 % (docs/conventions.md).
COLLISION = {
    "name": "collision", "time_step": 5e-5, "duration": 0.4, "integrator": "velocity_verlet",
    "convention": "edem", "skin": 0.01,
    "materials": {"sphere": {"shear_modulus": 5e6, "poisson": 0.3, "density": 1000}},
    "interactions": [{"materials": ["sphere", "sphere"], "model": "hertz_mindlin", "restitution": 0.1,
                      "friction": 0.1}],
    "particles": [
        {"material": "sphere", "radius": 0.5, "position": [0, 0, 0], "velocity": [1, 0, 0], "fixed_rotation": True},
        {"material": "sphere", "radius": 0.5, "position": [1.0002, 0, 0], "velocity": [-1, 0, 0],
         "fixed_rotation": True}],
    "output": {"kpi_every": 100, "kpis": ["particle[1].vx"]},
}

# The coarse stage runs pfc, whose damping factor 1 makes the realized
# restitution well below the typed one (0.069 for 0.1): its surface's
# minimum is far from the answer, and only the fine stage's offsets (edem,
# the scene's convention) bring the runs to the target.
STUDY = {
    "description": "the restitution that gives a rebound of 0.3 m/s",
    "scene": "collision.json",
    "parameters": [{"name": "e", "set": ["interactions[0].restitution"], "min": 0.05, "max": 0.6}],
    "targets": [{"kpi": "particle[1].vx", "value": 0.3, "tolerance": 0.002, "noise": 0.0005}],
    "coarse": {"set": {"convention": "pfc"}, "points": 4},
    "fine": {"runs": 4},
}


def write(tmp, name, value):
    with open(os.path.join(tmp, name), "w") as f:
        json.dump(value, f, indent=1)


def calibrate(tmp, *extra, check=True):
    return run("calibrate", "study.json", "--trace", "study.db", *extra, cwd=tmp, check=check)


def calibrated_value(text):
    line = next(line for line in text.splitlines() if line.strip().startswith("e = "))
    return float(line.split("=")[1])


def test_calibrate_corrects_a_biased_coarse_stage_with_few_fine_runs(tmp):
    write(tmp, "collision.json", COLLISION)
    write(tmp, "study.json", STUDY)
    _, out, _ = calibrate(tmp)
    report(out.split("calibrated:")[1].strip().replace("\n", "\n  "))
    e = calibrated_value(out)
    runs = rows(os.path.join(tmp, "study.db"), "SELECT id, command_line, status FROM runs ORDER BY id")
    coarse = [r for r in runs if ": coarse run " in r[1]]
    fine = [r for r in runs if ": fine run " in r[1]]
    assert len(coarse) == 4 and 1 <= len(fine) <= 4, runs
    assert all(r[2] == "completed" for r in runs), runs
    # the coarse (pfc) surface alone puts e well above the answer
    first_fine = rows(os.path.join(tmp, "study.db"), "SELECT command_line FROM runs WHERE command_line LIKE "
                      "'%fine run 1:%'")[0][0]
    e_first = float(first_fine.rsplit("e=", 1)[1])
    report(f"first fine run at e = {e_first:.6g} (the pfc surface's minimum), calibrated e = {e:.6g}")
    assert e_first > 0.33, first_fine
    # the answer, checked by a run of its own: edem realizes e within 0.2 %
    assert abs(e - 0.3) < 0.003, e
    run("run", "collision.json", "--set", f"interactions[0].restitution={e!r}", "--no-trace", "--csv", "v.csv",
        "--quiet", cwd=tmp)
    rebound = read_csv(os.path.join(tmp, "v.csv"))["particle[1].vx"][-1]
    assert abs(rebound - 0.3) <= 0.002, rebound
    stored = rows(os.path.join(tmp, "study.db"), "SELECT text FROM reports WHERE kind = 'calibrate'")
    assert len(stored) == 1 and stored[0][0] == out


def fine_table(text, parameters=1):
    """The fine stage's rows of a report: (parameter values, model) per run."""
    table = text.split("fine stage:")[1].split("\n  the fine runs' planes")[0].split("\n  corrections")[0]
    rows_ = [line.split() for line in table.splitlines()[2:] if line.strip()]
    values = [tuple(float(v) for v in r[2:2 + parameters]) for r in rows_]
    models = [" ".join(r[2 + parameters + 3:-2]).rstrip(",") for r in rows_]
    return [(v[0] if parameters == 1 else v, m) for v, m in zip(values, models)]


def test_calibrate_keeps_fine_runs_apart_until_they_determine_a_plane_then_trusts_it(tmp):
    # Without a noise floor the search goes on until its model's minimum is
    # a run already made. The surface (plus its level) would put fine run 2
    # 0.07 of the range from run 1; the spacing of 0.1 moves it out to 0.1,
    # and from then on the two runs' line alone places the runs.
    write(tmp, "collision.json", COLLISION)
    target = {k: v for k, v in STUDY["targets"][0].items() if k != "noise"}
    write(tmp, "study.json", dict(STUDY, targets=[target], fine={"runs": 6, "spacing": 0.1}))
    _, out, _ = calibrate(tmp)
    fine = fine_table(out)
    report("fine runs (e, model): " + "; ".join(f"{e:.6g} {m}" for e, m in fine))
    span = STUDY["parameters"][0]["max"] - STUDY["parameters"][0]["min"]
    assert [m for _, m in fine[:3]] == ["surface", "surface + level, spaced", "fine runs' plane"], fine
    assert abs(abs(fine[1][0] - fine[0][0]) / span - 0.1) <= 1 / 2000, fine
    assert all(m == "fine runs' plane" for _, m in fine[2:]), fine
    assert "it stopped because the fine runs' plane's minimum is a point already run" in out, out
    e = calibrated_value(out)
    assert abs(e - 0.3) < 0.003, e
    run("run", "collision.json", "--set", f"interactions[0].restitution={e!r}", "--no-trace", "--csv", "v.csv",
        "--quiet", cwd=tmp)
    rebound = read_csv(os.path.join(tmp, "v.csv"))["particle[1].vx"][-1]
    assert abs(rebound - 0.3) <= 0.002, rebound


def test_calibrate_spreads_the_fine_runs_off_the_line_of_those_before(tmp):
    # the rebound barely depends on the friction of a head-on collision, so
    # the model puts every run at one friction: three runs on a line, whose
    # plane would take its friction slope from rounding. The third is placed
    # the spacing off the line of the first two instead.
    write(tmp, "collision.json", COLLISION)
    target = {k: v for k, v in STUDY["targets"][0].items() if k != "noise"}
    friction = {"name": "mu", "set": ["interactions[0].friction"], "min": 0.05, "max": 0.5}
    write(tmp, "study.json", dict(STUDY, targets=[target], parameters=STUDY["parameters"] + [friction],
                                  fine={"runs": 6, "spacing": 0.1}))
    _, out, _ = calibrate(tmp)
    fine = fine_table(out, parameters=2)
    report("fine runs ((e, mu), model): " + "; ".join(f"({e:.6g}, {mu:.6g}) {m}" for (e, mu), m in fine))
    spans = [0.55, 0.45]
    units = [[(v - lo) / span for v, lo, span in zip(point, (0.05, 0.05), spans)] for point, _ in fine]
    for a in range(3):
        for b in range(a):
            assert max(abs(x - y) for x, y in zip(units[a], units[b])) >= 0.1 - 1e-9, (a, b, units)
    # the third run's distance from the line through the first two
    (x1, y1), (x2, y2), (x3, y3) = units[:3]
    off = abs((x2 - x1) * (y3 - y1) - (y2 - y1) * (x3 - x1)) / ((x2 - x1) ** 2 + (y2 - y1) ** 2) ** 0.5
    report(f"run 3 lies {off:.3f} off the line of runs 1 and 2 (normalized)")
    assert off >= 0.1 - 0.01, off
    assert fine[2][1].endswith("spaced") and fine[3][1] == "fine runs' plane", fine
    assert abs(calibrated_value(out) - 0.3) < 0.003, out


def test_calibrate_run_again_takes_every_run_from_its_trace(tmp):
    write(tmp, "collision.json", COLLISION)
    write(tmp, "study.json", STUDY)
    _, first, _ = calibrate(tmp)
    before = rows(os.path.join(tmp, "study.db"), "SELECT count(*) FROM runs")[0][0]
    _, again, _ = calibrate(tmp)
    after = rows(os.path.join(tmp, "study.db"), "SELECT count(*) FROM runs")[0][0]
    assert after == before, (before, after)
    assert again.count("from trace") == before, again
    assert calibrated_value(again) == calibrated_value(first)
    # a run taken from the trace reports the wall time the trace recorded
    # (given here as 1000 s + the run's number, which no clock would give)
    with sqlite3.connect(os.path.join(tmp, "study.db")) as db:
        db.execute("UPDATE stats SET value = 1000000 + 1000 * run WHERE name = 'wall_milliseconds'")
    _, _, progress = calibrate(tmp)
    reported = {int(r): float(sec) for r, sec in re.findall(r"run (\d+) from trace, completed, ([\d.]+) s", progress)}
    assert reported == {r: 1000.0 + r for r in range(1, before + 1)}, (reported, progress)
    # --force starts the study again in a new trace
    _, forced, _ = calibrate(tmp, "--force")
    assert "from trace" not in forced
    assert rows(os.path.join(tmp, "study.db"), "SELECT count(*) FROM runs")[0][0] == before


def test_calibrate_killed_mid_run_resumes_it_bit_identically(tmp):
    """A study killed while a run of it runs: run again, it resumes that run
    from its last snapshot, and the resumed run has the hashes of the same
    run made without the kill; the study's result is the same."""
    long_collision = dict(COLLISION, duration=10.0)  # 200,000 steps: a second or two per run
    write(tmp, "collision.json", long_collision)
    study = dict(STUDY, coarse={"set": {"convention": "pfc"}, "points": 3}, fine={"runs": 1})
    write(tmp, "study.json", study)
    trace = os.path.join(tmp, "study.db")
    proc = subprocess.Popen([DEMTRACE, "calibrate", "study.json", "--trace", "study.db", "--quiet",
                             "--snapshot-every", "25000"], cwd=tmp, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    killed_in = None
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
        try:
            found = rows(trace, "SELECT r.id, max(s.step) FROM runs r JOIN snapshots s ON s.run = r.id "
                                "WHERE r.id = 2 AND r.status = 'running' GROUP BY r.id")
        except sqlite3.Error:
            continue
        if found and found[0][1] >= 50000:
            proc.send_signal(signal.SIGKILL)
            killed_in = found[0]
            break
    proc.wait()
    assert killed_in, "the study ended before its second run could be killed"
    report(f"killed during run {killed_in[0]} after its snapshot at step {killed_in[1]}")
    _, resumed, _ = calibrate(tmp, "--snapshot-every", "25000")
    assert resumed.count(", resumed") == 1 and resumed.count("from trace") == 1, resumed
    write(tmp, "study.json", study)
    _, clean, _ = run("calibrate", "study.json", "--trace", "clean.db", "--snapshot-every", "25000", cwd=tmp)
    assert resumed.split("calibrated:")[1] == clean.split("calibrated:")[1].replace("clean.db", "study.db")
    db = sqlite3.connect(trace)
    try:
        db.execute("ATTACH DATABASE ? AS clean", (os.path.join(tmp, "clean.db"),))
        compared, differing = db.execute(
            "SELECT count(*), sum(x.state_hash <> y.state_hash) FROM steps x JOIN clean.steps y "
            "ON x.run = y.run AND x.step = y.step").fetchone()
        resumed_steps = db.execute("SELECT count(*) FROM steps WHERE run = 2").fetchone()[0]
    finally:
        db.close()
    report(f"{compared} step hashes compared with the uninterrupted study's, {differing} differ")
    assert differing == 0 and resumed_steps == 200001 and compared == 4 * 200001, (compared, differing)


def test_calibrate_adds_no_run_to_a_trace_of_another_hash_version(tmp):
    """A study trace written before the state hash's version 2: a run added
    to it would leave the trace claiming one version for hashes of two."""
    import shutil
    write(tmp, "collision.json", COLLISION)
    write(tmp, "study.json", STUDY)
    old = os.path.join(os.path.dirname(__file__), "..", "fuzz", "corpus", "trace", "valid-A-hertz.db")
    shutil.copy(old, os.path.join(tmp, "study.db"))
    counts = "SELECT (SELECT count(*) FROM runs), (SELECT count(*) FROM steps), (SELECT count(*) FROM snapshots)"
    before = rows(os.path.join(tmp, "study.db"), counts)
    code, _, err = calibrate(tmp, "--quiet", check=False)
    assert code == 2, (code, err)
    assert err.startswith("study.db: its state hashes are version 1 (a trace written before 2026-12-18), this "
                          "demtrace computes version 2"), err
    assert rows(os.path.join(tmp, "study.db"), counts) == before, "the refused trace gained or lost rows"


def test_calibrate_reuses_its_runs_across_a_reworded_scene_description(tmp):
    # The description is prose: rewording it (as a scene file gains its
    # provenance) keeps every run; a changed value does not (below).
    write(tmp, "collision.json", COLLISION)
    write(tmp, "study.json", STUDY)
    calibrate(tmp, "--coarse-only")
    write(tmp, "collision.json", dict(COLLISION, description="calibrated: see the study"))
    _, again, _ = calibrate(tmp, "--coarse-only")
    assert again.count("from trace") == 4, again
    write(tmp, "collision.json", dict(COLLISION, description="calibrated", time_step=4e-5))
    code, _, err = calibrate(tmp, "--coarse-only", "--quiet", check=False)
    assert code == 2 and "was made from another scene than the study file gives now" in err, (code, err)


def test_calibrate_refuses_a_trace_made_by_another_study(tmp):
    write(tmp, "collision.json", COLLISION)
    write(tmp, "study.json", STUDY)
    calibrate(tmp, "--coarse-only")
    changed = dict(STUDY, coarse={"set": {"convention": "liggghts"}, "points": 4})
    write(tmp, "study.json", changed)
    code, _, err = calibrate(tmp, "--coarse-only", "--quiet", check=False)
    assert code == 2
    assert err.strip() == ('study.db: run 1 ("demtrace calibrate study.json: coarse run 1: '
                           'e=0.050000000000000003") was made from another scene than the study file gives now; '
                           'run the study with --force to start again, or with another --trace'), err


def test_calibrate_bad_study_files_name_the_file_the_key_and_what_was_expected(tmp):
    write(tmp, "collision.json", COLLISION)
    cases = [
        ('{"scene": "collision.json",\n "parameters": [}', "study.json:2:17: invalid JSON: unexpected token near '}'"),
        (dict(STUDY, colour="red"), "study.json: colour: unknown key; expected one of description, scene, set, "
                                    "parameters, targets, coarse, fine"),
        # a message quotes the file's text, which it shows as one printable line
        ({"sce\nne": 1}, "study.json: sce?ne: unknown key; expected one of description, scene, set, "
                         "parameters, targets, coarse, fine"),
        ('[1,\x01]', "study.json:1:4: invalid JSON: invalid token near '?'"),
        ({k: v for k, v in STUDY.items() if k != "targets"},
         "study.json: targets: missing required key; expected an array of 1 to 8 target objects"),
        (dict(STUDY, parameters=[dict(STUDY["parameters"][0], max=0.01)]),
         "study.json: parameters[0].max: expected a number above min (0.050000000000000003), got 0.01"),
        (dict(STUDY, parameters=[dict(STUDY["parameters"][0], min=-1e308, max=1e308)]),
         "study.json: parameters[0].max: expected a range of finite width; max - min = 1e+308 - -1e+308 "
         "overflows"),
        (dict(STUDY, fine={"runs": 3, "spacing": 0.5}),
         "study.json: fine.spacing: expected a number in (0, 0.5), got 0.5"),
        (dict(STUDY, coarse={"points": 4, "spacing": 0.1}),
         "study.json: coarse.spacing: unknown key; expected one of set, points"),
        (dict(STUDY, coarse={"points": 2}),
         "study.json: coarse.points: expected an integer in [3, 125], got 2"),
        (dict(STUDY, targets=[dict(STUDY["targets"][0], tolerance=0)]),
         "study.json: targets[0].tolerance: expected a number > 0, got 0"),
        (dict(STUDY, parameters=[dict(STUDY["parameters"][0], set=[])]),
         "study.json: parameters[0].set: expected an array of 1 to 4 scene paths, got an empty array"),
        (dict(STUDY, parameters=[dict(STUDY["parameters"][0], set=["interactions[0].restitutio"])]),
         None),
    ]
    for study, message in cases:
        with open(os.path.join(tmp, "study.json"), "w") as f:
            f.write(study if isinstance(study, str) else json.dumps(study))
        code, _, err = calibrate(tmp, "--force", "--quiet", check=False)
        assert code == 2, (study, code, err)
        if message is None:  # a scene path that names nothing: the scene loader's own message
            assert err.strip() == ("collision.json: interactions[0].restitutio: unknown key; expected one of materials, "
                                   "model, restitution, friction, rolling_friction, beta_normal, beta_tangential, "
                                   "clamp_normal_force, eepa (set by the study file study.json)"), err
            report(f"bad scene path: {err.strip()}")
            continue
        assert err.strip() == message, f"\n  {err.strip()!r}\nexpected\n  {message!r}"
    code, _, err = run("calibrate", "missing.json", cwd=tmp, check=False)
    assert code == 2 and err.startswith("missing.json: cannot "), err


if __name__ == "__main__":
    sys.exit(main(globals()))
