"""The reduced draw-down (scenes/D-drawdown-reduced.json) flows, forms a
heap on each slide and one below, and its final KPIs are what the
measurements give for its final state.

The run is the golden trace golden/D-drawdown-reduced.db: tests/cli/
test_golden.py re-runs its recorded command and requires the same bits and
the same KPIs on the reference toolchain, so this file reads the golden
instead of running the scene a second time. What it adds: the physics is
plausible (material flowed, the heaps stand at angles a granular heap can
have), and `demtrace kpi` measuring the trace's last snapshot gives the
final KPIs the run recorded (the measurement code against itself on another
path: from a restored snapshot, not from the running world). And
scripts/drawdown_report.py, which makes docs/results-drawdown.md: its
tables from a copy of the golden given a second run."""
import datetime
import os
import shutil
import sqlite3
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import SOURCE, main, near, report, rows, run, summary  # noqa: E402

GOLDEN = os.path.join(SOURCE, "golden", "D-drawdown-reduced.db")


def recorded(sql):
    return rows(GOLDEN, sql)


def test_reduced_drawdown_flows_and_forms_heaps(_tmp):
    finals = dict(recorded("SELECT name, value FROM kpi_final WHERE run = 1"))
    for name, value in sorted(finals.items()):
        report(f"{name:44s} {value:.6g}")
    ((duration, last_step),) = recorded("SELECT duration, (SELECT max(step) FROM steps) FROM runs WHERE id = 1")
    assert duration == 1.6 and last_step == 80000, (duration, last_step)
    assert finals["mass_lower_compartment.before_opening"] == 0.0, "nothing passes a closed floor"
    assert finals["mass_lower_compartment.end"] > 0.5, "material must flow into the lower compartment"
    # the settled loose bed: a random packing of spheres, voidage 0.36 to 0.6
    assert 0.36 < finals["voidage.before_opening"] < 0.6
    for heap in ("top.left", "top.right", "bottom.left", "bottom.right"):
        assert 10 < finals[f"angle_of_repose.{heap}"] < 80, heap


def test_final_kpis_are_the_measurement_of_the_final_state(_tmp):
    ((last_snapshot,),) = recorded("SELECT max(step) FROM snapshots WHERE run = 1")
    assert last_snapshot == 80000, last_snapshot
    _, out, _ = run("kpi", GOLDEN, "--step", str(last_snapshot))
    measured = summary(out)
    finals = dict(recorded("SELECT name, value FROM kpi_final WHERE run = 1"))
    report(f"kpi --step {last_snapshot}: {measured}")
    # kpi prints 6 significant digits
    near(measured["mass_lower_compartment.state"], finals["mass_lower_compartment.end"], 5e-6, "mass below")
    for name, value in finals.items():
        if name.startswith("angle_of_repose."):
            near(measured[name], value, 5e-6, name)


def report_page(tmp, *traces):
    """scripts/drawdown_report.py over `traces`: (exit code, the page, stderr)."""
    out = os.path.join(tmp, "page.md")
    proc = subprocess.run([sys.executable, os.path.join(SOURCE, "scripts", "drawdown_report.py"), out, *traces],
                          capture_output=True, text=True)
    return proc.returncode, open(out).read() if proc.returncode == 0 else "", proc.stderr


def test_drawdown_report_reads_a_run_of_a_trace_and_its_wall_time(tmp):
    """The results page's tables from a trace's run: the KPI cells are its
    final KPIs, a calibration trial is named by its parameters, and the wall
    time is the trace's own (stats.wall_milliseconds) or, for a trace from
    before it was recorded and never resumed, start to end."""
    study = os.path.join(tmp, "study.db")
    shutil.copy(GOLDEN, study)
    with sqlite3.connect(study) as db:
        db.execute("INSERT INTO runs (scene_name, case_name, scene_source, scene_text, seed, integrator, convention,"
                   " threads, mode, time_step, duration, particle_count, wall_count, hash_stride, snapshot_every,"
                   " build_version, build_compiler, build_type, build_flags, cpu_model, command_line, started_utc,"
                   " ended_utc, status, resumed) SELECT scene_name, case_name, scene_source, scene_text, seed,"
                   " integrator, convention, threads, mode, time_step, duration, particle_count, wall_count,"
                   " hash_stride, snapshot_every, build_version, build_compiler, build_type, build_flags, cpu_model,"
                   " 'demtrace calibrate s.json: fine run 2: mu_r_pp=0.20400000000000001 mu_r_pw=0.8',"
                   " started_utc, ended_utc, status, 1 FROM runs WHERE id = 1")
        db.execute("INSERT INTO kpi_final SELECT 2, name, value + 1, details FROM kpi_final WHERE run = 1")
        db.execute("INSERT INTO stats VALUES (2, 'wall_milliseconds', 5430000)")
    finals = dict(rows(GOLDEN, "SELECT name, value FROM kpi_final WHERE run = 1"))
    ((started, ended),) = rows(GOLDEN, "SELECT started_utc, ended_utc FROM runs WHERE id = 1")
    code, page, err = report_page(tmp, f"{study}@1", study)
    assert code == 0, err
    trial = "D-drawdown-reduced (fine run 2: mu_r_pp=0.204, mu_r_pw=0.8)"
    assert f"| KPI | unit | D-drawdown-reduced | {trial} |" in page, page
    mass = finals["mass_lower_compartment.end"]
    assert f"| mass in the lower compartment at the end | kg | {mass:.3f} | {mass + 1:.3f} |" in page, page
    seconds = (datetime.datetime.fromisoformat(ended.rstrip("Z")) -
               datetime.datetime.fromisoformat(started.rstrip("Z"))).total_seconds()
    assert f"| D-drawdown-reduced | 1750 | 1 | det | {seconds / 60:.1f} min | {seconds / 60 / 1.6:.2f} |" in page, page
    # 5430 s over 1.6 simulated seconds
    assert f"| {trial} | 1750 | 1 | det | 90.5 min | 56.56 | completed |" in page, page
    with sqlite3.connect(study) as db:
        db.execute("DELETE FROM stats WHERE run = 2")
    code, page, err = report_page(tmp, study)
    assert code == 0, err
    assert f"| {trial} | 1750 | 1 | det | not recorded (resumed 1×) | – | completed |" in page, page
    for argument, message in ((f"{study}@3", f"{study}@3: no run 3; the trace has runs 1 to 2"),
                              (f"{GOLDEN}@2", f"{GOLDEN}@2: no run 2; the trace has one run, run 1"),
                              (os.path.join(tmp, "none.db"), f"{os.path.join(tmp, 'none.db')}: no such trace")):
        code, _, err = report_page(tmp, argument)
        assert code == 1 and err == f"drawdown_report: {message}\n", (code, err)
    report("drawdown_report: the golden's run 1 and a calibration trial beside it, the trace's wall time, "
           "and three refusals")


if __name__ == "__main__":
    sys.exit(main(dict(globals())))
