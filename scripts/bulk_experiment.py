"""The source's bulk experiment (its Tables 7-8) on demtrace: the draw-down at
S = 1 for both materials, one run per convention variant, and the spread
of non-deterministic two-thread runs from the same scene; then the page
docs/results-bulk.md.

  run MATERIAL VARIANT [--threads N]   one run into out/bulk/MATERIAL-VARIANT.db;
                                       a run interrupted earlier is resumed, a
                                       completed one only re-read
  adopt MATERIAL VARIANT TRACE@N       the row from run N of another trace (a
                                       calibration's trial), once a one-step run of
                                       the variant has recorded the same scene text
  missing [MATERIAL ...] [--only KINDS]
                                       every row the page still lacks, one after
                                       the other: the source's rows (one thread), the
                                       scheduling runs of the materials in turn, the
                                       rows that explain a difference (KINDS: a
                                       comma-separated choice of source, spread,
                                       explaining); stopped, run it again to go on.
                                       Two side by side take different rows: on two
                                       cores, one with --only spread (two threads)
                                       and one with --only source,explaining
  page                                 docs/results-bulk.md from the rows

MATERIAL: pellets, ore. VARIANT:
  edem        the scene as it is (its convention, edem)
  pfc-scaled  pfc with beta typed as demtrace convert writes it (beta(e) sqrt(5/6)):
              the source's recipe for the same forces
  pfc         pfc with beta(e) typed as for edem: the user error the source warns about
  pfc-half-dt the same at half the scene's time step (the pellets' pfc run is stopped
              by its energy check at 2e-5 s)
  edem-half-dt
              the scene at half its time step: against it, pfc-half-dt's
              difference is the unscaled damping's alone
  liggghts    the liggghts convention
  liggghts-history, liggghts-limit, liggghts-rolling
              edem with one of liggghts' rules (convention_rules:
              displacement_history on, limit_includes_damping on, rotate_rolling
              off): which of its differences moves the bulk result (the scene's
              convention must be edem). The fourth, scaled_wall_rolling (a wall
              contact's bending rate, 2026-12-18), has no row: the liggghts rows
              were run before it and are to be run again with the history rule
              docs/conventions.md names as not reproduced
  clamp       every interaction with clamp_normal_force (Hertz-Mindlin only)
  nondet-K    K = 1..10: two threads, --nondeterministic (thread-schedule order)

Each finished run's final KPIs, wall time (the trace's stats.wall_milliseconds,
summed over the processes that ran it), command and build go into docs/data/bulk-experiment.json, so the
page is remade from the repository without the traces (1.2 GB each with a
snapshot every 1000 steps; these keep one every 20,000, about 60 MB).

Run: /usr/bin/python3 scripts/bulk_experiment.py run pellets edem --threads 2"""
import fcntl
import hashlib
import json
import os
import sqlite3
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import drawdown_report  # noqa: E402  (scripts/drawdown_report.py: a trace's run and its wall time)

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
DEMTRACE = os.environ.get("DEMTRACE", os.path.join(ROOT, "build", "src", "cli", "demtrace"))
OUT = os.path.join(ROOT, "out", "bulk")
DATA = os.path.join(ROOT, "docs", "data", "bulk-experiment.json")
SNAPSHOT_EVERY = 20000
# A non-deterministic run's state hashes identify nothing (no other run can
# have its bits), so it records one every 1000 steps, which the trace's
# contract still checks, instead of every step; the tracing is no part of
# what a row is made of (it is not in the fingerprint).
NONDET_HASH_STRIDE = 1000
# the source's rows (its bulk experiment's); the others explain a difference
SOURCE_ROWS = ("edem", "pfc-scaled", "pfc", "liggghts", "clamp")
# liggghts' rules where edem's differ (docs/conventions.md, "One rule at a time")
LIGGGHTS_RULES = {"liggghts-history": ("displacement_history", True),
                  "liggghts-limit": ("limit_includes_damping", True),
                  "liggghts-rolling": ("rotate_rolling", False)}
KPIS = ["mass_lower_compartment.end", "voidage.before_opening", "kinetic_energy_density.before_opening",
        "angle_of_repose.top.mean", "angle_of_repose.bottom.mean", "angle_of_repose.top.left",
        "angle_of_repose.top.right", "angle_of_repose.bottom.left", "angle_of_repose.bottom.right"]


def scene_path(material):
    return os.path.join(ROOT, "scenes", f"D-drawdown-{material}.json")


def demtrace(*args):
    """stdout of a short demtrace command that succeeded."""
    proc = subprocess.run([DEMTRACE, *args], capture_output=True, text=True)
    check(proc.returncode, args, proc.stderr, None)
    return proc.stdout


