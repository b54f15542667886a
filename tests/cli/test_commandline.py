"""The conventions every command shares (docs/cli.md): --version and the
build identity a trace records, "--" ending the options, "-" for standard
input and output where a file is read or written, and the unit of every
column and table row."""
import os
import sqlite3
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
import clitest  # noqa: E402
from clitest import main, run, scene  # noqa: E402


def piped(*args, stdin="", cwd=None):
    """Run demtrace with `stdin`; returns (exit status, stdout, stderr)."""
    proc = subprocess.run([clitest.DEMTRACE, *args], input=stdin, cwd=cwd, capture_output=True, text=True,
                          timeout=600)
    return proc.returncode, proc.stdout, proc.stderr


def hashes(trace):
    db = sqlite3.connect(trace)
    try:
        return db.execute("SELECT step, state_hash FROM steps ORDER BY step").fetchall()
    finally:
        db.close()


def test_version_is_the_build_a_trace_records(tmp):
    _, out, _ = run("--version")
    trace = os.path.join(tmp, "a.db")
    run("run", scene("A-normal-collision.json"), "--steps", "2", "--trace", trace, "--quiet")
    db = sqlite3.connect(trace)
    version, compiler, build_type, flags = db.execute(
        "SELECT build_version, build_compiler, build_type, build_flags FROM runs").fetchone()
    db.close()
    lines = out.splitlines()
    assert lines[:2] == [f"demtrace {version}", f'build: {compiler}, {build_type}, flags "{flags}"'], out
    assert compiler and build_type and "-ffp-contract=off" in flags, out
    # the vector clone in use is no part of the identity: every clone gives the same bits;
    # nor is MPI: a rank count gives the same bits (docs/scaling.md)
    assert len(lines) == 4 and lines[3].startswith("vector clone: "), out
    assert lines[2] in ("mpi: built in (mpirun -np N demtrace run|resume ...)", "mpi: not built"), out


def test_double_dash_ends_the_options(tmp):
    with open(scene("A-normal-collision.json")) as f:
        text = f.read()
    with open(os.path.join(tmp, "--a.json"), "w") as f:
        f.write(text)
    rc, _, err = run("run", "--steps", "2", "--no-trace", "--quiet", "--a.json", cwd=tmp, check=False)
    assert rc == 2 and err.strip() == 'demtrace run: unknown option "--a.json"; see demtrace run --help', err
    rc, out, err = run("run", "--steps", "2", "--no-trace", "--csv", "a.csv", "--", "--a.json", cwd=tmp)
    assert rc == 0 and os.path.exists(os.path.join(tmp, "a.csv")), err
    # after "--" even --help is a file name
    rc, _, err = run("run", "--no-trace", "--", "--help", cwd=tmp, check=False)
    assert rc == 2 and err.strip() == "--help: cannot open: No such file or directory", err


def test_dash_is_standard_input_and_output(tmp):
    path = scene("A-normal-collision.json")
    with open(path) as f:
        text = f.read()
    # the scene from standard input runs the same bits as from its file
    run("run", path, "--steps", "6", "--trace", "file.db", "--csv", "file.csv", "--quiet", cwd=tmp)
    rc, out, err = piped("run", "-", "--steps", "6", "--trace", "stdin.db", "--csv", "-", stdin=text, cwd=tmp)
    assert rc == 0, err
    assert hashes(os.path.join(tmp, "stdin.db")) == hashes(os.path.join(tmp, "file.db"))
    db = sqlite3.connect(os.path.join(tmp, "stdin.db"))
    assert db.execute("SELECT scene_source FROM runs").fetchone()[0] == "-"
    db.close()
    # --csv - is the CSV alone on stdout: the summary lines would be rows of it
    with open(os.path.join(tmp, "file.csv")) as f:
        assert out == f.read(), out
    rc, out, _ = run("export", "file.db", "--step", "4", "--output", "-", cwd=tmp)
    run("export", "file.db", "--step", "4", "--output", "state.csv", cwd=tmp)
    with open(os.path.join(tmp, "state.csv")) as f:
        assert out == f.read(), out
    card = '{"materials": {"m": {"shear_modulus": 5e6, "poisson": 0.3, "density": 1000}}, ' \
           '"interactions": [{"materials": ["m", "m"], "model": "hertz_mindlin", "restitution": 0.5, "friction": 0.3}]}'
    with open(os.path.join(tmp, "card.json"), "w") as f:
        f.write(card)
    _, from_file, _ = run("convert", "card.json", "--from", "edem", "--to", "pfc", cwd=tmp)
    rc, out, err = piped("convert", "-", "--from", "edem", "--to", "pfc", "--output", "-", stdin=card, cwd=tmp)
    assert rc == 0 and out == from_file and '"beta_normal"' in out, (out, err)
    # where "-" cannot mean a stream, it is refused before anything is written
    rc, _, err = piped("run", "-", "--all-cases", stdin=text, cwd=tmp)
    assert rc == 2 and err.strip() == ("demtrace run: --all-cases takes the scene from a file and writes each "
                                       "case's CSV to a file; expected no - with it"), err
    rc, _, err = run("export", "file.db", "--step", "4", "--vtk", "-", cwd=tmp, check=False)
    assert rc == 2 and err.strip() == ("demtrace export: --vtk writes several files (the spheres, "
                                       "FILE-walls.vtp and FILE-contacts.vtp); expected a file name, not -"), err
    assert sorted(os.listdir(tmp)) == ["card.json", "file.csv", "file.db", "state.csv", "stdin.db"]


