#!/usr/bin/python3
"""Figures and a report for sltune output folders.

Usage: /usr/bin/python3 tools/plot.py DIR

DIR may hold, in any combination:
  - simulation folders (DIR itself or any subfolder with summary.json and <case>.csv, from
    `sltune simulate`); the folder name is the gain set's label ("paper", "tuned", ...);
  - DIR/tune/report.json and DIR/tune/condition21_slice.csv (from `sltune tune`);
  - DIR/compare/compare.json and compare.md (from `sltune compare`).

It writes PNG figures (1600x1000 px) under DIR/figures/ and DIR/report.md plus a self-contained
DIR/report.html (images embedded as base64). A part whose input is missing is skipped. Exit codes:
0 success, 1 some part could not be drawn from a malformed input (the rest is still written),
2 nothing to plot (or DIR is not a folder).

Only matplotlib (Agg backend), numpy and the standard library are used.
"""

import base64
import csv
import html
import json
import math
import os
import re
import sys
import traceback

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import colors as mcolors  # noqa: E402
from matplotlib import ticker  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

FIGSIZE = (16, 10)
DPI = 100
KINDS = ("q", "gains", "dhat", "u")
DESIGN_KEYS = ("k1d", "k2d", "alpha1", "alpha2", "alpha_d", "k1_0", "k2_0")
LINEAR_NAMES = {"x", "y", "z"}
GREEK = {"theta", "phi", "psi", "alpha", "beta", "gamma", "varphi", "omega"}
PAPER_CASES = ("case_I", "case_II", "case_III")
PAPER_FIRST_FIGURE = {"q": 2, "gains": 3, "dhat": 4, "u": 5}

plt.rcParams.update({
    "font.size": 14,
    "axes.titlesize": 15,
    "axes.labelsize": 14,
    "xtick.labelsize": 13,
    "ytick.labelsize": 13,
    "legend.fontsize": 12,
    "figure.titlesize": 17,
    "axes.grid": True,
    "grid.alpha": 0.3,
})
PALETTE = plt.rcParams["axes.prop_cycle"].by_key()["color"]

FAILURES = []  # parts that raised on malformed input


# ----------------------------------------------------------------------------------------------
# small helpers


def warn(msg):
    print("plot.py: " + msg, file=sys.stderr)


def guarded(what, fn, *args, **kwargs):
    """Run one part; on an error print it, remember the failure and go on."""
    try:
        return fn(*args, **kwargs)
    except Exception as exc:  # malformed input must not stop the other parts
        warn("could not draw %s: %s: %s" % (what, type(exc).__name__, exc))
        if os.environ.get("PLOT_DEBUG"):
            traceback.print_exc()
        FAILURES.append(what)
        return None


def load_json(path):
    if not os.path.isfile(path):
        return None
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as exc:
        warn("cannot read %s: %s" % (path, exc))
        FAILURES.append(path)
        return None


def num(v):
    """A JSON number (or null) as a float; None and non-numbers become nan."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def fmt(v, digits=4):
    """A number for a table cell; '–' when missing or not finite."""
    if v is None or isinstance(v, bool):
        return "–" if v is None else ("yes" if v else "no")
    if isinstance(v, str):
        return v
    if not math.isfinite(v):
        return "–" if math.isnan(v) else ("∞" if v > 0 else "−∞")
    return "%.*g" % (digits, v)


def safe_name(s):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", str(s)).strip("_") or "set"


def plural(n, word):
    return "%s %s%s" % (n, word, "" if n == 1 else "s")


def plain_log_ticks(ax, lo, hi, axis="x"):
    """Plain-number tick labels on a log axis that spans less than about two decades."""
    if not (lo > 0 and hi > lo) or math.log10(hi / lo) > 2:
        return
    a = ax.xaxis if axis == "x" else ax.yaxis
    a.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    a.set_major_formatter(ticker.FuncFormatter(lambda v, _: "%g" % v))
    a.set_minor_formatter(ticker.NullFormatter())


def margin21(g):
    """Condition (21) margin (k2+ad)(k1+ad k2d) - k1d ad at the initial gains k1_0, k2_0."""
    ad = num(g.get("alpha_d"))
    return (num(g.get("k2_0")) + ad) * (num(g.get("k1_0")) + ad * num(g.get("k2d"))) \
        - num(g.get("k1d")) * ad


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


# ----------------------------------------------------------------------------------------------
# coordinates: names, units and labels


class Coord:
    """One generalised coordinate: whether it is an angle, and its axis labels."""

    def __init__(self, name, angular, n_angular):
        self.name = name
        self.angular = angular
        self.tex = self._tex(name)
        self.scale = 180.0 / math.pi if angular else 1.0
        self.q_unit = "deg" if angular else "m"
        self.q_label = "$%s$ [%s]" % (self.tex, self.q_unit)
        ref = self.tex[:-1] + ",d}" if self.tex.endswith("}") else self.tex + "_d"
        self.ref_label = "$%s$ (reference)" % ref
        if angular:
            m = re.search(r"(\d+)$", name)
            sub = m.group(1) if m else ("" if n_angular == 1 else self.tex)
            self.u_label = ("$\\tau_{%s}$ [N m]" % sub) if sub else "$\\tau$ [N m]"
            self.dhat_label = "$\\hat{d}_{%s}$ [rad/s$^2$]" % self.tex
        else:
            self.u_label = "$F_{%s}$ [N]" % self.tex
            self.dhat_label = "$\\hat{d}_{%s}$ [m/s$^2$]" % self.tex

    @staticmethod
    def _tex(name):
        if name in GREEK:
            return "\\" + name
        m = re.fullmatch(r"([A-Za-z]+)(\d+)", name)
        if m:
            return "%s_{%s}" % m.groups()
        return name.replace("_", "\\_")


def make_coords(names, summary=None):
    """Coordinates of a problem. x, y, z are lengths; every other name is an angle, unless
    summary.json gives per-coordinate units ("coordinate_units": {name: "m" | "rad"})."""
    units = (summary or {}).get("coordinate_units")
    if not isinstance(units, dict):
        units = {}

    def angular(n):
        u = units.get(n)
        if isinstance(u, str):
            return u.strip().lower() in ("rad", "deg", "radian", "radians", "angle")
        return n not in LINEAR_NAMES

    flags = [angular(n) for n in names]
    return [Coord(n, a, sum(flags)) for n, a in zip(names, flags)]


def coord_list_text(coords):
    return ", ".join("$%s$" % c.tex for c in coords)


# ----------------------------------------------------------------------------------------------
# inputs


def read_csv(path):
    """A CSV file as {column: numpy array}."""
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [r for r in reader if r]
    data = np.array([[num(v) for v in r] for r in rows], dtype=float).reshape(len(rows), -1)
    if data.shape[1] != len(header):
        raise ValueError("%s: %d columns in the header, %d in the rows"
                         % (path, len(header), data.shape[1]))
    return {h: data[:, i] for i, h in enumerate(header)}


class SimSet:
    """A simulation folder: its label, summary.json and the case CSVs that exist."""

    def __init__(self, label, path, summary):
        self.label = label
        self.path = path
        self.summary = summary
        self.problem = summary.get("problem", "?")
        self.coord_names = list(summary.get("coordinates", []))
        self.coords = make_coords(self.coord_names, summary)
        self.horizon = num(summary.get("horizon"))
        self.cases = []  # (case summary dict, data dict)
        for c in summary.get("cases", []):
            csv_path = os.path.join(path, "%s.csv" % c.get("case"))
            if not os.path.isfile(csv_path):
                warn("%s: no %s.csv" % (path, c.get("case")))
                continue
            data = guarded(csv_path, read_csv, csv_path)
            if data is not None and "t" in data:
                self.cases.append((c, data))
        self.colour = PALETTE[0]

    def case(self, name):
        for c, d in self.cases:
            if c.get("case") == name:
                return c, d
        return None


def find_sim_sets(root):
    """Every folder under root (root included, figures/ excluded) holding summary.json."""
    found = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if d != "figures" and not d.startswith("."))
        if "summary.json" not in filenames:
            continue
        summary = load_json(os.path.join(dirpath, "summary.json"))
        if not isinstance(summary, dict) or not isinstance(summary.get("cases"), list):
            continue
        rel = os.path.relpath(dirpath, root)
        label = os.path.basename(os.path.abspath(dirpath)) if rel == "." else rel.replace(os.sep, "-")
        s = SimSet(label, dirpath, summary)
        if s.cases:
            found.append(s)
    found.sort(key=lambda s: (s.label != "paper", s.label))
    for i, s in enumerate(found):
        s.colour = PALETTE[i % len(PALETTE)]
    return found


def paper_set(sim_sets):
    for s in sim_sets:
        if s.label == "paper":
            return s
    return None


def case_title(case):
    desc = case.get("description")
    return "%s: %s" % (case.get("case"), desc) if desc else str(case.get("case"))


def diverged_text(case):
    if case.get("diverged"):
        tf = case.get("t_fail")
        return "DIVERGED at t = %s s" % fmt(num(tf)) if tf is not None else "DIVERGED"
    return ""


def paper_figure(case_name, coord_names, kind):
    """The number of the paper's figure that a per-case figure reproduces, or None."""
    if case_name in PAPER_CASES and list(coord_names) == ["x", "y", "theta"]:
        return PAPER_FIRST_FIGURE[kind] + 4 * PAPER_CASES.index(case_name)
    return None


