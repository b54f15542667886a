"""The scaling study (spec: scenes.md, "Scaling"): minutes of computation
per second of simulated time, and the same per 1000 particles, against the
particle count, on log axes. Reads the study's CSV, columns particles,
minutes_per_sim_second, minutes_per_sim_second_per_1000 (one row per
scale), as scripts/bench/scaling.py writes it."""
from . import plot
from .csvfile import read_columns

COLUMNS = ("particles", "minutes_per_sim_second", "minutes_per_sim_second_per_1000")


def draw(csv_path):
    c = read_columns(csv_path, COLUMNS)
    order = sorted(range(len(c["particles"])), key=lambda k: c["particles"][k])
    n = [c["particles"][k] for k in order]
    fig, ((total, per),) = plot.figure(1, 2, 9, 3.8)
    total.loglog(n, [c["minutes_per_sim_second"][k] for k in order], "o-")
    per.semilogx(n, [c["minutes_per_sim_second_per_1000"][k] for k in order], "o-", color="tab:orange")
    total.set(title="cost per simulated second", xlabel="particles", ylabel="minutes per simulated second")
    per.set(title="the same per 1000 particles", xlabel="particles",
            ylabel="minutes per simulated s per 1000 particles")
    per.set_ylim(bottom=0)
    for ax in (total, per):
        ax.grid(alpha=0.3, which="both")
    return fig
