"""Scene D (the draw-down): a side view of the final state, the slice of the
depth that the angle of repose images (docs/measurements.md), with the binary
grid images, the window of interest, the edge points, the fitted lines and
the angles written on it.

The positions are the run's last snapshot, exported by `demtrace export`
(the one code that reads snapshots); the images, windows, edges and fits are
the details the run stored with its angle-of-repose KPIs (kpi_final)."""
import csv
import math
import os
import subprocess
import tempfile

from matplotlib.collections import EllipseCollection
import numpy as np

from . import plot
from .csvfile import column_name
from .tracedb import TraceError, require_runs

ANGLES = ("top", "bottom")
# RGBA of the image's cells: heap, detached, edge point; empty is clear
CELL_COLOURS = {"#": (0.12, 0.47, 0.71, 0.35), "o": (1.0, 0.5, 0.05, 0.5), "E": (0.84, 0.15, 0.16, 0.8)}


def applies(trace, run):
    return "drawdown" in run.scene


def demtrace_binary(given=None):
    """--demtrace, else $DEMTRACE, else the build folder beside the scripts."""
    if given:
        return given
    if os.environ.get("DEMTRACE"):
        return os.environ["DEMTRACE"]
    return os.path.join(os.path.dirname(__file__), "..", "..", "build", "src", "cli", "demtrace")


def final_state(trace, run, demtrace):
    """(step, {column: numpy array}) of the run's last snapshot."""
    step = trace.last_snapshot_step(run.id)
    if step is None:
        raise TraceError(f"{trace.path}: run {run.id} has no snapshot; a side view needs the final state")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "state.csv")
        command = [demtrace, "export", trace.path, "--run", str(run.id), "--step", str(step), "--output", out]
        try:
            proc = subprocess.run(command, capture_output=True, text=True)
        except OSError as e:
            raise TraceError(f"{demtrace}: cannot run it ({e.strerror}); build demtrace or pass --demtrace BINARY")
        if proc.returncode != 0:
            raise TraceError(proc.stderr.strip() or f"{' '.join(command)} exited {proc.returncode}")
        with open(out, newline="") as f:
            rows = [{column_name(k): v for k, v in r.items()} for r in csv.DictReader(f)]
    return step, {key: np.array([float(r[key]) for r in rows]) for key in ("x", "y", "z", "radius")}


def draw_side(ax, details, width):
    """One side's image, window, edge points and fit; returns the fit's angle."""
    image = details["image_top_row_first"]
    rgba = np.array([[CELL_COLOURS.get(c, (0, 0, 0, 0)) for c in row] for row in image])
    x0, x1 = details["region_x"]
    if details["side"] == "right":  # imaged mirrored: column 0 at the right wall
        rgba, (x0, x1) = rgba[:, ::-1], (width - x1, width - x0)
    z0, z1 = details["region_z"]
    ax.imshow(rgba, extent=(x0, x1, z0, z1), origin="upper", interpolation="nearest", zorder=2)
    ax.add_patch(plot.plt.Rectangle((x0, z0), x1 - x0, z1 - z0, fill=False, lw=0.6, color="grey", zorder=3))
    lo, hi = details["window_z_low"], details["window_z_high"]
    ax.hlines([lo, hi], x0, x1, colors="purple", linestyles=":", lw=1.0, zorder=4)
    points = np.array(details["edge_points"]).reshape(-1, 2)
    if len(points):
        ax.plot(points[:, 0], points[:, 1], "o", ms=2.5, color="red", zorder=5)
    slope, intercept = details.get("slope"), details.get("intercept")
    angle = details.get("angle_deg")
    if slope and angle is not None and math.isfinite(angle):
        zs = np.array([lo, hi])
        xs = (zs - intercept) / slope
        ax.plot(xs, zs, color="black", lw=1.4, zorder=6)
        ax.text(xs.mean(), hi + 0.012, f"{details['name']} {details['side']}\n{angle:.1f}°", ha="center",
                va="bottom", fontsize=8, zorder=7, bbox={"fc": "white", "ec": "none", "alpha": 0.7, "pad": 1})


def side_details(finals):
    """The stored details of each angle and side, with their regions."""
    out = []
    for angle in ANGLES:
        entry = finals.get(f"angle_of_repose.{angle}.mean")
        if not entry or not entry[1]:
            continue
        d = entry[1]
        p = d["parameters"]
        for side in ("left", "right"):
            if side in d:
                out.append(dict(d[side], name=angle, side=side,
                                **{f"region_{a}": (p["region_min"][k], p["region_max"][k])
                                   for k, a in enumerate("xyz")}))
    return out


def draw_run(ax, trace, run, demtrace):
    geometry = run.scene["drawdown"]
    width, height, floor = geometry["width"], geometry["height"], geometry["floor_z"]
    step, state = final_state(trace, run, demtrace)
    finals = trace.finals(run.id)
    sides = side_details(finals)
    # the imaged slice: the angles' region in y, else the middle quarter of
    # the depth, as the measurement would take it
    y0, y1 = sides[0]["region_y"] if sides else (0.375 * geometry["depth"], 0.625 * geometry["depth"])
    inside = (state["y"] + state["radius"] > y0) & (state["y"] - state["radius"] < y1)
    offsets = np.column_stack([state["x"][inside], state["z"][inside]])
    diameters = 2 * state["radius"][inside]
    ax.add_collection(EllipseCollection(diameters, diameters, np.zeros(len(diameters)), units="xy",
                                        offsets=offsets, offset_transform=ax.transData, facecolors="#bbbbbb",
                                        edgecolors="#777777", linewidths=0.2, zorder=1))
    time = step * run.time_step  # s
    # the slides at that time: closed until t_open, fully open after open_duration
    opened = min(max((time - geometry["t_open"]) / geometry["open_duration"], 0.0), 1.0)
    half_gap = opened * geometry["opening"] / 2
    ax.plot([0, width / 2 - half_gap], [floor, floor], color="black", lw=2)
    ax.plot([width / 2 + half_gap, width], [floor, floor], color="black", lw=2)
    ax.plot([0, 0, width, width], [height, 0, 0, height], color="black", lw=2)
    for d in sides:
        draw_side(ax, d, width)
    top = max(state["z"].max() + 0.05, floor + 0.25) if len(state["z"]) else height
    ax.set_xlim(-0.01, width + 0.01)
    ax.set_ylim(-0.01, min(top, height + 0.01))
    ax.set_aspect("equal")
    mean = [f"{a} {finals[f'angle_of_repose.{a}.mean'][0]:.1f}°" for a in ANGLES
            if f"angle_of_repose.{a}.mean" in finals]
    ax.set_title(f"{run.scene_name}{' / ' + run.case_name if run.case_name else ''} (run {run.id}): step {step} "
                 f"(t = {time:g} s), slice y {y0:.3f}–{y1:.3f} m\n"
                 + ("mean angles " + ", ".join(mean) if mean else "no angle of repose in this trace"),
                 fontsize=9)
    ax.set(xlabel="x (m)", ylabel="z (m)")


def draw(trace, runs=None, demtrace=None):
    runs = require_runs(trace, [r for r in (runs or trace.runs()) if applies(trace, r)],
                        "no draw-down run (a scene with \"drawdown\"); expected a trace of scene D")
    run = runs[0]  # of an audit's runs, the reference
    width, height = run.scene["drawdown"]["width"], run.scene["drawdown"]["height"]  # m
    fig, ((ax,),) = plot.figure(1, 1, 6.5, 6.5 * min(height, 0.8) / width * 0.62 + 1)
    draw_run(ax, trace, run, demtrace_binary(demtrace))
    return fig