# ----------------------------------------------------------------------------------------------
# time-series figures (per set, and overlays of several sets)

KIND_WHAT = {
    "q": "configuration against reference",
    "gains": "learned control gains $k_1$, $k_2$",
    "dhat": "estimated disturbances",
    "u": "control inputs",
}


def series_panels(kind, coords):
    """(CSV column, y label, scale, coordinate or None, symbol) for each subplot of a kind."""
    if kind == "gains":
        return [("k1", "$k_1$ [1/s$^2$]", 1.0, None, "$k_1$"),
                ("k2", "$k_2$ [1/s]", 1.0, None, "$k_2$")]
    prefix = {"q": "q:", "dhat": "dhat:", "u": "u:"}[kind]
    out = []
    for c in coords:
        label = {"q": c.q_label, "dhat": c.dhat_label, "u": c.u_label}[kind]
        out.append((prefix + c.name, label, c.scale if kind == "q" else 1.0, c,
                    label.split(" [")[0]))
    return out


def clip_to_converged(ax, col, scale, runs):
    """With converged and diverged runs overlaid, keep the y range of the converged ones (a
    diverged run then leaves the axes) when the diverged run would dwarf them."""
    ok = [d[col] * scale for _, _, c, d, _ in runs if not c.get("diverged")]
    if not ok or len(ok) == len(runs):
        return
    vals = np.concatenate(ok)
    vals = vals[np.isfinite(vals)]
    if not vals.size:
        return
    lo, hi = float(vals.min()), float(vals.max())
    pad = 0.15 * ((hi - lo) or max(1.0, abs(hi)))
    cur = ax.get_ylim()
    if cur[1] - cur[0] > 3 * (hi - lo + 2 * pad):
        ax.set_ylim(lo - pad, hi + pad)
        ax.text(0.99, 0.03, "y range of the converged run(s); the diverged run leaves the axes",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=11, color="0.3")


def plot_timeseries(kind, runs, coords, title, path):
    """One subplot per coordinate (or per gain); each run is (label, colour, case, data, horizon).
    For kind "q" the reference of the first run is drawn dashed black."""
    panels = series_panels(kind, coords)
    if not all(p[0] in d for p in panels for _, _, _, d, _ in runs):
        warn("%s: the CSV lacks a column for %s; skipped" % (path, kind))
        return None
    fig, axes = plt.subplots(len(panels), 1, figsize=FIGSIZE, sharex=True, squeeze=False)
    axes = axes[:, 0]
    t_end = max([h for *_, h in runs if math.isfinite(h)] or [0.0])
    for ax, (col, ylabel, scale, coord, symbol) in zip(axes, panels):
        for label, colour, case, data, _ in runs:
            text = label if len(runs) > 1 else "%s, gain set '%s'" % (symbol, label)
            ax.plot(data["t"], data[col] * scale, color=colour, lw=2, label=text)
        if kind == "q":
            _, _, _, data, _ = runs[0]
            ref = "ref:" + coord.name
            if ref in data:
                ax.plot(data["t"], data[ref] * scale, "k--", lw=1.6, label=coord.ref_label)
        clip_to_converged(ax, col, scale, runs)
        for label, colour, case, data, _ in runs:
            if case.get("diverged") and case.get("t_fail") is not None:
                ax.axvline(num(case["t_fail"]), color=colour, ls=":", lw=2,
                           label="%s diverged (t = %s s)" % (label, fmt(num(case["t_fail"]))))
        ax.set_ylabel(ylabel)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    if t_end > 0:
        axes[-1].set_xlim(0, t_end)
    axes[-1].set_xlabel("time $t$ [s]")
    fig.suptitle(title)
    return save(fig, path)


