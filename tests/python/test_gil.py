"""The GIL is released in the long calls: a second Python thread makes progress meanwhile."""
import threading
import time

import numpy as np

import sltune
from conftest import PAPER, TINY


def ticks_during(call):
    """How often another Python thread ran its loop while `call` ran, and how long it took."""
    done = threading.Event()
    count = [0]

    def spin():
        while not done.is_set():
            count[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    t0 = time.perf_counter()
    call()
    seconds = time.perf_counter() - t0
    done.set()
    t.join()
    return count[0], seconds


def test_other_threads_run_during_evaluate_simulate_and_tune():
    tp = sltune.load_tune_problem(TINY)
    tp.evaluate(tp.space.start)  # the evaluator is made on first use
    designs = np.tile(tp.space.start, (400, 1))
    baseline, _ = ticks_during(lambda: time.sleep(0.2))  # the loop's rate with the GIL free
    for call in (lambda: tp.evaluate(designs),
                 lambda: [sltune.load_problem(PAPER).simulate("case_I") for _ in range(20)],
                 lambda: sltune.tune(tp, max_evals=30)):
        ticks, seconds = ticks_during(call)
        assert seconds > 0.1
        # Holding the GIL, the spinning thread would get a tick every 5 ms switch interval at
        # most (a few hundred per second); released, it runs freely.
        assert ticks > 0.05 * baseline / 0.2 * seconds, (ticks, seconds, baseline)