def check(returncode, args, stderr, stopped):
    """`stopped`: a trace in which a run the validity checks stopped is an
    answer, not a failure (docs/robustness.md: the run ends, its trace says
    why)."""
    if returncode != 0 and not (stopped and (trace_status(stopped) or "").startswith("failed: step")):
        raise SystemExit(f"demtrace {' '.join(args)} failed ({returncode}): {stderr}")


def demtrace_long(*args, stopped):
    """Run a long demtrace command, its output to the terminal; its wall
    time in seconds (used only for traces from builds that did not record
    their own: stats.wall_milliseconds, docs/trace-schema.md)."""
    started = time.monotonic()
    proc = subprocess.run([DEMTRACE, *args])
    check(proc.returncode, args, "", stopped)
    return time.monotonic() - started


def pfc_scaled_sets(material):
    """The --set overrides that make the scene pfc with the betas `demtrace
    convert` writes for the same forces as edem."""
    scene = json.load(open(scene_path(material)))
    card = {k: scene[k] for k in ("convention", "materials", "interactions") if k in scene}
    card_path = os.path.join(OUT, f"{material}-card.json")
    json.dump(card, open(card_path, "w"))
    converted = json.loads(demtrace("convert", card_path, "--from", scene.get("convention", "edem"), "--to", "pfc"))
    sets = ["convention=pfc"]
    for k, inter in enumerate(converted["interactions"]):
        for key in ("beta_normal", "beta_tangential"):
            sets.append(f"interactions[{k}].{key}={inter[key]!r}")
    return sets


def variant_args(material, variant):
    """(run arguments beyond the scene, description)."""
    if variant == "edem":
        return [], "the scene (edem)"
    if variant == "pfc-scaled":
        sets = pfc_scaled_sets(material)
        return [a for s in sets for a in ("--set", s)], "pfc, beta scaled by sqrt(5/6) (demtrace convert)"
    if variant == "pfc":
        return ["--set", "convention=pfc"], "pfc, beta(e) unscaled"
    if variant == "pfc-half-dt":
        return ["--set", "convention=pfc", "--set", "time_step=1e-05"], "pfc, beta(e) unscaled, time step 1e-5 s"
    if variant == "edem-half-dt":
        return ["--set", "time_step=1e-05"], "edem, time step 1e-5 s"
    if variant == "liggghts":
        return ["--set", "convention=liggghts"], "liggghts"
    if variant in LIGGGHTS_RULES:
        rule, value = LIGGGHTS_RULES[variant]
        return ["--set", "convention_rules=" + json.dumps({rule: value})], \
            f"edem with liggghts' {rule} {'on' if value else 'off'}"
    if variant == "clamp":
        count = len(json.load(open(scene_path(material)))["interactions"])
        return [a for k in range(count) for a in ("--set", f"interactions[{k}].clamp_normal_force=true")], \
            "edem with clamp_normal_force"
    if variant.startswith("nondet-") and variant[7:].isdigit():
        return ["--nondeterministic"], f"non-deterministic, 2 threads, repetition {variant[7:]}"
    raise SystemExit(f"unknown variant {variant!r}; expected edem, pfc-scaled, pfc, pfc-half-dt, "
                     f"edem-half-dt, liggghts, {', '.join(LIGGGHTS_RULES)}, clamp or nondet-K")


def fingerprint(material, extra):
    """What a run is made of: the scene file's bytes and the arguments beyond
    it. A completed trace whose row has another fingerprint (the scene file
    was changed since, as the calibrated opening changed it) is run again."""
    digest = hashlib.sha256(open(scene_path(material), "rb").read())
    digest.update("\0".join(extra).encode())
    return digest.hexdigest()


def trace_status(trace):
    if not os.path.exists(trace):
        return None
    with sqlite3.connect(f"file:{trace}?mode=ro", uri=True) as c:
        row = c.execute("SELECT status FROM runs ORDER BY id DESC LIMIT 1").fetchone()
    return row[0] if row else None


def read_row(trace, run=None):
    """The row of the trace's run `run` (default: its last), with the scene
    text it recorded under "scene_text" (adopt's; not kept in the rows);
    None when the trace has no such run."""
    info = drawdown_report.read_run(trace, run)
    if info is None:
        return None
    return {"command": info["command"], "threads": info["threads"], "mode": info["mode"],
            "build": f"{info['version']}, {info['compiler']}", "cpu": info["cpu"], "started": info["started"],
            "ended": info["ended"], "resumed": info["resumed"], "status": info["status"],
            "kpi": {k: info["kpi"][k][0] if k in info["kpi"] else None for k in KPIS},
            "seconds": drawdown_report.wall_seconds(info), "scene_text": info["scene_text"]}


