"""Scene C (a sphere on a 10 degree slope): the angular velocity and the
rolling torque against time, one colour per mu_r, with the rigid-body
solution dashed (docs/scenes.md, C).

After the tilt at t_tilt the gravity has a tangential part g_t besides the
normal g_n. Rolling without slip, while mu_r < g_t / g_n:
    d omega / dt = (5/7) (g_t - mu_r g_n) / R,   rolling torque mu_r R m g_n;
otherwise the sphere stays at rest and the rolling torque balances the
friction's, R m g_t. Every constant comes from the run's scene text. A peer
code's imported series (peerseries.py) adds its |omega| dotted; a dump
carries no rolling torque. Since a peer that agrees lies on the run's line
and the rigid body's, a third panel then draws the difference, peer minus
the run it is nearest to, at the samples both have."""
import math

from . import plot
from .tracedb import TraceError, require_runs

OMEGA, TORQUE = "particle[0].omega_deg", "contact.rolling_torque"


def applies(trace, run):
    return {OMEGA, TORQUE} <= set(trace.series_names(run.id))


def constants(run):
    """(R m, g_n, g_t, t_tilt, mu_r, R) of a scene-C run, from its scene."""
    s = run.scene
    try:
        first, tilted = s["gravity"][0], s["gravity"][-1]
        particle = s["particles"][0]
        material = s["materials"][particle["material"]]
        radius = particle["radius"]
        mass = material["density"] * 4.0 / 3.0 * math.pi * radius ** 3
        g_n = -first["g"][2]
        g_t = math.hypot(tilted["g"][0], tilted["g"][1])
        mu_r = s["interactions"][0].get("rolling_friction", 0.0)
        return radius * mass, g_n, g_t, tilted["from"], mu_r, radius
    except (KeyError, IndexError, TypeError) as e:
        raise TraceError(f"run {run.id}: the scene text lacks {e} needed for the rigid-body line; "
                         "expected scene C (a gravity change, one particle, one interaction)")


def analytical(run, times):
    """(omega in deg/s, rolling torque in N m) of the rigid body at `times`."""
    r_m, g_n, g_t, t_tilt, mu_r, radius = constants(run)
    rolls = mu_r < g_t / g_n
    alpha = 5.0 / 7.0 * (g_t - mu_r * g_n) / radius if rolls else 0.0  # rad/s^2
    torque = r_m * (mu_r * g_n if rolls else g_t)
    omega = [math.degrees(alpha * (t - t_tilt)) if t > t_tilt else 0.0 for t in times]
    return omega, [torque if t > t_tilt else 0.0 for t in times]


RIGID = {"color": "0.45", "lw": 0.9, "ls": "--"}  # the rigid-body lines: grey, apart from a black peer


def nearest_run(peer, curves):
    """The run whose |omega| the peer's is nearest to (mean |difference| at
    the steps both sampled), and the differences (times, peer - run)."""
    best = None
    theirs = {round(t / peer.time_step): w for t, w in zip(peer.times, peer.series[OMEGA])}
    for run, (times, omega) in curves.items():
        both = []
        for t, w in zip(times, omega):
            step = round(t / peer.time_step)
            if step in theirs:
                both.append((t, theirs[step] - w))
        if both:
            score = sum(abs(d) for _, d in both) / len(both)
            if best is None or score < best[0]:
                best = (score, run, [t for t, _ in both], [d for _, d in both])
    return (best[1], best[2], best[3]) if best else (None, [], [])


def draw(trace, runs=None, peers=()):
    runs = require_runs(trace, [r for r in (runs or trace.runs()) if applies(trace, r)],
                        f"no run with the {OMEGA} and {TORQUE} series; expected a trace of scene C")
    fig, axes = plot.figure(1, 3 if peers else 2, 13 if peers else 10, 4.2)
    w_ax, m_ax = axes[0][0], axes[0][1]
    curves = {}
    for run, colour in zip(runs, plot.colours(len(runs))):
        times, omega = trace.series(run.id, OMEGA)
        _, torque = trace.series(run.id, TORQUE)
        curves[run] = (times, omega)
        exact_omega, exact_torque = analytical(run, times)
        mu_r = constants(run)[4]
        w_ax.plot(times, omega, color=colour, lw=2.2, alpha=0.6, label=f"{run.label} (μ_r = {mu_r:g})")
        w_ax.plot(times, exact_omega, **RIGID)
        m_ax.plot(times, [1e6 * m for m in torque], color=colour, lw=2.2, alpha=0.6, label=run.label)
        m_ax.plot(times, [1e6 * m for m in exact_torque], **RIGID)
    w_ax.plot([], [], label="rigid body", **RIGID)
    for peer, colour in zip(peers, plot.PEER_COLOURS):
        w_ax.plot(peer.times, peer.series[OMEGA], color=colour, label=peer.label, **plot.PEER_STYLE)
    t_tilt = constants(runs[0])[3]
    w_ax.set(title=f"{runs[0].scene_name}: angular velocity (dashed: rigid body)", xlabel="time (s)",
             ylabel="|ω| (deg/s)")
    m_ax.set(title="rolling torque (dashed: rigid body)", xlabel="time (s)", ylabel="torque (µN m)")
    shown = [w_ax, m_ax]
    if peers:
        d_ax = axes[0][2]
        for peer, colour in zip(peers, plot.PEER_COLOURS):
            run, times, difference = nearest_run(peer, curves)
            if run is not None:
                d_ax.plot(times, difference, color=colour, lw=1.2, label=f"{peer.label} − {run.label}")
        d_ax.axhline(0.0, color="0.45", lw=0.6)
        d_ax.set(title="peer − run: |ω| difference", xlabel="time (s)", ylabel="Δ|ω| (deg/s)")
        d_ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
        d_ax.legend(fontsize=8, loc="upper right")
        shown.append(d_ax)
    for ax in shown:
        ax.axvline(t_tilt, color="grey", lw=0.6)
        ax.grid(alpha=0.3)
    w_ax.legend(fontsize=8)
    return fig
