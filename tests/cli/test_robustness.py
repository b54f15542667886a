"""The validity checks seen from the command line (docs/robustness.md): a
run that stops meaning anything ends with exit status 1, an event naming
the step, particle(s) and values, and a snapshot of the last good state that
replay verifies bit-exactly; the limits are set in the scene or with --set;
bad limits are refused with the file, the path and what was expected."""
import json
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import main, report, rows, run, scene  # noqa: E402

# Scene A's spheres 10 m apart, G = 100 MPa, dt = 1.5 x the Rayleigh step
# (allowed): they meet after ~620 steps and the coarse contact creates energy.
BLOW_UP = {
    "name": "blow-up",
    "time_step": 0.00805,
    "duration": 8.0,
    "allow_large_time_step": True,
    "skin": 0.05,
    "materials": {"sphere": {"shear_modulus": 100e6, "poisson": 0.3, "density": 1000}},
    "interactions": [{"materials": ["sphere", "sphere"], "model": "hertz_mindlin",
                      "restitution": 1.0, "friction": 0.1}],
    "particles": [
        {"material": "sphere", "radius": 0.5, "position": [0, 0, 0], "velocity": [1, 0, 0],
         "fixed_rotation": True},
        {"material": "sphere", "radius": 0.5, "position": [11, 0, 0], "velocity": [-1, 0, 0],
         "fixed_rotation": True},
    ],
}


def test_energy_blow_up_stops_with_event_and_last_good_snapshot(tmp):
    json.dump(BLOW_UP, open(os.path.join(tmp, "blow.json"), "w"))
    code, out, err = run("run", "blow.json", "--trace", "blow.db", "--quiet", cwd=tmp, check=False)
    assert code == 1, (code, err)
    db = os.path.join(tmp, "blow.db")
    events = rows(db, "SELECT step, kind, message FROM events ORDER BY step")
    report(f"events: {events}")
    assert [e[:2] for e in events] == [(0, "time_step_warning"), (640, "energy_growth")]
    message = events[1][2]
    assert message.startswith("step 640 (t = 5.152 s): kinetic energy 1143.26 J, more than the "
                              "523.599 J available since step 600"), message
    assert message.endswith("(stop above 0.2); last good state: step 620 (snapshot in the trace)")
    assert err.strip().endswith(message[:message.index("; last good")]), err
    assert rows(db, "SELECT step FROM snapshots ORDER BY step") == [(0,), (620,)]
    status = rows(db, "SELECT status FROM runs")[0][0]
    assert status.startswith("failed: step 640 (t = 5.152 s): kinetic energy"), status
    # the last good state (the last check that passed, step 620) was rebuilt
    # from an in-memory checkpoint (step 500):
    # re-executing from its snapshot reproduces every recorded hash
    code, out, err = run("replay", "blow.db", "--from", "620", cwd=tmp, check=False)
    assert code == 0, (code, out, err)
    assert "21 hashes verified, steps 620 to 640 (from the snapshot at step 620)" in out, out


def test_a_run_shorter_than_the_interval_is_checked_at_its_end(tmp):
    # scene A (e = 1) over 0.3 s at dt = 0.02 s runs 15 steps, fewer than the
    # checks' interval (20): its one collision makes 8 % of kinetic energy,
    # and each sphere moves twice the skin a step; both were found by no check
    code, out, err = run("run", scene("A-normal-collision.json"), "--case", "hertz-e1", "--set", "time_step=0.02",
                         "--set", "duration=0.3", "--trace", "a.db", "--quiet", cwd=tmp, check=False)
    assert code == 1, (code, err)
    events = rows(os.path.join(tmp, "a.db"), "SELECT step, kind, message FROM events ORDER BY step, rowid")
    assert events == [
        (0, "time_step_warning", "time step 0.02 s is 0.833 of the Rayleigh time step 0.0240018 s (above 0.3)"),
        (15, "energy_growth_warning", "step 15 (t = 0.3 s): kinetic energy 565.248 J, more than the 523.599 J "
         "available since step 0 (523.599 J kinetic + at most 0 J from the contacts + 0 J of gravity and wall "
         "work); the time step 0.02 s may be too large for these contacts (warn above 0.02)"),
        (15, "step_motion", "step 15 (t = 0.3 s): particle 0 moves 0.0207802 m per step (speed 1.03901 m/s x "
         "time step 0.02 s), 2.078 of the neighbour skin 0.01 m: contacts can be missed (tunnelling) (stop above "
         "1); last good state: step 0 (snapshot in the trace)"),
    ], events


