"""Reads DIR, draws every figure its inputs allow and writes report.md and report.html."""

import os
import sys

from . import compare_figures, inputs, report, sim_figures, style, tune_figures, verify_figures


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print("usage: /usr/bin/python3 tools/plot DIR", file=sys.stderr)
        return 2
    root = argv[1]
    if not os.path.isdir(root):
        print("plot: %s is not a folder" % root)
        return 2
    log = inputs.Log()
    data = inputs.Inputs.load(root, log)
    if data.empty():
        print("plot: nothing to plot in %s (no summary.json with case CSVs, tune/report.json, "
              "tune/condition21_slice.csv or compare/compare.json)" % root)
        return 2

    fig_dir = os.path.join(root, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    with style.context():
        child = style.SAVERS.fork(min(len(os.sched_getaffinity(0)), 4))
        figs = {"sim": sim_figures.per_set(data.sim_sets, fig_dir, log),
                "overlay": sim_figures.overlays(data.sim_sets, fig_dir, log),
                "compare": compare_figures.draw(data.comparisons, fig_dir, log),
                "tune": tune_figures.draw(data, fig_dir, log),
                "verify": verify_figures.draw(data.verify, fig_dir, log)}
    if child:
        style.SAVERS.finish_child()
    for failure in style.SAVERS.wait():
        path = failure.split(": ", 1)[0]
        log.warn("could not draw " + failure)
        log.failures.append(path)
        for key in figs:
            figs[key] = [r for r in figs[key] if r["path"] != path]
    report.write(root, data, figs)
    n = sum(len(v) for v in figs.values())
    print("plot: wrote %d figure(s) to %s, report.md and report.html" % (n, fig_dir))
    if log.failures:
        log.warn("%d part(s) could not be drawn: %s" % (len(log.failures), "; ".join(log.failures)))
        return 1
    return 0