def load_data():
    return json.load(open(DATA)) if os.path.exists(DATA) else {}


def update_row(key, change):
    """Apply change(row) to the row `key` (created empty) and write the file
    back, under a lock: two runs of the experiment side by side, one on
    each core, write the same file, and an unlocked read-change-write of
    one could drop the other's finished row."""
    os.makedirs(os.path.dirname(DATA), exist_ok=True)
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, "bulk-experiment.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        data = load_data()
        data[key] = change(data.get(key, {}))
        with open(DATA + ".partial", "w") as f:
            json.dump(data, f, indent=1, sort_keys=True)
            f.write("\n")
        os.replace(DATA + ".partial", DATA)
        return data[key]


def run(material, variant, threads):
    os.makedirs(OUT, exist_ok=True)
    trace = os.path.join(OUT, f"{material}-{variant}.db")
    extra, description = variant_args(material, variant)
    if variant.startswith("nondet-"):
        threads = 2
    key = f"{material}/{variant}"
    made_of = fingerprint(material, extra)
    entry = load_data().get(key, {})
    status = trace_status(trace)
    if status is not None and entry.get("fingerprint") != made_of:
        print(f"{key}: {trace} was made from another scene file or arguments; running it again", flush=True)
        status = None
    if status == "completed" or (status or "").startswith("failed: step"):
        print(f"{key}: {'completed' if status == 'completed' else 'stopped by its validity checks'} in {trace}; re-reading it", flush=True)
        seconds = entry.get("seconds")
    else:
        # The fingerprint goes in before the run, so that a run interrupted
        # now is resumed only if its scene is still the same.
        seconds = entry.get("seconds", 0.0) if status is not None else 0.0
        update_row(key, lambda _: {"fingerprint": made_of, "seconds": seconds, "description": description})
        if status is not None:
            print(f"{key}: resuming {trace}", flush=True)
            seconds += demtrace_long("resume", trace, stopped=trace)
        else:
            print(f"{key}: {description}, {threads} thread(s) -> {trace}", flush=True)
            tracing = ["--snapshot-every", str(SNAPSHOT_EVERY)]
            if variant.startswith("nondet-"):
                tracing += ["--hash-stride", str(NONDET_HASH_STRIDE)]
            seconds += demtrace_long("run", scene_path(material), "--threads", str(threads), "--trace", trace,
                                     "--force", *tracing, *extra, stopped=trace)
    row = read_row(trace)
    del row["scene_text"]
    if row["kpi"]["mass_lower_compartment.end"] is None and row["status"] == "completed":
        raise SystemExit(f"{key}: {trace} has no final KPIs")
    # the trace's own wall time, summed over every process that ran it; the
    # script's measure only for a trace without one
    if row["seconds"] is None:
        row["seconds"] = seconds
    row.update(description=description, fingerprint=made_of)
    update_row(key, lambda _: row)
    print(f"{key}: " + ", ".join(f"{k} {v:.4g}" for k, v in row["kpi"].items() if v is not None), flush=True)


def physics(scene_text):
    """A recorded scene without its description (the floats parse back to
    the same doubles: the text has 17 digits)."""
    scene = json.loads(scene_text)
    scene.pop("description", None)
    return scene


