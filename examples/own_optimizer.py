"""Your own optimiser: scipy.optimize on sltune's evaluator, next to sltune's own tune.

The problem's constraints (condition (21), peak |u| limits, no divergence, ...) become SciPy
inequality constraints; the search runs in the tuner's coordinates (log scale for the positive
parameters, TuneProblem.to_x / from_x) within the design bounds. Both optimisers get the same
number of evaluations, and both report the best feasible point they evaluated.

    PYTHONPATH=build/python /usr/bin/python3 examples/own_optimizer.py --max-evals 200
"""

import argparse
import os

import numpy as np
import scipy.optimize

import sltune

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class Budgeted:
    """problem.evaluate at optimiser coordinates x, each point once, at most `budget` times;
    keeps the best feasible point seen."""

    def __init__(self, tp: sltune.TuneProblem, budget: int, gradient: bool):
        self.tp, self.budget, self.gradient = tp, budget, gradient
        self.cache, self.best = {}, None

    def __call__(self, x):
        key = tuple(np.asarray(x, dtype=float))
        if key not in self.cache:
            if len(self.cache) >= self.budget:
                raise StopIteration
            design = self.tp.from_x(key)
            e = self.tp.evaluate(design, gradient=self.gradient)
            if self.gradient:  # chain rule to x: d design / d x = design on a log scale
                free = list(self.tp.space.free)
                dd = np.where(self.tp.space.log[free], design[free], 1.0)
                e["gradient_x"] = e["gradient"][free] * dd
                e["constraint_gradients_x"] = e["constraint_gradients"][:, free] * dd
            self.cache[key] = e
            if e["feasible"] and (self.best is None or e["objective"] < self.best[1]["objective"]):
                self.best = (design, e)
        return self.cache[key]


def scipy_tune(tp: sltune.TuneProblem, budget: int, method: str):
    gradient = method == "SLSQP"
    f = Budgeted(tp, budget, gradient)
    lo, hi = tp.x_bounds()
    x0 = tp.to_x(tp.space.start)
    tol = sltune.FEASIBILITY_TOLERANCE
    # SciPy's "ineq" means fun(x) >= 0; sltune's constraints are g(x) <= 0 when met.
    con = {"type": "ineq", "fun": lambda x: tol - f(x)["constraints"]}
    if gradient:
        con["jac"] = lambda x: -f(x)["constraint_gradients_x"]
    kw = dict(jac=(lambda x: f(x)["gradient_x"])) if gradient else {}
    try:
        if method == "COBYLA":  # no bounds in SciPy 1.10's COBYLA: as constraints too
            box = {"type": "ineq", "fun": lambda x: np.concatenate([x - lo, hi - x])}
            scipy.optimize.minimize(lambda x: f(x)["objective"], x0, method="COBYLA",
                                    constraints=[con, box],
                                    options={"maxiter": budget, "rhobeg": 0.5})
        else:
            scipy.optimize.minimize(lambda x: f(x)["objective"], x0, method=method,
                                    bounds=list(zip(lo, hi)), constraints=[con],
                                    options={"maxiter": budget}, **kw)
    except StopIteration:  # the budget is spent
        pass
    return f


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default=os.path.join(ROOT, "problems", "ppr_robust.yaml"))
    ap.add_argument("--max-evals", type=int, default=200)
    ap.add_argument("--method", default="COBYLA", choices=["COBYLA", "SLSQP"],
                    help="SLSQP uses sltune's exact gradients")
    args = ap.parse_args()

    tp = sltune.load_tune_problem(args.problem)
    f = scipy_tune(tp, args.max_evals, args.method)
    if f.best is None:
        raise SystemExit("scipy found no feasible point")
    # The same budget in all: max_evals is per stage, and one run (no restarts).
    stages = tp.options["stages"]
    own = sltune.tune(tp, max_evals=max(1, args.max_evals // len(stages)), restarts=1)
    start = tp.evaluate(tp.space.start)

    rows = [("start point", start["objective"], start["feasible"], 1),
            ("scipy " + args.method, f.best[1]["objective"], True, len(f.cache)),
            ("sltune " + " -> ".join(stages), own.objective, own.feasible, own.evaluations)]
    print(f"{'':40} {'objective':>10} {'feasible':>9} {'evaluations':>12}")
    for name, objective, feasible, evals in rows:
        print(f"{name:40} {objective:10.5f} {str(feasible):>9} {evals:12d}")
    design = f.best[0]
    print("scipy's design:  " + " ".join(f"{k}={v:.6g}" for k, v in zip(sltune.DESIGN_NAMES,
                                                                          design)))
    print("sltune's design: " + " ".join(f"{k}={v:.6g}" for k, v in own.gains.items()))



if __name__ == "__main__":
    main()
