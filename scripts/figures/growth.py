"""bisect in tolerance mode: how the difference between two runs grows.
Reads the file of `demtrace bisect A.db B.db --tol X --series FILE.csv`
(docs/bisect.md): step_a,step_b,time_s,position_NORM_m,
velocity_NORM_m_per_s, and draws both norms against time on a log axis, with
the tolerance when given."""
from . import plot
from .csvfile import CsvError, read_columns


def norm_columns(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    position = [c for c in header if c.startswith("position_") and c.endswith("_m")]
    velocity = [c for c in header if c.startswith("velocity_") and c.endswith("_m_per_s")]
    if not position or not velocity:
        raise CsvError(f"{path}:1: expected bisect's series header step_a,step_b,time_s,position_NORM_m,"
                       "velocity_NORM_m_per_s")
    return position[0], velocity[0]


def draw(csv_path, tolerance=None):
    position, velocity = norm_columns(csv_path)
    c = read_columns(csv_path, ("time_s", position, velocity))
    fig, ((ax,),) = plot.figure(1, 1, 8, 4)
    norm = position.split("_")[1]
    # an exact zero (the runs agree) has no place on a log axis: a gap
    def gap(v):
        return v if v > 0 else float("nan")

    ax.semilogy(c["time_s"], [gap(v) for v in c[position]], lw=1.2, label=f"position, {norm} (m)")
    ax.semilogy(c["time_s"], [gap(v) for v in c[velocity]], lw=1.0, label=f"velocity, {norm} (m/s)")
    if tolerance:
        ax.axhline(tolerance, color="red", ls="--", lw=0.8, label=f"tolerance {tolerance:g} m")
    ax.set(title="growth of the difference between the two runs (gaps: equal)", xlabel="time (s)",
           ylabel="difference")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return fig