def sim_figures(sim_sets, fig_dir):
    """The paper's four figures per set and case. Returns a list of figure records."""
    records = []
    for s in sim_sets:
        for case, data in s.cases:
            name = case.get("case")
            mode = case.get("mode", "")
            div = diverged_text(case)
            runs = [(s.label, s.colour, case, data, s.horizon)]
            for kind in KINDS:
                title = "%s (%s), gain set '%s': %s" % (case_title(case), mode, s.label,
                                                       KIND_WHAT[kind])
                if kind in ("q", "dhat", "u"):
                    title += " (%s)" % coord_list_text(s.coords)
                if div:
                    title += " — " + div
                path = os.path.join(fig_dir, "%s_%s_%s.png" % (safe_name(s.label),
                                                               safe_name(name), kind))
                if guarded(path, plot_timeseries, kind, runs, s.coords, title, path):
                    paper_fig = paper_figure(name, s.coord_names, kind)
                    caption = "Gain set '%s', %s, %s mode: %s." % (
                        s.label, case_title(case), mode, re.sub(r"\$", "", KIND_WHAT[kind]))
                    if div:
                        caption += " " + div + "."
                    if paper_fig:
                        caption += " Cf. the paper's Figure %d." % paper_fig
                    records.append({"path": path, "caption": caption, "group": s.label})
    return records


def overlay_figures(sim_sets, fig_dir):
    """Every set overlaid, per case, for the cases in two or more sets of one problem shape."""
    records = []
    if len(sim_sets) < 2:
        return records
    names = []
    for s in sim_sets:
        for case, _ in s.cases:
            if case.get("case") not in names:
                names.append(case.get("case"))
    for name in names:
        members = [s for s in sim_sets if s.case(name)]
        if not members:
            continue
        base = members[0]
        same = [s for s in members if s.coord_names == base.coord_names]
        if len(same) < len(members):
            warn("overlay of %s: sets with other coordinates left out: %s"
                 % (name, ", ".join(s.label for s in members if s not in same)))
        if len(same) < 2:
            continue
        modes = {s.case(name)[0].get("mode") for s in same}
        runs = []
        for s in same:
            case, data = s.case(name)
            mode = str(case.get("mode"))
            label = s.label if len(modes) == 1 or mode in s.label else "%s (%s)" % (s.label, mode)
            runs.append((label, s.colour, case, data, s.horizon))
        divs = [r[0] for r in runs if r[2].get("diverged")]
        sets_text = ", ".join(r[0] for r in runs)
        mode_text = " (%s)" % next(iter(modes)) if len(modes) == 1 else ""
        for kind in KINDS:
            title = "%s%s: %s — gain sets %s" % (case_title(same[0].case(name)[0]), mode_text,
                                                 KIND_WHAT[kind], sets_text)
            if divs:
                title += " — DIVERGED: " + ", ".join(divs)
            path = os.path.join(fig_dir, "overlay_%s_%s.png" % (safe_name(name), kind))
            if guarded(path, plot_timeseries, kind, runs, base.coords, title, path):
                records.append({"path": path, "group": "overlay",
                                "caption": "%s: %s, gain sets %s overlaid%s." % (
                                    name, re.sub(r"\$", "", KIND_WHAT[kind]), sets_text,
                                    " (reference dashed black)" if kind == "q" else "")})
    return records


# ----------------------------------------------------------------------------------------------
# comparison figures (compare.json)


def split_comparisons(comparisons):
    """(validation comparison, true-plant comparison); either may be None."""
    val = true = None
    for c in comparisons:
        ps = str(c.get("plant_set", "")).lower()
        if "true" in ps or c.get("plants") == 1:
            true = true or c
        elif val is None:
            val = c
    return val, true


def compare_colours(comparisons):
    labels = []
    for c in comparisons:
        for lab in c.get("sets", []):
            if lab not in labels:
                labels.append(lab)
    return {lab: PALETTE[i % len(PALETTE)] for i, lab in enumerate(labels)}


def find_row(comparison, case, mode):
    if comparison is None:
        return None
    for r in comparison.get("rows", []):
        if r.get("case") == case and r.get("mode") == mode:
            return r
    return None


def plot_validation_cost(comparisons, case, colours, path):
    """ECDF of per-plant ISE on the validation plants, one subplot per mode, one line per set;
    the true plant's ISE as dotted vertical lines."""
    val, true = split_comparisons(comparisons)
    rows = [r for r in val.get("rows", []) if r.get("case") == case]
    fig, axes = plt.subplots(1, len(rows), figsize=FIGSIZE, sharey=True, squeeze=False)
    axes = axes[0]
    for ax, row in zip(axes, rows):
        mode = row.get("mode")
        true_row = find_row(true, case, mode)
        for label in val.get("sets", []):
            cell = row.get("sets", {}).get(label, {})
            per_plant = [num(v) for v in cell.get("ise_per_plant", [])]
            n = len(per_plant)
            ok = np.sort([v for v in per_plant if math.isfinite(v) and v > 0])
            ndiv = int(cell.get("diverged", n - len(ok)))
            colour = colours.get(label, "C0")
            if n and len(ok):
                y = np.arange(1, len(ok) + 1) / n
                ax.step(np.concatenate([[ok[0]], ok]), np.concatenate([[0.0], y]), where="post",
                        color=colour, lw=2.5, label="%s (%d diverged)" % (label, ndiv))
            else:
                ax.plot([], [], color=colour, lw=2.5,
                        label="%s (%d diverged of %d)" % (label, ndiv, n))
            if true_row is not None:
                tcell = true_row.get("sets", {}).get(label, {})
                tv = [num(v) for v in tcell.get("ise_per_plant", [])]
                if tv and math.isfinite(tv[0]) and tv[0] > 0:
                    ax.axvline(tv[0], color=colour, ls=":", lw=2,
                               label="%s on the true plant (ISE %s)" % (label, fmt(tv[0], 3)))
                elif tcell:
                    ax.plot([], [], color=colour, ls=":", lw=2,
                            label="%s on the true plant: diverged" % label)
        ax.set_xscale("log")
        plain_log_ticks(ax, *ax.get_xlim())
        ax.set_ylim(0, 1.02)
        ax.set_title("%s mode" % mode)
        ax.set_xlabel("ISE per plant, $\\sum_i w_i \\int e_i^2\\,dt$ (SI)")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=12, ncol=1)
    axes[0].set_ylabel("fraction of the %d plants with ISE ≤ x\n(diverged plants never count)"
                       % val.get("plants", 0))
    fig.suptitle("%s: per-plant tracking cost on the %s — gain sets %s"
                 % (case, val.get("plant_set", "validation set"), ", ".join(val.get("sets", []))))
    return save(fig, path)


