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
path: from a restored snapshot, not from the running world)."""
import os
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


if __name__ == "__main__":
    sys.exit(main(dict(globals())))
