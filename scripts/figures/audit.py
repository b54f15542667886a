"""demtrace audit traces: the spread of every final KPI over the runs, per
mode (det, nondet) and thread count. Each run's value is drawn as its
relative difference from run 1 (the reference of the audit's report), one
row per KPI: the deterministic runs sit on 0 exactly, the non-deterministic
ones scatter by what thread scheduling does to the result."""
import math

from . import plot
from .tracedb import TraceError, require_runs


def spread(trace, runs):
    """{kpi: [(run, relative difference from run 1)]} for KPIs with a finite,
    non-zero reference value."""
    reference = trace.finals(runs[0].id)
    out = {}
    for run in runs:
        for name, (value, _) in trace.finals(run.id).items():
            ref = reference.get(name, (math.nan, None))[0]
            if math.isfinite(ref) and ref != 0 and math.isfinite(value):
                out.setdefault(name, []).append((run, (value - ref) / abs(ref)))
    return out


def draw(trace, runs=None):
    runs = require_runs(trace, runs or trace.runs(), "no runs; expected a trace written by demtrace audit")
    if len(runs) < 2:
        raise TraceError(f"{trace.path}: one run only; an audit figure compares runs "
                         "(expected a trace written by demtrace audit)")
    data = spread(trace, runs)
    groups = sorted({(r.mode, r.threads) for r in runs})
    colour = dict(zip(groups, plot.colours(len(groups))))
    names = list(data)
    fig, ((ax,),) = plot.figure(1, 1, 9, 0.32 * len(names) + 1.6)
    offsets = {g: (k - (len(groups) - 1) / 2) * 0.15 for k, g in enumerate(groups)}
    for row, name in enumerate(names):
        for run, rel in data[name]:
            g = (run.mode, run.threads)
            ax.plot(100 * rel, row + offsets[g], "o", ms=4, color=colour[g], alpha=0.8)
    for g in groups:
        ax.plot([], [], "o", color=colour[g], label=f"{g[0]}, {g[1]} thread{'s' if g[1] > 1 else ''}")
    ax.set_yticks(range(len(names)), names, fontsize=8)
    ax.invert_yaxis()
    ax.axvline(0, color="grey", lw=0.6)
    ax.grid(alpha=0.3, axis="x")
    ax.set(xlabel=f"difference from run 1 ({runs[0].mode}, {runs[0].threads} thread) in %",
           title=f"{runs[0].scene_name}: final KPIs of {len(runs)} runs by mode and thread count")
    ax.legend(fontsize=8, loc="lower right")
    return fig
