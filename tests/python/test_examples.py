"""The two design-workflow examples run (on the tiny problem, small budgets) and say what they
should: a sweep with one tuned point per link length and its plot; SciPy ending feasible next to
sltune's tune at the same budget."""
import os
import subprocess

import numpy as np

from conftest import PYTHON, ROOT, TINY, python_env


def run(script, *args):
    r = subprocess.run([PYTHON, os.path.join(ROOT, "examples", script), *map(str, args)],
                       capture_output=True, text=True, env=python_env(), timeout=240)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_design_sweep(tmp_path):
    out = run("design_sweep.py", "--problem", TINY, "--scales", 0.8, 1.0, 1.25, "--max-evals", 15,
              "--out", tmp_path)
    table = np.loadtxt(tmp_path / "sweep.csv", delimiter=",", skiprows=1)
    assert np.allclose(table[:, 0], [0.4, 0.5, 0.625])  # the true l = 0.5 m scaled
    assert np.all(np.isfinite(table[:, 1:3])) and np.all(table[:, 2] > 0)
    assert len(set(table[:, 2])) == 3  # a different problem, a different optimum, at each l
    assert (tmp_path / "sweep.png").stat().st_size > 10000
    assert out.count("l = ") == 3


def test_own_optimizer_scipy_ends_feasible(tmp_path):
    for method in ("COBYLA", "SLSQP"):
        out = run("own_optimizer.py", "--problem", TINY, "--max-evals", 25, "--method", method)
        rows = {line[:40].strip(): line[40:].split() for line in out.splitlines()
                if line.startswith(("start", "scipy", "sltune"))}
        scipy_row = rows[f"scipy {method}"]
        assert scipy_row[1] == "True" and int(scipy_row[2]) <= 25
        assert float(scipy_row[0]) <= float(rows["start point"][0])
        sltune_row = rows["sltune nlopt:LN_COBYLA"]
        assert int(sltune_row[2]) <= 25  # the same budget