# every probe (include/demtrace/probes.h) and its unit
PROBE_UNITS = [("contact.overlap_ratio", "1"), ("contact.normal_elastic_force", "N"), ("contact.normal_force", "N"),
               ("contact.tangential_spring", "N"), ("contact.rolling_torque", "N m"),
               ("particle[1].vx", "m/s"), ("particle[1].vy", "m/s"), ("particle[1].vz", "m/s"),
               ("particle[0].wx", "rad/s"), ("particle[0].wy", "rad/s"), ("particle[0].wz", "rad/s"),
               ("particle[0].omega_deg", "deg/s"), ("kinetic_energy", "J"), ("max_overlap_ratio", "1"),
               ("contact_count", "1")]


def test_units_in_every_header_and_table(tmp):
    kpis = "output.kpis=[" + ",".join(f'"{name}"' for name, _ in PROBE_UNITS) + "]"
    run("run", scene("A-normal-collision.json"), "--steps", "4", "--set", kpis, "--trace", "a.db", "--csv", "a.csv",
        "--quiet", cwd=tmp)
    with open(os.path.join(tmp, "a.csv")) as f:
        header = f.readline().rstrip("\n")
    assert header == "step,time [s]," + ",".join(f"{n} [{u}]" for n, u in PROBE_UNITS), header
    # the readers strip the unit: columns by name
    assert list(clitest.read_csv(os.path.join(tmp, "a.csv"))) == ["step", "time"] + [n for n, _ in PROBE_UNITS]
    _, out, _ = run("export", "a.db", "--step", "2", "--output", "-", cwd=tmp)
    assert out.splitlines()[0] == ("id,x [m],y [m],z [m],vx [m/s],vy [m/s],vz [m/s],wx [rad/s],wy [rad/s],"
                                   "wz [rad/s],radius [m]"), out
    # the kpi table: "  name value [unit]"
    golden = os.path.join(clitest.SOURCE, "golden", "D-drawdown-reduced.db")
    _, out, _ = run("kpi", golden, "--step", "80000")
    units = {line.split()[0]: line.split()[-1] for line in out.splitlines() if line.startswith("  ")}
    assert units == {"mass_lower_compartment.state": "[kg]", "voidage.state": "[1]",
                     "kinetic_energy_density.state": "[J/m^3]", "bulk_density.state": "[kg/m^3]",
                     "angle_of_repose.top.left": "[deg]", "angle_of_repose.top.right": "[deg]",
                     "angle_of_repose.top.mean": "[deg]", "angle_of_repose.bottom.left": "[deg]",
                     "angle_of_repose.bottom.right": "[deg]", "angle_of_repose.bottom.mean": "[deg]"}, out
    assert abs(clitest.summary(out)["angle_of_repose.bottom.mean"] - 38.7747) < 1e-4, out


if __name__ == "__main__":
    sys.exit(main(dict(globals())))
