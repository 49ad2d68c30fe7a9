"""TuneProblem.evaluate against the C++ evaluator as the CLI's tune ran it (its journal, in exact
hexfloat), one design and batches, at any thread count."""
import json

import numpy as np
import pytest

import sltune
from conftest import TINY


def journal(folder):
    lines = (folder / "journal.jsonl").read_text().splitlines()[1:]  # after the fingerprint
    return [json.loads(line.rsplit(" ", 1)[0]) for line in lines]


def hexes(values):
    return np.array([float.fromhex(v) for v in values])


def test_evaluate_is_the_tunes_evaluation_bit_for_bit(cli_tune):
    tp = sltune.load_tune_problem(TINY)
    records = [r for r in journal(cli_tune) if not r["grad"]]
    assert len(records) >= 20
    designs = np.array([tp.from_x(hexes(r["x"])) for r in records])
    one = tp.evaluate(designs[0])
    assert one["objective"] == float.fromhex(records[0]["f"])
    assert np.array_equal(one["constraints"], hexes(records[0]["c"]))
    assert np.array_equal(one["costs"].ravel(), hexes(records[0]["cost"]))
    assert one["diverged"] == records[0]["diverged"]
    batch = tp.evaluate(designs)  # every recorded point at once, in parallel
    assert np.array_equal(batch["objective"], [float.fromhex(r["f"]) for r in records])
    assert np.array_equal(batch["constraints"], [hexes(r["c"]) for r in records])
    assert batch["costs"].shape == (len(records), 2, 2)


def test_start_point_is_the_journals_first_evaluation(cli_tune):
    tp = sltune.load_tune_problem(TINY)
    first = journal(cli_tune)[0]
    x = tp.to_x(tp.space.start)
    assert np.array_equal(x, hexes(first["x"]))
    assert tp.evaluate(tp.from_x(x))["objective"] == float.fromhex(first["f"])


def test_batch_is_each_design_alone_at_any_thread_count():
    tp = sltune.load_tune_problem(TINY, threads=1)
    rng = np.random.default_rng(3)
    lo, hi = tp.space.lower, tp.space.upper
    designs = np.exp(rng.uniform(np.log(lo), np.log(hi), size=(9, 7)))
    alone = [tp.evaluate(d) for d in designs]
    tp.threads = 2
    batch = tp.evaluate(designs)
    for i, a in enumerate(alone):
        assert batch["objective"][i] == a["objective"]
        assert np.array_equal(batch["constraints"][i], a["constraints"])
        assert np.array_equal(batch["costs"][i], a["costs"])
        assert batch["feasible"][i] == a["feasible"]


def test_result_layout_and_gradient():
    tp = sltune.load_tune_problem(TINY)
    r = tp.evaluate(dict(zip(sltune.DESIGN_NAMES, tp.space.start)), gradient=True)
    assert r["cases"] == ["wave", "hold"] and r["modes"] == ["continuous", "sampled"]
    assert r["costs"].shape == (2, 2)
    assert list(r["constraint_dict"]) == r["constraint_names"]
    assert r["feasible"] == all(c <= sltune.FEASIBILITY_TOLERANCE for c in r["constraints"])
    assert r["gradient"].shape == (7,)
    assert r["constraint_gradients"].shape == (len(r["constraints"]), 7)
    # the exact derivative against a central difference in k2d
    h = 1e-6 * tp.space.start[1]
    up, down = tp.space.start.copy(), tp.space.start.copy()
    up[1] += h
    down[1] -= h
    fd = (tp.evaluate(up)["objective"] - tp.evaluate(down)["objective"]) / (2 * h)
    assert r["gradient"][1] == pytest.approx(fd, rel=1e-4)


def test_plants_sets():
    tp = sltune.load_tune_problem(TINY)
    assert tp.plant_columns == ["m1", "m2", "m3", "J3", "l", "disturbance_scale"]
    train = tp.plants("training")
    assert train.shape == (5, 6)  # the true plant, then 4 Sobol points
    assert np.array_equal(train[0], [5, 10, 15, 1.5, 0.5, 1])
    assert tp.plant_labels("training")[0] == "true"
    val = tp.plants()
    assert val.shape == (8, 6)
    nominal = np.array([4, 8, 12, 1.7, 0.8])
    assert np.all(np.abs(val[:, :5] / nominal - 1) <= 0.2 + 1e-12)
    assert tp.plants("holdout").shape == (0, 6)