def plot_compare_summary(comparisons, colours, path):
    """Grouped bars of mean ISE (over the plants where every set converges) per case/mode and
    set, one panel per plant set; diverged plants written above the bars."""
    panels = [c for c in comparisons if c.get("rows")]
    fig, axes = plt.subplots(len(panels), 1, figsize=FIGSIZE, squeeze=False)
    axes = axes[:, 0]
    for ax, cmp in zip(axes, panels):
        rows = cmp["rows"]
        sets = cmp.get("sets", [])
        width = 0.8 / max(1, len(sets))
        x = np.arange(len(rows))
        tops, notes = [], []
        for j, label in enumerate(sets):
            vals = [num(r.get("sets", {}).get(label, {}).get("ise_mean")) for r in rows]
            xs = x - 0.4 + width * (j + 0.5)
            good = [(xi, v) for xi, v in zip(xs, vals) if math.isfinite(v) and v > 0]
            if good:
                ax.bar([g[0] for g in good], [g[1] for g in good], width * 0.95,
                       color=colours.get(label, "C0"), label=label)
                tops.extend(g[1] for g in good)
            else:
                ax.bar([], [], color=colours.get(label, "C0"), label=label)
            for xi, v, r in zip(xs, vals, rows):
                cell = r.get("sets", {}).get(label, {})
                d = int(cell.get("diverged", 0) or 0)
                text = ("%d div." % d) if d else ""
                if not (math.isfinite(v) and v > 0):
                    text = (text + "\n" if text else "") + "n/a"
                if text:
                    notes.append((xi, v if math.isfinite(v) and v > 0 else None, text))
        if tops:
            lo, hi = min(tops), max(tops)
            ax.set_yscale("log")
            ax.set_ylim(lo / 3, hi * 6)
            for xi, v, text in notes:
                ax.text(xi, (v if v else lo / 2.5) * 1.15, text, ha="center", va="bottom",
                        fontsize=11)
        ax.set_xticks(x)
        ax.set_xticklabels(["%s\n%s (%s)" % (r.get("case"), r.get("mode"),
                                             plural(r.get("common_plants", "?"), "plant"))
                            for r in rows])
        ax.set_ylabel("mean ISE\n(common plants)")
        ax.set_title("%s (%s)" % (cmp.get("plant_set"), plural(cmp.get("plants"), "plant")))
        ax.legend(loc="upper left", ncol=max(1, len(sets)))
    fig.suptitle("Mean ISE per case and mode over the plants where every set converges — gain sets "
                 + ", ".join(compare_colours(comparisons)))
    return save(fig, path)


def compare_figures(comparisons, fig_dir):
    # only comparisons with gain sets and rows that hold them
    comparisons = [c for c in comparisons if isinstance(c, dict) and c.get("sets") and
                   any(isinstance(r, dict) and r.get("sets") for r in c.get("rows", []))]
    records = []
    colours = compare_colours(comparisons)
    val, _ = split_comparisons(comparisons)
    if val is not None:
        cases = []
        for r in val.get("rows", []):
            if r.get("case") not in cases:
                cases.append(r.get("case"))
        for case in cases:
            path = os.path.join(fig_dir, "validation_cost_%s.png" % safe_name(case))
            if guarded(path, plot_validation_cost, comparisons, case, colours, path):
                records.append({"path": path, "group": "compare", "caption":
                                "%s: empirical CDF of the per-plant ISE on the %s, per mode and "
                                "gain set (dotted: the problem's true plant)."
                                % (case, val.get("plant_set"))})
    path = os.path.join(fig_dir, "compare_summary.png")
    if any(c.get("rows") for c in comparisons) and \
            guarded(path, plot_compare_summary, comparisons, colours, path):
        records.insert(0, {"path": path, "group": "compare", "caption":
                           "Mean ISE per case and mode for each gain set (log scale), over the "
                           "plants where every set converges; diverged plants noted above the bars."})
    return records


# ----------------------------------------------------------------------------------------------
# tuning figures (report.json, condition21_slice.csv)


def result_name(res, i, n):
    if res.get("case"):
        return "tuned (%s)" % res["case"]
    return "tuned" if n == 1 else "tuned #%d" % (i + 1)


