"""The draw-down results page from traces: the KPI table of each run (mass
in the lower compartment, mean voidage and kinetic-energy density before
opening, top and bottom angles of repose left/right/mean), its wall time
and minutes of computation per simulated second, the command that made it
and the build, plus the final binary images of the angle measurement.

Reads the traces with Python's sqlite3 only; a notes file (markdown), when
given, is placed after the tables. TRACE.db is the trace's last run,
TRACE.db@N its run N (a calibration's trace holds one run per trial).
Run: /usr/bin/python3 scripts/drawdown_report.py OUT.md [--notes NOTES.md] TRACE.db[@N] [...]"""
import datetime
import json
import os
import re
import sqlite3
import sys

ROWS = [
    ("mass_lower_compartment.end", "mass in the lower compartment at the end", "kg", "{:.3f}"),
    ("voidage.before_opening", "mean voidage before opening", "", "{:.4f}"),
    ("kinetic_energy_density.before_opening", "mean kinetic energy density before opening", "J/m³", "{:.4g}"),
    ("bulk_density.before_opening", "mean bulk density before opening", "kg/m³", "{:.1f}"),
    ("angle_of_repose.top.left", "top angle of repose, left", "°", "{:.2f}"),
    ("angle_of_repose.top.right", "top angle of repose, right", "°", "{:.2f}"),
    ("angle_of_repose.top.mean", "top angle of repose, mean", "°", "{:.2f}"),
    ("angle_of_repose.bottom.left", "bottom angle of repose, left", "°", "{:.2f}"),
    ("angle_of_repose.bottom.right", "bottom angle of repose, right", "°", "{:.2f}"),
    ("angle_of_repose.bottom.mean", "bottom angle of repose, mean", "°", "{:.2f}"),
]


def utc(text):
    return datetime.datetime.strptime(text, "%Y-%m-%dT%H:%M:%SZ")


def load(argument):
    """The run TRACE.db[@N] names (default: the trace's last), or an exit
    naming what is missing."""
    path, run_id = argument, None
    if re.search(r"@\d+$", argument):
        path, _, number = argument.rpartition("@")
        run_id = int(number)
    if not os.path.exists(path):
        sys.exit(f"drawdown_report: {path}: no such trace")
    info = read_run(path, run_id)
    if info is None:
        with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as c:
            count = c.execute("SELECT count(*) FROM runs").fetchone()[0]
        sys.exit(f"drawdown_report: {argument}: " + (f"no run {run_id}; the trace has " + (f"runs 1 to {count}" if count > 1 else "one run, run 1") if count
                                                     else "the trace has no runs"))
    info["path"] = argument
    info["label"] = label(info)
    return info


def read_run(path, run_id=None):
    """Run `run_id` of the trace at `path` (None: its last) as a dict: its
    identity, its recorded wall time ("wall_ms", None when not recorded),
    its scene text and its final KPIs (name: (value, details)); None when
    the trace has no such run. bulk_experiment reads its rows with it; the
    figures package has its own reader (figures/tracedb.py)."""
    with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as c:
        run = c.execute("SELECT id, scene_name, threads, mode, particle_count, duration, command_line, "
                        "build_version, build_compiler, build_flags, cpu_model, started_utc, ended_utc, status, "
                        "resumed, (SELECT value FROM stats WHERE stats.run = runs.id AND name = 'wall_milliseconds'), "
                        "scene_text FROM runs WHERE id = ?1 OR (?1 IS NULL AND id = (SELECT max(id) FROM runs))",
                        (run_id,)).fetchone()
        if run is None:
            return None
        keys = ["id", "scene", "threads", "mode", "particles", "duration", "command", "version", "compiler", "flags",
                "cpu", "started", "ended", "status", "resumed", "wall_ms", "scene_text"]
        info = dict(zip(keys, run))
        info["kpi"] = {name: (value, details) for name, value, details in
                       c.execute("SELECT name, value, details FROM kpi_final WHERE run = ?", (info["id"],))}
    return info


