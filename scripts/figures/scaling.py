"""The scaling study (docs/scenes.md, "Scaling"): minutes of computation
per second of simulated time, and the same per 1000 particles, against the
particle count, on log axes. Reads the study's CSV, columns particles,
minutes_per_sim_second, minutes_per_sim_second_per_1000 (one row per
scale), as scripts/bench/scaling.py writes it."""
from . import plot
from .csvfile import read_columns

COLUMNS = ("particles", "minutes_per_sim_second", "minutes_per_sim_second_per_1000")


# The source's figures (per simulated second at dt = 2e-5 s): (label, particles, minutes).
SOURCE = (("commercial CPU code, 14k", 14000, 3.6), ("commercial CPU code, 430k", 430000, 172.0),
          ("GPU engine, 430k", 430000, 15.4))


def draw(csv_path):
    c = read_columns(csv_path, COLUMNS)
    # one line per thread count when the study has several (scripts/bench/scaling.py)
    threads = c.get("threads") or [1.0] * len(c["particles"])
    fig, ((total, per),) = plot.figure(1, 2, 9, 3.8)
    for t in sorted(set(threads)):
        rows = sorted((k for k in range(len(threads)) if threads[k] == t), key=lambda k: c["particles"][k])
        n = [c["particles"][k] for k in rows]
        label = f"demtrace, {int(t)} thread{'s' if t != 1 else ''}"
        total.loglog(n, [c["minutes_per_sim_second"][k] for k in rows], "o-", label=label)
        per.semilogx(n, [c["minutes_per_sim_second_per_1000"][k] for k in rows], "o-", label=label)
    for label, n, minutes in SOURCE:
        marker = "s" if label.startswith("commercial") else "^"
        total.loglog([n], [minutes], marker, color="black", label=f"source: {label}")
        per.semilogx([n], [minutes / (n / 1000.0)], marker, color="black")
    per.axhspan(0.25, 0.46, color="grey", alpha=0.2, label="source: CPU codes, 0.25-0.46")
    total.set(title="cost per simulated second", xlabel="particles", ylabel="minutes per simulated second")
    per.set(title="the same per 1000 particles", xlabel="particles",
            ylabel="minutes per simulated s per 1000 particles")
    per.set_ylim(bottom=0)
    for ax in (total, per):
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    return fig
