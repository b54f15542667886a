"""The golden traces (golden/README.md): each is re-run with exactly its
recorded command (runs.command_line, with the trace written here instead)
and diffed against it.

The golden's runs row records the build identity (version with the source
revision, compiler and architecture, build type, flags, CPU). The bits are
promised across every part of it but the floating-point flags
(docs/determinism.md, "What the bits hold across"), so a re-run by any
build with the project's floating-point flags must be bit-identical, and
diff must judge it by bits; a build with other floating-point flags
(-ffp-contract=fast, -ffast-math) must make diff say so ("BUILDS DIFFER in
floating-point flags") and judge by the golden's tolerances, which the
re-run must meet. DT_GOLDEN_EXPECT=bits or =tolerances states which the
build under test must get (tests/cli/test_portable.py runs this file
against other builds); without it, a build whose flags are the golden's
must get bits.

Also: a deliberate change of the physics (a friction coefficient 0.3 ->
0.30001 in scene B) makes diff fail with a report that names the scene
difference, the first differing step and the KPI beyond tolerance; and the
verdicts themselves, by relabelling a copy of a run as another build."""
import json
import os
import re
import shlex
import shutil
import sqlite3
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import SOURCE, first_differing_recorded_step, main, report, rows, run  # noqa: E402

GOLDEN = os.path.join(SOURCE, "golden")
BUILDS_DIFFER = re.compile(r"^BUILDS DIFFER in [a-zA-Z ,-]+: the golden's bits are not promised here; judged by its "
                           r"tolerances$", re.M)


def query(path, sql, *args):
    return rows(path, sql, *args)[0]


def golden_args(golden, trace, *extra):
    """The golden's recorded command without "demtrace", writing `trace`."""
    words = shlex.split(query(golden, "SELECT command_line FROM runs")[0])
    assert words[:2] == ["demtrace", "run"], words
    args = words[1:]
    at = args.index("--trace")
    args[at + 1] = trace
    return args + list(extra)


def rerun(golden, tmp, *extra):
    trace = os.path.join(tmp, os.path.basename(golden))
    run(*golden_args(golden, trace, *extra), cwd=SOURCE)
    return trace


def diff(trace, golden):
    code, out, err = run("diff", trace, golden, check=False)
    assert code in (0, 1), f"demtrace diff exited {code}: {err.strip()}"
    return code, out


def expected_judgement(trace, golden, out):
    """"bits" or "tolerances": what diff must judge this build by."""
    expect = os.environ.get("DT_GOLDEN_EXPECT")
    if expect:
        assert expect in ("bits", "tolerances"), f"DT_GOLDEN_EXPECT={expect}: expected bits or tolerances"
        return expect
    (run_flags,), (golden_flags,) = (query(p, "SELECT build_flags FROM runs") for p in (trace, golden))
    if run_flags == golden_flags:
        return "bits"
    return "tolerances" if BUILDS_DIFFER.search(out) else "bits"


def builds_line(out):
    return next(line for line in out.splitlines() if line.startswith("builds: "))


def check_golden(tmp, name):
    golden = os.path.join(GOLDEN, name)
    trace = rerun(golden, tmp)
    code, out = diff(trace, golden)
    verdict = out.strip().splitlines()[-1]
    builds = builds_line(out)
    if expected_judgement(trace, golden, out) == "bits":
        assert not BUILDS_DIFFER.search(out), out
        assert builds.startswith("builds: the same") or builds.endswith(
            "(the bits are promised to hold across it)"), out
        assert code == 0, out
        assert "IDENTICAL: every common recorded step has the same state hash" in out, out
        assert verdict == "PASS: bit-identical to the golden", out
        (golden_build,), (run_build,) = (query(p, "SELECT build_version || ', ' || build_compiler FROM runs")
                                         for p in (golden, trace))
        report(f"{name}: bit-identical, judged by bits (golden {golden_build}; run {run_build}; {builds})")
    else:
        assert BUILDS_DIFFER.search(out), out
        assert code == 0 and verdict.startswith("PASS"), out
        report(f"{name}: {BUILDS_DIFFER.search(out).group(0)}; {verdict}")


def golden_names():
    return sorted(f for f in os.listdir(GOLDEN) if f.endswith(".db"))


def make_golden_test(name):
    return lambda tmp: check_golden(tmp, name)


for _name in golden_names():
    globals()["test_golden_" + re.sub(r"\W", "_", _name[:-3])] = make_golden_test(_name)


EXPECTED = ["A-normal-collision-eepa-F0-1250-e0.1.db", "A-normal-collision-hertz-e0.1.db",
            "B-shear-collision-mu0.3-e1.db", "C-rolling-slope-mu_r0.1.db", "D-drawdown-reduced.db"]


