"""The look of every figure: size, fonts, palette, saving, and plain tick labels on log axes."""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the figure modules take plt from here)
from matplotlib import ticker  # noqa: E402

FIGSIZE = (16, 10)
DPI = 100
RC = {
    "font.size": 14,
    "axes.titlesize": 15,
    "axes.labelsize": 14,
    "xtick.labelsize": 13,
    "ytick.labelsize": 13,
    "legend.fontsize": 12,
    "figure.titlesize": 17,
    "axes.grid": True,
    "grid.alpha": 0.3,
}
PALETTE = matplotlib.rcParamsDefault["axes.prop_cycle"].by_key()["color"]


def context():
    """The figure settings, in force only inside a `with` block (nothing changes at import)."""
    return matplotlib.rc_context(RC)


def colour(i):
    return PALETTE[i % len(PALETTE)]


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def plain_log_ticks(ax, lo, hi, axis="x"):
    """Plain-number tick labels on a log axis that spans less than about two decades."""
    if not (lo > 0 and hi > lo) or math.log10(hi / lo) > 2:
        return
    a = ax.xaxis if axis == "x" else ax.yaxis
    a.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    a.set_major_formatter(ticker.FuncFormatter(lambda v, _: "%g" % v))
    a.set_minor_formatter(ticker.NullFormatter())