def plot_convergence(report, path):
    """Best objective against the evaluation number, one line per result; the value of every
    evaluation as faint dots (hollow when infeasible); stage changes as dashed lines."""
    results = [r for r in report.get("results", []) if r.get("history")]
    fig, ax = plt.subplots(figsize=FIGSIZE)
    all_vals = []
    boundaries = {}
    n_max = 1
    for i, res in enumerate(results):
        colour = PALETTE[i % len(PALETTE)]
        hist = res["history"]
        n = np.arange(1, len(hist) + 1)
        best = np.array([num(h.get("best")) for h in hist])
        value = np.array([num(h.get("value")) for h in hist])
        feas = np.array([bool(h.get("feasible")) for h in hist])
        name = result_name(res, i, len(results))
        ax.plot(n, best, color=colour, lw=2.5, drawstyle="steps-post",
                label="%s: best (incumbent)" % name)
        ax.scatter(n[feas], value[feas], color=colour, alpha=0.35, s=28,
                   label="%s: evaluation (feasible)" % name)
        ax.scatter(n[~feas], value[~feas], facecolors="none", edgecolors=colour, alpha=0.6,
                   s=28, lw=1.2, label="%s: evaluation (infeasible)" % name)
        n_max = max(n_max, len(hist))
        all_vals.extend(v for v in np.concatenate([best, value]) if math.isfinite(v))
        stages = [h.get("stage") for h in hist]
        for k in range(len(stages)):
            if k == 0 or stages[k] != stages[k - 1]:
                boundaries.setdefault((k + 1, stages[k]), colour)
    for j, ((pos, stage), colour) in enumerate(sorted(boundaries.items(), key=lambda b: b[0])):
        if pos > 1:
            ax.axvline(pos - 0.5, color="0.35", ls="--", lw=1.5)
        ax.text(pos - 0.5, 0.985 - 0.05 * (j % 2), " stage: %s" % stage, color="0.2",
                transform=ax.get_xaxis_transform(), ha="left", va="top", fontsize=12)
    ax.set_xlim(0.5, n_max + 0.5)
    ax.xaxis.set_major_locator(ticker.MaxNLocator(integer=True))
    if all_vals and min(all_vals) > 0:
        ax.set_yscale("log")
        lo, hi = min(all_vals), max(all_vals)
        ax.set_ylim(lo / 1.5, hi * (4 if hi / lo > 3 else 1.6))
        plain_log_ticks(ax, lo / 1.5, hi * 4, axis="y")
    elif all_vals:
        lo, hi = min(all_vals), max(all_vals)
        span = (hi - lo) or 1.0
        ax.set_ylim(lo - 0.05 * span, hi + 0.25 * span)
    ax.set_xlabel("evaluation number (within each result)")
    ax.set_ylabel("objective (1 = as good as the problem's gains)"
                  if report.get("normalise") in (None, "problem_gains") else "objective")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=12)
    opt = report.get("optimizer", {})
    fig.suptitle("Tuning convergence: %s — %s, %s evaluations in %s s (feasible: %s)"
                 % (report.get("problem", "?"), " → ".join(opt.get("stages", [])),
                    report.get("evaluations", "?"), fmt(num(report.get("seconds")), 3),
                    fmt(report.get("feasible"))))
    return save(fig, path)


def read_slice(path):
    d = read_csv(path)
    a, k, m = d["alpha_d"], d["k1d"], d["margin"]
    A, K = np.unique(a), np.unique(k)
    M = np.full((len(K), len(A)), np.nan)
    M[np.searchsorted(K, k), np.searchsorted(A, a)] = m
    return A, K, M, (a, k, m)


def slice_fixed_text(raw, design):
    """Names the gains the slice was computed at, when they are results[0]'s (checked)."""
    a, k, m = raw
    if not design or len(m) == 0:
        return ""
    idx = np.linspace(0, len(m) - 1, min(len(m), 25)).astype(int)
    ok = all(abs(margin21(dict(design, alpha_d=a[i], k1d=k[i])) - m[i])
             <= 1e-6 * max(1.0, abs(m[i])) for i in idx)
    if not ok:
        return ""
    return "other gains at the tuned $k_{2d}$ = %s, $k_1(0)$ = %s, $k_2(0)$ = %s" % (
        fmt(num(design["k2d"])), fmt(num(design["k1_0"])), fmt(num(design["k2_0"])))


def problem_gain_points(paper, comparisons):
    """[(label, gains)] of the problem's own gains: the 'paper' simulation folder's per-case gains,
    else gains a compare file may give ("gains": {set label: design or {case: design}})."""
    pts = []
    if paper is not None:
        for case, _ in paper.cases:
            if isinstance(case.get("gains"), dict):
                pts.append(("paper %s" % case.get("case"), case["gains"]))
        if pts:
            return pts
    for cmp in comparisons or []:
        g = cmp.get("gains")
        if not isinstance(g, dict):
            continue
        for label, v in g.items():
            if label == "tune" or not isinstance(v, dict):
                continue
            if "k1d" in v:
                pts.append((label, v))
            else:
                pts.extend(("%s %s" % (label, c), d) for c, d in v.items() if isinstance(d, dict))
        if pts:
            return pts
    return pts


def plot_condition21(slice_path, report, points, path):
    """Margin of (21) on the log-log (alpha_d, k1d) slice, the zero contour, the tuned point(s)
    and the problem's own gains."""
    A, K, M, raw = read_slice(slice_path)
    results = report.get("results", []) if report else []
    fig, ax = plt.subplots(figsize=FIGSIZE)
    ax.grid(False)
    finite = M[np.isfinite(M)]
    vmax = float(np.max(np.abs(finite))) if finite.size else 1.0
    lin = 1.0 if vmax > 10 else max(vmax / 10, 1e-6)
    norm = mcolors.SymLogNorm(linthresh=lin, vmin=-vmax, vmax=vmax, base=10)
    mesh = ax.pcolormesh(A, K, M, cmap="RdBu", norm=norm, shading="nearest")
    cb = fig.colorbar(mesh, ax=ax, pad=0.02)
    cb.set_label("margin of (21): $(k_2+\\alpha_d)(k_1+\\alpha_d k_{2d}) - k_{1d}\\alpha_d$"
                 "   (> 0: (21) holds)")
    handles = []
    if finite.size and finite.min() < 0 < finite.max():
        ax.contour(A, K, M, levels=[0.0], colors="k", linewidths=2.5)
        handles.append(Line2D([], [], color="k", lw=2.5, label="margin = 0 (boundary of (21))"))
    ax.set_xscale("log")
    ax.set_yscale("log")
    xs, ys = [A.min(), A.max()], [K.min(), K.max()]

    def grouped(pairs):  # gain sets sharing one (alpha_d, k1d) point become one marker
        groups = []
        for label, g, m in pairs:
            key = (num(g.get("alpha_d")), num(g.get("k1d")))
            for grp in groups:
                if grp[0] == key:
                    grp[1].append(label)
                    grp[2].append(m)
                    break
            else:
                groups.append([key, [label], [m]])
        return groups

    tuned = [(result_name(r, i, len(results)), r["design"],
              num(r.get("condition21_margin", margin21(r["design"]))))
             for i, r in enumerate(results) if r.get("design")]
    own = [(label, g, margin21(g)) for label, g in points]
    for kind, groups in (("tuned", grouped(tuned)), ("own", grouped(own))):
        for j, ((x, y), labels, margins) in enumerate(groups):
            if kind == "tuned":
                style = dict(marker="*", ms=24, color=PALETTE[(j + 1) % len(PALETTE)])
                what = "margin"
            else:
                style = dict(marker="osD^vP"[j % 6], ms=15, color="gold")
                what = "own margin"
            handles.append(ax.plot(x, y, ls="none", mec="k", mew=1.5, **style,
                                   label="%s: $\\alpha_d$ = %s, $k_{1d}$ = %s (%s %s)"
                                   % (", ".join(labels), fmt(x, 3), fmt(y, 3), what,
                                      " / ".join(fmt(m, 3) for m in margins)))[0])
            xs.append(x)
            ys.append(y)
    ax.set_xlim(min(xs) / 1.3, max(xs) * 1.3)
    ax.set_ylim(min(ys) / 1.3, max(ys) * 1.3)
    ax.set_xlabel("disturbance learning rate $\\alpha_d$ [1/s]")
    ax.set_ylabel("desired gain $k_{1d}$ [1/s$^2$]")
    if handles:
        ax.legend(handles=handles, loc="lower left", fontsize=12, framealpha=0.92)
    design = results[0].get("design") if results else None
    fixed = slice_fixed_text(raw, design)
    if fixed and len(results) > 1:
        fixed = fixed.replace("the tuned", "%s's" % result_name(results[0], 0, len(results)))
    name = report.get("problem", "?") if report else "?"
    fig.suptitle("Stability condition (21) on the ($\\alpha_d$, $k_{1d}$) slice — %s%s"
                 % (name, (",\n" + fixed) if fixed else ""))
    return save(fig, path)


