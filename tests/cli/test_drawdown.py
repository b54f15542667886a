"""The reduced draw-down (scenes/D-drawdown-reduced.json) flows, forms a
heap on each slide and one below, and reproduces its own recorded KPIs: a
change in the physics, the generator or the measurements shows here.

The recorded values come from the reference toolchain (Debian 12, gcc 12.2,
x86-64), where the run is bit-exact; the summary table prints 6 significant
digits, hence the 5e-6 relative tolerance. The flow is chaotic: any change
to the bits of the physics moves the angles by degrees, so this test fails
on every such change and its values are re-recorded with the reason."""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import main, report, run, scene, summary  # noqa: E402

# name: value printed by `demtrace run` (6 significant digits); re-recorded
# on 2026-12-17 when the edem convention stopped clamping the normal force
RECORDED = {
    "mass_lower_compartment.before_opening": 0.0,
    "voidage.before_opening": 0.550314,
    "kinetic_energy_density.before_opening": 0.0690301,
    "bulk_density.before_opening": 1663.84,
    "mass_lower_compartment.end": 1.26092,
    "angle_of_repose.top.left": 66.0629,
    "angle_of_repose.top.right": 56.6115,
    "angle_of_repose.top.mean": 61.3372,
    "angle_of_repose.bottom.left": 39.6335,
    "angle_of_repose.bottom.right": 37.9159,
    "angle_of_repose.bottom.mean": 38.7747,
}


def test_reduced_drawdown_flows_and_keeps_its_kpis(tmp):
    _, out, err = run("run", scene("D-drawdown-reduced.json"), "--threads", "2", cwd=tmp)
    values = summary(out)
    for name, value in values.items():
        report(f"{name:44s} {value:.6g}")
    assert values["mass_lower_compartment.end"] > 0.5, "material must flow into the lower compartment"
    assert 10 < values["angle_of_repose.bottom.mean"] < 70 and 10 < values["angle_of_repose.top.mean"] < 80
    for name, expected in RECORDED.items():
        actual = values[name]
        assert abs(actual - expected) <= 5e-6 * max(abs(expected), 1e-12) + 1e-12, \
            f"{name} = {actual}, recorded {expected}"


if __name__ == "__main__":
    sys.exit(main(dict(globals())))
