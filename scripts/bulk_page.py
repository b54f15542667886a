"""docs/results-bulk.md from docs/data/bulk-experiment.json (the rows that
scripts/bulk_experiment.py records) and the calibration reports in
docs/data/calibrate-*.txt. Standard library only.

Run: /usr/bin/python3 scripts/bulk_experiment.py page"""
import datetime
import os
import statistics

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
VARIANTS = ["edem", "pfc-scaled", "pfc", "pfc-half-dt", "edem-half-dt", "liggghts", "liggghts-history",
            "liggghts-limit", "liggghts-rolling", "clamp"]
# A variant that changes two things at once is also measured against the
# row that changes only the other one: pfc-half-dt against edem at the same
# step is the unscaled damping alone.
ALSO_AGAINST = {"pfc-half-dt": "edem-half-dt"}
SPREAD = [f"nondet-{k}" for k in range(1, 11)]
COLUMNS = [("mass_lower_compartment.end", "mass below", "kg", "{:.2f}"),
           ("voidage.before_opening", "voidage", "", "{:.4f}"),
           ("kinetic_energy_density.before_opening", "KE density", "J/m³", "{:.3g}"),
           ("angle_of_repose.top.mean", "θ_top", "°", "{:.1f}"),
           ("angle_of_repose.bottom.mean", "θ_bot", "°", "{:.1f}")]
# The source's Tables 7 (ore) and 8 (pellets): its two codes' ranges.
SOURCE = {"ore": {"total": 43.9, "mass_lower_compartment.end": (19.0, 19.5), "voidage.before_opening": (0.46, 0.46),
                  "angle_of_repose.top.mean": (52, 52), "angle_of_repose.bottom.mean": (38, 42)},
          "pellets": {"total": 36.1, "mass_lower_compartment.end": (27.0, 27.3),
                      "voidage.before_opening": (0.42, 0.42), "angle_of_repose.top.mean": (25, 26),
                      "angle_of_repose.bottom.mean": (26, 29)}}
# Variants a material cannot have: the clamp is a Hertz-Mindlin option, and
# EEPA refuses it (its attraction is its law).
NOT_APPLICABLE = {("ore", "clamp"): "– (EEPA refuses the clamp)"}
MATERIAL_NAMES = {"pellets": "iron ore pellets (Hertz–Mindlin, Table 8)", "ore": "cohesive iron ore (EEPA, Table 7)"}


def cell(value, fmt):
    return "–" if value is None else fmt.format(value)


def source_cell(material, key):
    lo_hi = SOURCE[material].get(key)
    if not lo_hi:
        return "–"
    lo, hi = lo_hi
    return f"{lo:g}" if lo == hi else f"{lo:g}–{hi:g}"


def signed(value, fmt):
    """A difference in a column's format with its sign: "{:.2f}" -> "+0.25"."""
    return ("{:+" + fmt[2:]).format(value)


def stop_reason(r):
    """"" for a completed run; for one its validity checks stopped, where and
    why: its status "failed: step S (t = T s): why; advice" without the
    advice."""
    status = r.get("status", "completed")
    return "" if status == "completed" else status[len("failed: "):].split(";")[0]


def differences(rows):
    """(variant, row, baseline, baseline row) of every variant run beside
    the edem row, then of every pair of ALSO_AGAINST run."""
    against_edem = [(v, rows[v], "edem", rows["edem"]) for v in VARIANTS[1:] if rows[v] and rows["edem"]]
    return against_edem + [(v, rows[v], ref, rows[ref]) for v, ref in ALSO_AGAINST.items() if rows[v] and rows[ref]]


def spread_of(rows, key):
    values = [r["kpi"][key] for r in rows if r["kpi"].get(key) is not None]
    if len(values) < 2:
        return None
    return statistics.mean(values), statistics.stdev(values), max(values) - min(values), len(values)