def tune_figures(tune_dir, report, paper, comparisons, fig_dir):
    records = []
    if report and any(r.get("history") for r in report.get("results", [])):
        path = os.path.join(fig_dir, "convergence.png")
        if guarded(path, plot_convergence, report, path):
            records.append({"path": path, "group": "tune", "caption":
                            "Tuning convergence: the incumbent objective (history 'best') against "
                            "the evaluation number, one line per result; faint dots are the "
                            "evaluations (hollow: infeasible); dashed lines mark optimiser "
                            "stages. While no point is feasible the incumbent may rise."})
    slice_path = os.path.join(tune_dir, "condition21_slice.csv")
    if os.path.isfile(slice_path):
        path = os.path.join(fig_dir, "condition21.png")
        points = problem_gain_points(paper, comparisons)
        if guarded(path, plot_condition21, slice_path, report, points, path):
            records.append({"path": path, "group": "tune", "caption":
                            "Margin of stability condition (21) on the log-log (alpha_d, k1d) "
                            "slice of condition21_slice.csv (the other gains fixed at the first "
                            "tuned result's); black: margin = 0. The problem's own gains are "
                            "marked at their (alpha_d, k1d) with the margin at their own gains."})
    return records


# ----------------------------------------------------------------------------------------------
# report: a list of blocks rendered to Markdown and to HTML


def h(level, text):
    return ("h", level, text)


def para(text):
    return ("p", text)


def items(lst):
    return ("ul", list(lst))


def table(header, rows):
    return ("table", list(header), [list(r) for r in rows])


def image(path, caption):
    return ("img", path, caption)


def split_md_row(line, ncols=None):
    """Cells of a Markdown table row; '\\|' is a literal bar. A row with more cells than the
    header (an unescaped bar in its first, label cell) gets its first cells joined back."""
    cells = re.split(r"(?<!\\)\|", line.strip())
    if cells and cells[0].strip() == "":
        cells = cells[1:]
    if cells and cells[-1].strip() == "":
        cells = cells[:-1]
    if ncols and len(cells) > ncols:
        extra = len(cells) - ncols
        cells = ["|".join(cells[:extra + 1])] + cells[extra + 1:]
    return [c.strip().replace("\\|", "|") for c in cells]


def parse_markdown(text, shift=0):
    """The subset of Markdown sltune writes (headings, lists, tables, paragraphs) as blocks."""
    blocks, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        line = lines[i]
        s = line.strip()
        if not s:
            i += 1
        elif s.startswith("#"):
            m = re.match(r"(#+)\s*(.*)", s)
            blocks.append(h(min(6, len(m.group(1)) + shift), m.group(2)))
            i += 1
        elif s.startswith("|"):
            header = split_md_row(s)
            rows = []
            i += 1
            while i < len(lines) and lines[i].strip().startswith("|"):
                r = lines[i].strip()
                if not re.fullmatch(r"\|?(\s*:?-+:?\s*\|)*\s*:?-+:?\s*\|?", r):
                    rows.append(split_md_row(r, len(header)))
                i += 1
            blocks.append(table(header, rows))
        elif re.match(r"[-*] ", s):
            lst = []
            while i < len(lines) and re.match(r"\s*[-*] ", lines[i]):
                lst.append(re.sub(r"^\s*[-*] ", "", lines[i]).strip())
                i += 1
            blocks.append(items(lst))
        else:
            text_lines = []
            while i < len(lines) and lines[i].strip() and not re.match(r"\s*(#|\||[-*] )",
                                                                         lines[i]):
                text_lines.append(lines[i].strip())
                i += 1
            blocks.append(para(" ".join(text_lines)))
    return blocks


def md_cell(s):
    return str(s).replace("\n", " ").replace("|", "\\|")


def render_markdown(blocks):
    out = []
    for b in blocks:
        if b[0] == "h":
            out.append("#" * b[1] + " " + b[2] + "\n")
        elif b[0] == "p":
            out.append(b[1] + "\n")
        elif b[0] == "ul":
            out.append("\n".join("- " + x for x in b[1]) + "\n")
        elif b[0] == "table":
            lines = ["| " + " | ".join(md_cell(c) for c in b[1]) + " |",
                     "|" + "---|" * len(b[1])]
            lines += ["| " + " | ".join(md_cell(c) for c in r) + " |" for r in b[2]]
            out.append("\n".join(lines) + "\n")
        elif b[0] == "img":
            out.append("![%s](%s)\n\n*%s*\n" % (os.path.basename(b[1]), b[1], b[2]))
    return "\n".join(out)


def inline_html(text):
    """Escapes text; `code` spans become <code>."""
    parts = re.split(r"`([^`]*)`", text)
    return "".join(html.escape(p) if i % 2 == 0 else "<code>%s</code>" % html.escape(p)
                   for i, p in enumerate(parts))


CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif;
       max-width: 1250px; margin: 2em auto; padding: 0 1.5em; color: #222; line-height: 1.45; }
