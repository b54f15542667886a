"""What every figure shares: the Agg backend, the size of a saved PNG."""
import io

import matplotlib
from PIL import Image

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

from . import outfile  # noqa: E402

DPI = 100  # small PNGs for the docs: a 9 x 6 in figure is 900 x 600 px


def figure(rows, cols, width=9.0, height=6.0):
    fig, axes = plt.subplots(rows, cols, figsize=(width, height), squeeze=False, layout="constrained")
    return fig, axes


def png_bytes(fig):
    """The figure as a PNG of at most 128 colours: a line plot loses nothing
    visible and its file is a third of the full-colour one (~40 KB)."""
    raw = io.BytesIO()
    fig.savefig(raw, dpi=DPI, format="png")
    plt.close(fig)
    raw.seek(0)
    image = Image.open(raw).convert("RGB").quantize(colors=128, method=Image.Quantize.MEDIANCUT)
    out = io.BytesIO()
    image.save(out, format="png", optimize=True)
    return out.getvalue()


def save(fig, path):
    outfile.write(path, png_bytes(fig), "the figure")


def colours(count):
    cmap = plt.get_cmap("viridis" if count > 10 else "tab10")
    return [cmap(k / max(count - 1, 1)) if count > 10 else cmap(k) for k in range(count)]


# A peer code's curves (peerseries.py): dotted, in colours the runs' palette
# gives last, so they stand apart from the runs beside them.
PEER_COLOURS = ["black", "#d62728", "#8c564b"]
PEER_STYLE = {"ls": ":", "lw": 1.6}
