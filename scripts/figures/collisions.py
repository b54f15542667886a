"""Scenes A and B (two spheres colliding): the normal force, elastic and
total, against time and against the overlap ratio delta/R; the overlap and
the velocities against time. One colour per case (the levels of the scene);
the time axis is cut to the contacts, with a margin. A peer code's imported
series (peerseries.py) is drawn dotted beside them: its total normal force
(a dump has no elastic part), overlap and velocities."""
from . import plot
from .tracedb import require_runs

ELASTIC, TOTAL = "contact.normal_elastic_force", "contact.normal_force"
OVERLAP = "contact.overlap_ratio"


def applies(trace, run):
    names = set(trace.series_names(run.id))
    return {ELASTIC, TOTAL, OVERLAP} <= names


def contact_window(curves):
    """[t0, t1] around every sample with a positive overlap, with a 15 % margin."""
    touching = [t for times, ratio in curves for t, r in zip(times, ratio) if r > 0]
    if not touching:
        every = [t for times, _ in curves for t in times]
        return min(every), max(every)
    t0, t1 = min(touching), max(touching)
    end = max(t for times, _ in curves for t in times)
    margin = 0.15 * (t1 - t0 or 1e-3)
    return max(t0 - margin, 0.0), min(t1 + margin, end)


def velocity_names(names):
    return sorted(n for n in names if n.startswith("particle[") and n.rsplit(".", 1)[1] in ("vx", "vy", "vz"))


def clip(series, t0, t1):
    """The samples with t0 <= time <= t1 (smaller PNGs, same picture)."""
    times, values = series
    kept = [(t, v) for t, v in zip(times, values) if t0 <= t <= t1]
    return [t for t, _ in kept], [v for _, v in kept]


def draw(trace, runs=None, cases=None, peers=()):
    """cases: only the runs whose case name starts with this prefix; peers:
    PeerSeries to draw beside them."""
    runs = [r for r in (runs or trace.runs()) if not cases or r.case_name.startswith(cases)]
    runs = require_runs(trace, [r for r in runs if applies(trace, r)],
                        "no run with the contact.normal_force, normal_elastic_force and overlap_ratio series; "
                        "expected a trace of scene A or B")
    fig, axes = plot.figure(2, 2, 9, 6.5)
    (f_t, f_d), (d_t, v_t) = axes
    data = {r.id: {n: trace.series(r.id, n) for n in trace.series_names(r.id)} for r in runs}
    t0, t1 = contact_window([data[r.id][OVERLAP] for r in runs])
    data = {run: {n: clip(s, t0, t1) for n, s in series.items()} for run, series in data.items()}
    for run, colour in zip(runs, plot.colours(len(runs))):
        s = data[run.id]
        (times, elastic), (_, total), (_, ratio) = s[ELASTIC], s[TOTAL], s[OVERLAP]
        ms = [1e3 * t for t in times]
        f_t.plot(ms, elastic, color=colour, lw=1.2, label=run.label)
        f_t.plot(ms, total, color=colour, lw=0.9, ls="--")
        f_d.plot(ratio, elastic, color=colour, lw=1.2)
        f_d.plot(ratio, total, color=colour, lw=0.9, ls="--")
        d_t.plot(ms, ratio, color=colour, lw=1.2)
        for name, style in zip(velocity_names(s), ["-", "--", ":", "-."]):
            v_t.plot(ms, s[name][1], color=colour, lw=1.0, ls=style)
    for peer, colour in zip(peers, plot.PEER_COLOURS):
        s = {n: clip((peer.times, v), t0, t1) for n, v in peer.series.items()}
        (times, total), (_, ratio) = s[TOTAL], s[OVERLAP]
        ms = [1e3 * t for t in times]
        f_t.plot(ms, total, color=colour, label=f"{peer.label} (total)", **plot.PEER_STYLE)
        f_d.plot(ratio, total, color=colour, **plot.PEER_STYLE)
        d_t.plot(ms, ratio, color=colour, **plot.PEER_STYLE)
        for name in velocity_names(data[runs[0].id]):  # the components the runs' probes hold
            if name in s:
                v_t.plot(ms, s[name][1], color=colour, **plot.PEER_STYLE)
    scene = runs[0].scene_name
    f_t.set(title=f"{scene}: normal force (solid elastic, dashed total)", xlabel="time (ms)", ylabel="force (N)")
    f_d.set(title="normal force against overlap", xlabel="overlap ratio δ/R", ylabel="force (N)")
    d_t.set(title="overlap", xlabel="time (ms)", ylabel="overlap ratio δ/R")
    for name, style in zip(velocity_names(data[runs[0].id]), ["-", "--", ":", "-."]):
        v_t.plot([], [], color="black", lw=1.0, ls=style, label=name)
    v_t.legend(fontsize=7)
    v_t.set(title="velocity", xlabel="time (ms)", ylabel="velocity (m/s)")
    for ax in (f_t, f_d, d_t, v_t):
        ax.grid(alpha=0.3)
    f_t.legend(fontsize=7)
    return fig
