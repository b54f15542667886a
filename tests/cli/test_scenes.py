"""The shipped scene files A, B and C, run through the command line, give
the analytical and expected results of the spec (scenes.md)."""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import main, near, read_csv, report, run, scene  # noqa: E402


def run_cases(tmp, scene_file, *extra):
    out = os.path.join(tmp, "k.csv")
    run("run", scene(scene_file), "--all-cases", "--csv", out, "--quiet", *extra, cwd=tmp)
    return lambda case: read_csv(os.path.join(tmp, f"k-{case}.csv"))


def contact_duration(series):
    """Time between the first and last sample with a positive overlap."""
    times = [t for t, d in zip(series["time"], series["contact.overlap_ratio"]) if d > 0]
    return times[-1] - times[0]


def test_scene_a_hertz_elastic_rebound_and_peak(tmp):
    case = run_cases(tmp, "A-normal-collision.json")
    a = case("hertz-e1")
    nu, g = 0.3, 5e6
    e_star = 1 / (2 * (1 - nu * nu) / (2 * g * (1 + nu)))
    m_star = 1000 * 4 / 3 * math.pi * 0.125 / 2
    peak = (15 * m_star * 4 / (16 * e_star * math.sqrt(0.25))) ** 0.4
    measured = max(a["contact.overlap_ratio"]) * 0.5
    report(f"e = 1: peak overlap {measured:.9g} m (Hertz {peak:.9g}); rebound {a['particle[0].vx'][-1]:.12f} m/s")
    near(measured, peak, 1e-3, "peak overlap")
    near(-a["particle[0].vx"][-1], 1.0, 1e-6, "rebound speed of sphere 0")
    near(a["particle[1].vx"][-1], 1.0, 1e-6, "rebound speed of sphere 1")
    # realized restitution grows with e (edem convention: the clamp raises low e, see test_collision.c)
    rebounds = [-case(c)["particle[0].vx"][-1] for c in ("hertz-e0.01", "hertz-e0.1", "hertz-e1")]
    report(f"realized restitution for e = 0.01, 0.1, 1: {rebounds}")
    assert rebounds[0] < rebounds[1] < rebounds[2]
    near(rebounds[0], 0.17275, 1e-3, "realized e for 0.01 (edem clamp)")
    near(rebounds[1], 0.25262, 1e-3, "realized e for 0.1 (edem clamp)")
    soft, stiff = case("hertz-G0.5MPa-e0.01"), case("hertz-e0.01")
    assert max(soft["contact.overlap_ratio"]) > max(stiff["contact.overlap_ratio"])
    assert contact_duration(soft) > contact_duration(stiff)


def test_scene_a_eepa_pull_off_force_at_contact(tmp):
    case = run_cases(tmp, "A-normal-collision.json")
    a = case("eepa-F0-1250-e0.1")
    first = next(f for f, d in zip(a["contact.normal_elastic_force"], a["contact.overlap_ratio"]) if d > 0)
    report(f"F_0 = -1250 N: elastic force at the first contact sample {first:.6f} N")
    assert -1250 <= first < -1240


def test_scene_b_duration_and_peak_tangential_force(tmp):
    case = run_cases(tmp, "B-shear-collision.json")
    results = []
    for mu in (0.1, 0.3, 0.5):
        b = case(f"mu{mu}-e1")
        results.append((mu, contact_duration(b), max(b["contact.tangential_spring"])))
        report(f"mu_s {mu}: duration {results[-1][1]:.6f} s, peak spring {results[-1][2]:.4f} N")
    for mu, duration, peak in results[1:]:
        near(duration, results[0][1], 0.02, f"contact duration at mu_s {mu}")
        near(peak / mu, results[0][2] / results[0][0], 0.01, f"peak spring / mu_s at mu_s {mu}")


def test_scene_c_angular_velocity_after_tilt(tmp):
    case = run_cases(tmp, "C-rolling-slope.json")
    theta = math.radians(10)
    for mu_r in (0.0, 0.1):
        c = case(f"mu_r{mu_r:g}")
        expected = 5 / 7 * 9.81 / 0.005 * (math.sin(theta) - mu_r * math.cos(theta)) * 0.5 * 180 / math.pi
        report(f"mu_r {mu_r}: omega {c['particle[0].omega_deg'][-1]:.4f} deg/s, rigid body {expected:.4f}")
        near(c["particle[0].omega_deg"][-1], expected, 0.01, f"omega at mu_r {mu_r}")
    held = case("mu_r0.2")
    mass = 3900 * 4 / 3 * math.pi * 0.005 ** 3
    torque = mass * 9.81 * math.sin(theta) * 0.005
    tail = held["contact.rolling_torque"][-1000:]
    report(f"mu_r 0.2: max omega {max(held['particle[0].omega_deg'][-1000:]):.3g} deg/s, "
           f"mean torque {sum(tail) / len(tail):.6g} N m (m g sin R = {torque:.6g})")
    assert max(held["particle[0].omega_deg"][-1000:]) < 1.0
    near(sum(tail) / len(tail), torque, 0.01, "steady rolling torque")


if __name__ == "__main__":
    sys.exit(main(dict(globals())))
