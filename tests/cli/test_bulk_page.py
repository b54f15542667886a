"""scripts/bulk_page.py and scripts/bulk_experiment.py (docs/results-bulk.md):
the page made from rows whose values are known, so that every difference,
spread and verdict it prints can be checked by hand, and the runner's
fingerprint, which decides whether a completed trace may be re-read, and its
adoption of another trace's run."""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import DEMTRACE, SOURCE, main, run  # noqa: E402

sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import bulk_experiment  # noqa: E402
import bulk_page  # noqa: E402


def row(mass, voidage, top, bottom, status="completed", description="d"):
    kpi = {"mass_lower_compartment.end": mass, "voidage.before_opening": voidage,
           "kinetic_energy_density.before_opening": 0.002, "angle_of_repose.top.mean": top,
           "angle_of_repose.bottom.mean": bottom}
    return {"kpi": kpi, "status": status, "description": description, "seconds": 600.0, "threads": 1,
            "command": f"demtrace run {SOURCE}{os.sep}scenes/D-drawdown-pellets.json --threads 1"}


def page(tmp, data):
    path = os.path.join(tmp, "page.md")
    bulk_page.write(data, path, notes=None)  # the generated sections alone
    return open(path).read()


def test_page_differences_spread_and_verdicts(tmp):
    data = {"pellets/edem": row(26.0, 0.456, 30.0, 32.0),
            "pellets/liggghts": row(27.5, 0.456, 30.5, 35.0),
            # the spread: top 29, 30, 31 (max - min 2), bottom 31, 32, 33, mass 25.8, 26.0, 26.2
            "pellets/nondet-1": row(25.8, 0.456, 29.0, 31.0),
            "pellets/nondet-2": row(26.0, 0.456, 30.0, 32.0),
            "pellets/nondet-3": row(26.2, 0.456, 31.0, 33.0),
            # a run begun and not finished (no KPIs yet) is said so, without values
            "pellets/clamp": {"fingerprint": "x", "seconds": 10.0}}
    text = page(tmp, data)
    assert "| liggghts − edem | +1.50 | +0.0000 | +0 | +0.5 | +3.0 | | |" in text, text
    assert "| scheduling: mean of 3 non-deterministic 2-thread runs | 26.00 | 0.4560 | 0.002 | 30.0 | 32.0 | | |" \
        in text, text
    assert "| scheduling: standard deviation | 0.20 | 0.0000 | 0 | 1.0 | 1.0 | | |" in text, text
    assert "| scheduling: max − min | 0.40 | 0.0000 | 0 | 2.0 | 2.0 | | |" in text, text
    assert ("- **liggghts − edem**: beyond the spread in mass below (+1.50 against a spread of 0.40), "
            "θ_bot (+3.0 against a spread of 2.0)") in text, text
    assert "**Provisional: from 3 of the 10 runs**, whose max − min can only widen" in text, text
    assert ("| clamp | begun, not finished | begun, not finished | begun, not finished | begun, not finished | "
            "begun, not finished | | `scripts/bulk_experiment.py run pellets clamp` (resumes it) |") in text, text
    assert ("| pfc | not run | not run | not run | not run | not run | | `scripts/bulk_experiment.py run pellets "
            "pfc` |") in text, text
    # with all ten the verdict stands as it is
    ten = dict(data, **{f"pellets/nondet-{k}": row(26.0, 0.456, 30.0, 32.0) for k in range(4, 11)})
    text = page(tmp, ten)
    assert "Verdict per convention" in text and "Provisional" not in text, text
    # commands are shown relative to the repository
    assert "`demtrace run scenes/D-drawdown-pellets.json --threads 1`" in text, text
    # the ore cannot have the clamp
    assert "| clamp | – (EEPA refuses the clamp) |" in text, text


