"""The look of every figure: size, fonts, palette, saving, and plain tick labels on log axes."""

import math
import os
import sys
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


class Savers:
    """Figures rendered by several processes: fork() starts copies of this one after the inputs
    are read; every process draws every figure (cheap) but lays out and renders (most of a
    figure's time) only every width-th, so the figures of `tools/run` take about half the time
    on 2 cores. Agg holds no threads, so the fork is safe; the bytes of each PNG are those of a
    single process."""

    def __init__(self):
        self.width, self.index, self.count = 1, 0, 0
        self.children = []  # (pid, read end of its pipe)
        self.failed = []    # in a child: "path: error" of its figures that could not be drawn
        self.pipe = None

    def fork(self, width):
        """Starts width - 1 children; True in a child (which then reports with finish_child)."""
        for i in range(1, width):
            r, w = os.pipe()
            pid = os.fork()
            if pid == 0:
                os.close(r)
                for _, other in self.children:
                    os.close(other)
                self.width, self.index, self.pipe, self.children = width, i, w, []
                sys.stderr = open(os.devnull, "w")  # the parent prints every warning once
                return True
            os.close(w)
            self.children.append((pid, r))
        self.width = width
        return False

    def save(self, fig, path):
        mine = self.count % self.width == self.index
        self.count += 1
        try:
            if mine:
                fig.tight_layout()
                write_atomic(path, lambda f: fig.savefig(f, dpi=DPI, format="png"))
        except Exception as exc:
            if self.pipe is None:
                raise
            self.failed.append("%s: %s: %s" % (path, type(exc).__name__, exc))
        finally:
            plt.close(fig)
        return path

    def finish_child(self):
        os.write(self.pipe, "\n".join(self.failed).encode())
        os._exit(0)

    def wait(self):
        """In the parent: waits for the children; returns "path: error" of every figure they
        could not draw."""
        failed = []
        for pid, r in self.children:
            with os.fdopen(r, "rb") as f:
                failed += [line for line in f.read().decode().split("\n") if line]
            _, status = os.waitpid(pid, 0)
            if status != 0:
                failed.append("figure worker %d: exit code %d" % (pid, os.waitstatus_to_exitcode(status)))
        self.children = []
        return failed


SAVERS = Savers()


def save(fig, path):
    return SAVERS.save(fig, path)


def plain_log_ticks(ax, lo, hi, axis="x"):
    """Plain-number tick labels on a log axis that spans less than about two decades."""
    if not (lo > 0 and hi > lo) or math.log10(hi / lo) > 2:
        return
    a = ax.xaxis if axis == "x" else ax.yaxis
    a.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    a.set_major_formatter(ticker.FuncFormatter(lambda v, _: "%g" % v))
    a.set_minor_formatter(ticker.NullFormatter())
