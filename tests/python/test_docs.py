"""Docs that cannot rot: every relative link in README.md and docs/ resolves (to a file, and to
a heading of it when it names one), every fenced YAML block loads, and every fenced Python
block runs.

A YAML block whose first line is a marker comment is checked as it says:
  # fragment                      YAML syntax only (a piece of a file, not a file)
  # fragment of problems/X.yaml   its top-level sections replace X's, and the result loads
  # gain file for problems/X.yaml read as a gain file of that problem
and any other block is a whole problem file, loaded by the tuner's loader. Python blocks run
in a folder where problems/ and robots/ are the repository's; a block whose first line is
  # stand-ins: NAME, ...
gets those names from the test (a robot's SDK, say), each described at STAND_INS below."""
import os
import re
import time

import numpy as np
import pytest
import yaml

import sltune
from conftest import ROOT

PAGES = [os.path.join(ROOT, "README.md")] + sorted(
    os.path.join(ROOT, "docs", f) for f in os.listdir(os.path.join(ROOT, "docs")) if f.endswith(".md"))


def blocks(language):
    """(page, line, text) of every fenced block of `language`."""
    out = []
    for page in PAGES:
        lines = open(page, encoding="utf-8").read().split("\n")
        i = 0
        while i < len(lines):
            if lines[i].strip() == "```" + language:
                start = i + 1
                i += 1
                while not lines[i].startswith("```"):
                    i += 1
                out.append((os.path.relpath(page, ROOT), start + 1, "\n".join(lines[start:i]) + "\n"))
            i += 1
    return out


def slug(heading):
    """GitHub's anchor of a heading."""
    s = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return s.replace(" ", "-")


def anchors(page):
    text = re.sub(r"```.*?```", "", open(page, encoding="utf-8").read(), flags=re.S)
    return {slug(h) for h in re.findall(r"^#+ (.*)$", text, flags=re.M)}


def test_every_relative_link_resolves():
    bad = []
    for page in PAGES:
        text = re.sub(r"```.*?```", "", open(page, encoding="utf-8").read(), flags=re.S)
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+:", target):
                continue  # a URL
            path, _, anchor = target.partition("#")
            file = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
            if not os.path.exists(file):
                bad.append(f"{os.path.relpath(page, ROOT)}: {target}: no such file")
            elif anchor and file.endswith(".md") and anchor not in anchors(file):
                bad.append(f"{os.path.relpath(page, ROOT)}: {target}: no such heading")
            elif not os.path.realpath(file).startswith(ROOT + os.sep):
                bad.append(f"{os.path.relpath(page, ROOT)}: {target}: outside the repository")
    assert not bad, "\n".join(bad)


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    """A folder laid out as the repository is for its problem files: problems/ and robots/."""
    for d in ("robots", "problems"):
        os.makedirs(tmp_path / d)
        for f in os.listdir(os.path.join(ROOT, d)):
            os.symlink(os.path.join(ROOT, d, f), tmp_path / d / f)
    monkeypatch.chdir(tmp_path)
    return tmp_path


YAML_BLOCKS = blocks("yaml")


def test_the_docs_have_yaml_blocks():
    assert len(YAML_BLOCKS) >= 5


@pytest.mark.parametrize("page,line,text", YAML_BLOCKS, ids=[f"{p}:{n}" for p, n, _ in YAML_BLOCKS])
def test_yaml_block_loads(page, line, text, sandbox):
    first = text.split("\n", 1)[0].strip()
    path = sandbox / "problems" / "doc_block.yaml"
    if first == "# fragment":
        yaml.safe_load(text)
        return
    if first.startswith("# fragment of "):
        base = yaml.safe_load(open(os.path.join(ROOT, first[len("# fragment of "):])))
        piece = yaml.safe_load(text)
        assert set(piece) <= set(base) | {"uncertainty", "objective", "constraints", "design",
                                          "optimizer"}, f"{page}:{line}: unknown sections"
        base.update(piece)
        path.write_text(yaml.safe_dump(base, sort_keys=False))
        sltune.load_tune_problem(str(path))
        return
    if first.startswith("# gain file for "):
        path.write_text(text)
        sltune.read_gains(str(path), sltune.load_problem(os.path.join(ROOT, first[len("# gain file for "):])))
        return
    path.write_text(text)
    sltune.load_tune_problem(str(path))


class StandInRobot:
    """A robot's SDK in a docs example: its arm at rest at the reference's start, held there for
    a few samples (the example's loop is what is checked, not tracking)."""

    def __init__(self, dof, q0):
        self.q, self.qd, self.left, self.written = np.array(q0, float), np.zeros(dof), 20, []

    def running(self):
        self.left -= 1
        return self.left >= 0

    def read(self):
        return self.q, self.qd

    def write(self, u):
        assert np.all(np.isfinite(u)) and len(u) == len(self.q)
        self.written.append(u)


def stand_ins(names, sandbox):
    """The stand-ins a block asks for: `robot` (a StandInRobot of the UR5e's track case) and a
    tuned gain file `out/ur5e/tune/gains.yaml` (the problem's own gains, written as tune writes
    them)."""
    out = {}
    p = sltune.load_problem(os.path.join(ROOT, "problems", "ur5e_robust.yaml"))
    for name in names:
        if name == "robot":
            r, _, _ = p.reference("track", 0.0)
            out["robot"] = StandInRobot(len(p.coordinates), r[0])
        elif name == "out/ur5e/tune/gains.yaml":
            os.makedirs(sandbox / "out" / "ur5e" / "tune", exist_ok=True)
            sltune.write_gains(str(sandbox / name), p.gains(), problem=p)
        else:
            raise AssertionError(f"no stand-in for {name}")
    return out


PYTHON_BLOCKS = blocks("python")


@pytest.mark.parametrize("page,line,text", PYTHON_BLOCKS, ids=[f"{p}:{n}" for p, n, _ in PYTHON_BLOCKS])
def test_python_block_runs(page, line, text, sandbox, monkeypatch):
    monkeypatch.setattr(time, "sleep", lambda seconds: None)  # a loop's real-time pacing
    first = text.split("\n", 1)[0].strip()
    names = [n.strip() for n in first[len("# stand-ins:"):].split(",")] if first.startswith("# stand-ins:") else []
    scope = stand_ins(names, sandbox)
    exec(compile(text, f"{page}:{line}", "exec"), scope)
    if "robot" in scope and isinstance(scope["robot"], StandInRobot):
        assert scope["robot"].written, "the loop wrote no command"
