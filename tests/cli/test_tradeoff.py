"""demtrace tradeoff: wall time and KPI error of a scene at several time
steps, integrators, skins and tracing options, against the finest setting;
the report printed and stored in the trace."""
import math
import os
import sqlite3
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import main, near, report, run, scene  # noqa: E402


def table(out):
    """The error table's rows by number: (varied, dt/R, integrator, skin, tracing, [errors], max error);
    a run that failed has NaN errors."""
    rows = {}
    lines = out.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("relative error"))
    for line in lines[start + 2:]:
        parts = line.split(" failed: ")[0].split()
        if not parts or not parts[0].isdigit():
            break
        # #, varied, dt/R, dt s, integrator, skin, tracing, steps, wall s, cpu s, speed-up, KPIs..., max error
        errors = [float(x) if x != "n/a" else math.nan for x in parts[11:]]
        if " failed: " in line:
            errors.append(math.nan)
        rows[int(parts[0])] = (parts[1], float(parts[2]), parts[4], float(parts[5]), parts[6], errors[:-1],
                               errors[-1])
    return rows


def reference_value(out, name):
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0] == name and parts[-2] == "=":
            return float(parts[-1])
    raise AssertionError(f"no reference value of {name} in the report")


def test_scene_a_errors_grow_with_the_time_step(tmp):
    _, out, _ = run("tradeoff", scene("A-normal-collision.json"), "--case", "hertz-e0.1", "--dt-fractions",
                    "0.05,0.1,0.2,0.3", "--integrators", "velocity_verlet,explicit_euler", "--skins", "0.005",
                    "--tracing", "none,hash", "--trace", "t.db", cwd=tmp)
    for line in out.splitlines()[:20]:
        report(line)
    rows = table(out)
    assert len(rows) == 8, rows
    # the finest setting is the scene's own (dt 5e-5 s = 0.0021 R), compared with itself
    varied, fraction, integrator, _, tracing, errors, worst = rows[1]
    assert (varied, integrator, tracing) == ("scene", "velocity_verlet", "none") and fraction < 0.003
    assert errors == [0.0, 0.0, 0.0] and worst == 0.0
    steps = [r for r in rows.values() if r[0] == "dt"]
    assert [r[1] for r in steps] == [0.05, 0.1, 0.2, 0.3]
    worst = [r[6] for r in steps]
    assert all(a < b for a, b in zip(worst, worst[1:])), f"max error by dt/R {worst} does not grow"
    assert worst[0] > 0.001 and worst[-1] > 0.2, worst
    # a hash per step, or a 4x smaller skin, change nothing of the physics: the same bits
    for r in rows.values():
        if r[0] in ("tracing", "skin"):
            assert r[5] == [0.0, 0.0, 0.0], r
    euler = next(r for r in rows.values() if r[2] == "explicit_euler")
    assert euler[6] > 1e-4, f"explicit Euler at the scene's step agrees to {euler[6]}"
    with sqlite3.connect(os.path.join(tmp, "t.db")) as db:
        stored = db.execute("SELECT text FROM reports WHERE kind = 'tradeoff'").fetchone()[0]
        runs = db.execute("SELECT command_line, status FROM runs").fetchall()
    assert stored == out
    assert len(runs) == 1 and runs[0][0].endswith(", hash)") and runs[0][1] == "completed", runs


