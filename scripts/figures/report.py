"""`demtrace report TRACE`: one self-contained HTML page with the runs'
identity, their final KPIs (side by side when the trace holds several
runs, with their spread), the figures that apply to the trace, embedded as
PNG data: URIs, and the reports tools stored in it (an audit's).

Which figures: every family whose KPIs the runs hold (collisions.applies,
rolling.applies, drawdown.applies), the audit spread for a trace of several
runs with final KPIs, and the remaining KPI series in one generic figure. A
figure that cannot be drawn is replaced by a line saying why, so a partial
trace still gets its page. Peer series (--peer LABEL=SERIES.csv, a LIGGGHTS
or LAMMPS dump through `demtrace import --csv`; peerseries.py) get a table
of their own and are drawn in the collisions and rolling figures beside the
runs."""
import base64
import html
import math
import os
import sys

from . import audit, collisions, drawdown, outfile, peerseries, plot, rolling, series
from .tracedb import Trace, TraceError

STYLE = """
body { font-family: sans-serif; margin: 2em; max-width: 70em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
#identity th, #identity td { text-align: left; } #identity td:first-child { white-space: nowrap; }
figure { margin: 1em 0 2em; } figure img { max-width: 100%; border: 1px solid #ddd; }
pre { background: #f6f6f6; padding: 1em; overflow-x: auto; font-size: 0.8em; }
.note { color: #a33; } .wide { overflow-x: auto; }
"""

IDENTITY = [("scene", lambda r: r.scene_name), ("case", lambda r: r.case_name or "-"),
            ("integrator", lambda r: r.integrator), ("convention", lambda r: r.convention),
            ("threads", lambda r: r.threads), ("mode", lambda r: r.mode), ("Δt (s)", lambda r: f"{r.time_step:g}"),
            ("duration (s)", lambda r: f"{r.duration:g}"), ("particles", lambda r: r.particle_count),
            ("walls", lambda r: r.wall_count), ("status", lambda r: r.status), ("started", lambda r: r.started_utc),
            ("ended", lambda r: r.ended_utc or "-"),
            ("wall time", lambda r: "-" if r.wall_milliseconds is None else f"{r.wall_milliseconds / 1000:.1f} s"),
            ("build", lambda r: f"demtrace {r.build_version}, {r.build_compiler}, {r.build_type}, "
                                f"flags {r.build_flags}"), ("cpu", lambda r: r.cpu_model),
            ("command", lambda r: r.command_line)]


def e(value):
    return html.escape(str(value))


def number(value):
    return "NaN" if not math.isfinite(value) else f"{value:.6g}"


def identity_table(runs):
    head = "".join(f"<th>run {r.id}</th>" for r in runs)
    rows = "".join(f"<tr><td>{e(name)}</td>" + "".join(f"<td>{e(get(r))}</td>" for r in runs) + "</tr>"
                   for name, get in IDENTITY)
    return f'<div class="wide"><table id="identity"><tr><th></th>{head}</tr>{rows}</table></div>'


def kpi_table(trace, runs):
    """Final KPIs, one column per run; each cell's data-value is repr(value),
    the exact double, for whoever reads the page by program."""
    finals = {r.id: trace.finals(r.id) for r in runs}
    names = list(dict.fromkeys(n for r in runs for n in finals[r.id]))
    if not names:
        return "<p>No final KPIs in this trace.</p>"
    several = len(runs) > 1
    head = "".join(f"<th>run {r.id}{' ' + e(r.case_name) if r.case_name else ''}</th>" for r in runs)
    rows = []
    for name in names:
        cells, values = [], []
        for r in runs:
            if name in finals[r.id]:
                v = finals[r.id][name][0]
                values.append(v)
                cells.append(f'<td data-run="{r.id}" data-value="{v!r}">{number(v)}</td>')
            else:
                cells.append(f'<td data-run="{r.id}">-</td>')
        finite = [v for v in values if math.isfinite(v)]
        spread = f"<td>{number(max(finite) - min(finite))}</td>" if several and finite else (
            "<td>-</td>" if several else "")
        rows.append(f'<tr data-kpi="{e(name)}"><td>{e(name)}</td>{"".join(cells)}{spread}</tr>')
    spread_head = "<th>max − min</th>" if several else ""
    return f'<div class="wide"><table id="kpis"><tr><th>KPI</th>{head}{spread_head}</tr>{"".join(rows)}</table></div>'


def series_table(trace, runs):
    """Each KPI series' largest |value| (signed) and last value per run: the
    numbers of the scenes that store no final KPIs (A, B, C)."""
    names = list(dict.fromkeys(n for r in runs for n in trace.series_names(r.id)))
    if not names:
        return ""
    head = "".join(f"<th>run {r.id} peak</th><th>last</th>" for r in runs)
    rows = []
    for name in names:
        cells = []
        for r in runs:
            values = [v for v in trace.series(r.id, name)[1] if math.isfinite(v)]
            if values:
                peak = max(values, key=abs)
                cells.append(f"<td>{number(peak)}</td><td>{number(values[-1])}</td>")
            else:
                cells.append("<td>-</td><td>-</td>")
        rows.append(f'<tr data-series="{e(name)}"><td>{e(name)}</td>{"".join(cells)}</tr>')
    return (f'<h2>KPI series</h2><div class="wide"><table id="series"><tr><th>series</th>{head}</tr>'
            f'{"".join(rows)}</table></div>')


