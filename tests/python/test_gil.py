"""The GIL is released in the long calls: a second Python thread runs while one call is under
way (holding the GIL, a call into C++ would let no other Python thread run until it returns)."""
import threading
import time

import numpy as np

import sltune
from conftest import PAPER, TINY


def stamps_inside(call):
    """Times at which another Python thread ran during the middle 60 % of one `call`."""
    done = threading.Event()
    stamps = []

    def spin():
        while not done.is_set():
            stamps.append(time.perf_counter())
            for _ in range(100):
                pass

    t = threading.Thread(target=spin)
    t.start()
    time.sleep(0.01)
    t0 = time.perf_counter()
    call()
    t1 = time.perf_counter()
    done.set()
    t.join()
    lo, hi = t0 + 0.2 * (t1 - t0), t1 - 0.2 * (t1 - t0)
    return [s for s in stamps if lo < s < hi], t1 - t0


def edited(tmp_path, path, old, new):
    text = open(path).read()
    assert old in text
    out = tmp_path / f"edited_{len(list(tmp_path.iterdir()))}.yaml"
    out.write_text(text.replace(old, new, 1))
    return out


def test_other_threads_run_during_evaluate_simulate_tune_and_compare(tmp_path):
    # Each call made long enough (about 0.3 s on a quiet machine with AVX-512) that a second
    # thread has time to run in its middle.
    heavy = sltune.load_tune_problem(edited(tmp_path, TINY, "count: 4, seed: 1", "count: 400, seed: 1"))
    heavy.evaluate(heavy.space.start)  # the evaluator is made on first use
    long_sim = sltune.load_problem(edited(tmp_path, PAPER, "horizon: 70 ", "horizon: 10500 "))
    many = sltune.load_tune_problem(edited(tmp_path, TINY, "count: 8, seed: 2",
                                           "count: 2000, seed: 2"))
    start = heavy.space.start
    for name, call in [("evaluate", lambda: heavy.evaluate(np.tile(start, (64, 1)))),
                       ("simulate", lambda: long_sim.simulate("case_I")),
                       ("tune", lambda: sltune.tune(heavy, max_evals=40)),
                       ("compare", lambda: sltune.compare(many, gains=[start]))]:
        inside, seconds = stamps_inside(call)
        assert seconds > 0.05, (name, seconds)
        assert len(inside) >= 3, (name, seconds, len(inside))
