"""Problem.simulate against the CLI's trace CSV and summary.json, bit for bit."""
import json

import numpy as np
import pytest

import sltune
from conftest import PAPER, TINY, run_cli


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [[float(v) for v in line.split(",")] for line in f]  # shortest round-trip text
    return header, np.array(rows)


@pytest.mark.parametrize("mode", [None, "sampled"])
def test_simulate_matches_cli_csv_bit_for_bit(tmp_path, mode):
    run_cli("simulate", PAPER, "--out", tmp_path, *(["--mode", mode] if mode else []))
    summary = json.loads((tmp_path / "summary.json").read_text())
    p = sltune.load_problem(PAPER)
    assert p.cases == ["case_I", "case_II", "case_III"]
    for i, case in enumerate(p.cases):
        header, rows = read_csv(tmp_path / f"{case}.csv")
        r = p.simulate(case, mode=mode)
        assert r["columns"] == header
        assert r["trace"].shape == rows.shape  # fewer rows than 1401 where the run diverged
        assert rows.shape[1] == 1 + 5 * 3 + 2 and r["diverged"] == (len(rows) < 1401)
        assert np.array_equal(r["trace"], rows)  # every bit
        assert np.array_equal(r["t"], rows[:, 0])
        assert np.array_equal(r["q"], rows[:, 1:4])
        assert np.array_equal(r["u"], rows[:, 10:13])
        assert np.array_equal(r["k1"], rows[:, 13])
        assert np.array_equal(r["dhat"], rows[:, 15:18])
        assert np.array_equal(r["error"], rows[:, 7:10] - rows[:, 1:4])
        assert r["summary"] == summary["cases"][i]


def test_simulate_with_gains_as_file_dict_and_array(tmp_path):
    p = sltune.load_problem(TINY)
    d = {"k1d": 2, "k2d": 1.5, "alpha1": 1, "alpha2": 0.5, "alpha_d": 1, "k1_0": 2, "k2_0": 2}
    sltune.write_gains(tmp_path / "g.yaml", d)
    run_cli("simulate", TINY, "--gains", tmp_path / "g.yaml", "--case", "hold", "--out", tmp_path)
    _, rows = read_csv(tmp_path / "hold.csv")
    for gains in (d, list(d.values()), tmp_path / "g.yaml", {"hold": d}):
        assert np.array_equal(p.simulate("hold", gains=gains)["trace"], rows)
    assert not np.array_equal(p.simulate("hold")["trace"], rows)  # the problem's own differ


def test_shapes_and_one_copy():
    p = sltune.load_problem(PAPER)
    r = p.simulate("case_I")
    n = p.steps + 1
    assert r["u"].shape == r["q"].shape == r["error"].shape == (n, 3)
    assert r["t"].shape == r["k1"].shape == (n,)
    assert r["u"].base is not None and r["q"].base is r["u"].base  # views of one array
    assert r["t"][-1] == pytest.approx(70.0)


def test_check_is_the_cli_margin():
    p = sltune.load_problem(PAPER)
    out = run_cli("check", PAPER).stdout
    margins = p.check()
    for case, m in margins.items():
        assert f"{case:<12} margin {m:12.6g}  ok" in out
    bad = {k: 1.0 for k in sltune.DESIGN_NAMES} | {"k1d": 100.0, "alpha_d": 1.0,
                                                   "k1_0": 0.1, "k2_0": 0.1, "k2d": 0.1}
    assert all(m < 0 for m in p.check(bad).values())
