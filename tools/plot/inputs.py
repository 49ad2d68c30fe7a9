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


def listed(v):
    """v if it is a list, else an empty one (for a malformed input)."""
    return v if isinstance(v, list) else []


def dicts(values):
    return [v for v in values if isinstance(v, dict)]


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


def case_title(case):
    desc = case.get("description")
    return "%s: %s" % (case.get("case"), desc) if desc else str(case.get("case"))


def diverged_text(case):
    if case.get("diverged"):
        tf = case.get("t_fail")
        return "DIVERGED at t = %s s" % fmt(num(tf)) if tf is not None else "DIVERGED"
    return ""


# ----------------------------------------------------------------------------------------------
# the runs under DIR and their problems


class Run:
    """A folder one sltune command wrote: its kind (simulation, tune, front, compare, verify),
    path, what was read from it, and the problem it names (compare.json and verify.json name
    none: None)."""

    def __init__(self, kind, path, content, problem=None, slot=None):
        self.kind, self.path, self.content = kind, path, content
        self.problem = problem if isinstance(problem, str) and problem else None
        self.slot = slot  # what a report holds one of: "tune", "compare", "verify", "front peak"

    def labels(self):
        """The gain sets a comparison or verification ran (named by their gain files' folders)."""
        if self.kind == "compare":
            return unique(lab for c in self.content for lab in listed(c.get("sets")))
        return listed(self.content.get("sets")) if self.kind == "verify" else []

    def gains(self):
        """The gain sets the run holds (a tune's results, a comparison's sets, a simulation's
        cases, a front's points), each as a tuple of DESIGN_KEYS."""
        if self.kind == "tune":
            sets = [r.get("design") for r in dicts(listed((self.content[0] or {}).get("results")))]
        elif self.kind == "compare":
            per_set = [g for c in self.content if isinstance(c.get("gains"), dict)
                       for g in c["gains"].values()]
            sets = [g for per_case in dicts(per_set) for g in per_case.values()]
        elif self.kind == "simulation":
            sets = [c.get("gains") for c, _ in self.content.cases]
        else:
            sets = [p.get("gains") for p in dicts(listed(self.content.get("front")))] \
                if self.kind == "front" else []
        return {tuple(num(g.get(k)) for k in DESIGN_KEYS) for g in dicts(sets)}

    def ran_gains_of(self, other):
        """Whether other is a tune whose gains this run ran (by its folder's name)."""
        return other.kind == "tune" and os.path.basename(other.path) in self.labels()

    def shares_gains(self, other):
        return bool(self.gains() & other.gains())


class Refusal(Exception):
    """Runs that cannot go into one report per problem; the message is one line."""


def read_runs(dirpath, filenames, log):
    """The runs of one folder (a tune may hold a front.json too)."""
    runs = []
    join = lambda name: os.path.join(dirpath, name)  # noqa: E731
    if "summary.json" in filenames:
        summary = log.load_json(join("summary.json"))
        if isinstance(summary, dict) and isinstance(summary.get("cases"), list):
            s = SimSet(None, dirpath, summary, log)
            if s.cases:
                runs.append(Run("simulation", dirpath, s, summary.get("problem")))
    report = log.load_json(join("report.json")) if "report.json" in filenames else None
    report = report if isinstance(report, dict) else None
    slice_path = join("condition21_slice.csv")
    slice_path = slice_path if "condition21_slice.csv" in filenames else None
    if report or slice_path:
        runs.append(Run("tune", dirpath, (report, slice_path), (report or {}).get("problem"), "tune"))
    if "front.json" in filenames:
        f = log.load_json(join("front.json"))
        if isinstance(f, dict) and isinstance(f.get("front"), list) \
                and f.get("front_of", "peak") in ("peak", "settled"):
            runs.append(Run("front", dirpath, f, f.get("problem"), "front " + f.get("front_of", "peak")))
    if "compare.json" in filenames:
        c = log.load_json(join("compare.json"))
        c = [x for x in ([c] if isinstance(c, dict) else c) if isinstance(x, dict)] \
            if isinstance(c, (dict, list)) else []
        if c:
            runs.append(Run("compare", dirpath, c, None, "compare"))
    if "verify.json" in filenames:
        v = log.load_json(join("verify.json"))
        if isinstance(v, dict):
            runs.append(Run("verify", dirpath, v, None, "verify"))
    return runs


def find_runs(root, log):
    """Every run at any depth under root, whatever the folders' names, in sorted order. Not
    looked into: figures/, hidden folders and a front's own front/ (its points' tunes are the
    front's). A tune in root itself is refused: the report would replace its report.md."""
    runs = []
    for dirpath, dirnames, filenames in os.walk(root):
        skip = {"figures", "front"} if "front.json" in filenames else {"figures"}
        dirnames[:] = sorted(d for d in dirnames if d not in skip and not d.startswith("."))
        runs += read_runs(dirpath, filenames, log)
    if any(r.kind == "tune" and r.path == root for r in runs):
        raise Refusal("%s holds a tune (its own report.md is the tune's); plot the folder that "
                      "holds it" % root)
    return runs


