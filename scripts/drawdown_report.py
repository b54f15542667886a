"""The draw-down results page from traces: the KPI table of each run (mass
in the lower compartment, mean voidage and kinetic-energy density before
opening, top and bottom angles of repose left/right/mean), its wall time
and minutes of computation per simulated second, the command that made it
and the build, plus the final binary images of the angle measurement.

Reads the traces with Python's sqlite3 only; a notes file (markdown), when
given, is placed after the tables.
Run: /usr/bin/python3 scripts/drawdown_report.py OUT.md [--notes NOTES.md] TRACE.db [TRACE.db ...]"""
import datetime
import json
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


def load(path):
    c = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    run = c.execute("SELECT id, scene_name, threads, mode, particle_count, duration, command_line, "
                    "build_version, build_compiler, build_flags, cpu_model, started_utc, ended_utc, status "
                    "FROM runs ORDER BY id DESC LIMIT 1").fetchone()
    keys = ["id", "scene", "threads", "mode", "particles", "duration", "command", "version", "compiler", "flags",
            "cpu", "started", "ended", "status"]
    info = dict(zip(keys, run))
    info["kpi"] = {name: (value, details) for name, value, details in
                   c.execute("SELECT name, value, details FROM kpi_final WHERE run = ?", (info["id"],))}
    info["path"] = path
    # the column's name: the scene, and what the command line set on top of it
    sets = re.findall(r"--set (\S+)", info["command"] or "")
    info["label"] = info["scene"] + (f" ({', '.join(sets)})" if sets else "")
    return info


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
        wall = (utc(r["ended"]) - utc(r["started"])).total_seconds() if r["ended"] else float("nan")
        lines.append(f"| {r['label']} | {r['particles']} | {r['threads']} | {r['mode']} | {wall / 60:.1f} min | "
                     f"{wall / 60 / r['duration']:.2f} | {r['status']} |")
    lines.append("")
    if notes:
        lines += [open(notes).read().rstrip(), ""]
    for r in runs:
        lines += [f"## {r['scene']}", "", f"- command: `{r['command']}`",
                  f"- build: demtrace {r['version']}, {r['compiler']}, flags `{r['flags']}`, CPU {r['cpu']}",
                  f"- trace: `{r['path']}`", "", "```", images(r, "top"), images(r, "bottom"), "```", ""]
    open(out_path, "w").write("\n".join(lines))


if __name__ == "__main__":
    args = sys.argv[2:]
    notes = None
    if args[:1] == ["--notes"]:
        notes, args = args[1], args[2:]
    main(sys.argv[1], args, notes)