def test_a_sphere_set_up_inside_a_wall_is_reported_at_the_start(tmp):
    # scene C's sphere (R 5 mm) with its centre 1 mm above the plane: 80 %
    # inside; the contact threw it out before the first check and nothing was
    # reported. The initial state's overlap check stops the run at step 0,
    # whether or not the integrator has evaluated forces by then
    message = ("step 0 (t = 0 s): particle 0 and wall 0 (slope) overlap by 0.004 m, 0.8 of the smaller radius "
               "0.005 m (stop above 0.5)")
    for integrator in ["velocity_verlet", "symplectic_euler", "explicit_euler"]:
        code, out, err = run("run", scene("C-rolling-slope.json"), "--set", "particles[0].position=[0, 0, 0.001]",
                             "--set", f"integrator={integrator}", "--trace", "c.db", "--force", "--quiet", cwd=tmp,
                             check=False)
        assert code == 1 and err.strip().splitlines()[-1] == message, (integrator, code, err)
        db = os.path.join(tmp, "c.db")
        assert rows(db, "SELECT step, kind, message FROM events") == [(0, "overlap", message)], integrator
        assert rows(db, "SELECT status FROM runs") == [("failed: " + message,)]
        assert rows(db, "SELECT max(step) FROM steps") == [(0,)]
    # 20 % inside: a warning at step 0, and the run goes on
    code, out, err = run("run", scene("C-rolling-slope.json"), "--set", "particles[0].position=[0, 0, 0.004]",
                         "--steps", "10", "--trace", "c.db", "--force", "--quiet", cwd=tmp)
    assert rows(os.path.join(tmp, "c.db"), "SELECT step, kind, message FROM events") == [
        (0, "overlap_warning", "step 0 (t = 0 s): particle 0 and wall 0 (slope) overlap by 0.001 m, 0.2 of the "
         "smaller radius 0.005 m (warn above 0.1)")]


def test_quiet_hides_the_summary_not_the_warnings(tmp):
    # --quiet dropped the events with the summary: a warning went unseen
    # unless one opened the trace
    args = ["run", scene("C-rolling-slope.json"), "--set", "particles[0].position=[0, 0, 0.004]", "--steps", "10",
            "--no-trace"]
    warning = ("demtrace: step 0: overlap_warning: step 0 (t = 0 s): particle 0 and wall 0 (slope) overlap by "
               "0.001 m, 0.2 of the smaller radius 0.005 m (warn above 0.1)")
    _, out, err = run(*args, "--quiet", cwd=tmp)
    assert out == "" and err.strip() == warning, (out, err)
    _, out, err = run(*args, cwd=tmp)
    assert out.startswith("C-rolling-slope / mu_r0: 10 steps") and err.strip() == warning, (out, err)


def test_limits_from_the_command_line_warn_then_stop(tmp):
    shutil.copy(scene("A-normal-collision.json"), os.path.join(tmp, "a.json"))
    limits = 'validity={"overlap": {"warn": 0.01, "stop": 0.04}}'
    code, out, err = run("run", "a.json", "--case", "hertz-e0.1", "--trace", "a.db", "--quiet",
                         "--set", limits, cwd=tmp, check=False)
    assert code == 1, (code, err)
    events = rows(os.path.join(tmp, "a.db"), "SELECT step, kind, message FROM events ORDER BY step")
    assert events == [
        (60, "overlap_warning", "step 60 (t = 0.003 s): particles 0 and 1 overlap by 0.00551145 m, "
         "0.01102 of the smaller radius 0.5 m (warn above 0.01)"),
        (320, "overlap", "step 320 (t = 0.016 s): particles 0 and 1 overlap by 0.020102 m, 0.0402 of "
         "the smaller radius 0.5 m (stop above 0.04); last good state: step 300 (snapshot in the trace)"),
    ], events
    # the defaults (warn 0.1, stop 0.5) leave the same case alone
    code, out, err = run("run", "a.json", "--case", "hertz-e0.1", "--trace", "b.db", "--quiet",
                         cwd=tmp, check=False)
    assert code == 0, err
    assert rows(os.path.join(tmp, "b.db"), "SELECT count(*) FROM events") == [(0,)]


def test_bad_limits_are_refused(tmp):
    shutil.copy(scene("A-normal-collision.json"), os.path.join(tmp, "a.json"))
    cases = [
        ('validity={"overlap": {"warn": 0.9}}',
         "a.json: validity.overlap: expected warn (0.9) at most stop (0.5); 0 turns a level off "
         "(set on the command line)"),
        ('validity={"overlap": {"wran": 0.9}}',
         "a.json: validity.overlap.wran: unknown key; expected one of warn, stop (set on the command line)"),
        ('validity={"every": 0}',
         "a.json: validity.every: expected an integer in [1, 2147483647], got 0 (set on the command line)"),
    ]
    for limits, message in cases:
        code, out, err = run("run", "a.json", "--no-trace", "--quiet", "--set", limits, cwd=tmp, check=False)
        assert code == 2 and err.strip() == message, (code, err)


if __name__ == "__main__":
    sys.exit(main(globals()))