def material_section(data, material, out):
    # An entry without KPIs is a run still going (its fingerprint and time so far).
    finished = {k: r for k, r in data.items() if "kpi" in r}
    rows = {v: finished.get(f"{material}/{v}") for v in VARIANTS}
    spread_rows = [finished[f"{material}/{s}"] for s in SPREAD if f"{material}/{s}" in finished]
    out.append(f"## {MATERIAL_NAMES[material]}\n")
    header = "| variant | " + " | ".join(f"{name} [{unit}]" if unit else name for _, name, unit, _ in COLUMNS)
    out.append(header + " | wall time | command |")
    out.append("|" + "---|" * (len(COLUMNS) + 3))
    out.append(f"| the source (its two codes) | " + " | ".join(source_cell(material, k) for k, *_ in COLUMNS)
               + " | | |")
    for v in VARIANTS:
        r = rows[v]
        if (material, v) in NOT_APPLICABLE:
            out.append(f"| {v} | {NOT_APPLICABLE[material, v]} |" + " |" * (len(COLUMNS) + 1))
            continue
        if not r:
            begun = f"{material}/{v}" in data
            out.append(f"| {v} | " + " | ".join("begun, not finished" if begun else "not run" for _ in COLUMNS) +
                       f" | | `scripts/bulk_experiment.py run {material} {v}`{' (resumes it)' if begun else ''} |")
            continue
        wall = f"{r['seconds'] / 60:.1f} min" if r.get("seconds") else "–"
        reason = stop_reason(r)
        stopped = f" **stopped by its validity checks at {reason}**" if reason else ""
        command = f"`{r['command'].replace(ROOT + os.sep, '')}`"
        if r.get("adopted_from"):
            command += f", adopted: {r['adopted_from']}"
        out.append(f"| {v}: {r['description']}{stopped} | " + " | ".join(cell(r['kpi'].get(k), f) for k, _, _, f in COLUMNS)
                   + f" | {wall} ({r['threads']} thr.) | {command} |")
    for v, r, ref, base in differences(rows):
        diffs = []
        for k, _, _, f in COLUMNS:
            a, b = r["kpi"].get(k), base["kpi"].get(k)
            diffs.append("–" if a is None or b is None else signed(a - b, f))
        out.append(f"| {v} − {ref} | " + " | ".join(diffs) + " | | |")
    spreads = {k: spread_of(spread_rows, k) for k, *_ in COLUMNS}
    if any(spreads.values()):
        n = max(s[3] for s in spreads.values() if s)
        out.append(f"| scheduling: mean of {n} non-deterministic 2-thread runs | " +
                   " | ".join(cell(s[0] if s else None, f) for (k, _, _, f), s in zip(COLUMNS, spreads.values()))
                   + " | | |")
        out.append("| scheduling: standard deviation | " +
                   " | ".join(cell(s[1] if s else None, f) for (k, _, _, f), s in zip(COLUMNS, spreads.values()))
                   + " | | |")
        out.append("| scheduling: max − min | " +
                   " | ".join(cell(s[2] if s else None, f) for (k, _, _, f), s in zip(COLUMNS, spreads.values()))
                   + " | | |")
    elif spread_rows:
        # one run is a value, not yet a spread
        r = spread_rows[0]
        out.append(f"| scheduling: the one non-deterministic 2-thread run so far (of 10) | " +
                   " | ".join(cell(r['kpi'].get(k), f) for k, _, _, f in COLUMNS) +
                   f" | | `scripts/bulk_experiment.py run {material} nondet-K`, K = 2..10 |")
    else:
        out.append(f"| scheduling spread | " + " | ".join("not run" for _ in COLUMNS) +
                   f" | | `scripts/bulk_experiment.py run {material} nondet-K`, K = 1..10 |")
    out.append("")
    if differences(rows) and any(spreads.values()):
        n = max(s[3] for s in spreads.values() if s)
        # a range of few runs is narrower than that of ten: the verdict says so
        provisional = (f" **Provisional: from {n} of the {len(SPREAD)} runs**, whose max − min can only "
                       "widen as the others come in, so a difference called beyond it may yet fall within it."
                       if n < len(SPREAD) else "")
        out.append("Verdict per convention (a difference from edem, or from the row named, beyond the scheduling "
                   f"runs' max − min is one thread scheduling alone does not move).{provisional}\n")
        for v, r, ref, base in differences(rows):
            beyond, unmeasured = [], False
            for k, name, unit, f in COLUMNS:
                s = spreads.get(k)
                a, b = r["kpi"].get(k), base["kpi"].get(k)
                if a is None or b is None:
                    unmeasured = True
                elif s and abs(a - b) > s[2]:
                    beyond.append(f"{name} ({signed(a - b, f)} against a spread of "
                                  f"{f.format(s[2])})")
            # a stopped run has no end KPIs, and neither has its difference
            # from a stopped baseline: the verdict names which stopped
            stopped = [who for who, row in (("", r), (f"its baseline {ref} ", base)) if stop_reason(row)]
            both = " both have" if stop_reason(base) else " it has"
            verdict = ("beyond the spread in " + ", ".join(beyond) if beyond
                       else "within the scheduling spread in every KPI" + (both if unmeasured else ""))
            for who in reversed(stopped):
                verdict = f"{who}stopped by its validity checks before the end, so it has no end KPIs; " + verdict
            out.append(f"- **{v} − {ref}**: " + verdict)
        out.append("")


