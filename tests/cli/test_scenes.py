"""The shipped scene files A, B and C, run through the command line, give
the analytical and expected results of docs/scenes.md."""
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import main, near, read_csv, report, rows, run, scene  # noqa: E402


def run_cases(tmp, scene_file, *extra):
    out = os.path.join(tmp, "k.csv")
    run("run", scene(scene_file), "--all-cases", "--csv", out, "--quiet", *extra, cwd=tmp)
    return lambda case: read_csv(os.path.join(tmp, f"k-{case}.csv"))


def contact_duration(series):
    """Time between the first and last sample with a positive overlap."""
    times = [t for t, d in zip(series["time"], series["contact.overlap_ratio"]) if d > 0]
    return times[-1] - times[0]


def test_every_shipped_scene_loads_and_steps(tmp):
    """A scene file that no longer parses is a broken main job (the draw-down
    scenes once carried unescaped quotes in their descriptions for a day):
    every file in scenes/ runs one step of every case, untraced."""
    folder = os.path.dirname(scene("A-normal-collision.json"))
    names = sorted(n for n in os.listdir(folder) if n.endswith(".json"))
    assert len(names) >= 7, names
    for name in names:
        run("run", scene(name), "--all-cases", "--steps", "1", "--no-trace", "--quiet", cwd=tmp)
    report(f"{len(names)} scene files load and step: {', '.join(names)}")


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
    # realized restitution grows with e (rebound speed of a sphere that came at 1 m/s)
    rebounds = [-case(c)["particle[0].vx"][-1] for c in ("hertz-e0.01", "hertz-e0.1", "hertz-e1")]
    report(f"realized restitution for e = 0.01, 0.1, 1: {rebounds}")
    assert rebounds[0] < rebounds[1] < rebounds[2]
    soft, stiff = case("hertz-G0.5MPa-e0.01"), case("hertz-e0.01")
    assert max(soft["contact.overlap_ratio"]) > max(stiff["contact.overlap_ratio"])
    assert contact_duration(soft) > contact_duration(stiff)


def damping_ratio(e):
    """beta(e) of the spec (models.md): -ln e / sqrt(pi^2 + ln^2 e)."""
    return -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)


# Within 1 % of e (docs/scenes.md), and 1.05 % at e = 0.01: the reference
# integration of the continuous law gives e itself, and velocity Verlet at
# dt = 5e-5 s falls 1.001 % short at e = 0.01 (a first-order error that
# halves with dt; test_collision.c measures both).
REBOUND_TOLERANCE = {0.01: 0.0105, 0.1: 0.01}


def scene_a_rebounds(tmp, name, settings):
    """Rebound speeds of both spheres for e = 0.01 and 0.1 with --set settings."""
    speeds = {}
    for e in REBOUND_TOLERANCE:
        out = os.path.join(tmp, f"{name}-{e}.csv")
        extra = [arg for s in settings(e) for arg in ("--set", s)]
        run("run", scene("A-normal-collision.json"), "--case", f"hertz-e{e:g}", "--csv", out, "--quiet",
            "--trace", os.path.join(tmp, f"{name}-{e}.db"), *extra, cwd=tmp)
        a = read_csv(out)
        speeds[e] = (-a["particle[0].vx"][-1], a["particle[1].vx"][-1])
    return speeds


def normal_clamps(trace):
    return rows(trace, "SELECT value FROM stats WHERE name = 'normal_clamps'")[0][0]


