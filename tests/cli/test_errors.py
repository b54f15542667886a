"""Bad input on the command line and in scene files: a one-line error
naming the file, the JSON path (and line:column where the JSON parser has
it) and what was expected; exit status 2. Messages are asserted exactly."""
import fcntl
import hashlib
import json
import os
import shutil
import sqlite3
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import main, run, scene, skip  # noqa: E402


def copy_scene(tmp, name="C-rolling-slope.json"):
    shutil.copy(scene(name), os.path.join(tmp, "c.json"))
    return "c.json"


def expect(tmp, args, message, status=2):
    code, out, err = run(*args, cwd=tmp, check=False)
    lines = err.strip().splitlines()
    assert code == status, f"exit status {code}, expected {status}; stderr: {err.strip()}"
    assert lines == [message], f"stderr\n  {err.strip()!r}\nexpected\n  {message!r}"


def test_malformed_json_names_line_and_column(tmp):
    with open(os.path.join(tmp, "bad.json"), "w") as f:
        f.write('{"name": "x",\n "time_step": 1e-5,, }')
    expect(tmp, ["run", "bad.json"], "bad.json:2:20: invalid JSON: string or '}' expected near ','")


def test_unknown_key(tmp):
    s = json.load(open(scene("C-rolling-slope.json")))
    s["materials"]["sphere"]["colour"] = "red"
    json.dump(s, open(os.path.join(tmp, "c.json"), "w"))
    expect(tmp, ["run", "c.json"], "c.json: materials.sphere.colour: unknown key; expected one of "
           "shear_modulus, youngs_modulus, poisson, density, rigid")


def test_negative_radius(tmp):
    name = copy_scene(tmp)
    expect(tmp, ["run", name, "--set", "particles[0].radius=-0.005"],
           "c.json: particles[0].radius: expected a number > 0, got -0.005 (set on the command line)")


def test_radius_without_a_finite_mass(tmp):
    # a radius of 1e308 m made an infinite mass, and the run failed at step 1
    # blaming the time step; the loader now refuses it, in each particle form
    name = copy_scene(tmp)
    expected = ("expected a radius from about 3.9e-63 to 7.7e+60 m, where the mass and moment of inertia at "
                "density 3900 kg/m^3 are finite and non-zero, got")
    expect(tmp, ["run", name, "--set", "particles[0].radius=1e308"],
           f"c.json: particles[0].radius: {expected} 1e+308 (set on the command line)")
    s = json.load(open(scene("C-rolling-slope.json")))
    s["particles"] = {"generate": {"count": 1, "material": "sphere", "radius": 1e-100,
                                   "region": {"min": [0, 0, 0], "max": [1, 1, 1]}}}
    json.dump(s, open(os.path.join(tmp, "g.json"), "w"))
    expect(tmp, ["run", "g.json"], f"g.json: particles.generate.radius: {expected} 1e-100")
    with open(os.path.join(tmp, "pos.csv"), "w") as f:
        f.write("# demtrace positions v1\n0,0,0.01,0.005\n0,0,1,1e61\n")
    s["particles"] = {"file": "pos.csv", "material": "sphere"}
    json.dump(s, open(os.path.join(tmp, "f.json"), "w"))
    expect(tmp, ["run", "f.json"], f"f.json: particles.file: {expected} 1e+61 for particle 1 of pos.csv")


def test_missing_material(tmp):
    name = copy_scene(tmp)
    expect(tmp, ["run", name, "--set", "particles[0].material=glass"],
           'c.json: particles[0].material: unknown material "glass"; defined: sphere (set on the command line)')


def test_time_step_above_rayleigh(tmp):
    name = copy_scene(tmp)
    expect(tmp, ["run", name, "--set", "time_step=2e-4"],
           "c.json: time_step: 0.0002 s is 1.87 times the Rayleigh time step 0.000106931 s; "
           "expected at most 0.000106931 s (or set allow_large_time_step to run anyway)")


def test_time_step_above_rayleigh_allowed_when_insisting(tmp):
    name = copy_scene(tmp)
    run("run", name, "--set", "time_step=2e-4", "--set", "allow_large_time_step=true", "--steps", "10",
        "--quiet", cwd=tmp)


def test_bad_override_path(tmp):
    name = copy_scene(tmp)
    code, out, err = run("run", name, "--set", "interactions[7].restitution=0.5", cwd=tmp, check=False)
    assert code == 2 and err.count("\n") == 1 and "interactions[7]" in err and "no such element" in err, err