def test_page_a_stopped_run_is_not_within_the_spread(tmp):
    stopped = row(None, 0.454, None, None, description="pfc",
                  status="failed: step 114240 (t = 2.2848 s): kinetic energy 19.6 J; the time step may be too large")
    data = {"pellets/edem": row(26.0, 0.456, 30.0, 32.0), "pellets/pfc": stopped,
            "pellets/nondet-1": row(25.8, 0.456, 29.0, 31.0), "pellets/nondet-2": row(26.2, 0.456, 31.0, 33.0)}
    text = page(tmp, data)
    assert ("| pfc: pfc **stopped by its validity checks at step 114240 (t = 2.2848 s): kinetic energy 19.6 J** "
            "| – | 0.4540 |") in text, text
    assert "| pfc − edem | – | -0.0020 | +0 | – | – | | |" in text, text
    assert ("- **pfc − edem**: stopped by its validity checks before the end, so it has no end KPIs; beyond the "
            "spread in voidage (-0.0020 against a spread of 0.0000)") in text, text
    # with only the KPIs it has within the spread, it says so, and not "every KPI"
    data["pellets/pfc"] = dict(stopped, kpi=dict(stopped["kpi"], **{"voidage.before_opening": 0.456}))
    assert ("- **pfc − edem**: stopped by its validity checks before the end, so it has no end KPIs; within the "
            "scheduling spread in every KPI it has") in page(tmp, data)


def test_page_measures_a_two_change_variant_also_against_its_one_change_row(tmp):
    # pfc-half-dt changes the damping and the step; edem-half-dt the step alone
    data = {"pellets/edem": row(26.0, 0.456, 30.0, 32.0), "pellets/pfc-half-dt": row(26.5, 0.455, 31.5, 30.0),
            "pellets/nondet-1": row(25.8, 0.456, 29.0, 31.0), "pellets/nondet-2": row(26.2, 0.456, 31.0, 33.0)}
    text = page(tmp, data)
    assert "| pfc-half-dt − edem | +0.50 | -0.0010 | +0 | +1.5 | -2.0 | | |" in text, text
    assert "pfc-half-dt − edem-half-dt" not in text, text
    data["pellets/edem-half-dt"] = row(26.1, 0.455, 30.5, 31.5)
    text = page(tmp, data)
    assert "| pfc-half-dt − edem-half-dt | +0.40 | +0.0000 | +0 | +1.0 | -1.5 | | |" in text, text
    assert ("- **pfc-half-dt − edem**: beyond the spread in mass below (+0.50 against a spread of 0.40)"
            in text), text
    assert "- **pfc-half-dt − edem-half-dt**: within the scheduling spread in every KPI" in text, text
    # a baseline its validity checks stopped has no end KPIs to differ from, and the verdict says so
    data["pellets/edem-half-dt"] = row(None, 0.455, None, None, status="failed: step 9 (t = 1 s): why; advice")
    text = page(tmp, data)
    assert ("- **pfc-half-dt − edem-half-dt**: its baseline edem-half-dt stopped by its validity checks before the "
            "end, so it has no end KPIs; within the scheduling spread in every KPI both have") in text, text
    # the pair needs no edem row
    del data["pellets/edem"]
    assert "| pfc-half-dt − edem-half-dt | – | +0.0000 | +0 | – | – | | |" in page(tmp, data)


def test_page_shows_one_scheduling_run_as_a_value_not_a_spread(tmp):
    text = page(tmp, {"pellets/edem": row(26.0, 0.456, 30.0, 32.0), "pellets/nondet-1": row(25.8, 0.456, 29.0, 31.0)})
    assert ("| scheduling: the one non-deterministic 2-thread run so far (of 10) | 25.80 | 0.4560 | 0.002 | 29.0 | "
            "31.0 | | `scripts/bulk_experiment.py run pellets nondet-K`, K = 2..10 |") in text, text
    assert "Verdict per convention" not in text and "standard deviation" not in text, text


