"""`sltune plot DIR` finds every run under DIR, whatever the folders' names and at any depth; the
runs of two problems get a report each; a run it cannot place, or two tunes of one problem, are
refused in one line with nothing written; one problem's report is the same in any layout.

The run folders are small stand-ins, shaped as the C++ side writes them (summary.json and a case
CSV, report.json, front.json, compare.json, verify.json), with numbers that mark whose they are.

Usage: /usr/bin/python3 -m pytest tests/plot/test_folders.py
"""

import json
import os
import re
import subprocess
import sys

import pytest

PLOT = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                    "tools", "plot")
PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable


def write(path, content):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(content if isinstance(content, str) else json.dumps(content))


def gains(k1d):
    return {"k1d": k1d, "k2d": 2.0, "alpha1": 1.0, "alpha2": 0.2, "alpha_d": 3.0, "k1_0": 1.0,
            "k2_0": 1.0}


def simulation(folder, problem, k1d):
    write(os.path.join(folder, "summary.json"),
          {"problem": problem, "source": "problems/%s.yaml" % problem, "coordinates": ["x"],
           "coordinate_units": {"x": "m"}, "step": 0.1, "horizon": 1.0,
           "cases": [{"case": "c", "description": "a step", "mode": "continuous",
                      "gains": gains(k1d), "diverged": False, "t_fail": None,
                      "settled": {"rms": {"x": 0.01}}, "peak_abs_u": {"x": 2.0},
                      "final_k1": 1.0, "final_k2": 2.0, "condition21_margin_min": 1.5,
                      "condition21_margin_initial": 1.5}]})
    rows = ["t,q:x,qdot:x,ref:x,u:x,k1,k2,dhat:x"]
    rows += ["%g,%g,0,1,%g,1,2,0" % (0.1 * i, 1 - 0.8 ** i, 0.8 ** i) for i in range(11)]
    write(os.path.join(folder, "c.csv"), "\n".join(rows) + "\n")


def tune(folder, problem, k1d):
    write(os.path.join(folder, "report.json"),
          {"problem": problem, "description": "stand-in", "problem_file": "problems/%s.yaml" % problem,
           "verdict": {"adopt": True, "reasons": ["stand-in"], "comparisons": []},
           "optimizer": {"stages": ["nlopt:LN_COBYLA"]}, "evaluations": 10, "seconds": 1.0,
           "results": [{"case": None, "design": gains(k1d), "condition21_margin": 1.5,
                        "objective": 0.9, "constraints": {}}]})


def front(folder, problem, k1d):
    write(os.path.join(folder, "front.json"),
          {"problem": problem, "front_of": "peak",
           "front": [{"budget": 1.1, "feasible": True, "gains": gains(k1d),
                      "verdict": {"adopt": True, "comparisons": [
                          {"plant_set": "validation set",
                           "summary": {"ise_ratio_max": 0.9, "ise_ratio_mean": 0.8,
                                       "peak_abs_u_ratio_max": 1.05}}]}}]})
    tune(os.path.join(folder, "front", "1.1"), problem, k1d)  # the point's own tune, the front's


def compare(folder, label, ise):
    cells = {s: {"ise_mean": v, "ise_worst": 2 * v, "diverged": 0, "ise_per_plant": [v, 1.5 * v, 2 * v]}
             for s, v in ((label, ise), ("problem gains", 1.0))}
    write(os.path.join(folder, "compare.json"),
          [{"plant_set": "validation set", "plants": 3, "sets": [label, "problem gains"],
            "cases": ["c"], "modes": ["continuous"], "coordinates": ["x"], "dominance": [],
            "rows": [{"case": "c", "mode": "continuous", "common_plants": 3, "sets": cells}]}])


def verify(folder, label, peak):
    cells = {s: {"worst": {"peak_u:x": {"value": v, "diverged": False},
                           "ise": {"value": 1.0, "diverged": False}},
                 "certificate": {"diverged": 0, "over_budget": 0, "bound": 0.01}}
             for s, v in ((label, peak), ("problem gains", 1.0))}
    write(os.path.join(folder, "verify.json"),
          {"sets": [label, "problem gains"], "reference": "problem gains", "cases": ["c"],
           "modes": ["continuous"], "coordinates": ["x"], "box": [{"name": "m", "min": 1, "max": 2}],
           "search": {"plants": 4, "corners": 2, "sobol_points": 2},
           "certificate": {"plants": 5, "epsilon": 0.01, "beta": 0.001},
           "rows": [{"case": "c", "mode": "continuous", "sets": cells}]})


def problem_runs(root, name, marks, where, label=None):
    """One problem's runs in root; `where` maps each kind to its folder. The problem's numbers,
    `marks` (its tune's k1d, its comparison's ISE, its verification's peak), show up in its
    report and in no other. The tuned gain set is labelled `label`, by default as sltune labels
    it: by the folder of its gain file, the tune's."""
    k1d, ise, peak = marks
    label = label or os.path.basename(where["tune"])
    tune(os.path.join(root, where["tune"]), name, k1d)
    compare(os.path.join(root, where["compare"]), label, ise)
    verify(os.path.join(root, where["verify"]), label, peak)
    if "front" in where:
        front(os.path.join(root, where["front"]), name, k1d)
    for sim in where.get("simulations", []):
        # simulations of another problem file (as `tools/run` simulates ppr_paper with the
        # gains tuned on ppr_robust) go with the tune beside them
        simulation(os.path.join(root, sim), name + "_nominal", k1d)


A = ("gen3", (123.4, 0.1234, 4.321))
B = ("gen3_deploy", (567.8, 0.5678, 8.765))
STANDARD = {"tune": "tune", "compare": "compare", "verify": "verify", "front": "front",
            "simulations": ["paper", "tuned"]}
