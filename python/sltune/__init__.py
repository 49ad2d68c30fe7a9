"""sltune: simulate, score and tune the simple-learning (SL) robust tracking controller.

The Python face of the C++ library (docs/python.md). Every long call (``simulate``,
``evaluate``, ``tune``, ``compare``) runs in C++ with the GIL released, and its results are
bitwise those of the ``sltune`` command line for the same inputs::

    import sltune
    p = sltune.load_problem("problems/ppr_paper.yaml")
    run = p.simulate("case_I")               # dict of NumPy arrays: t, q, qdot, u, ...
    tp = sltune.load_tune_problem("problems/ppr_robust.yaml")
    tp.evaluate(tp.space.start)              # objective, constraints, per-(case, mode) costs
    result = sltune.tune(tp, "out/tune", max_evals=200)
    sltune.compare(tp, gains=[result], paper=True)

A *design* is the 7 SL parameters ``k1d k2d alpha1 alpha2 alpha_d k1_0 k2_0`` (``DESIGN_NAMES``):
a dict of those names, or a sequence of 7 numbers in that order. *Gains* (for a whole problem)
are a design (used for every case), a dict of case name to design, a gain file's path, the dict
``read_gains`` returns, or a ``TuneResult``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core

__all__ = [
    "ConfigError", "OutputError", "Problem", "TuneProblem", "DesignSpace", "TuneResult",
    "Controller", "Robot",
    "load_problem", "load_tune_problem", "tune", "compare", "verify", "read_gains", "write_gains",
    "plot",
    "DESIGN_NAMES", "FEASIBILITY_TOLERANCE", "__version__",
]

__version__ = _core.version
DESIGN_NAMES: tuple = tuple(_core.design_names)
#: A constraint value up to this counts as met (as in the tuner).
FEASIBILITY_TOLERANCE: float = _core.feasibility_tolerance


class ConfigError(ValueError):
    """Bad input (a problem or gain file, an option): the CLI's one-line message.

    ``str(e)`` is the message the CLI prints (``FILE:LINE:COL: what is wrong``); ``file``,
    ``line`` and ``column`` (1-based; None where the mistake has no position, e.g. a missing
    file) say where, ``message`` what.
    """

    def __init__(self, text: str, file: Optional[str] = None, line: Optional[int] = None,
                 column: Optional[int] = None, message: Optional[str] = None):
        super().__init__(text)
        self.file, self.line, self.column = file, line, column
        self.message = text if message is None else message


class OutputError(OSError):
    """An output that could not be written (full disk, read-only folder); the CLI exits 3.

    ``str(e)`` is ``PATH: what failed: reason``; ``filename`` is the path.
    """

    def __init__(self, text: str, file: Optional[str] = None, line: Optional[int] = None,
                 column: Optional[int] = None, message: Optional[str] = None):
        super().__init__(text)
        self.filename = file
        self.message = text if message is None else message

    def __str__(self) -> str:
        return self.args[0]


_core._register_errors(ConfigError, OutputError)

PathLike = Union[str, "os.PathLike[str]"]
DesignLike = Union[Mapping[str, float], Sequence[float], np.ndarray]


def _design(d: DesignLike) -> np.ndarray:
    """A design as 7 floats (ValueError for unknown or missing names, a wrong shape, NaN)."""
    if isinstance(d, Mapping):
        unknown = [k for k in d if k not in DESIGN_NAMES]
        missing = [k for k in DESIGN_NAMES if k not in d]
        if unknown or missing:
            raise ValueError("a design names k1d k2d alpha1 alpha2 alpha_d k1_0 k2_0"
                             + (f"; unknown: {', '.join(map(str, unknown))}" if unknown else "")
                             + (f"; missing: {', '.join(missing)}" if missing else ""))
        d = [d[k] for k in DESIGN_NAMES]
    a = np.asarray(d, dtype=float)
    if a.shape != (7,):
        raise ValueError(f"a design is 7 numbers ({' '.join(DESIGN_NAMES)}), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("a design must be finite, got " + np.array2string(a))
    return a


def _as_dict(values: Sequence[float]) -> Dict[str, float]:
    return {k: float(v) for k, v in zip(DESIGN_NAMES, values)}


def _per_case(core: "_core.Problem", gains: Any) -> np.ndarray:
    """One design per case of the problem (a (cases, 7) array) from any form of gains."""
    own = core.designs()
    if gains is None:
        return own
    if isinstance(gains, TuneResult):
        gains = gains.gain_set
    if isinstance(gains, (str, os.PathLike)):
        gains = _core.read_gains(os.fspath(gains), core)
    if isinstance(gains, Mapping) and "cases" in gains and "all" in gains:  # a gain set
        out = own.copy()
        for i, name in enumerate(core.cases):
            if name in gains["cases"]:
                out[i] = _design(gains["cases"][name])
            elif gains["all"] is not None:
                out[i] = _design(gains["all"])
            else:
                raise ValueError(f"no gains for case '{name}'")
        return out
    if isinstance(gains, Mapping) and gains and all(k in core.cases for k in gains):
        out = own.copy()
        for name, d in gains.items():
            out[core.cases.index(name)] = _design(d)
        return out
    return np.tile(_design(gains), (len(core.cases), 1))


class Problem:
    """A problem file's simulation part: the true plant, the controller's model, the cases.

    Made by ``load_problem``. Attributes: ``name``, ``source`` (the file), ``cases`` (names),
    ``coordinates`` (``['x', 'y', 'theta']`` for the PPR robot), ``mode`` (the file's default),
    ``step``, ``steps``, ``truth`` and ``nominal`` (the plants' parameters).
    """

    def __init__(self, core: "_core.Problem"):
        self._core = core

    name = property(lambda self: self._core.name)
    source = property(lambda self: self._core.source)
    cases = property(lambda self: list(self._core.cases))
    coordinates = property(lambda self: list(self._core.coordinates))
    mode = property(lambda self: self._core.mode)
    step = property(lambda self: self._core.step)
    steps = property(lambda self: self._core.steps)
    truth = property(lambda self: dict(self._core.truth),
                     doc="The true plant's physical parameters, by name (PPR: m1 m2 m3 J3 l).")
    nominal = property(lambda self: dict(self._core.nominal),
                       doc="The controller's nominal model's parameters, by name.")

    def gains(self) -> Dict[str, Dict[str, float]]:
        """The problem's own gains (the paper's): case name -> design dict."""
        return {c: _as_dict(d) for c, d in zip(self.cases, self._core.designs())}

    def simulate(self, case: Union[str, int], mode: Optional[str] = None,
                 gains: Any = None) -> Dict[str, Any]:
        """Runs one case (the reference rollout, as ``sltune simulate``).

        ``mode``: ``"continuous"`` or ``"sampled"``; None takes the problem file's. ``gains``:
        None (the case's own), a design, or gains for the whole problem (module docstring).
        Returns a dict of NumPy arrays, one row per sample: ``t`` (n,), ``q``, ``qdot``,
        ``reference``, ``error`` (= reference - q), ``u``, ``dhat`` (n, dof), ``k1``, ``k2`` (n,);
        ``summary``, the case's entry of the CLI's summary.json (ISE, RMS, peaks, margins);
        with a real loop (docs/real-arm.md) also ``q_meas``, ``qdot_meas`` (what the controller
        read) and ``torque`` (what the joints got);
        ``diverged`` and ``t_fail``. The arrays are views into one array of the trace, the
        CSV's columns (``columns``) in order.
        """
        names = self.cases
        index = case if isinstance(case, int) else (names.index(case) if case in names else -1)
        if not 0 <= index < len(names):
            raise ValueError(f"no case {case!r} in problem {self.name}; cases: {', '.join(names)}")
        modes = {None: -1, "continuous": 0, "sampled": 1}
        if mode not in modes:
            raise ValueError(f"mode: expected 'continuous' or 'sampled', got {mode!r}")
        design = None if gains is None else _per_case(self._core, gains)[index]
        rows, summary = self._core.simulate(index, modes[mode], design)
        n = len(self.coordinates)
        s = json.loads(summary)["cases"][0]
        q, qdot, ref = rows[:, 1:1 + n], rows[:, 1 + n:1 + 2 * n], rows[:, 1 + 2 * n:1 + 3 * n]
        out = {
            "t": rows[:, 0], "q": q, "qdot": qdot, "reference": ref, "error": ref - q,
            "u": rows[:, 1 + 3 * n:1 + 4 * n], "k1": rows[:, 1 + 4 * n],
            "k2": rows[:, 2 + 4 * n], "dhat": rows[:, 3 + 4 * n:3 + 5 * n],
            "columns": self._core.columns,
            "trace": rows, "summary": s, "diverged": s["diverged"], "t_fail": s["t_fail"],
        }
        if rows.shape[1] > 3 + 5 * n:  # a real loop: what the controller read, the joint got
            at = 3 + 5 * n
            out["q_meas"], out["qdot_meas"], out["torque"] = (
                rows[:, at + j * n:at + (j + 1) * n] for j in range(3))
        return out

    def reference(self, case: Union[str, int], t: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The reference of ``case`` at the times ``t`` (s): ``(r, rdot, rddot)``, each
        (len(t), dof), as the rollout evaluates it (what a deployed loop feeds
        ``Controller.step``)."""
        names = self.cases
        index = case if isinstance(case, int) else (names.index(case) if case in names else -1)
        if not 0 <= index < len(names):
            raise ValueError(f"no case {case!r} in problem {self.name}; cases: {', '.join(names)}")
        return self._core.reference(index, np.atleast_1d(np.asarray(t, dtype=float)))

    def check(self, gains: Any = None) -> Dict[str, float]:
        """Condition (21) margin at (k1_0, k2_0) per case, as ``sltune check``: case -> margin
        (the gains pass where every margin is > 0)."""
        return dict(zip(self.cases, self._core.margins(_per_case(self._core, gains))))

    def __repr__(self) -> str:
        return f"<sltune.Problem {self.name} ({self.source}): cases {', '.join(self.cases)}>"


@dataclass(frozen=True)
class DesignSpace:
    """The search space of a tune: per design parameter its bounds (natural units; equal for a
    fixed one), whether it is fixed and searched on a log scale, and the start point."""

    names: tuple
    lower: np.ndarray
    upper: np.ndarray
    fixed: np.ndarray
    log: np.ndarray
    start: np.ndarray
    free: tuple  #: indices of the free parameters (the x of to_x / from_x)

    def bounds(self) -> List[tuple]:
        """(lower, upper) per parameter, e.g. for scipy.optimize."""
        return list(zip(self.lower.tolist(), self.upper.tolist()))


class TuneProblem:
    """A problem file with its tuning sections: what ``sltune tune`` optimises.

    Made by ``load_tune_problem``. ``problem`` is its simulation part (a ``Problem``),
    ``space`` the design space, ``modes`` the objective's modes, ``options`` the optimizer
    section, ``threads`` the rollouts ``evaluate`` runs in parallel (0: all cores).
    """

    def __init__(self, core: "_core.TuneProblem"):
        self._core = core
        self.problem = Problem(core.problem)
        s = core.space()
        self.space = DesignSpace(DESIGN_NAMES, np.array(s["lower"]), np.array(s["upper"]),
                                 np.array(s["fixed"]), np.array(s["log"]), np.array(s["start"]),
                                 tuple(s["free"]))

    source = property(lambda self: self.problem.source)
    cases = property(lambda self: self.problem.cases)
    modes = property(lambda self: list(self._core.modes))
    options = property(lambda self: dict(self._core.options),
                       doc="The problem file's optimizer section, every tune option: stages, "
                           "max_evals (per stage), multistart, restarts, seed, xtol_rel, "
                           "ftol_rel, time_limit, stall_evals, stall_rel, per_case, threads.")
    description = property(lambda self: self._core.description)

    @property
    def threads(self) -> int:
        return self._core.threads

    @threads.setter
    def threads(self, n: int) -> None:
        self._core.threads = int(n)

    def evaluate(self, x: Any, gradient: bool = False) -> Dict[str, Any]:
        """Scores designs as the tuner does: the training plants, every case, the problem's own
        gains as the reference of relative limits and normalisation.

        ``x``: one design (a dict or 7 numbers) or an (n, 7) array, run as one parallel batch
        (a design per thread). Returns a dict: ``objective``, ``feasible`` (every constraint
        <= FEASIBILITY_TOLERANCE), ``diverged`` (training rollouts), ``constraints`` (values,
        <= 0 when met) and ``constraint_names``, ``constraint_dict``, ``costs`` (cases x modes:
        the aggregated cost per (case, mode); ``cases`` and ``modes`` name the axes); with
        ``gradient`` also ``gradient`` (7,) and ``constraint_gradients`` (constraints, 7), exact
        derivatives (ceres::Jet) in natural units. For a batch every entry gains a first axis n.
        """
        if isinstance(x, Mapping):
            a, one = _design(x), True
        else:
            a = np.asarray(x, dtype=float)
            one = a.ndim == 1
            if one:
                a = _design(a)
            elif a.ndim != 2 or a.shape[1] != 7 or a.shape[0] == 0:
                raise ValueError(f"designs: expected shape (7,) or (n, 7), got {a.shape}")
            elif not np.all(np.isfinite(a)):
                bad = sorted(set(np.nonzero(~np.isfinite(a))[0].tolist()))
                raise ValueError(f"designs {bad} are not finite")
        r = self._core.evaluate(np.ascontiguousarray(a), gradient)
        nc, nm = len(self.cases), len(self.modes)
        r["costs"] = r["costs"].reshape(-1, nc, nm)
        r["cases"], r["modes"] = self.cases, self.modes
        if one:
            for k in ("objective", "constraints", "costs", "diverged", "feasible", "gradient",
                      "constraint_gradients"):
                if k in r:
                    r[k] = r[k][0]
            r["objective"] = float(r["objective"])
            r["feasible"] = bool(r["feasible"])
            r["diverged"] = int(r["diverged"])
            r["constraint_dict"] = dict(zip(r["constraint_names"], r["constraints"].tolist()))
        return r

    def plants(self, set: str = "validation") -> np.ndarray:
        """The true plants of a set (``"training"``, ``"validation"`` or ``"holdout"``) as an
        (n, p + 1) array: a row per plant, the plant's physical parameters then the scale on the
        disturbance (columns named by ``plant_columns``)."""
        return self._core.plants(set)[0]

    @property
    def plant_columns(self) -> List[str]:
        """Column names of ``plants``: the plant's parameters, then ``disturbance_scale``."""
        return list(self._core.plants("training")[1])

    def plant_labels(self, set: str = "validation") -> List[str]:
        """The labels of ``plants(set)``'s rows (``true``, ``train:3``, ...)."""
        return list(self._core.plants(set)[2])

    def to_x(self, design: DesignLike) -> np.ndarray:
        """The optimiser's coordinates of a design: its free parameters, log of the positive
        ones searched on a log scale (as the tuner searches)."""
        return np.array(self._core.to_x(_design(design)))

    def from_x(self, x: Sequence[float]) -> np.ndarray:
        """The design (7 numbers) at optimiser coordinates ``x`` (fixed parameters filled in)."""
        return np.array(self._core.from_x(np.asarray(x, dtype=float)))

    def x_bounds(self) -> tuple:
        """(lower, upper) of ``to_x``'s coordinates."""
        lo, hi = self._core.x_bounds()
        return np.array(lo), np.array(hi)

    def __repr__(self) -> str:
        return f"<sltune.TuneProblem {self.problem.name} ({self.source})>"


@dataclass
class TuneResult:
    """The outcome of ``tune``.

    ``gains`` the tuned design (a dict; per case a dict of case -> dict when tuned per case),
    ``objective`` its training objective, ``feasible``, ``evaluations``, ``verdict`` the line the
    CLI prints (adopt or not against the problem's own gains on validation and the true plant),
    ``adopt`` and ``reasons``, ``worse`` every criterion on which the tuned gains are worse
    than the problem's own (dicts: criterion, ratio, where; divergence first, then the largest
    ratio), ``box`` what the verdict's run of the uncertainty box found (a dict:
    search_plants, certificate_plants, diverging, certificate_diverged, divergence_bound, ...;
    None when not run), ``neighbourhood`` the rounded and +-1 % gains (designs, diverged,
    lost, worst_ise_ratio, worst; None when not run), ``at_bounds`` the tuned parameters that
    ended on a bound of the problem's design box (dicts: name, bound "lower" or "upper", value,
    and case when tuned per case; widen design.NAME.min or .max to let the tuner go on),
    ``interrupted``, ``out`` the folder (None
    without files),
    ``gain_set`` what gains.yaml holds (``write_gains`` writes it), ``report`` report.json's
    content, ``summary`` the CLI's printout. A front (``front=[...]``) keeps one per budget in
    ``sets``, the first also on the result itself.
    """

    gains: Any
    objective: Any
    feasible: bool
    evaluations: int
    verdict: str
    adopt: bool
    reasons: List[str]
    interrupted: bool
    out: Optional[str]
    gain_set: Dict[str, Any]
    report: Dict[str, Any]
    summary: str
    budget: float = 0.0
    rollouts: int = 0
    seconds: float = 0.0
    brief: str = ""
    worse: List[Dict[str, Any]] = field(default_factory=list)
    box: Optional[Dict[str, Any]] = None
    neighbourhood: Optional[Dict[str, Any]] = None
    at_bounds: List[Dict[str, Any]] = field(default_factory=list)
    sets: List["TuneResult"] = field(default_factory=list, repr=False)

    @staticmethod
    def _of(s: Dict[str, Any], run: Dict[str, Any]) -> "TuneResult":
        designs = [_as_dict(d) for d in s["designs"]]
        per_case = any(s["case_names"])
        report = json.loads(s["report"])
        return TuneResult(
            gains=dict(zip(s["case_names"], designs)) if per_case else designs[0],
            objective=list(s["objectives"]) if per_case else s["objectives"][0],
            feasible=s["feasible"], evaluations=s["evaluations"], verdict=s["verdict"],
            adopt=s["adopt"], reasons=list(s["reasons"]), interrupted=s["interrupted"],
            out=s["dir"], gain_set=s["gain_set"], report=report,
            summary=run["summary"], budget=s["budget"], rollouts=s["rollouts"],
            seconds=s["seconds"], brief=s["brief"], worse=[dict(w) for w in s["worse"]],
            box=report["verdict"]["box"], neighbourhood=report["verdict"]["neighbourhood"],
            at_bounds=[dict(b) for b in s["at_bounds"]])


def load_problem(path: PathLike) -> Problem:
    """Loads a problem file (``problems/*.yaml``) for simulation; ConfigError on any mistake."""
    return Problem(_core.Problem.load(os.fspath(path)))


def load_tune_problem(path: PathLike, threads: int = 0) -> TuneProblem:
    """Loads a problem file with its tuning sections (uncertainty, objective, constraints,
    design, optimizer); ``threads`` of ``evaluate`` (0: all cores). ConfigError on any mistake."""
    tp = TuneProblem(_core.TuneProblem.load(os.fspath(path)))
    tp.threads = threads
    return tp


def _tune_problem(problem: Union[TuneProblem, PathLike]) -> TuneProblem:
    return problem if isinstance(problem, TuneProblem) else load_tune_problem(problem)


def tune(problem: Union[TuneProblem, PathLike], out: Optional[PathLike] = None, *,
         stages: Optional[Sequence[str]] = None, max_evals: Optional[int] = None,
         restarts: Optional[int] = None, multistart: Optional[int] = None,
         per_case: Optional[bool] = None, front: Optional[Sequence[float]] = None,
         threads: int = 0, seed: Optional[int] = None, resume: bool = False,
         overwrite: bool = False, front_from: Optional[PathLike] = None, front_of: str = "peak",
         progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
         box: bool = True) -> TuneResult:
    """Tunes the SL design as ``sltune tune PROBLEM --out OUT`` does, and returns the result.

    ``problem``: a TuneProblem or a problem file. ``out``: the output folder; there the run
    writes what the CLI writes (journal.jsonl, gains.yaml, report.json, report.md,
    condition21_slice.csv; a front: front.json and front/<budget>/) and takes the folder's
    lock. A folder that already holds a tune (its journal or gains) or a front is refused
    (ConfigError) unless ``resume=True`` continues it or ``overwrite=True`` replaces it.
    ``out=None`` tunes without any file (no journal, so no ``resume``); the result still
    carries the gains, the verdict and report.json's content. The other arguments override
    the problem's optimizer section like the CLI's options (``stages`` = ``--optimizer``,
    ``front`` = ``--front``, ``front_of`` = ``--front-of``: "peak" or "settled", what the
    front's budgets are, ``front_from`` = ``--from``: a finished tune's folder, the front's
    point at the problem's own budget; None keeps the problem's); ``threads`` 0 uses every core.
    ``progress(info)`` is called at most every 0.1 s with a dict: stage, evals, max_evals,
    best, feasible, violation, elapsed. ``box=False`` (the CLI's ``--no-box``) is a quick look:
    the verdict judges the validation plants alone, without the run of the uncertainty box and
    of the gains' neighbourhood it otherwise needs to adopt (``TuneResult.box`` is then None).

    Ctrl-C (in the main thread, where Python takes signals) or an exception from ``progress``
    stops the run before its next evaluation; the best gains so far and the reports are
    written, marked interrupted, as the CLI does, and then the KeyboardInterrupt (or the
    exception) is raised, with the stopped run's TuneResult as its ``result`` attribute (its
    gains are the best so far, also with ``out=None``). ConfigError for bad options,
    OutputError for an output that cannot be written.
    """
    tp = _tune_problem(problem)
    try:
        run = _core.tune(tp._core, None if out is None else os.fspath(out),
                         None if stages is None else list(stages), max_evals, multistart,
                         restarts, per_case, [] if front is None else [float(b) for b in front],
                         int(threads), seed, bool(resume), bool(overwrite),
                         None if front_from is None else os.fspath(front_from), str(front_of),
                         progress, bool(box))
    except BaseException as e:
        stopped = e.__dict__.pop("sltune_run", None) if hasattr(e, "__dict__") else None
        if stopped is not None:
            e.result = _result(stopped)
        raise
    return _result(run)


def _result(run: Dict[str, Any]) -> "TuneResult":
    sets = [TuneResult._of(s, run) for s in run["sets"]]
    first = sets[0]
    first.sets = sets
    return first


def _label(gains: Any, i: int) -> str:
    if isinstance(gains, (str, os.PathLike)):
        path = os.fspath(gains)
        return (os.path.basename(os.path.dirname(path))
                or os.path.splitext(os.path.basename(path))[0])
    if isinstance(gains, TuneResult):
        return os.path.basename(os.path.normpath(gains.out)) if gains.out else "tuned"
    return f"set {i + 1}"


def _labelled(tp: TuneProblem, gains: Sequence[Any]) -> Tuple[List[str], np.ndarray]:
    """The labels and the (sets, cases, 7) designs of compare's and verify's ``gains``."""
    labels, designs = [], []
    for i, g in enumerate(gains):
        if isinstance(g, tuple) and len(g) == 2 and isinstance(g[0], str):
            label, g = g
        else:
            label = _label(g, i)
        labels.append(label)
        designs.append(_per_case(tp.problem._core, g))
    return labels, np.array(designs, dtype=float).reshape((len(designs), len(tp.cases), 7))


def compare(problem: Union[TuneProblem, PathLike], gains: Sequence[Any], paper: bool = True,
            threads: int = 0, out: Optional[PathLike] = None,
            overwrite: bool = False) -> Dict[str, Any]:
    """Compares gain sets on the validation plants and the true plant, as ``sltune compare``.

    ``gains``: a list of gains (module docstring); an entry may be a ``(label, gains)`` pair,
    else it is labelled as the CLI labels a file (its folder's name) or "set N". ``paper``:
    also the problem's own gains (the last set, the reference of the verdicts). Returns
    compare.json's content as Python objects; with ``out`` also writes compare.json and
    compare.md there, as the CLI does (a folder holding another comparison is refused unless
    ``overwrite=True``).
    """
    tp = _tune_problem(problem)
    labels, designs = _labelled(tp, gains)
    text = _core.compare(tp._core, labels, designs, bool(paper), int(threads),
                         "" if out is None else os.fspath(out), bool(overwrite))
    return json.loads(text)


def verify(problem: Union[TuneProblem, PathLike], gains: Sequence[Any] = (), paper: bool = True,
           points: int = 1024, iterations: int = 40, epsilon: float = 0.01, beta: float = 1e-3,
           budget: float = 0.0, seed: int = 1, threads: int = 0,
           out: Optional[PathLike] = None, overwrite: bool = False) -> Dict[str, Any]:
    """The worst plant of the uncertainty box per gain set and (case, mode), and the scenario
    certificate, as ``sltune verify`` (docs/cli.md says what each number means and what the
    bound assumes).

    ``gains`` as for :func:`compare`; ``paper``: also the problem's own gains, the reference (the
    last set). ``points``: Sobol points of the search after the box's corners; ``iterations``:
    compass-search iterations per target; ``epsilon``, ``beta``: the certificate's level and
    1 - confidence (N = ceil(ln beta / ln(1 - epsilon)) i.i.d. uniform plants); ``budget``: a
    peak |u_i| above budget x the reference's worst case is a violation (0: what the verdict
    allows unseen plants, the problem's peak_u_unseen, else its peak_u_relative; a problem
    without either has no relative condition, only divergence and its absolute limits, as
    ``certificate.conditions`` says). Returns verify.json's content; with
    ``out`` also writes verify.json and verify.md there, as the CLI does (refused over another
    verification unless ``overwrite=True``).
    """
    tp = _tune_problem(problem)
    labels, designs = _labelled(tp, gains)
    text = _core.verify(tp._core, labels, designs,
                        bool(paper), int(points), int(iterations), float(epsilon), float(beta),
                        float(budget), int(seed), int(threads),
                        "" if out is None else os.fspath(out), bool(overwrite))
    return json.loads(text)


class Controller:
    """The SL controller a gain file describes, as a robot's control loop runs it: the
    ``sampled`` reading of the rollout one sample at a time, so that its u is bit for bit the
    one the gains were scored with (C++: ``sltune::control::SampledController``).

    ``gains_file``: a gain file of a URDF problem as ``tune`` (or ``write_gains`` with the
    problem) writes it; ``case``: the case whose gains to use (None: the file's one design, or
    its only case); ``urdf``: the robot's URDF instead of the path the file records. The URDF's
    SHA-256 must be the recorded one. ConfigError otherwise.

    Each sample: ``u = c.step(q, qdot, r, rdot, rddot)`` (arrays of ``dof`` numbers; ValueError
    for another length), then hold u until the next, ``sample_time`` seconds later. ``k1``,
    ``k2``, ``dhat``: what the next step uses; ``reset()`` starts again from the file's k1_0,
    k2_0 and d_hat = 0. ``gravity(q)``: the nominal model's g(q), for a driver that adds its own
    gravity compensation and so must be sent u - gravity(q).
    """

    def __init__(self, gains_file: PathLike, case: Optional[str] = None,
                 urdf: Optional[PathLike] = None):
        self._core = _core.Controller(os.fspath(gains_file), case or "",
                                      "" if urdf is None else os.fspath(urdf))

    def step(self, q: Any, qdot: Any, r: Any, rdot: Any, rddot: Any) -> np.ndarray:
        return self._core.step(q, qdot, r, rdot, rddot)

    def gravity(self, q: Any) -> np.ndarray:
        return self._core.gravity(q)

    def reset(self) -> None:
        self._core.reset()

    k1 = property(lambda self: self._core.k1)
    k2 = property(lambda self: self._core.k2)
    dhat = property(lambda self: self._core.dhat)
    dof = property(lambda self: self._core.dof)
    sample_time = property(lambda self: self._core.sample_time)

    def __repr__(self) -> str:
        return f"<sltune.Controller {self.dof} joints at {self.sample_time} s>"


class Robot:
    """A problem's simulated arm for a control loop to drive, one sample at a time: the plant
    of the ``sampled`` reading, with the problem's RK4 substeps, the case's disturbance and the
    real loop around it (its delay, sensing and drive, elastic joints: docs/real-arm.md).

    ``Robot(problem, case, plant=None)``: the case's initial state on the problem's true plant;
    ``plant``: ``"nominal"`` for the controller's own model, or a dict of parameter -> value
    (names as ``Problem.truth`` lists them: a plant of the uncertainty box, say) set on the
    true plant. Each sample: ``q, qdot = robot.read()`` (what the controller reads: through the
    sensing, if the problem has one), then ``robot.write(u)`` (or ``step(u)``) runs the sample
    under command u. ``q``, ``qdot``: the true state; ``torque``: what the joints got at the
    last sample's start; ``t``, ``sample``; ``running()``: inside the case's horizon and not
    diverged; ``reset()``: back to the start. A ``Controller`` on ``read()`` writing its u
    reproduces ``Problem.simulate(case, "sampled")`` bit for bit.
    """

    def __init__(self, problem: Problem, case: str, plant: Union[str, Mapping[str, float], None] = None):
        if isinstance(problem, TuneProblem):
            problem = problem.problem
        if case not in problem.cases:
            raise ValueError(f"no case {case!r} in problem {problem.name}; "
                             f"cases: {', '.join(problem.cases)}")
        if plant not in (None, "nominal") and not isinstance(plant, Mapping):
            raise ValueError(f"plant: expected None, 'nominal' or a dict of parameters, got {plant!r}")
        overrides = dict(plant) if isinstance(plant, Mapping) else {}
        self._core = _core.Robot(problem._core, problem.cases.index(case),
                                 {str(k): float(v) for k, v in overrides.items()}, plant == "nominal")
        self._steps = problem.steps

    def read(self) -> Tuple[np.ndarray, np.ndarray]:
        return self._core.read()

    def step(self, u: Any) -> None:
        self._core.step(u)

    write = step

    def running(self) -> bool:
        return self._core.sample < self._steps and not self._core.diverged

    def reset(self) -> None:
        self._core.reset()

    q = property(lambda self: self._core.q)
    qdot = property(lambda self: self._core.qdot)
    torque = property(lambda self: self._core.torque)
    sample = property(lambda self: self._core.sample)
    t = property(lambda self: self._core.sample * self._core.sample_time)
    diverged = property(lambda self: self._core.diverged)
    dof = property(lambda self: self._core.dof)
    substeps = property(lambda self: self._core.substeps)
    sample_time = property(lambda self: self._core.sample_time)

    def __repr__(self) -> str:
        return f"<sltune.Robot {self.dof} joints at {self.sample_time} s, sample {self.sample}>"


def read_gains(path: PathLike, problem: Union[Problem, TuneProblem, None] = None) -> Dict[str, Any]:
    """Reads a gain file (a ROS 2 parameters file, as ``tune`` writes it).

    Returns ``{"node", "all" (a design dict or None), "cases" (case -> design dict),
    "metadata"}``. With ``problem`` the file is checked against it (known cases, every case
    covered); a file with per-case gains needs it. ConfigError with the position of a mistake.
    """
    core = problem.problem._core if isinstance(problem, TuneProblem) else (
        problem._core if problem is not None else None)
    g = _core.read_gains(os.fspath(path), core)
    g["all"] = None if g["all"] is None else _as_dict(g["all"])
    g["cases"] = {c: _as_dict(d) for c, d in g["cases"].items()}
    return g


def write_gains(path: PathLike, gains: Any, problem: Union[Problem, TuneProblem, None] = None,
                node: str = "sl_controller") -> None:
    """Writes a gain file (atomically; numbers in full precision), as ``tune`` writes them.

    ``gains``: a TuneResult (its gains.yaml, byte for byte), the dict ``read_gains`` returns,
    a design (one for every case) or a dict of case -> design. With ``problem`` the file is
    for that problem: per-case gains must name its cases, and its name and file are recorded,
    with what ``Controller`` needs of it (sample time, modes: a TuneProblem's objective's or a
    Problem's own; for a URDF plant the file, its SHA-256 and the nominal model's overrides).
    OutputError when the file cannot be written.
    """
    if isinstance(gains, TuneResult):
        g = dict(gains.gain_set)
    elif isinstance(gains, Mapping) and "cases" in gains and "all" in gains:
        g = {"node": gains.get("node", node), "all": gains["all"], "cases": gains["cases"],
             "metadata": dict(gains.get("metadata", {}))}
    elif isinstance(gains, Mapping) and gains and not any(k in DESIGN_NAMES for k in gains):
        g = {"node": node, "all": None, "cases": dict(gains), "metadata": {}}
    else:
        g = {"node": node, "all": gains, "cases": {}, "metadata": {}}
    if problem is not None:
        p = problem.problem if isinstance(problem, TuneProblem) else problem
        unknown = [c for c in g["cases"] if c not in p.cases]
        if unknown:
            raise ValueError(f"cases {unknown} are not in problem {p.name}")
        if g["all"] is None and len(g["cases"]) < len(p.cases):
            missing = [c for c in p.cases if c not in g["cases"]]
            raise ValueError(f"no gains for cases {missing}")
        g["metadata"].setdefault("problem", p.name)
        g["metadata"].setdefault("problem_file", p.source)
        modes = problem.modes if isinstance(problem, TuneProblem) else [p.mode]
        for k, v in p._core.deployment_metadata(modes).items():
            g["metadata"].setdefault(k, v)
    g["all"] = None if g["all"] is None else _design(g["all"])
    g["cases"] = {str(c): _design(d) for c, d in g["cases"].items()}
    g["metadata"] = {str(k): str(v) for k, v in g["metadata"].items()}
    _core.write_gains(os.fspath(path), g)


def plot(folder: PathLike) -> List[str]:
    """Figures and report.md/html from the outputs in ``folder`` (simulate, tune, compare), as
    ``sltune plot``: runs the tools/plot package with Debian's /usr/bin/python3 (matplotlib).
    Returns the PNG files written; CalledProcessError when the plot package fails."""
    folder = os.fspath(folder)
    if not os.path.isdir(folder):
        raise ConfigError(f"{folder}: not a folder", folder, None, None, "not a folder")
    candidates = ([os.environ["SLTUNE_PLOT_SCRIPT"]] if os.environ.get("SLTUNE_PLOT_SCRIPT")
                  else []) + list(_core.plot_candidates)
    script = next((c for c in candidates if os.path.exists(c)), None)
    if script is None:
        raise ConfigError(f"{candidates[-1]}: plot package not found", candidates[-1])
    python = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
    started = time.time()
    subprocess.run([python, script, folder], check=True)
    # One report's figures/ in folder, or with runs of several problems one per problem in a
    # report_PROBLEM/ folder under that problem's runs: what this run wrote.
    out = []
    for top, dirs, files in os.walk(folder):
        dirs[:] = [d for d in dirs if not d.startswith(".")]
        if os.path.basename(top) != "figures":
            continue
        out += [os.path.join(top, f) for f in files if f.endswith(".png")
                and os.path.getmtime(os.path.join(top, f)) >= started - 1]
    return sorted(out)
