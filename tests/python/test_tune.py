"""sltune.tune against the CLI's tune: the same gains file byte for byte, with and without an
output folder; resume; progress; compare and verify against the CLI's compare.json and
verify.json."""
import json
import time

import pytest

import sltune
from conftest import TINY, run_cli


def test_tune_writes_the_clis_gains_byte_for_byte(cli_tune, tmp_path):
    calls = []
    t0 = time.monotonic()
    r = sltune.tune(TINY, tmp_path / "py", max_evals=20, threads=1, progress=calls.append)
    elapsed = time.monotonic() - t0
    cli_gains = (cli_tune / "gains.yaml").read_bytes()
    assert (tmp_path / "py" / "gains.yaml").read_bytes() == cli_gains
    for f in ("report.json", "report.md", "condition21_slice.csv", "journal.jsonl"):
        assert (tmp_path / "py" / f).exists()
    assert r.out == str(tmp_path / "py") and not r.interrupted
    assert r.evaluations == 20 and isinstance(r.gains, dict)
    assert r.verdict in run_cli("tune", TINY, "--out", tmp_path / "cli2", "--max-evals", 20).stdout
    assert r.report["verdict"] is not None
    # progress: dicts, at most one per 0.1 s
    assert calls and set(calls[0]) >= {"stage", "evals", "max_evals", "best", "feasible"}
    assert len(calls) <= elapsed / 0.1 + 1
    # the same result without any file, and written by write_gains
    r2 = sltune.tune(TINY, max_evals=20)
    assert r2.out is None and r2.gains == r.gains and r2.objective == r.objective
    sltune.write_gains(tmp_path / "again.yaml", r2)
    assert (tmp_path / "again.yaml").read_bytes() == cli_gains
    assert sltune.read_gains(tmp_path / "again.yaml")["all"] == r.gains


def test_resume_replays_to_the_same_gains(cli_tune, tmp_path):
    import shutil
    shutil.copytree(cli_tune, tmp_path / "run", ignore=shutil.ignore_patterns(".sltune.lock"))
    r = sltune.tune(TINY, tmp_path / "run", max_evals=20, resume=True)
    assert (tmp_path / "run" / "gains.yaml").read_bytes() == (cli_tune / "gains.yaml").read_bytes()
    assert r.evaluations == 20


def test_options_as_the_cli_takes_them(tmp_path):
    r = sltune.tune(TINY, stages=["nlopt:LN_SBPLX"], max_evals=8, seed=3)
    cli = run_cli("tune", TINY, "--out", tmp_path, "--optimizer", "nlopt:LN_SBPLX",
                  "--max-evals", 8, "--seed", 3)
    assert (tmp_path / "gains.yaml").read_text().count("\n") > 5
    assert sltune.read_gains(tmp_path / "gains.yaml")["all"] == r.gains
    assert r.brief.split(",")[0] in cli.stdout
    per = sltune.tune(TINY, max_evals=5, per_case=True)
    assert set(per.gains) == {"wave", "hold"} and len(per.objective) == 2
    front = sltune.tune(TINY, tmp_path / "front", max_evals=5, front=[1.2, 1.5])
    assert [s.budget for s in front.sets] == [1.2, 1.5]
    assert (tmp_path / "front" / "front.json").exists()
    # The front's point at the problem's budget (1.5) from a finished tune, as --from takes it.
    sltune.tune(TINY, tmp_path / "own", max_evals=5)
    sltune.tune(TINY, tmp_path / "from", max_evals=5, front=[1.2, 1.5], front_from=tmp_path / "own")
    assert ((tmp_path / "from" / "front" / "1.5" / "gains.yaml").read_bytes()
            == (tmp_path / "own" / "gains.yaml").read_bytes())
    # A front against settled error, as --front-of settled: front.json says what its budgets are.
    settled = sltune.tune(TINY, tmp_path / "settled", max_evals=5, front=[2, 1.5],
                          front_of="settled")
    assert [s.budget for s in settled.sets] == [1.5, 2]
    assert json.loads((tmp_path / "settled" / "front.json").read_text())["front_of"] == "settled"
    with pytest.raises(ValueError, match="front_of"):
        sltune.tune(TINY, max_evals=5, front=[1.5], front_of="force")


def test_compare_is_the_clis_compare_json(cli_tune, tmp_path):
    gains = cli_tune / "gains.yaml"
    run_cli("compare", TINY, "--gains", gains, "--paper", "--out", tmp_path)
    expected = json.loads((tmp_path / "compare.json").read_text())
    assert sltune.compare(TINY, gains=[gains], paper=True) == expected
    tp = sltune.load_tune_problem(TINY)
    got = sltune.compare(tp, gains=[(cli_tune.name, sltune.read_gains(gains))])
    assert got == expected


def test_verify_is_the_clis_verify_json(cli_tune, tmp_path):
    gains = cli_tune / "gains.yaml"
    args = ["--points", "16", "--iterations", "4", "--epsilon", "0.2", "--beta", "0.05"]
    run_cli("verify", TINY, "--gains", gains, "--paper", "--out", tmp_path, *args)
    expected = json.loads((tmp_path / "verify.json").read_text())
    got = sltune.verify(TINY, gains=[gains], paper=True, points=16, iterations=4, epsilon=0.2,
                        beta=0.05, out=tmp_path / "py")
    for j in (expected, got):
        j.pop("seconds")
    assert got == expected
    assert json.loads((tmp_path / "py" / "verify.json").read_text())["rows"] == expected["rows"]
    with pytest.raises(sltune.ConfigError, match="needs a gain set"):
        sltune.verify(TINY, gains=[], paper=False)
    with pytest.raises(ValueError):
        sltune.verify(TINY, epsilon=1.5)