ODD = {"tune": "runs/2024-05/My Tune", "compare": "checks/cmp.v2", "verify": "a/b/c/worst case",
       "front": "x/pareto", "simulations": ["paper", "tuned"]}


def plot(root):
    return subprocess.run([PYTHON, PLOT, str(root)], capture_output=True, text=True)


def tree(root):
    """Every file under root with its size and modification time."""
    out = {}
    for dirpath, _, files in os.walk(root):
        for f in files:
            st = os.stat(os.path.join(dirpath, f))
            out[os.path.join(dirpath, f)] = (st.st_size, st.st_mtime_ns)
    return out


def reports(root):
    return sorted(os.path.relpath(d, root) for d, _, files in os.walk(root) if "report.html" in files)


def shows(md, marks):
    """Which of a problem's numbers the report shows."""
    return [m for m in marks if re.search(r"(?<![\d.])%s(?![\d])" % re.escape("%g" % m), md)]


def images_exist(folder):
    md = open(os.path.join(folder, "report.md"), encoding="utf-8").read()
    refs = re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", md)
    return refs and all(os.path.isfile(os.path.join(folder, r)) for r in refs)


def test_every_run_is_found_at_any_depth_whatever_its_name(tmp_path):
    problem_runs(tmp_path, A[0], A[1], ODD)
    r = plot(tmp_path)
    assert r.returncode == 0, r.stderr
    assert reports(tmp_path) == ["."]
    md = open(tmp_path / "report.md", encoding="utf-8").read()
    assert shows(md, A[1]) == list(A[1])  # the tune, the comparison and the verification
    assert "Trade-off front" in md and "Gain set 'tuned'" in md
    assert images_exist(tmp_path)


def test_one_problem_gives_the_same_report_in_any_layout(tmp_path):
    """The standard layout (`tools/run`'s) gives DIR/report.md as before; the same runs in odd
    folders give the same report, figures and all, but for where they were read from."""
    texts, figures = [], []
    for layout in (STANDARD, ODD):
        root = tmp_path / ("odd" if layout is ODD else "standard")
        problem_runs(root, A[0], A[1], layout, label="tuned gains")
        r = plot(root)
        assert r.returncode == 0, r.stderr
        assert len(r.stdout.splitlines()) == 1 and not r.stderr
        assert reports(root) == ["."]
        md = open(root / "report.md", encoding="utf-8").read()
        md = md.replace(str(root), "DIR").replace(layout["tune"] + "/report.md", "TUNE/report.md")
        texts.append(md)
        figures.append(sorted(os.listdir(root / "figures")))
    assert texts[0] == texts[1]
    assert figures[0] == figures[1] and len(figures[0]) > 5


def test_two_problems_get_a_report_each(tmp_path):
    # gen3 in a folder of its own; gen3_deploy's tune beside it, its checks elsewhere (they ran
    # the gains of the tune in `deploy`, and are labelled so), a simulation of its gains too
    problem_runs(tmp_path, A[0], A[1], {"tune": "gen3/quick", "compare": "gen3/compare",
                                        "verify": "gen3/deep/verify", "front": "gen3/front",
                                        "simulations": ["gen3/paper", "gen3/tuned"]})
    problem_runs(tmp_path, B[0], B[1], {"tune": "deploy", "compare": "checks/compare",
                                        "verify": "checks/verify", "simulations": ["deploy sim"]})
    before = tree(tmp_path)
    r = plot(tmp_path)
    assert r.returncode == 0 and not r.stderr, r.stderr
    assert not os.path.exists(tmp_path / "report.md")  # no merged report
    found = reports(tmp_path)
    assert len(found) == 2
    texts = {f: open(tmp_path / f / "report.md", encoding="utf-8").read() for f in found}
    runs = {A[0]: ["gen3/quick", "gen3/compare", "gen3/deep/verify", "gen3/front", "gen3/paper",
                   "gen3/tuned"],
            B[0]: ["deploy", "checks/compare", "checks/verify", "deploy sim"]}
    for (name, marks), (_, others) in ((A, B), (B, A)):
        mine = [f for f, md in texts.items() if shows(md, marks) == list(marks)]
        assert len(mine) == 1 and shows(texts[mine[0]], others) == [], name
        assert images_exist(tmp_path / mine[0])
        # the terminal says which folders went into which report
        line = next(l for l in r.stdout.splitlines() if os.path.join(mine[0], "report.html") in l)
        assert all(run + " (" in line for run in runs[name]), line
        # the report sits in the folder that holds the problem's runs
        home = os.path.commonpath([os.path.dirname(run) for run in runs[name]])
        assert os.path.commonpath([home, mine[0]]) == home
    after = tree(tmp_path)
    assert all(after.get(path) == before[path] for path in before)  # the runs untouched


@pytest.mark.parametrize("layout", ["a comparison beside two problems' tunes",
                                    "two tunes of one problem", "DIR is a tune folder"])
def test_what_cannot_be_placed_is_refused_in_one_line(tmp_path, layout):
    problem_runs(tmp_path, A[0], A[1], {"tune": "tune", "compare": "a/compare", "verify": "a/verify"})
    if layout == "a comparison beside two problems' tunes":
        tune(tmp_path / "deploy", B[0], B[1][0])
        compare(tmp_path / "compare", "gains", 0.3)  # of a gain file in no tune's folder
    elif layout == "two tunes of one problem":
        tune(tmp_path / "deploy", A[0], 99.5)
    root = tmp_path / "tune" if layout == "DIR is a tune folder" else tmp_path
    before = tree(tmp_path)
    r = plot(root)
    assert r.returncode == 2
    assert len(r.stderr.splitlines()) == 1 and not r.stdout, (r.stdout, r.stderr)
    assert tree(tmp_path) == before  # nothing written