def test_page_holds_the_materials_to_the_sources_ordering(tmp):
    pellets = row(27.1, 0.42, 25.5, 27.5)
    text = page(tmp, {"pellets/edem": pellets})
    assert "Not yet measured: the edem row of the ore is still to run." in text, text
    # 19.25 of 43.9 kg through (44 %) against 27.1 of 36.1 (75 %); 52 against 25.5 degrees
    text = page(tmp, {"pellets/edem": pellets, "ore/edem": row(19.25, 0.46, 52.0, 40.0)})
    assert ("- The ore keeps more mass up: 44 % of it goes through against 75 % of the pellets (the source: 44 % "
            "against 75 %): holds.") in text, text
    assert ("- The ore's top heap is steeper: θ_top 52.0° against 25.5° (the source: 52° against 25.5°): "
            "holds.") in text, text
    # an ore that flows more than the pellets, as the spec's ore without rolling friction did
    text = page(tmp, {"pellets/edem": pellets, "ore/edem": row(36.0, 0.44, 23.4, 34.2)})
    assert "82 % of it goes through against 75 % of the pellets" in text and text.count("**does not hold**") == 2, text


def test_fingerprint_follows_the_scene_file_and_the_arguments(tmp):
    scene = os.path.join(tmp, "scenes", "D-drawdown-pellets.json")
    os.makedirs(os.path.dirname(scene))
    with open(scene, "w") as f:
        f.write('{"drawdown": {"opening": 0.1}}')
    saved = bulk_experiment.ROOT
    bulk_experiment.ROOT = tmp
    try:
        first = bulk_experiment.fingerprint("pellets", ["--set", "convention=pfc"])
        assert bulk_experiment.fingerprint("pellets", ["--set", "convention=pfc"]) == first
        assert bulk_experiment.fingerprint("pellets", ["--set", "convention=liggghts"]) != first
        assert bulk_experiment.fingerprint("pellets", ["--set", "convention", "=pfc"]) != first
        with open(scene, "w") as f:
            f.write('{"drawdown": {"opening": 0.1461}}')
        assert bulk_experiment.fingerprint("pellets", ["--set", "convention=pfc"]) != first
    finally:
        bulk_experiment.ROOT = saved


def test_adopt_takes_a_row_only_from_a_run_of_the_variant(tmp):
    """`adopt` records a row from another trace's run (a calibration's best
    trial) only when that run's recorded scene is the variant's to the last
    bit, its description aside: here one-step runs of the pellets scene, as
    it is and with another restitution, stand for the trials."""
    trials = os.path.join(tmp, "trials.db")
    pellets = os.path.join(SOURCE, "scenes", "D-drawdown-pellets.json")
    run("run", pellets, "--steps", "1", "--trace", trials, "--force", "--quiet")
    run("run", pellets, "--steps", "1", "--trace", trials, "--append", "--quiet",
        "--set", "interactions[0].restitution=0.1000000000000001")
    run("run", pellets, "--steps", "1", "--trace", trials, "--append", "--quiet", "--nondeterministic",
        "--threads", "2")
    saved = bulk_experiment.DEMTRACE, bulk_experiment.OUT, bulk_experiment.DATA
    bulk_experiment.DEMTRACE, bulk_experiment.OUT = DEMTRACE, tmp
    bulk_experiment.DATA = os.path.join(tmp, "rows.json")
    try:
        bulk_experiment.adopt("pellets", "edem", f"{trials}@1")
        row = json.load(open(bulk_experiment.DATA))["pellets/edem"]
        assert row["adopted_from"].endswith("trials.db run 1") and row["status"] == "completed", row
        assert row["fingerprint"] == bulk_experiment.fingerprint("pellets", []), row
        refusals = [("edem", f"{trials}@2", f"adopt: {trials}@2 is not a run of pellets/edem: its recorded "
                                            "scene differs"),
                    ("clamp", f"{trials}@1", f"adopt: {trials}@1 is not a run of pellets/clamp: its recorded "
                                             "scene differs"),
                    ("edem", f"{trials}@3", f"adopt: {trials}@3 is a nondet run, completed; expected a "
                                            "completed deterministic run"),
                    ("edem", f"{trials}@4", f"adopt: {trials}@4: the trace has no run 4"),
                    ("edem", trials, f"adopt: {trials}: expected TRACE.db@RUN of an existing trace"),
                    ("nondet-1", f"{trials}@1", "adopt: a non-deterministic row is its own run; only a "
                                                "deterministic one can be adopted")]
        for variant, source, message in refusals:
            try:
                bulk_experiment.adopt("pellets", variant, source)
                raise AssertionError(f"{variant} from {source} was adopted")
            except SystemExit as e:
                assert str(e) == message, (str(e), message)
        assert list(json.load(open(bulk_experiment.DATA))) == ["pellets/edem"]
    finally:
        bulk_experiment.DEMTRACE, bulk_experiment.OUT, bulk_experiment.DATA = saved


