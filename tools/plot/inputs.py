"""What DIR holds, as written by the C++ side: simulation folders (summary.json, case CSVs),
the tune report (report.json, condition21_slice.csv) and the comparison (compare.json); plus
the small helpers every part uses to read and print values."""

import csv
import json
import math
import os
import re
import sys
import traceback

import numpy as np

from .style import PALETTE

DESIGN_KEYS = ("k1d", "k2d", "alpha1", "alpha2", "alpha_d", "k1_0", "k2_0")
LINEAR_NAMES = {"x", "y", "z"}
GREEK = {"theta", "phi", "psi", "alpha", "beta", "gamma", "varphi", "omega"}


class Log:
    """Warnings on stderr and the parts that could not be drawn."""

    def __init__(self):
        self.failures = []

    @staticmethod
    def warn(msg):
        print("plot: " + msg, file=sys.stderr)

    def guarded(self, what, fn, *args, **kwargs):
        """Runs one part; on an error prints it, remembers the failure and goes on."""
        try:
            return fn(*args, **kwargs)
        except Exception as exc:  # malformed input must not stop the other parts
            self.warn("could not draw %s: %s: %s" % (what, type(exc).__name__, exc))
            if os.environ.get("PLOT_DEBUG"):
                traceback.print_exc()
            self.failures.append(what)
            return None

    def load_json(self, path):
        if not os.path.isfile(path):
            return None
        try:
            with open(path, encoding="utf-8") as f:
                return json.load(f)
        except (OSError, ValueError) as exc:
            self.warn("cannot read %s: %s" % (path, exc))
            self.failures.append(path)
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


def unique(values):
    """The values in first-seen order, without repeats and without empty ones."""
    out = []
    for v in values:
        if v and v not in out:
            out.append(v)
    return out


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
        # a long name (a URDF joint's) puts its unit on a line of its own
        self.q_label = ("$%s$\n[%s]" if len(name) > 8 else "$%s$ [%s]") % (self.tex, self.q_unit)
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
        return "\\mathrm{%s}" % name.replace("_", "\\_")  # a joint's name, upright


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


# ----------------------------------------------------------------------------------------------
# simulation folders


class SimSet:
    """A simulation folder: its label, summary.json and the case CSVs that exist."""

    def __init__(self, label, path, summary, log):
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
                log.warn("%s: no %s.csv" % (path, c.get("case")))
                continue
            data = log.guarded(csv_path, read_csv, csv_path)
            if data is not None and "t" in data:
                self.cases.append((c, data))
        self.colour = None

    def case(self, name):
        for c, d in self.cases:
            if c.get("case") == name:
                return c, d
        return None


def find_sim_sets(root, log, palette):
    """Every folder under root (root included, figures/ excluded) holding summary.json; the
    'paper' folder first, each with its colour."""
    found = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if d != "figures" and not d.startswith("."))
        if "summary.json" not in filenames:
            continue
        summary = log.load_json(os.path.join(dirpath, "summary.json"))
        if not isinstance(summary, dict) or not isinstance(summary.get("cases"), list):
            continue
        rel = os.path.relpath(dirpath, root)
        label = os.path.basename(os.path.abspath(dirpath)) if rel == "." else rel.replace(os.sep, "-")
        s = SimSet(label, dirpath, summary, log)
        if s.cases:
            found.append(s)
    found.sort(key=lambda s: (s.label != "paper", s.label))
    for i, s in enumerate(found):
        s.colour = palette[i % len(palette)]
    return found


def case_title(case):
    desc = case.get("description")
    return "%s: %s" % (case.get("case"), desc) if desc else str(case.get("case"))


def diverged_text(case):
    if case.get("diverged"):
        tf = case.get("t_fail")
        return "DIVERGED at t = %s s" % fmt(num(tf)) if tf is not None else "DIVERGED"
    return ""


# ----------------------------------------------------------------------------------------------
# everything in DIR


class Inputs:
    """What DIR holds: simulation sets, the tune report and its slice, the comparisons."""

    def __init__(self, root, sim_sets, report, slice_path, comparisons, fronts=(), verify=None):
        self.root = root
        self.sim_sets = sim_sets
        self.report = report          # report.json as a dict, or None
        self.slice_path = slice_path  # condition21_slice.csv, or None
        self.comparisons = comparisons  # compare.json's plant sets (a list, maybe empty)
        self.fronts = list(fronts)    # front.json files as dicts (tune --front), one per kind
        self.verify = verify          # verify/verify.json as a dict, or None

    @classmethod
    def load(cls, root, log):
        tune_dir = os.path.join(root, "tune")
        report = log.load_json(os.path.join(tune_dir, "report.json"))
        slice_path = os.path.join(tune_dir, "condition21_slice.csv")
        comparisons = log.load_json(os.path.join(root, "compare", "compare.json"))
        if isinstance(comparisons, dict):
            comparisons = [comparisons]
        comparisons = [c for c in comparisons if isinstance(c, dict)] \
            if isinstance(comparisons, list) else []
        # A front.json in DIR, DIR/tune or a folder DIR/front*: the first of each kind (the
        # budgets peak or settled).
        fronts, kinds = [], set()
        subs = sorted(d for d in os.listdir(root) if d.startswith("front")
                      and os.path.isdir(os.path.join(root, d))) if os.path.isdir(root) else []
        for where in [root, tune_dir] + [os.path.join(root, d) for d in subs]:
            if not os.path.isfile(os.path.join(where, "front.json")):
                continue
            f = log.load_json(os.path.join(where, "front.json"))
            if isinstance(f, dict) and isinstance(f.get("front"), list) \
                    and f.get("front_of", "peak") in ("peak", "settled") \
                    and f.get("front_of", "peak") not in kinds:
                kinds.add(f.get("front_of", "peak"))
                fronts.append(f)
        verify = log.load_json(os.path.join(root, "verify", "verify.json"))
        return cls(root, find_sim_sets(root, log, PALETTE),
                   report if isinstance(report, dict) else None,
                   slice_path if os.path.isfile(slice_path) else None, comparisons, fronts,
                   verify if isinstance(verify, dict) else None)

    def empty(self):
        return not (self.sim_sets or self.report or self.slice_path or self.comparisons
                    or self.fronts or self.verify)

    def paper_set(self):
        """The simulation folder labelled 'paper' (the problem's own gains), or None."""
        return next((s for s in self.sim_sets if s.label == "paper"), None)

    def results(self):
        return (self.report or {}).get("results", [])

    def problem_gain_points(self):
        """[(label, gains, condition (21) margin)] of the problem's own gains: the 'paper'
        simulation folder's per-case gains, else those of the reference (last) set of the
        first comparison."""
        paper = self.paper_set()
        if paper is not None:
            pts = [("paper %s" % c.get("case"), c["gains"], num(c.get("condition21_margin_initial")))
                   for c, _ in paper.cases if isinstance(c.get("gains"), dict)]
            if pts:
                return pts
        for cmp in self.comparisons:
            sets = cmp.get("sets") or []
            gains = (cmp.get("gains") or {}).get(sets[-1]) if sets else None
            margins = (cmp.get("condition21_margin") or {}).get(sets[-1]) or {}
            if isinstance(gains, dict):
                return [("%s %s" % (sets[-1], c), d, num(margins.get(c)))
                        for c, d in gains.items() if isinstance(d, dict)]
        return []


def result_name(res, i, n):
    if res.get("case"):
        return "tuned (%s)" % res["case"]
    return "tuned" if n == 1 else "tuned #%d" % (i + 1)
