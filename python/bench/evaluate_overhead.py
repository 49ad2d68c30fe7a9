"""What the Python layer costs: a Python `evaluate` of a problem's training set against the C++
evaluation of the same Evaluator in the same process (calls interleaved, medians), and a batch of
designs on all threads against one thread and against one call per design.

    PYTHONPATH=build/python /usr/bin/python3 python/bench/evaluate_overhead.py [PROBLEM] [--repeats N] [--batch N]

Prints one JSON object (docs/PERFORMANCE.md, "Python").
"""

import argparse
import json
import os
import statistics
import time

import numpy as np

import sltune

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def median_time(call, repeats, cpu=None):
    """Median wall time of `call`; with a list `cpu`, appends the process's CPU time per call
    over its wall time (how many threads were busy)."""
    times = []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        call()
        times.append(time.perf_counter() - t0)
        if cpu is not None:
            cpu.append((time.process_time() - c0) / times[-1])
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("problem", nargs="?", default=os.path.join(ROOT, "problems", "ppr_robust.yaml"))
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()

    tp = sltune.load_tune_problem(args.problem, threads=args.threads)
    x = tp.space.start
    tp.evaluate(x)  # the Evaluator (and its reference) is made on first use
    cpp, py = [], []
    for i in range(args.repeats):  # interleaved (ABBA), so that a busy neighbour hits both alike
        if i % 2 == 0:
            cpp += tp._core.time_evaluate(x, 1)
        py.append(median_time(lambda: tp.evaluate(x), 1))
        if i % 2 == 1:
            cpp += tp._core.time_evaluate(x, 1)
    cpp_s, py_s = statistics.median(cpp), statistics.median(py)
    cpp_min, py_min = min(cpp), min(py)

    rng = np.random.default_rng(1)
    lo, hi = np.log(tp.space.lower), np.log(tp.space.upper)
    designs = np.exp(rng.uniform(lo + 0.3 * (hi - lo), hi - 0.3 * (hi - lo), (args.batch, 7)))
    reps = max(3, args.repeats // 7)
    busy = []
    all_threads = median_time(lambda: tp.evaluate(designs), reps, busy)
    per_design = median_time(lambda: [tp.evaluate(d) for d in designs], reps)
    threads = tp._core.threads
    tp.threads = 1
    tp.evaluate(x)
    one_thread = median_time(lambda: tp.evaluate(designs), reps)
    tp.threads = threads
    print(json.dumps({
        "problem": args.problem,
        "cores": os.cpu_count(),
        "evaluation_ms_cpp": 1e3 * cpp_s,
        "evaluation_ms_python": 1e3 * py_s,
        "python_overhead_percent": 100 * (py_s / cpp_s - 1),
        "evaluation_ms_cpp_min": 1e3 * cpp_min,
        "evaluation_ms_python_min": 1e3 * py_min,
        "python_overhead_percent_min": 100 * (py_min / cpp_min - 1),
        "batch": args.batch,
        "batch_s_all_threads": all_threads,
        "batch_s_1_thread": one_thread,
        "batch_s_one_call_per_design": per_design,
        "batch_speedup_vs_1_thread": one_thread / all_threads,
        "batch_cpu_over_wall": statistics.median(busy),
        "load_average_1min": os.getloadavg()[0],
        "batch_speedup_vs_one_call_per_design": per_design / all_threads,
    }, indent=2))


if __name__ == "__main__":
    main()