def test_scene_a_reference_is_hertz(tmp):
    """The reference of the elastic case against Hertz's theory (m* = m/2,
    R* = R/2, E* = E / (2 (1 - nu^2)), approach speed 2 m/s)."""
    _, out, _ = run("tradeoff", scene("A-normal-collision.json"), "--case", "hertz-e1", "--dt-fractions", "0.1",
                    "--integrators", "velocity_verlet", "--skins", "0.01", "--tracing", "none", "--trace", "t.db",
                    cwd=tmp)
    rho, radius, g, nu, v = 1000.0, 0.5, 5e6, 0.3, 2.0
    m = rho * 4.0 / 3.0 * math.pi * radius ** 3 / 2.0
    r_eff = radius / 2.0
    e_eff = 2.0 * g * (1.0 + nu) / (2.0 * (1.0 - nu ** 2))
    duration = 2.868 * (m ** 2 / (r_eff * e_eff ** 2 * v)) ** 0.2
    overlap = (15.0 * m * v ** 2 / (16.0 * e_eff * math.sqrt(r_eff))) ** 0.4
    peak = 4.0 / 3.0 * e_eff * math.sqrt(r_eff) * overlap ** 1.5
    report(f"contact duration {reference_value(out, 'contact_duration')} s, Hertz {duration:.6g} s")
    report(f"peak force {reference_value(out, 'peak_normal_force')} N, Hertz {peak:.6g} N")
    near(reference_value(out, "contact_duration"), duration, 0.002, "contact duration")
    near(reference_value(out, "peak_normal_force"), peak, 0.001, "peak normal force")
    near(reference_value(out, "rebound_velocity"), -1.0, 1e-6, "rebound velocity at e = 1")


def test_scene_c_rolls_as_theory_says(tmp):
    """Rolling without slip down 10 degrees for 0.5 s: omega = 5/7 g sin(10) t / R."""
    _, out, _ = run("tradeoff", scene("C-rolling-slope.json"), "--case", "mu_r0", "--dt-fractions", "0.3",
                    "--integrators", "velocity_verlet", "--skins", "5e-4", "--tracing", "none", "--trace", "c.db",
                    cwd=tmp)
    assert "KPIs (rolling):" in out
    omega = 5.0 / 7.0 * 1.7034886229125867 * 0.5 / 0.005 * 180.0 / math.pi
    report(f"omega at the end {reference_value(out, 'omega_at_end')} deg/s, theory {omega:.6g}")
    near(reference_value(out, "omega_at_end"), omega, 0.002, "omega after 0.5 s of rolling")
    rows = table(out)
    assert len(rows) == 2 and rows[2][0] == "dt" and 0 < rows[2][6] < 1e-3, rows


def test_bad_options(tmp):
    a = scene("A-normal-collision.json")
    cases = [
        (["--dt-fractions", "0.1,x"], 'demtrace tradeoff: --dt-fractions: expected numbers in (0, 1] separated by '
                                      'commas (at most 16), got "0.1,x"'),
        (["--dt-fractions", "0.1,,0.2"], 'demtrace tradeoff: --dt-fractions: expected numbers in (0, 1] separated '
                                         'by commas (at most 16), got "0.1,,0.2"'),
        (["--dt-fractions", "1.5"], "demtrace tradeoff: time step fraction 1.5: expected a number in (0, 1] of the "
                                    "Rayleigh time step"),
        (["--integrators", "rk4"], 'demtrace tradeoff: --integrators: expected explicit_euler, symplectic_euler or '
                                   'velocity_verlet separated by commas (at most 3), got "rk4"'),
        (["--tracing", "full"], 'demtrace tradeoff: --tracing: expected none, hash or hash+snapshots separated by '
                                'commas (at most 3), got "full"'),
        (["--skins", "0"], "demtrace tradeoff: skin 0: expected a length > 0 in m"),
        (["--repeat", "0"], 'demtrace tradeoff: --repeat: expected a whole number >= 1, got "0"'),
    ]
    for args, message in cases:
        code, _, err = run("tradeoff", a, *args, "--trace", "t.db", cwd=tmp, check=False)
        assert code == 2 and err.strip() == message, (args, code, err)
    code, _, err = run("tradeoff", cwd=tmp, check=False)
    assert code == 2 and err.strip() == "demtrace tradeoff: expected a scene file; see demtrace tradeoff --help"
    open(os.path.join(tmp, "old.db"), "w").close()
    code, _, err = run("tradeoff", a, "--trace", "old.db", cwd=tmp, check=False)
    assert code == 2 and err.strip() == "old.db: already exists; refusing to overwrite it without --force", err


if __name__ == "__main__":
    sys.exit(main(dict(globals())))