def test_missing_runs_the_sources_rows_then_the_spreads_then_the_explaining_rows(_tmp):
    data = {"pellets/edem": row(26.0, 0.456, 30.0, 32.0), "pellets/nondet-1": row(25.8, 0.456, 29.0, 31.0),
            "ore/edem": {"fingerprint": "x", "seconds": 60.0}}  # begun: resumed in its turn
    rows = bulk_experiment.missing_rows(data, ["pellets", "ore"])
    assert rows[:10] == [("pellets", "pfc-scaled"), ("pellets", "pfc"), ("pellets", "liggghts"),
                         ("pellets", "clamp"), ("ore", "edem"), ("ore", "pfc-scaled"), ("ore", "pfc"),
                         ("ore", "liggghts"), ("ore", "nondet-1"), ("pellets", "nondet-2")], rows
    assert rows[-5:] == [("ore", "pfc-half-dt"), ("ore", "edem-half-dt"), ("ore", "liggghts-history"),
                         ("ore", "liggghts-limit"), ("ore", "liggghts-rolling")], rows
    # 10 rows a material, less the ore's clamp, and 10 scheduling runs each, less the two done
    assert len(rows) == 2 * 10 - 1 + 2 * 10 - 2 and ("ore", "clamp") not in rows, rows
    assert bulk_experiment.missing_rows(data, ["ore"])[:2] == [("ore", "edem"), ("ore", "pfc-scaled")]
    assert bulk_experiment.missing_rows(data, ["ore"], ("explaining",))[:2] == [("ore", "pfc-half-dt"),
                                                                               ("ore", "edem-half-dt")]


def test_missing_leaves_a_row_another_process_runs_to_it(tmp):
    saved = bulk_experiment.OUT, bulk_experiment.DATA
    bulk_experiment.OUT, bulk_experiment.DATA = tmp, os.path.join(tmp, "data.json")
    try:
        with open(bulk_experiment.DATA, "w") as f:
            json.dump({"pellets/edem": row(26.0, 0.456, 30.0, 32.0)}, f)
        # a claim is a lock on its own open file: a second open is another holder
        other = bulk_experiment.claim("pellets", "nondet-1")
        found = bulk_experiment.next_missing(["pellets"], ("spread",))
        assert found[:2] == ("pellets", "nondet-2"), found
        assert bulk_experiment.claim("pellets", "nondet-2") is None, "a claimed row was claimed twice"
        found[2].close()
        other.close()
        # released (as a killed holder's lock is), the row is the next again
        found = bulk_experiment.next_missing(["pellets"], ("spread",))
        assert found[:2] == ("pellets", "nondet-1"), found
        found[2].close()
        # a row finished meanwhile drops out: the list is made again from the data
        with open(bulk_experiment.DATA, "w") as f:
            json.dump({"pellets/nondet-1": row(25.8, 0.456, 29.0, 31.0)}, f)
        found = bulk_experiment.next_missing(["pellets"], ("spread",))
        assert found[:2] == ("pellets", "nondet-2"), found
        found[2].close()
    finally:
        bulk_experiment.OUT, bulk_experiment.DATA = saved


if __name__ == "__main__":
    sys.exit(main(globals()))
