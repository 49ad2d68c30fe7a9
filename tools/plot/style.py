"""The look of every figure: size, fonts, palette, saving, and plain tick labels on log axes."""

import math
import os
import textwrap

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


def write_atomic(path, write):
    """Calls write(f) on a temporary file beside `path`, fsyncs it and renames it into place (then
    syncs the folder): a reader sees the old file or the new one, never half of one."""
    tmp = "%s.tmp.%d" % (path, os.getpid())
    try:
        with open(tmp, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    fd = os.open(os.path.dirname(path) or ".", os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def suptitle(fig, text, width=125):
    """The figure's title, each line wrapped to `width` characters so it fits the figure."""
    fig.suptitle("\n".join(textwrap.fill(line, width) for line in text.split("\n")))


def save(fig, path):
    fig.tight_layout()
    write_atomic(path, lambda f: fig.savefig(f, dpi=DPI, format="png"))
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