def test_scene_a_rebounds_at_its_restitution_in_every_convention(tmp):
    """No convention clamps (models.md, the correction of 2026-12-17): edem
    and liggghts as typed, pfc with beta scaled by sqrt(5/6) as the source
    does, each rebound within 1 % of e."""
    settings = {
        "edem": lambda e: [],
        "liggghts": lambda e: ["convention=liggghts"],
        "pfc": lambda e: ["convention=pfc", f"interactions[0].beta_normal={damping_ratio(e) * math.sqrt(5 / 6)!r}",
                          f"interactions[0].beta_tangential={damping_ratio(e) * math.sqrt(5 / 6)!r}"],
    }
    for convention, setting in settings.items():
        speeds = scene_a_rebounds(tmp, convention, setting)
        for e, pair in speeds.items():
            report(f"{convention}, e = {e}: rebound {pair[0]:.6f} / {pair[1]:.6f} m/s")
            for v in pair:
                near(v, e, REBOUND_TOLERANCE[e], f"{convention} rebound at e = {e}")
        assert normal_clamps(os.path.join(tmp, f"{convention}-0.01.db")) == 0


def test_scene_a_clamp_option_keeps_the_old_rebound(tmp):
    """clamp_normal_force on: the total normal force is held at >= 0, the late
    viscous pull is gone and the rebound is far above e. Expected: the
    reference integration with the clamp (test_collision.c: 0.172881 and
    0.252729 at dt -> 0; the engine at dt = 5e-5 s is 7e-4 and 4e-4 below)."""
    speeds = scene_a_rebounds(tmp, "clamped", lambda e: ["interactions[0].clamp_normal_force=true"])
    reference = {0.01: 0.172881, 0.1: 0.252729}
    for e, pair in speeds.items():
        report(f"clamped, e = {e}: rebound {pair[0]:.6f} m/s (reference {reference[e]})")
        near(pair[0], reference[e], 1e-3, f"clamped rebound at e = {e}")
    clamps = normal_clamps(os.path.join(tmp, "clamped-0.01.db"))
    report(f"normal_clamps in the clamped e = 0.01 trace: {clamps}")
    assert clamps > 100, clamps


def test_scene_a_lasts_its_longest_contact(tmp):
    """G = 0.5 MPa, e = 0.01 is the longest contact (0.364 s): the run ends
    after it, the spheres in free flight. Hertz-Mindlin: apart, rebounding
    at e. EEPA (lambda_p 0.2): its plastic overlap stays after the force has
    fallen to F_min = F_0 = 0, so the spheres fly apart while still
    overlapping geometrically; its force is 0 and its speed constant."""
    case = run_cases(tmp, "A-normal-collision.json")
    for name in ("hertz-G0.5MPa-e0.01", "eepa-G0.5MPa-e0.01"):
        a = case(name)
        loaded = [t for t, f in zip(a["time"], a["contact.normal_force"]) if f != 0]
        tail = len(a["time"]) // 20  # the last 0.02 s
        report(f"{name}: force from {loaded[0]:.4f} to {loaded[-1]:.4f} s, run ends at {a['time'][-1]:.4f} s, "
               f"rebound {-a['particle[0].vx'][-1]:.6f} m/s")
        assert loaded[-1] < a["time"][-tail], name
        assert len(set(a["particle[0].vx"][-tail:])) == 1 and a["particle[0].vx"][-1] < 0, name
    hertz = case("hertz-G0.5MPa-e0.01")
    assert hertz["contact.overlap_ratio"][-1] <= 0
    near(-hertz["particle[0].vx"][-1], 0.01, REBOUND_TOLERANCE[0.01], "soft rebound")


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


def scene_b_series(tmp, case, convention):
    out = os.path.join(tmp, f"b-{case}-{convention}.csv")
    run("run", scene("B-shear-collision.json"), "--case", case, "--set", f"convention={convention}",
        "--no-trace", "--quiet", "--csv", out)
    return read_csv(out)


