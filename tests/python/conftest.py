"""Shared set-up of the Python tests: the sltune module under test (PYTHONPATH=build/python) and
the CLI of the same build (SLTUNE_CLI, else the sltune binary beside build/python)."""
import os
import subprocess
import sys

import pytest

import sltune

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TINY = os.path.join(ROOT, "tests", "data", "tiny_tune.yaml")
PAPER = os.path.join(ROOT, "problems", "ppr_paper.yaml")
ROBUST = os.path.join(ROOT, "problems", "ppr_robust.yaml")


def _cli():
    env = os.environ.get("SLTUNE_CLI")
    if env:
        return env
    build = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(sltune.__file__))))
    return os.path.join(build, "sltune")


CLI = _cli()


def run_cli(*args, check=True):
    """Runs the CLI; returns the CompletedProcess (text)."""
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"sltune {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}")
    return r


@pytest.fixture(scope="session")
def cli_tune(tmp_path_factory):
    """The CLI's tune of the tiny problem (20 evaluations): its output folder."""
    out = tmp_path_factory.mktemp("cli_tune")
    run_cli("tune", TINY, "--out", out, "--max-evals", 20)
    return out


def python_env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.dirname(os.path.dirname(os.path.abspath(sltune.__file__)))]
        + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return env


PYTHON = sys.executable
