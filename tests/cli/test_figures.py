"""The figures package (scripts/figures, docs/figures.md) from the command
line: each family writes a PNG of the documented size from a trace or a CSV,
its rigid-body line is the solution the trace's own run follows, and bad
input gets a one-line error naming the file (and line) and what was
expected."""
import os
import struct
import subprocess
import sys

import clitest
from clitest import near, run, scene

SCRIPTS = os.path.join(clitest.SOURCE, "scripts")
GOLDEN = os.path.join(clitest.SOURCE, "golden")


def figures(*args):
    env = dict(os.environ, PYTHONPATH=SCRIPTS, DEMTRACE=clitest.DEMTRACE)
    return subprocess.run(["/usr/bin/python3", "-m", "figures", *args], env=env, capture_output=True, text=True,
                          timeout=600)


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    return struct.unpack(">II", head[16:24])


def draws(tmp, family, source, size, *extra):
    out = os.path.join(tmp, family + ".png")
    proc = figures(family, source, out, *extra)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"{out}: {family} figure of {source}", proc.stdout
    assert png_size(out) == size, png_size(out)
    assert os.path.getsize(out) < 120_000, os.path.getsize(out)


def test_scaling_from_a_csv(tmp):
    path = os.path.join(tmp, "scaling.csv")
    with open(path, "w") as f:
        f.write("particles,minutes_per_sim_second,minutes_per_sim_second_per_1000\n"
                "27000,9.8,0.363\n14000,5.1,0.364\n54000,20.5,0.380\n")
    draws(tmp, "scaling", path, (900, 380))
    with open(path, "w") as f:
        f.write("particles,minutes_per_sim_second\n14000,5.1\n")
    proc = figures("scaling", path, os.path.join(tmp, "x.png"))
    assert proc.returncode == 2 and proc.stderr.strip() == (
        f"figures scaling: {path}:1: missing column minutes_per_sim_second_per_1000; expected a header with "
        "particles,minutes_per_sim_second,minutes_per_sim_second_per_1000"), proc.stderr
    with open(path, "w") as f:
        f.write("particles,minutes_per_sim_second,minutes_per_sim_second_per_1000\n14000,5.1,0.36\nabc,1,2\n")
    proc = figures("scaling", path, os.path.join(tmp, "x.png"))
    assert proc.returncode == 2 and proc.stderr.strip() == (
        f"figures scaling: {path}:3: column particles: expected a number, got 'abc'"), proc.stderr


def test_growth_from_bisect_series(tmp):
    traces = []
    for integrator in ("symplectic_euler", "velocity_verlet"):
        traces.append(os.path.join(tmp, integrator + ".db"))
        run("run", scene("C-rolling-slope.json"), "--case", "mu_r0.1", "--set", f"integrator={integrator}",
            "--set", "duration=0.06", "--trace", traces[-1], "--quiet")
    series = os.path.join(tmp, "growth.csv")
    rc, _, _ = run("bisect", *traces, "--tol", "1e-6", "--series", series, check=False)
    assert rc == 1
    draws(tmp, "growth", series, (800, 400), "--tol", "1e-6")
    proc = figures("growth", os.path.join(GOLDEN, "README.md"), os.path.join(tmp, "x.png"))
    assert proc.returncode == 2 and proc.stderr.strip().endswith(
        "README.md:1: expected bisect's series header step_a,step_b,time_s,position_NORM_m,velocity_NORM_m_per_s"), \
        proc.stderr


def test_trace_figures(tmp):
    draws(tmp, "collisions", os.path.join(GOLDEN, "B-shear-collision-mu0.3-e1.db"), (900, 650))
    draws(tmp, "rolling", os.path.join(GOLDEN, "C-rolling-slope-mu_r0.1.db"), (1000, 420))
    draws(tmp, "drawdown", os.path.join(GOLDEN, "D-drawdown-reduced.db"), (650, 744))
    c = os.path.join(GOLDEN, "C-rolling-slope-mu_r0.1.db")
    proc = figures("collisions", c, os.path.join(tmp, "x.png"))
    assert proc.returncode == 2 and proc.stderr.strip() == (
        f"figures collisions: {c}: no run with the contact.normal_force, normal_elastic_force and overlap_ratio "
        "series; expected a trace of scene A or B"), proc.stderr
    proc = figures("rolling", c, os.path.join(tmp, "x.png"), "--run", "4")
    assert proc.returncode == 2 and proc.stderr.strip() == (
        f"figures rolling: {c}: no run 4; demtrace info {c} lists the runs"), proc.stderr
    proc = figures("audit", c, os.path.join(tmp, "x.png"))
    assert proc.returncode == 2 and "one run only; an audit figure compares runs" in proc.stderr, proc.stderr


def test_rolling_line_is_the_runs_solution(tmp):
    """The dashed lines of the C figure against the recorded run: 0.5 s after
    the tilt the angular velocity agrees to 0.1 % (the rest of the bounce),
    the rolling torque is mu_r R m g_n."""
    path = os.path.join(tmp, "c.db")
    run("run", scene("C-rolling-slope.json"), "--case", "mu_r0.1", "--trace", path, "--quiet")
    sys.path.insert(0, SCRIPTS)
    from figures import rolling, tracedb  # noqa: E402 (needs the scripts folder on the path)
    trace = tracedb.Trace(path)
    (r,) = trace.runs()
    times, omega = trace.series(r.id, rolling.OMEGA)
    _, torque = trace.series(r.id, rolling.TORQUE)
    exact_omega, exact_torque = rolling.analytical(r, times)
    trace.close()
    assert times[-1] == 0.8 and exact_omega[0] == 0.0
    near(exact_omega[-1], 3017.82, 1e-5, "rigid-body omega at 0.8 s (deg/s)")
    near(omega[-1], exact_omega[-1], 1e-3, "recorded omega at 0.8 s (deg/s)")
    near(torque[-1], exact_torque[-1], 1e-9, "rolling torque at 0.8 s (N m)")


if __name__ == "__main__":
    raise SystemExit(clitest.main(globals()))
