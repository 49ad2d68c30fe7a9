"""A design sweep: how well can the SL controller track as the PPR robot's link length changes?

For each link length l (the true robot's and, in the same ratio, the controller's model), tune a
gain set with a short budget and plot the best achievable tracking cost against l. The cost is
the problem's objective: with `normalise: problem_gains` (as in the shipped problems), 1 is the
problem's own (the paper's) gains at that length, lower is better.

    PYTHONPATH=build/python /usr/bin/python3 examples/design_sweep.py --out sweep
"""

import argparse
import os
import re
import sys
import tempfile

import numpy as np

import sltune

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def with_link_length(text: str, scale: float) -> str:
    """The problem file's text with `l` of the true plant and of the nominal model x scale."""
    def scaled(line: re.Match) -> str:
        return re.sub(r"(\bl:\s*)([-+0-9.eE]+)",
                      lambda m: m.group(1) + repr(float(m.group(2)) * scale), line.group(0))
    out, n = re.subn(r"^\s*(true|nominal):\s*\{[^}]*\}", scaled, text, flags=re.M)
    if n != 2:
        sys.exit("expected the plant's `true: {...}` and `nominal: {...}` on one line each")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default=os.path.join(ROOT, "problems", "ppr_robust.yaml"))
    ap.add_argument("--scales", type=float, nargs="+", default=[0.6, 0.8, 1.0, 1.2, 1.4],
                    help="link lengths as multiples of the problem's")
    ap.add_argument("--max-evals", type=int, default=150, help="evaluations per stage of a tune")
    ap.add_argument("--restarts", type=int, default=1)
    ap.add_argument("--out", default="sweep", help="folder for sweep.csv and sweep.png")
    args = ap.parse_args()

    text = open(args.problem).read()
    base = sltune.load_tune_problem(args.problem)
    l0 = base.problem.truth["l"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for s in args.scales:
            path = os.path.join(tmp, f"l_{s:g}.yaml")
            with open(path, "w") as f:
                f.write(with_link_length(text, s))
            tp = sltune.load_tune_problem(path)
            start = tp.evaluate(tp.space.start)
            r = sltune.tune(tp, max_evals=args.max_evals, restarts=args.restarts)
            rows.append((s * l0, start["objective"], r.objective, r.feasible, r.adopt))
            print(f"l = {s * l0:6.3f} m: start point {start['objective']:8.4f}, tuned "
                  f"{r.objective:8.4f} ({'feasible' if r.feasible else 'INFEASIBLE'}; "
                  f"{r.verdict})", flush=True)

    os.makedirs(args.out, exist_ok=True)
    table = np.array(rows, dtype=float)
    np.savetxt(os.path.join(args.out, "sweep.csv"), table, delimiter=",",
               header="l,start_objective,tuned_objective,feasible,adopt", comments="")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(table[:, 0], table[:, 1], "o--", label="start point")
    ax.plot(table[:, 0], table[:, 2], "-", color="C1")
    ok = table[:, 3] > 0
    if ok.any():
        ax.plot(table[ok, 0], table[ok, 2], "o", color="C1",
                label=f"tuned ({args.max_evals} evaluations per stage)")
    if not ok.all():
        ax.plot(table[~ok, 0], table[~ok, 2], "x", color="C3", markersize=9,
                label="tuned, constraints not met (a larger budget may meet them)")
    ax.set_xlabel("link length l [m] (true plant)")
    ax.set_ylabel("objective (training plants)")
    ax.set_title(f"Best tracking cost against link length: {base.problem.name}")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "sweep.png"), dpi=120)
    print(f"wrote {args.out}/sweep.csv and {args.out}/sweep.png")


if __name__ == "__main__":
    main()