h1, h2, h3, h4 { color: #1a3a5c; }
h2 { border-bottom: 2px solid #d0d8e0; padding-bottom: 0.2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.8em 0 1.2em; font-size: 0.92em; }
th, td { border: 1px solid #c8ced6; padding: 0.3em 0.7em; text-align: right; }
th { background: #eef2f6; }
td:first-child, th:first-child { text-align: left; }
tr:nth-child(even) td { background: #f8fafc; }
figure { margin: 1.2em 0 2em; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.92em; color: #555; margin-top: 0.3em; }
code { background: #f2f4f7; padding: 0 0.25em; border-radius: 3px; }
"""


def render_html(blocks, root, title):
    out = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
           "<title>%s</title>" % html.escape(title), "<style>%s</style>" % CSS, "</head>",
           "<body>"]
    for b in blocks:
        if b[0] == "h":
            out.append("<h%d>%s</h%d>" % (b[1], inline_html(b[2]), b[1]))
        elif b[0] == "p":
            out.append("<p>%s</p>" % inline_html(b[1]))
        elif b[0] == "ul":
            out.append("<ul>%s</ul>" % "".join("<li>%s</li>" % inline_html(x) for x in b[1]))
        elif b[0] == "table":
            rows = ["<tr>%s</tr>" % "".join("<th>%s</th>" % html.escape(str(c)) for c in b[1])]
            rows += ["<tr>%s</tr>" % "".join("<td>%s</td>" % html.escape(str(c)) for c in r)
                     for r in b[2]]
            out.append("<table>%s</table>" % "\n".join(rows))
        elif b[0] == "img":
            with open(os.path.join(root, b[1]), "rb") as f:
                data = base64.b64encode(f.read()).decode("ascii")
            out.append('<figure><img src="data:image/png;base64,%s" alt="%s" data-file="%s">'
                       "<figcaption>%s</figcaption></figure>"
                       % (data, html.escape(os.path.basename(b[1])), html.escape(b[1]),
                          html.escape(b[2])))
    out += ["</body>", "</html>", ""]
    return "\n".join(out)


# ----------------------------------------------------------------------------------------------
# report sections


def problem_section(sim_sets, report, comparisons):
    names = []
    for n in [s.problem for s in sim_sets] + [(report or {}).get("problem")]:
        if n and n not in names:
            names.append(n)
    lst = []
    if names:
        lst.append("problem(s): " + ", ".join("`%s`" % n for n in names))
    sources = []
    for src in [s.summary.get("source") for s in sim_sets] + [(report or {}).get("problem_file")]:
        if src and src not in sources:
            sources.append(src)
    if sources:
        lst.append("problem file(s): " + ", ".join("`%s`" % s for s in sources))
    if sim_sets:
        s = sim_sets[0]
        lst.append("coordinates: %s (SI: m for lengths, rad for angles; the figures show angles "
                   "in degrees)" % ", ".join(s.coord_names))
        lst.append("simulation: step %s s, horizon %s s" % (fmt(num(s.summary.get("step"))),
                                                            fmt(s.horizon)))
        lst.append("simulation folders (gain sets): " + ", ".join(
            "`%s` (%s)" % (x.label, ", ".join("%s %s" % (c.get("case"), c.get("mode"))
                                               for c, _ in x.cases)) for x in sim_sets))
    if report:
        for key, what in (("training", "training plants"), ("validation", "validation plants"),
                          ("aggregate", "aggregate over plants")):
            if report.get(key) is not None:
                lst.append("%s: %s" % (what, report[key]))
        if report.get("modes"):
            lst.append("modes scored: " + ", ".join(report["modes"]))
    if comparisons:
        lst.append("comparison plant sets: " + ", ".join(
            "%s (%s)" % (c.get("plant_set"), plural(c.get("plants"), "plant")) for c in comparisons))
    return [h(2, "Problem"), items(lst)] if lst else []


def optimiser_section(report):
    if not report:
        return []
    opt = report.get("optimizer", {})
    lst = ["stages: " + " → ".join(opt.get("stages", []))]
    lst += ["%s: %s" % (k, fmt(v) if not isinstance(v, (list, dict)) else json.dumps(v))
            for k, v in opt.items() if k != "stages"]
    for k in ("evaluations", "seconds", "interrupted", "feasible"):
        if k in report:
            v = report[k]
            lst.append("%s: %s" % (k, fmt(v) if not isinstance(v, (int, float)) or
                                   isinstance(v, bool) else fmt(float(v), 6)))
    blocks = [h(2, "Optimiser"), items(lst)]
    if report.get("terminations"):
        blocks += [para("Stages ended:"), items(report["terminations"])]
    return blocks


def gains_columns(sim_sets, report):
    """[(column title, gains dict, margin)] of the paper's per-case gains and the tuned ones."""
    cols = []
    paper = paper_set(sim_sets)
    if paper is not None:
        for case, _ in paper.cases:
            g = case.get("gains") or {}
            cols.append(("paper: %s" % case.get("case"), g,
                         num(case.get("condition21_margin_initial", margin21(g)))))
    results = (report or {}).get("results", [])
    for i, res in enumerate(results):
        d = res.get("design", {})
        cols.append((result_name(res, i, len(results)), d,
                     num(res.get("condition21_margin", margin21(d)))))
    if not results:  # no tune report: the other simulation folders' gains, one column per set
        for s in sim_sets:
            if s is paper:
                continue
            seen = []
            for case, _ in s.cases:
                g = case.get("gains") or {}
                if g not in [x[1] for x in seen]:
                    seen.append((case.get("case"), g))
            for cname, g in seen:
                title = s.label if len(seen) == 1 else "%s: %s" % (s.label, cname)
                cols.append((title, g, margin21(g)))
    return cols


def gains_section(sim_sets, report):
    cols = gains_columns(sim_sets, report)
    if not cols:
        return []
    rows = [[k] + [fmt(num(g.get(k))) for _, g, _ in cols] for k in DESIGN_KEYS]
    rows.append(["condition (21) margin at k1_0, k2_0"] + [fmt(m) for _, _, m in cols])
    blocks = [h(2, "Gains"), para("The tuned design parameters against the paper's (the problem's "
                                  "own per-case gains, from the `paper` simulation folder)."),
              table(["parameter"] + [c[0] for c in cols], rows)]
    results = (report or {}).get("results", [])
    if results:
        tol = num(report.get("constraint_tolerance")) if report.get("constraint_tolerance") is not None else 0.0
        rows = [["objective"] + [fmt(num(r.get("objective"))) for r in results],
                ["diverged training rollouts"] + [fmt(r.get("training_diverged")) for r in results]]
        keys = []
        for r in results:
            for k in r.get("constraints", {}):
                if k not in keys:
                    keys.append(k)
        for k in keys:
            cells = []
            for r in results:
                v = r.get("constraints", {}).get(k)
                cells.append("–" if v is None else "%s %s" % (fmt(num(v)),
                                                              "(met)" if num(v) <= tol else "(VIOLATED)"))
            rows.append([k] + cells)
        names = [result_name(r, i, len(results)) for i, r in enumerate(results)]
        blocks += [h(3, "Objective and constraints (a constraint is met when its value is ≤ 0, to the tuner's tolerance)"),
                   table(["quantity"] + names, rows)]
    return blocks


def simulation_table(sim_sets):
    if not sim_sets:
        return []
    names = sim_sets[0].coord_names
    header = ["gain set", "case", "mode", "status"] + \
             ["settled RMS e:%s" % c for c in names] + ["peak |u:%s|" % c for c in names] + \
             ["final k1", "final k2", "min (21) margin"]
    rows = []
    for s in sim_sets:
        for case, _ in s.cases:
            settled = case.get("settled") or {}
            rms = settled.get("rms") or {}
            pu = case.get("peak_abs_u") or {}
            rows.append([s.label, case.get("case"), case.get("mode"),
                         diverged_text(case) or "ok"] +
                        [fmt(num(rms.get(c))) for c in names] + [fmt(num(pu.get(c))) for c in names] +
                        [fmt(num(case.get("final_k1"))), fmt(num(case.get("final_k2"))),
                         fmt(num(case.get("condition21_margin_min")))])
    return [para("Per gain set and case (SI units: m, rad, N, N m; settled statistics after the "
                 "problem's settling time)."), table(header, rows)]


def compare_overview(comparisons):
    blocks = []
    for cmp in comparisons:
        sets = cmp.get("sets", [])
        header = ["case", "mode", "common plants"] + \
                 ["%s: ISE mean / worst (diverged)" % s for s in sets]
        rows = []
        for r in cmp.get("rows", []):
            cells = [r.get("case"), r.get("mode"), fmt(r.get("common_plants"))]
            none = r.get("common_plants") == 0  # no plant where every set converges
            for s in sets:
                c = r.get("sets", {}).get(s, {})
                cells.append("%s / %s (%s)" % (fmt(num(c.get("ise_mean"))),
                                              "–" if none else fmt(num(c.get("ise_worst"))),
                                              fmt(c.get("diverged"))))
            rows.append(cells)
        blocks += [h(3, "Overview: %s (%s)" % (cmp.get("plant_set"), plural(cmp.get("plants"), "plant"))),
                   table(header, rows)]
    return blocks


def figure_blocks(records, root):
    return [image(os.path.relpath(r["path"], root).replace(os.sep, "/"), r["caption"])
            for r in records if os.path.isfile(r["path"])]


def build_report(root, sim_sets, report, comparisons, compare_md, figs):
    title = "sltune report"
    names = sorted({s.problem for s in sim_sets} | ({report["problem"]} if report and
                                                     report.get("problem") else set()))
    if names:
        title += ": " + ", ".join(names)
    blocks = [h(1, title), para("Written by `tools/plot.py` from `%s`." % os.path.abspath(root))]
    blocks += problem_section(sim_sets, report, comparisons)
    blocks += optimiser_section(report)
    blocks += gains_section(sim_sets, report)
    if figs["tune"]:
        blocks += [h(2, "Tuning figures")] + figure_blocks(figs["tune"], root)
    if comparisons or compare_md:
        blocks.append(h(2, "Comparison"))
        blocks += compare_overview(comparisons or [])
        blocks += figure_blocks(figs["compare"], root)
        if compare_md:
            blocks += [h(3, "Full comparison tables (compare.md)")]
            blocks += parse_markdown(compare_md, shift=2)
    if sim_sets:
        blocks += [h(2, "Simulations")] + simulation_table(sim_sets)
        if figs["overlay"]:
            blocks += [h(3, "All gain sets overlaid")] + figure_blocks(figs["overlay"], root)
        for s in sim_sets:
            recs = [r for r in figs["sim"] if r["group"] == s.label]
            if recs:
                blocks += [h(3, "Gain set '%s'" % s.label)] + figure_blocks(recs, root)
    return title, blocks


# ----------------------------------------------------------------------------------------------


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print("usage: /usr/bin/python3 tools/plot.py DIR", file=sys.stderr)
        return 2
    root = argv[1]
    if not os.path.isdir(root):
        print("plot.py: %s is not a folder" % root)
        return 2
    sim_sets = find_sim_sets(root)
    tune_dir = os.path.join(root, "tune")
    report = load_json(os.path.join(tune_dir, "report.json"))
    if not isinstance(report, dict):
        report = None
    has_slice = os.path.isfile(os.path.join(tune_dir, "condition21_slice.csv"))
    comparisons = load_json(os.path.join(root, "compare", "compare.json"))
    if isinstance(comparisons, dict):
        comparisons = [comparisons]
    if not isinstance(comparisons, list):
        comparisons = None
    compare_md = None
    md_path = os.path.join(root, "compare", "compare.md")
    if os.path.isfile(md_path):
        with open(md_path, encoding="utf-8") as f:
            compare_md = f.read()
    if not (sim_sets or report or has_slice or comparisons or compare_md):
        print("plot.py: nothing to plot in %s (no summary.json with case CSVs, tune/report.json, "
              "tune/condition21_slice.csv or compare/compare.json)" % root)
        return 2

    fig_dir = os.path.join(root, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    figs = {"sim": sim_figures(sim_sets, fig_dir),
            "overlay": overlay_figures(sim_sets, fig_dir),
            "compare": compare_figures(comparisons, fig_dir) if comparisons else [],
            "tune": tune_figures(tune_dir, report, paper_set(sim_sets), comparisons, fig_dir)
            if (report or has_slice) else []}

    title, blocks = build_report(root, sim_sets, report, comparisons, compare_md, figs)
    with open(os.path.join(root, "report.md"), "w", encoding="utf-8") as f:
        f.write(render_markdown(blocks))
    with open(os.path.join(root, "report.html"), "w", encoding="utf-8") as f:
        f.write(render_html(blocks, root, title))
    n = sum(len(v) for v in figs.values())
    print("plot.py: wrote %d figure(s) to %s, report.md and report.html" % (n, fig_dir))
    if FAILURES:
        warn("%d part(s) could not be drawn: %s" % (len(FAILURES), "; ".join(FAILURES)))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