def test_a_folder_of_results_is_refused_without_overwrite(tmp_path):
    first = sltune.tune(TINY, tmp_path / "run", max_evals=5)
    gains = (tmp_path / "run" / "gains.yaml").read_bytes()
    with pytest.raises(sltune.ConfigError, match="holds a finished tune"):
        sltune.tune(TINY, tmp_path / "run", max_evals=5)
    assert (tmp_path / "run" / "gains.yaml").read_bytes() == gains
    again = sltune.tune(TINY, tmp_path / "run", max_evals=5, overwrite=True)
    assert again.gains == first.gains
    with pytest.raises(ValueError, match="exclude"):
        sltune.tune(TINY, tmp_path / "run", max_evals=5, overwrite=True, resume=True)
    # compare writes what the CLI writes, and refuses to replace it likewise.
    sltune.compare(TINY, gains=[tmp_path / "run" / "gains.yaml"], out=tmp_path / "cmp")
    assert {p.name for p in (tmp_path / "cmp").iterdir()} == {"compare.md", "compare.json"}
    with pytest.raises(sltune.ConfigError, match="holds a comparison"):
        sltune.compare(TINY, gains=[tmp_path / "run" / "gains.yaml"], out=tmp_path / "cmp")
    sltune.compare(TINY, gains=[tmp_path / "run" / "gains.yaml"], out=tmp_path / "cmp",
                   overwrite=True)


def test_the_result_names_what_got_worse_as_the_report_does():
    r = sltune.tune(TINY, max_evals=5)
    assert r.worse == r.report["verdict"]["worse"]
    for w in r.worse:
        assert w["ratio"] > 1 and w["where"] and w["criterion"] in r.verdict
    assert "worse on: " in r.verdict


def test_options_are_the_one_list_of_tune_options(tmp_path):
    tp = sltune.load_tune_problem(TINY)
    assert list(tp.options) == list(sltune._core.option_names)
    r = sltune.tune(tp, max_evals=2)
    assert set(r.report["optimizer"]) == set(tp.options) - {"threads"}


def test_the_verdict_runs_the_box_and_the_neighbourhood_unless_asked_not_to(tmp_path):
    r = sltune.tune(TINY, tmp_path / "box", max_evals=5)
    assert r.box == r.report["verdict"]["box"] and r.box["certificate_plants"] >= 16
    assert r.box["search_plants"] > 0
    assert not r.box["diverging"] or not r.adopt
    assert r.neighbourhood["designs"] == 15  # rounded, and +-1 % on each of the 7 parameters
    assert "box: " in r.verdict and "neighbours (rounded, +-1 %)" in r.verdict
    quick = sltune.tune(TINY, max_evals=5, box=False)
    assert quick.box is None and quick.neighbourhood is None
    assert "box: not run (--no-box" in quick.verdict
    cli = run_cli("tune", TINY, "--out", tmp_path / "cli", "--max-evals", 5, "--no-box")
    assert "box: not run (--no-box" in cli.stdout
    md = (tmp_path / "cli" / "report.md").read_text()
    assert "this verdict holds for the validation plants alone" in md


def test_at_bounds_names_the_parameters_the_box_decided(tmp_path):
    # known_optimum.yaml with k1_0 and k2_0 in [0.5, 100]: its ISE r^2 (k1 + k2^2) / (2 k1 k2) is
    # least at k2 = sqrt(k1), where it is r^2 / sqrt(k1): the optimum is k1_0 = 100, on its
    # maximum, and k2_0 = 10, inside.
    import math
    import os
    from conftest import ROOT
    text = open(os.path.join(ROOT, "tests", "data", "known_optimum.yaml")).read()
    for box in ("k1_0:    {min: 0.5, max: 4}", "k2_0:    {min: 0.5, max: 8}"):
        assert box in text
        text = text.replace(box, box.split("max:")[0] + "max: 100}")
    path = tmp_path / "on_bound.yaml"
    path.write_text(text)
    tp = sltune.load_tune_problem(path)
    r = sltune.tune(tp, stages=["nlopt:LD_SLSQP"], max_evals=100, threads=1)
    assert r.feasible
    assert 99.9 < r.gains["k1_0"] <= 100 and abs(r.gains["k2_0"] - 10) < 0.1
    # The rule, from the box: within 1e-3 of its width on the log scale of a bound.
    s = tp.space
    expected = []
    for k in s.free:
        x, lo, hi = r.gains[s.names[k]], s.lower[k], s.upper[k]
        width = math.log(hi / lo)
        for bound, b in (("lower", lo), ("upper", hi)):
            if abs(math.log(x / b)) <= 1e-3 * width:
                expected.append({"name": s.names[k], "bound": bound, "value": x})
    assert [b["name"] for b in expected] == ["k1_0"]
    assert r.at_bounds == expected
    assert r.report["at_bounds"] == expected
    assert "at a bound of design: k1_0 = 100 (upper; widen design.k1_0.max if the robot allows)" in r.summary
    # Per case (one case here) each names its case.
    per = sltune.tune(tp, stages=["nlopt:LD_SLSQP"], max_evals=100, threads=1, per_case=True)
    assert per.at_bounds == [dict(expected[0], case="step")]