def ordering_section(data, out):
    """The source's ordering of the two materials (the ore keeps more mass
    up and has the steeper top heap), held to the edem rows of both."""
    finished = {k: r for k, r in data.items() if "kpi" in r}
    rows = {m: finished.get(f"{m}/edem") for m in ("pellets", "ore")}
    out.append("## The source's ordering of the materials\n")
    if not all(rows.values()):
        missing = " and ".join(m for m, r in rows.items() if not r)
        out.append(f"Not yet measured: the edem row of the {missing} is still to run.\n")
        return
    mass, top = "mass_lower_compartment.end", "angle_of_repose.top.mean"
    through = {m: r["kpi"][mass] / SOURCE[m]["total"] for m, r in rows.items()}
    source = {m: sum(SOURCE[m][mass]) / 2 / SOURCE[m]["total"] for m in rows}
    angle = {m: r["kpi"][top] for m, r in rows.items()}
    source_angle = {m: sum(SOURCE[m][top]) / 2 for m in rows}
    holds = lambda yes: "holds" if yes else "**does not hold**"  # noqa: E731
    out.append(f"- The ore keeps more mass up: {100 * through['ore']:.0f} % of it goes through against "
               f"{100 * through['pellets']:.0f} % of the pellets (the source: {100 * source['ore']:.0f} % against "
               f"{100 * source['pellets']:.0f} %): {holds(through['ore'] < through['pellets'])}.")
    out.append(f"- The ore's top heap is steeper: θ_top {angle['ore']:.1f}° against {angle['pellets']:.1f}° "
               f"(the source: {source_angle['ore']:g}° against {source_angle['pellets']:g}°): "
               f"{holds(angle['ore'] > angle['pellets'])}.\n")


NOTES = os.path.join(ROOT, "docs", "results-bulk-notes.md")


def write(data, path, notes=NOTES):
    """The page of `data` at `path`, with the notes file (None: without,
    as the tests make the generated sections alone) after its head."""
    out = ["# The bulk experiment: the source's Tables 7–8 on demtrace", "",
           f"Made by `/usr/bin/python3 scripts/bulk_experiment.py page` on "
           f"{datetime.datetime.utcnow():%Y-%m-%d %H:%M} UTC from `docs/data/bulk-experiment.json` (each row: "
           "the final KPIs of one S = 1 run, recorded by `scripts/bulk_experiment.py run MATERIAL VARIANT` from "
           "its trace) and the calibration reports `docs/data/calibrate-*.txt`.", ""]
    if notes and os.path.exists(notes):
        out.append(open(notes).read().rstrip() + "\n")
    for material in ("pellets", "ore"):
        material_section(data, material, out)
    ordering_section(data, out)
    for name in ("pellets", "ore"):
        report = os.path.join(ROOT, "docs", "data", f"calibrate-{name}.txt")
        if os.path.exists(report):
            out.append(f"## Calibration report: {name}\n")
            out.append("```")
            out.append(open(report).read().rstrip())
            out.append("```\n")
    with open(path + ".partial", "w") as f:
        f.write("\n".join(out).rstrip() + "\n")
    os.replace(path + ".partial", path)
    print(f"wrote {path}")