def test_every_golden_states_its_toolchain_and_tolerances(tmp):
    # .gitignore ignores *.db: a golden left out of a commit shows here
    assert golden_names() == EXPECTED, f"golden/ holds {golden_names()}, expected {EXPECTED}"
    for name in golden_names():
        path = os.path.join(GOLDEN, name)
        table = dict(rows(path, "SELECT name, coalesce(value, text) FROM golden"))
        for key in ("kpi_rel_tol", "kpi_abs_tol", "position_abs_tol", "velocity_abs_tol", "toolchain", "command"):
            assert key in table, f"{name}: no {key} in its golden table"
        assert "gcc 12.2" in table["toolchain"] and "x86_64" in table["toolchain"], table["toolchain"]
        assert query(path, "SELECT status FROM runs")[0] == "completed"
    report(f"{len(golden_names())} golden traces, "
           f"{sum(os.path.getsize(os.path.join(GOLDEN, n)) for n in golden_names()) / 1e6:.1f} MB")


def test_a_changed_friction_fails_with_a_readable_report(tmp):
    golden = os.path.join(GOLDEN, "B-shear-collision-mu0.3-e1.db")
    trace = rerun(golden, tmp, "--set", "interactions[0].friction=0.30001")
    code, out = diff(trace, golden)
    assert code == 1, out
    step = first_differing_recorded_step(trace, golden)
    assert step is not None
    assert re.search(r"^scenes: differ at character \d+: A .*\"friction\":0\.30001.* \| B .*\"friction\":0\.29999",
                     out, re.M), out
    assert f"FIRST DIFFERING STEP: {step} " in out, out
    assert re.search(r"^  contact\.tangential_spring +series .*BEYOND$", out, re.M), out
    assert re.search(r"^KPIs: \d+ compared, [1-9]\d* beyond tolerance$", out, re.M), out
    verdict = out.strip().splitlines()[-1]
    if expected_judgement(trace, golden, out) == "bits":
        assert re.match(r"FAIL: the bits differ (across builds that differ in [a-zA-Z ,-]+, where they are promised "
                        rf"to hold|on the golden's own build) \(first at step {step}\): the physics changed",
                        verdict), out
    else:
        assert verdict.startswith("FAIL by tolerances (the builds differ)"), out
    report(f"friction 0.30001: first differing step {step}; {verdict[:60]}...")
    for line in out.splitlines():
        if line.startswith(("FIRST", "scenes:", "  contact.tangential_spring", "KPIs:")):
            report("  " + line.strip())


def test_a_perturbed_run_never_passes(tmp):
    """A run whose trace records a perturbation (a bit flipped on purpose)
    fails against the golden even when every recorded hash agrees: the flip
    healed between two recorded steps, which a hash stride hides, and the
    event is the only trace of it, and bisect, finding the records equal,
    says so. The copy of the golden with the event added is that run's
    record."""
    golden = os.path.join(GOLDEN, "B-shear-collision-mu0.3-e1.db")
    healed = os.path.join(tmp, "healed.db")
    shutil.copy(golden, healed)
    db = sqlite3.connect(healed)
    db.execute("INSERT INTO events (run, step, time, kind, message) VALUES "
               "(1, 617, 0.03085, 'perturbation', '617:0:vx: flipped the last bit of particle 0''s vx')")
    db.commit()
    db.close()
    code, out = diff(healed, golden)
    verdict = out.strip().splitlines()[-1]
    report(verdict)
    assert code == 1 and verdict == (
        "FAIL: the run records a perturbation (a bit flipped on purpose after step 617, event "
        "\"perturbation\"), so it is not the golden's physics; no recorded hash shows the flipped bit (it "
        "healed between two recorded steps, or came after the last)"), out
    code, out, _ = run("bisect", healed, golden, check=False)
    report(out.strip().splitlines()[-1])
    assert code == 0 and out.strip().endswith(
        "but run A records a perturbation after step 617 (event \"perturbation\"): no recorded hash shows "
        "the flipped bit (it healed between two recorded steps, or came after the last), so the states "
        "differed where none was recorded"), out


def relabel(path, sql):
    db = sqlite3.connect(path)
    db.execute(sql)
    db.commit()
    db.close()


def relabel_as_another_build(path):
    """Another build in the one part the bits are not promised across."""
    relabel(path, "UPDATE runs SET build_flags = build_flags || ' -ffast-math'")


def test_a_promised_difference_is_judged_by_bits(tmp):
    """Another compiler, architecture, build type, CPU and -march: the bits
    are promised across all of them, so diff judges by bits, and a run whose
    bits differ fails although its KPIs are within the tolerances."""
    golden = os.path.join(GOLDEN, "A-normal-collision-hertz-e0.1.db")
    trace = rerun(golden, tmp)
    relabel(trace, "UPDATE runs SET build_compiler = 'clang 99.0 for riscv64', build_type = 'debug', "
                   "build_flags = build_flags || ' -O1 -march=native', cpu_model = 'Another CPU'")
    code, out = diff(trace, golden)
    assert code == 0 and out.strip().endswith("PASS: bit-identical to the golden"), out
    assert re.search(r"^builds: DIFFER in (source revision, )?compiler, architecture, build type, other flags, CPU "
                     r"\(the bits are promised to hold across it\)$", out, re.M), out
    assert not BUILDS_DIFFER.search(out), out
    moved = os.path.join(tmp, "moved")
    os.mkdir(moved)
    trace = rerun(golden, moved, "--set", "interactions[0].restitution=0.1000001")
    relabel(trace, "UPDATE runs SET build_compiler = 'clang 99.0 for riscv64'")
    code, out = diff(trace, golden)
    verdict = out.strip().splitlines()[-1]
    report(f"relabelled as clang for riscv64: {verdict[:110]}...")
    assert code == 1 and re.match(r"FAIL: the bits differ across builds that differ in (source revision, )?compiler, "
                                  r"architecture(, other flags)?, where they are promised to hold \(first at step \d+\): the physics "
                                  r"changed, or the build broke the promise", verdict), out