def peer_table(peers):
    """Each peer series' largest |value| (signed) and last value, like the
    runs' series table; data-value holds the exact double."""
    if not peers:
        return ""
    names = list(dict.fromkeys(n for p in peers for n in p.names()))
    head = "".join(f"<th>{e(p.label)} peak</th><th>last</th>" for p in peers)
    rows = []
    for name in names:
        cells = []
        for p in peers:
            values = [v for v in p.series.get(name, []) if math.isfinite(v)]
            if values:
                peak = max(values, key=abs)
                cells.append(f'<td data-peer="{e(p.label)}" data-value="{peak!r}">{number(peak)}</td>'
                             f'<td data-peer="{e(p.label)}" data-value="{values[-1]!r}">{number(values[-1])}</td>')
            else:
                cells.append("<td>-</td><td>-</td>")
        rows.append(f'<tr data-series="{e(name)}"><td>{e(name)}</td>{"".join(cells)}</tr>')
    sources = ", ".join(f"{e(p.label)}: <code>{e(p.path)}</code>" for p in peers)
    return (f"<h2>Peer series</h2><p>Imported with <code>demtrace import --csv</code> ({sources}); times are "
            f"steps × the runs' time step. From the dump's positions and forces: contact.normal_force is the "
            f"total normal force (a dump has no elastic part), contact.tangential_spring the rest of the "
            f"contact's force; a lone sphere's weight is taken out of its force first.</p>"
            f'<div class="wide"><table id="peers"><tr><th>series</th>{head}</tr>{"".join(rows)}</table></div>')


def embedded(name, caption, fig):
    data = base64.b64encode(plot.png_bytes(fig)).decode("ascii")
    return (f'<figure><img id="fig-{name}" alt="{e(caption)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{e(caption)}</figcaption></figure>")


def figures(trace, runs, demtrace, peers=()):
    """(name, caption, draw) of every figure that applies to these runs."""
    out = []
    covered = set()
    drawn = f"; dotted: {', '.join(p.label for p in peers)}" if peers else ""
    if any(collisions.applies(trace, r) for r in runs):
        out.append(("collisions", "normal force, overlap and velocities of every case" + drawn,
                    lambda: collisions.draw(trace, runs, peers=peers)))
        covered |= {collisions.ELASTIC, collisions.TOTAL, collisions.OVERLAP}
    if any(rolling.applies(trace, r) for r in runs):
        out.append(("rolling", "angular velocity and rolling torque against the rigid body" +
                    (f"; dotted on |ω|: {', '.join(p.label for p in peers)} (a dump has no rolling torque), "
                     "and its difference from the run it is nearest to" if peers else ""),
                    lambda: rolling.draw(trace, runs, peers=peers)))
        covered |= {rolling.OMEGA, rolling.TORQUE}
    if any(drawdown.applies(trace, r) for r in runs):
        out.append(("drawdown", "side view of the final state with the angle-of-repose images and fits",
                    lambda: drawdown.draw(trace, runs, demtrace)))
    if len(runs) > 1 and any(trace.finals(r.id) for r in runs):
        out.append(("audit", "final KPIs of every run against run 1, by mode and thread count",
                    lambda: audit.draw(trace, runs)))
    rest = [n for n in dict.fromkeys(n for r in runs for n in trace.series_names(r.id))
            if n not in covered and not n.startswith("particle[")]
    if rest:
        out.append(("series", "the other KPI series: " + ", ".join(rest[:series.MAX_PANELS]),
                    lambda: series.draw(trace, runs, rest)))
    return out


def page(trace, demtrace=None, warn=None, peer_specs=()):
    runs = trace.runs()
    if not runs:
        raise TraceError(f"{trace.path}: the trace holds no run; expected a trace written by demtrace run")
    peers = peerseries.load(peer_specs, runs)
    parts = [f"<h1>demtrace report: {e(os.path.basename(trace.path))}</h1>",
             f"<p>{len(runs)} run{'s' if len(runs) > 1 else ''} of {e(runs[0].scene_name)} in "
             f"<code>{e(trace.path)}</code>.</p>",
             "<h2>Runs</h2>", identity_table(runs),
             "<h2>Final KPIs</h2>", kpi_table(trace, runs), series_table(trace, runs), peer_table(peers),
             "<h2>Figures</h2>"]
    for name, caption, draw in figures(trace, runs, demtrace, peers):
        try:
            parts.append(embedded(name, caption, draw()))
        except TraceError as err:
            if warn:
                warn(f"figure {name}: {err}")
            parts.append(f'<p class="note" id="missing-{name}">Figure {e(name)} not drawn: {e(err)}</p>')
    for kind, created, text in trace.reports():
        parts.append(f"<h2>Stored report: {e(kind)} ({e(created)})</h2><pre>{e(text)}</pre>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>demtrace report: {e(os.path.basename(trace.path))}</title><style>{STYLE}</style></head>"
            f"<body>\n{chr(10).join(parts)}\n</body></html>\n")


def write(trace_path, output, demtrace=None, peer_specs=()):
    trace = Trace(trace_path)
    try:
        text = page(trace, demtrace, warn=lambda m: print(f"demtrace report: {m}", file=sys.stderr),
                    peer_specs=peer_specs)
    finally:
        trace.close()
    try:
        outfile.write(output, text.encode("utf-8"), "the report")
    except outfile.OutFileError as err:
        raise TraceError(str(err)) from None
    return len(text)