def inside(path, folder):
    return path == folder or path.startswith(os.path.join(folder, ""))


def rel(path, root):
    return os.path.relpath(path, root).replace(os.sep, "/")


def nearest_problem(root, run, groups):
    """The problem of a run that names none of the groups' (a comparison, a verification, a
    simulation of another problem file): that of the runs in the nearest folder above it; where
    that folder holds several problems' runs, the one whose tune it ran the gains of, else the
    one with a run that holds gains it holds."""
    where = os.path.dirname(run.path) if run.path != root else root
    while True:
        near = [p for p, rs in groups.items() if any(inside(r.path, where) for r in rs)]
        if len(near) == 1:
            return near[0]
        if near:
            for link in (Run.ran_gains_of, Run.shares_gains):
                linked = [p for p in near if any(link(run, r) for r in groups[p])]
                if len(linked) == 1:
                    return linked[0]
            raise Refusal("%s: cannot tell which problem's runs it goes with (%s, beside it in %s); "
                          "put each problem's runs in a folder of their own"
                          % (run.path, " or ".join(near), where))
        where = os.path.dirname(where)


KIND_WORDS = {"tune": "tunes", "compare": "comparisons", "verify": "verifications",
              "front peak": "fronts of peak budgets", "front settled": "fronts of settled allowances"}


def by_problem(root, runs):
    """{problem: its runs}. A run's problem is the name (`problem`) report.json, front.json and
    summary.json give; the problems are those of the tunes and fronts (else of the simulations).
    A run that names none of them goes with the runs nearest to it (nearest_problem). A report
    shows one tune, comparison and verification and one front of each kind: two of one problem
    are refused."""
    names = unique(r.problem for r in runs if r.kind in ("tune", "front")) or \
        unique(r.problem for r in runs if r.kind == "simulation")
    groups = {n: [] for n in names} if len(names) > 1 else {names[0] if names else None: []}
    # the named runs first, then the comparisons and verifications, then the other simulations
    for r in sorted(runs, key=lambda r: (r.problem not in groups, r.kind == "simulation")):
        p = r.problem if r.problem in groups else next(iter(groups)) if len(groups) == 1 \
            else nearest_problem(root, r, groups)
        groups[p].append(r)
    for p, rs in groups.items():
        rs.sort(key=runs.index)
        for slot, word in KIND_WORDS.items():
            same = [r for r in rs if r.slot == slot]
            if len(same) > 1:
                files = unique((r.content[0] or {}).get("problem_file") for r in same) \
                    if slot == "tune" else []
                raise Refusal("%s are %s of %s%s; a report shows one: plot them from folders of "
                              "their own" % (" and ".join(r.path for r in same), word,
                                             p or "one problem", " (problem files %s)"
                                             % ", ".join(files) if len(files) > 1 else ""))
    return groups


def home_of(root, runs):
    """The folder that holds a problem's runs: the deepest one above all of them."""
    return os.path.commonpath([os.path.dirname(r.path) if r.path != root else root for r in runs])


# ----------------------------------------------------------------------------------------------
# everything in one report


class Inputs:
    """What one report shows: simulation sets, the tune report and its slice, the comparisons."""

    def __init__(self, root, sim_sets, report, slice_path, comparisons, fronts=(), verify=None,
                 tune_dir=None):
        self.root = root
        self.sim_sets = sim_sets
        self.report = report          # report.json as a dict, or None
        self.slice_path = slice_path  # condition21_slice.csv, or None
        self.comparisons = comparisons  # compare.json's plant sets (a list, maybe empty)
        self.fronts = list(fronts)    # front.json files as dicts (tune --front), one per kind
        self.verify = verify          # verify.json as a dict, or None
        self.tune_dir = tune_dir      # the tune's folder, or None

    @classmethod
    def from_runs(cls, root, runs):
        """The report of `runs` (of one problem, from by_problem); the simulation sets are
        labelled by their folders' paths under root, the 'paper' folder first."""
        one = lambda kind: next((r for r in runs if r.kind == kind), None)  # noqa: E731
        tune, cmp, ver = one("tune"), one("compare"), one("verify")
        sim_sets = [r.content for r in runs if r.kind == "simulation"]
        for s in sim_sets:
            where = os.path.relpath(s.path, root)
            s.label = os.path.basename(os.path.abspath(s.path)) if where == "." \
                else where.replace(os.sep, "-")
        sim_sets.sort(key=lambda s: (s.label != "paper", s.label))
        for i, s in enumerate(sim_sets):
            s.colour = PALETTE[i % len(PALETTE)]
        report, slice_path = tune.content if tune else (None, None)
        return cls(root, sim_sets, report, slice_path, cmp.content if cmp else [],
                   [r.content for r in runs if r.kind == "front"],
                   ver.content if ver else None, tune.path if tune else None)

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