def test_bad_cli_arguments(tmp):
    name = copy_scene(tmp)
    expect(tmp, ["run", name, "--threads", "x"],
           'demtrace run: --threads: expected a whole number from 1 to 1024, got "x"')
    expect(tmp, ["run", name, "--threads", "0"],
           'demtrace run: --threads: expected a whole number from 1 to 1024, got "0"')
    # the pool aborted (exit 134, no message) when the system refused the 100,000 threads
    expect(tmp, ["run", name, "--threads", "100000"],
           'demtrace run: --threads: expected a whole number from 1 to 1024, got "100000"')
    expect(tmp, ["replay", "a.db", "--threads", "1025"],
           'demtrace replay: --threads: expected a whole number from 1 to 1024, got "1025"')
    expect(tmp, ["run", name, "--colour"], 'demtrace run: unknown option "--colour"; see demtrace run --help')
    expect(tmp, ["run", name, "--set", "novalue"], 'demtrace: --set: expected PATH=VALUE, got "novalue"')
    expect(tmp, ["run", name, "--case", "nope"],
           'c.json: cases: unknown case "nope"; defined: mu_r0, mu_r0.1, mu_r0.2')
    expect(tmp, ["run", "missing.json"], "missing.json: cannot open: No such file or directory")
    expect(tmp, ["frobnicate"], 'demtrace: unknown command "frobnicate"; expected one of: run replay resume info verify export report kpi audit tradeoff calibrate bisect diff positions '
           'convert deck import (demtrace --help lists them)')


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def test_a_second_writer_is_refused(tmp):
    name = copy_scene(tmp)
    run("run", name, "--steps", "50", "--trace", "t.db", "--quiet", cwd=tmp)
    with sqlite3.connect(os.path.join(tmp, "t.db")) as db:  # as if killed: resumable
        db.execute("UPDATE runs SET status = 'running', ended_utc = NULL")
    db.close()
    before = digest(os.path.join(tmp, "t.db"))
    refusal = "t.db: another demtrace process is writing this trace (it holds t.db.lock); refusing to write it as well"
    # the lock a writer holds, taken the way demtrace takes it
    with open(os.path.join(tmp, "t.db.lock"), "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        expect(tmp, ["resume", "t.db", "--quiet"], refusal)
        expect(tmp, ["run", name, "--steps", "10", "--trace", "t.db", "--force", "--quiet"], refusal)
        expect(tmp, ["audit", name, "--steps", "10", "--threads", "1", "--modes", "det", "--trace", "t.db",
                     "--force"], refusal)
        assert digest(os.path.join(tmp, "t.db")) == before, "a refused writer changed the trace"
    # released: the same resume goes through, and its writer removes the lock file
    code, out, err = run("resume", "t.db", "--quiet", cwd=tmp)
    assert out.strip() == "t.db: resumed from the snapshot at step 50 and completed", out
    assert not os.path.exists(os.path.join(tmp, "t.db.lock"))


def unwritable_folder(tmp):
    """A folder this process may not create files in: a read-only folder of
    its own, or /sys for root (whom the permission bits do not stop)."""
    folder = "/sys"
    if os.geteuid() != 0:
        folder = os.path.join(tmp, "read-only")
        os.mkdir(folder, 0o555)
    try:
        os.close(os.open(os.path.join(folder, "probe"), os.O_CREAT | os.O_WRONLY))
    except OSError:
        return folder
    os.unlink(os.path.join(folder, "probe"))
    skip(f"{folder} is writable here")


def test_an_output_that_cannot_be_written_is_named_as_given(tmp):
    # the trace's message named its temporary ("a.db.creating-PID") or lock
    # file and said "No such file or directory"; a CSV renamed into a folder
    # left "X.partial" behind
    a = scene("A-normal-collision.json")
    expect(tmp, ["run", a, "--steps", "2", "--trace", "no/a.db"],
           "no/a.db: cannot write the trace: the folder no does not exist")
    ro = unwritable_folder(tmp)
    expect(tmp, ["run", a, "--steps", "2", "--trace", f"{ro}/a.db"],
           f"{ro}/a.db: cannot write the trace: the folder {ro} is not writable")
    expect(tmp, ["run", a, "--steps", "2", "--no-trace", "--csv", "no/a.csv"],
           "no/a.csv: cannot write the CSV: the folder no does not exist")
    os.mkdir(os.path.join(tmp, "taken"))
    expect(tmp, ["run", a, "--steps", "2", "--no-trace", "--csv", "taken"],
           "taken: cannot write the CSV: it is a folder")
    run("run", a, "--steps", "4", "--trace", "a.db", "--quiet", cwd=tmp)
    expect(tmp, ["export", "a.db", "--step", "2", "--output", "no/s.csv"],
           "no/s.csv: cannot write the state CSV: the folder no does not exist")
    expect(tmp, ["export", "a.db", "--step", "2", "--vtk", "taken/x/s.vtu"],
           "taken/x/s.vtu: cannot write the VTK file: the folder taken/x does not exist")
    expect(tmp, ["deck", a, "--case", "hertz-e0.1", "--code", "liggghts", "--output", "no/deck"],
           "no/deck: cannot create the folder: the folder no does not exist")
    assert sorted(os.listdir(tmp)) == sorted(["a.db", "taken"] + (["read-only"] if ro != "/sys" else []))
    assert os.listdir(os.path.join(tmp, "taken")) == []


def test_help_has_an_example(tmp):
    code, out, err = run("run", "--help", cwd=tmp)
    assert "example:" in out and "demtrace run scenes/" in out
    # every command that demtrace --help lists has --help with an example of itself
    code, out, err = run("--help", cwd=tmp)
    commands = [line.split()[0] for line in out.splitlines() if line.startswith("  ") and line.strip()]
    assert len(commands) >= 15, out
    for command in commands:
        code, text, err = run(command, "--help", cwd=tmp)
        assert code == 0 and "example" in text and f"demtrace {command}" in text, (command, code, text, err)


if __name__ == "__main__":
    sys.exit(main(dict(globals())))