def test_another_build_is_judged_by_tolerances(tmp):
    golden = os.path.join(GOLDEN, "A-normal-collision-hertz-e0.1.db")
    trace = rerun(golden, tmp)
    relabel_as_another_build(trace)
    code, out = diff(trace, golden)
    assert code == 0, out
    assert "builds: DIFFER" in out, out
    assert re.search(r"^BUILDS DIFFER in floating-point flags: ", out, re.M) and BUILDS_DIFFER.search(out), out
    assert out.strip().endswith("PASS: bit-identical to the golden (even though the builds differ)"), out
    # a small change of the physics on another build: the tolerances decide
    moved = os.path.join(tmp, "moved")
    os.mkdir(moved)
    trace = rerun(golden, moved, "--set", "interactions[0].restitution=0.1000001")
    relabel_as_another_build(trace)
    code, out = diff(trace, golden)
    verdict = out.strip().splitlines()[-1]
    assert code == 1 and verdict.startswith("FAIL by tolerances (the builds differ)"), out
    report(f"relabelled as another build: {verdict}")
    # the same run within wide tolerances passes by them
    wide = os.path.join(tmp, "wide.db")
    shutil.copy(golden, wide)
    db = sqlite3.connect(wide)
    db.execute("UPDATE golden SET value = 1e-3 WHERE name IN ('kpi_rel_tol', 'position_abs_tol', 'velocity_abs_tol')")
    db.commit()
    db.close()
    code, out = diff(trace, wide)
    assert code == 0 and out.strip().endswith("PASS by tolerances (the builds differ; bits differ)"), out


def relabel_as_fma_build(path):
    """A copy of a run labelled as built with FMA contraction: flags that
    change floating-point results, across which no bits are promised."""
    db = sqlite3.connect(path)
    db.execute("UPDATE runs SET build_flags = replace(build_flags, '-ffp-contract=off', '-ffp-contract=fast')")
    db.commit()
    db.close()


def test_the_draw_down_tolerances_catch_a_doubled_rolling_limit_and_accept_another_bed(tmp):
    """The reduced draw-down's final KPIs are judged, for another build, by
    bands: the mean +- three standard deviations of each over ten other
    generator seeds (golden/spread-D-drawdown-reduced.json). The rolling
    limit doubled fails (the settled bed's voidage and bulk density lie 4.8
    deviations out), and the same scene from another seed passes (another
    starting bed: what an FMA build's generator makes)."""
    golden = os.path.join(GOLDEN, "D-drawdown-reduced.db")
    spread = json.load(open(os.path.join(GOLDEN, "spread-D-drawdown-reduced.json")))
    table = dict(rows(golden, "SELECT name, value FROM golden WHERE name LIKE 'kpi_band%'"))
    for kpi in ("voidage.before_opening", "bulk_density.before_opening"):
        k = spread["kpis"][kpi]
        assert table["kpi_band_centre:" + kpi] == k["mean"], (kpi, table, k)
        assert abs(table["kpi_band_half:" + kpi] - 3 * k["sd"]) < 1e-5 * k["sd"], (kpi, table, k)
    doubled = os.path.join(tmp, "doubled")
    os.mkdir(doubled)
    trace = rerun(golden, doubled, "--set", "interactions[0].rolling_friction=0.2",
                  "--set", "interactions[1].rolling_friction=0.2")
    relabel_as_fma_build(trace)
    code, out = diff(trace, golden)
    verdict = out.strip().splitlines()[-1]
    assert code == 1 and verdict.startswith("FAIL by tolerances"), out
    for kpi in ("voidage.before_opening", "bulk_density.before_opening"):
        assert re.search(rf"^  {re.escape(kpi)} +final .*BEYOND$", out, re.M), out
    report(f"rolling limit doubled: {verdict}")
    for line in out.splitlines():
        if line.endswith("BEYOND"):
            report("  " + line.strip())
    other = os.path.join(tmp, "other")
    os.mkdir(other)
    seed = spread["variants"][0].split("=")[1]
    trace = rerun(golden, other, "--set", f"seed={seed}")
    relabel_as_fma_build(trace)
    code, out = diff(trace, golden)
    verdict = out.strip().splitlines()[-1]
    assert code == 0 and verdict.startswith("PASS by tolerances"), out
    report(f"seed {seed} instead of 1: {verdict}")


if __name__ == "__main__":
    sys.exit(main(globals()))