def adopt(material, variant, source):
    """The row of `variant` from a run another command made (the calibration
    whose best trial is the shipped scene's run), when it is that run: a
    one-step run of the variant into a scratch trace records the scene the
    run recorded (the canonical text of the scene with its overrides: every
    parameter to the last bit; its description, prose, aside), and the run
    is deterministic and completed. A thread count moves no bit
    (docs/determinism.md), so its threads need not be the row's. A run
    without a recorded wall time keeps the one the row already has from
    the same run (an estimate written beside it)."""
    if variant.startswith("nondet-"):
        raise SystemExit("adopt: a non-deterministic row is its own run; only a deterministic one can be adopted")
    trace, _, number = source.rpartition("@")
    if not number.isdigit() or not os.path.exists(trace):
        raise SystemExit(f"adopt: {source}: expected TRACE.db@RUN of an existing trace")
    extra, description = variant_args(material, variant)
    scratch = os.path.join(OUT, f"{material}-{variant}-adopt-check.db")
    demtrace("run", scene_path(material), "--steps", "1", "--trace", scratch, "--force", "--quiet", *extra)
    wanted = physics(read_row(scratch)["scene_text"])
    os.remove(scratch)
    row = read_row(trace, int(number))
    if row is None:
        raise SystemExit(f"adopt: {source}: the trace has no run {number}")
    if physics(row.pop("scene_text")) != wanted:
        raise SystemExit(f"adopt: {source} is not a run of {material}/{variant}: its recorded scene differs")
    if row["mode"] != "det" or row["status"] != "completed":
        raise SystemExit(f"adopt: {source} is a {row['mode']} run, {row['status']}; expected a completed "
                         "deterministic run")
    key = f"{material}/{variant}"
    row.update(description=description, fingerprint=fingerprint(material, extra),
               adopted_from=f"{os.path.relpath(trace, ROOT)} run {number}")

    def keep_estimate(old):
        if row["seconds"] is None and old.get("adopted_from") == row["adopted_from"]:
            row.update({k: old[k] for k in ("seconds", "seconds_note") if k in old})
        return row
    update_row(key, keep_estimate)
    print(f"{key}: adopted {source} (its recorded scene is the variant's): " +
          ", ".join(f"{k} {v:.4g}" for k, v in row["kpi"].items() if v is not None), flush=True)


KINDS = ("source", "spread", "explaining")


def missing_rows(data, materials, kinds=KINDS):
    """(material, variant) of every row the page lists and `data` has not
    finished, in the order `missing` runs them: each material's rows the
    source's experiment has (edem first, the others measured against it),
    then the scheduling runs of the materials in turn, so that both spreads
    grow together and the page's verdicts firm up, then the rows that
    explain a difference (pfc and edem at half the step, liggghts' rules
    one at a time); of these kinds, those `kinds` names."""
    import bulk_page  # noqa: E402  (scripts/bulk_page.py: the page's rows)
    done = {k for k, r in data.items() if "kpi" in r}
    rows = {"source": [(m, v) for m in materials for v in bulk_page.VARIANTS if v in SOURCE_ROWS],
            "spread": [(m, v) for v in bulk_page.SPREAD for m in materials],
            "explaining": [(m, v) for m in materials for v in bulk_page.VARIANTS if v not in SOURCE_ROWS]}
    return [(m, v) for kind in KINDS if kind in kinds for m, v in rows[kind]
            if (m, v) not in bulk_page.NOT_APPLICABLE and f"{m}/{v}" not in done]


def claim(material, variant):
    """The row's claim, an open file holding an exclusive lock on
    out/bulk/MATERIAL-VARIANT.claim, or None when another process holds it.
    The lock ends with the process that holds it, killed or not."""
    os.makedirs(OUT, exist_ok=True)
    held = open(os.path.join(OUT, f"{material}-{variant}.claim"), "w")
    try:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        held.close()
        return None
    return held


def next_missing(materials, kinds=KINDS):
    """(material, variant, claim) of the first row missing_rows lists now
    that no other process has claimed; None when there is none."""
    for material, variant in missing_rows(load_data(), materials, kinds):
        held = claim(material, variant)
        if held:
            return material, variant, held
    return None


def run_missing(materials, kinds):
    """Every missing row, one at a time, the list made again before each
    (a row another process finished, or a variant added since, counts),
    each run under its claim: two of these side by side take different
    rows."""
    while (found := next_missing(materials, kinds)):
        material, variant, held = found
        with held:
            run(material, variant, 1)


def main(argv):
    if len(argv) >= 3 and argv[0] == "run":
        threads = int(argv[argv.index("--threads") + 1]) if "--threads" in argv else 2
        held = claim(argv[1], argv[2])
        if not held:
            raise SystemExit(f"{argv[1]}/{argv[2]}: another process is running this row")
        with held:
            run(argv[1], argv[2], threads)
    elif len(argv) == 4 and argv[0] == "adopt":
        adopt(argv[1], argv[2], argv[3])
    elif argv[:1] == ["missing"]:
        words = argv[1:]
        kinds = KINDS
        if "--only" in words[:-1]:  # with its value after it
            at = words.index("--only")
            kinds = tuple(words[at + 1].split(","))
            del words[at:at + 2]
        if not set(words) <= {"pellets", "ore"} or not set(kinds) <= set(KINDS):
            raise SystemExit(__doc__)
        run_missing(words or ["pellets", "ore"], kinds)
    elif argv[:1] == ["page"]:
        import bulk_page  # noqa: E402  (scripts/bulk_page.py)
        bulk_page.write(load_data(), os.path.join(ROOT, "docs", "results-bulk.md"))
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(__file__))
    main(sys.argv[1:])