def label(info):
    """The column's name: the scene, and what the command line set on top of
    it (a calibration's trial: the parameters it set, as the study names
    them)."""
    command = info["command"] or ""
    trial = re.search(r": ((?:coarse|fine) run \d+): (.*)$", command)
    if trial:
        values = [f"{name}={float(value):.4g}" for name, value in re.findall(r"(\S+)=(\S+)", trial.group(2))]
        return f"{info['scene']} ({trial.group(1)}: {', '.join(values)})"
    sets = re.findall(r"--set (\S+)", command)
    return info["scene"] + (f" ({', '.join(sets)})" if sets else "")


def wall_seconds(info):
    """The trace's own wall time (summed over the processes that ran it);
    for a trace from before it was recorded, start to end, which for a
    resumed run also counts the time between its processes (None then)."""
    if info["wall_ms"] is not None:
        return info["wall_ms"] / 1000
    if info["ended"] and not info["resumed"]:
        return (utc(info["ended"]) - utc(info["started"])).total_seconds()
    return None


def images(info, which):
    value = info["kpi"].get(f"angle_of_repose.{which}.mean")
    if not value or not value[1]:
        return ""
    d = json.loads(value[1])
    out = [f"{which} angle, left side ({d['left']['angle_deg']:.2f}°) and right side "
           f"({d['right']['angle_deg']:.2f}°): '#' heap, 'o' detached, 'E' edge points, top row first\n"]
    for left, right in zip(d["left"]["image_top_row_first"], d["right"]["image_top_row_first"]):
        out.append(f"    {left}   {right[::-1]}")
    return "\n".join(out) + "\n"


def main(out_path, traces, notes=None):
    runs = [load(p) for p in traces]
    lines = ["# Draw-down test (scene D) at S = 1: results", "",
             f"Made by `/usr/bin/python3 scripts/drawdown_report.py {out_path} "
             f"{'--notes ' + notes + ' ' if notes else ''}{' '.join(traces)}` from the traces "
             "of the runs below; every value is read from the trace's final KPIs (`demtrace kpi TRACE "
             "--step N` recomputes any of them).", ""]
    header = "| KPI | unit | " + " | ".join(r["label"] for r in runs) + " |"
    lines += [header, "|---|---|" + "---|" * len(runs)]
    for name, label, unit, fmt in ROWS:
        cells = [fmt.format(r["kpi"][name][0]) if name in r["kpi"] else "—" for r in runs]
        lines.append(f"| {label} | {unit} | " + " | ".join(cells) + " |")
    lines += ["", "| run | particles | threads | mode | wall time | min per simulated s | status |",
              "|---|---|---|---|---|---|---|"]
    for r in runs:
        wall = wall_seconds(r)
        why = f"resumed {r['resumed']}×" if r["ended"] else "still running"
        cost = (f"{wall / 60:.1f} min | {wall / 60 / r['duration']:.2f}" if wall is not None else
                f"not recorded ({why}) | –")
        lines.append(f"| {r['label']} | {r['particles']} | {r['threads']} | {r['mode']} | {cost} | "
                     f"{r['status']} |")
    lines.append("")
    if notes:
        lines += [open(notes).read().rstrip(), ""]
    for r in runs:
        lines += [f"## {r['label']}", "", f"- command: `{r['command']}`",
                  f"- build: demtrace {r['version']}, {r['compiler']}, flags `{r['flags']}`, CPU {r['cpu']}",
                  f"- trace: `{r['path']}`", "", "```", images(r, "top"), images(r, "bottom"), "```", ""]
    open(out_path, "w").write("\n".join(lines))


if __name__ == "__main__":
    args = sys.argv[2:]
    notes = None
    if args[:1] == ["--notes"]:
        notes, args = args[1], args[2:]
    main(sys.argv[1], args, notes)