def test_scene_b_tangential_spring_is_a_force_in_every_convention(tmp):
    # under liggghts the contact's history is the displacement xi (m); the
    # probe reported |xi| until it reported the force k_t |xi| (N). Scene B
    # slides: the spring sits at each convention's Coulomb limit, mu_s
    # F_n^elastic (edem) or mu_s |F_n| (liggghts, damping included)
    mu = 0.3
    for convention, normal in (("edem", "contact.normal_elastic_force"), ("liggghts", "contact.normal_force")):
        b = scene_b_series(tmp, "mu0.3-e0.1", convention)
        touching = [k for k, d in enumerate(b["contact.overlap_ratio"]) if d > 0]
        ratio = [b["contact.tangential_spring"][k] / (mu * abs(b[normal][k])) for k in touching]
        at_limit = sum(1 for r in ratio if abs(r - 1) <= 1e-12)
        report(f"{convention}: spring / (mu_s {normal}) at most {max(ratio):.17g}, "
               f"at the limit in {at_limit} of {len(ratio)} contact samples")
        assert max(ratio) <= 1 + 1e-12
        assert at_limit >= 0.9 * len(ratio) and len(ratio) > 600
    # without damping both limits are mu_s F_n: the same force in both
    peaks = [max(scene_b_series(tmp, "mu0.3-e1", c)["contact.tangential_spring"]) for c in ("edem", "liggghts")]
    report(f"e = 1: peak spring {peaks[0]:.17g} N (edem), {peaks[1]:.17g} N (liggghts)")
    near(peaks[1], peaks[0], 1e-12, "liggghts's peak spring against edem's")


# A reduced pellets box (Hertz-Mindlin, rolling resistance type C, e = 0.1)
# in its first 0.06 s of settling: sliding, damped and rolling contacts on
# the floor and between pellets, so that each of the four rules a
# convention sets moves the bits.
SMALL_BED = ["--set", "drawdown.depth=0.025", "--set", "particles.generate.count=400",
             "--set", 'particles.generate.region={"min":[0,0,0.5],"max":[0.5,0.025,0.7]}',
             "--set", "duration=0.06"]
RULES = ("displacement_history", "limit_includes_damping", "rotate_rolling", "scaled_wall_rolling")


def bed_hashes(tmp, name, convention, rules=None):
    trace = os.path.join(tmp, f"{name}.db")
    extra = ["--set", "convention_rules=" + json.dumps(rules)] if rules else []
    run("run", scene("D-drawdown-pellets.json"), *SMALL_BED, "--set", f"convention={convention}", *extra,
        "--trace", trace, "--force", "--quiet", cwd=tmp)
    return rows(trace, "SELECT step, state_hash FROM steps ORDER BY step")


def test_convention_rules_one_at_a_time_compose_the_conventions(tmp):
    # liggghts is edem with its four rules set otherwise, and the other way
    # round, to the bit at every step; each rule alone is a fourth law
    edem, liggghts = bed_hashes(tmp, "edem", "edem"), bed_hashes(tmp, "liggghts", "liggghts")
    assert len(edem) == 3001 and edem != liggghts
    as_liggghts = {"displacement_history": True, "limit_includes_damping": True, "rotate_rolling": False,
                   "scaled_wall_rolling": True}
    assert bed_hashes(tmp, "edem-as-liggghts", "edem", as_liggghts) == liggghts
    assert bed_hashes(tmp, "liggghts-as-edem", "liggghts", {k: not v for k, v in as_liggghts.items()}) == edem
    # a rule set to what the convention has already changes nothing
    assert bed_hashes(tmp, "edem-as-edem", "edem", {"displacement_history": False}) == edem
    singles = {}
    for rule in RULES:
        singles[rule] = bed_hashes(tmp, rule, "edem", {rule: as_liggghts[rule]})
        first = next(k for k, (a, b) in enumerate(zip(singles[rule], edem)) if a != b)
        report(f"edem with liggghts' {rule}: first differs from edem at step {first}")
        assert singles[rule] not in (edem, liggghts), rule
    assert len({tuple(h) for h in singles.values()}) == 4
    # the trace keeps the rules in the scene text, and a resume takes them
    info = run("info", os.path.join(tmp, "rotate_rolling.db"), cwd=tmp)[1]
    assert "edem convention with rotate_rolling off" in info, info
    # and bisect names the two laws it compares
    out = run("bisect", "edem.db", "rotate_rolling.db", cwd=tmp, check=False)[1]
    assert "edem convention, 1 thread" in out and "edem convention with rotate_rolling off, 1 thread" in out, out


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
