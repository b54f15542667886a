"""Any KPI time series that no other figure family draws (the draw-down's
kinetic energy, contact count, ...): one panel per series, one curve per
run."""
from . import plot

MAX_PANELS = 6


def draw(trace, runs, names):
    names = names[:MAX_PANELS]
    cols = min(len(names), 3)
    rows = (len(names) + cols - 1) // cols
    fig, axes = plot.figure(rows, cols, 3.2 * cols + 0.6, 2.6 * rows + 0.4)
    for k, ax in enumerate(axes.flat):
        if k >= len(names):
            ax.set_visible(False)
            continue
        for run, colour in zip(runs, plot.colours(len(runs))):
            times, values = trace.series(run.id, names[k])
            if times:
                ax.plot(times, values, color=colour, lw=1.0, label=run.label)
        ax.set(title=names[k], xlabel="time (s)")
        ax.title.set_fontsize(9)
        ax.grid(alpha=0.3)
    if len(runs) > 1:
        axes.flat[0].legend(fontsize=7)
    return fig
