"""Finds the runs under DIR, draws every figure their inputs allow and writes report.md and
report.html: in DIR for the runs of one problem, else one report per problem."""

import os
import sys

from . import compare_figures, inputs, report, sim_figures, style, tune_figures, verify_figures


def draw(data, fig_dir, log):
    os.makedirs(fig_dir, exist_ok=True)
    return {"sim": sim_figures.per_set(data.sim_sets, fig_dir, log),
            "overlay": sim_figures.overlays(data.sim_sets, fig_dir, log),
            "compare": compare_figures.draw(data.comparisons, fig_dir, log),
            "tune": tune_figures.draw(data, fig_dir, log),
            "verify": verify_figures.draw(data.verify, fig_dir, log)}


def reports(root, groups):
    """[(output folder, Inputs, note)]: DIR itself for one problem; for several, per problem
    HOME/report_PROBLEM/, HOME the folder that holds its runs, each said on the terminal."""
    if len(groups) == 1:
        return [(root, inputs.Inputs.from_runs(root, next(iter(groups.values()))), "")]
    print("plot: runs of %d problems under %s, one report each:" % (len(groups), root))
    out = []
    for name, runs in groups.items():
        home = inputs.home_of(root, runs)
        where = os.path.join(home, "report_" + inputs.safe_name(name))
        folders = ", ".join("%s (%s)" % (inputs.rel(r.path, root), r.kind) for r in runs)
        print("plot: %s: %s -> %s" % (name, folders, os.path.join(where, "report.html")))
        note = (" The runs of `%s` under it: %s; the other problems' runs there have reports of "
                "their own." % (name, ", ".join("`%s`" % inputs.rel(r.path, home) for r in runs)))
        out.append((where, inputs.Inputs.from_runs(home, runs), note))
    return out


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print("usage: /usr/bin/python3 tools/plot DIR", file=sys.stderr)
        return 2
    root = argv[1]
    if not os.path.isdir(root):
        print("plot: %s is not a folder" % root)
        return 2
    log = inputs.Log()
    try:  # every refusal before anything is written
        runs = inputs.find_runs(root, log)
        groups = inputs.by_problem(root, runs)
    except inputs.Refusal as exc:
        print("plot: %s" % exc, file=sys.stderr)
        return 2
    if not runs:
        print("plot: nothing to plot in %s (no summary.json with case CSVs, report.json, "
              "condition21_slice.csv, front.json, compare.json or verify.json in any folder under it)"
              % root)
        return 2

    todo = reports(root, groups)
    with style.context():
        child = style.SAVERS.fork(min(len(os.sched_getaffinity(0)), 4))
        drawn = [draw(data, os.path.join(out, "figures"), log) for out, data, _ in todo]
    if child:
        style.SAVERS.finish_child()
    for failure in style.SAVERS.wait():
        path = failure.split(": ", 1)[0]
        log.warn("could not draw " + failure)
        log.failures.append(path)
        for figs in drawn:
            for key in figs:
                figs[key] = [r for r in figs[key] if r["path"] != path]
    for (out, data, note), figs in zip(todo, drawn):
        report.write(out, data, figs, note)
        n = sum(len(v) for v in figs.values())
        print("plot: wrote %d figure(s) to %s, report.md and report.html"
              % (n, os.path.join(out, "figures")))
    if log.failures:
        log.warn("%d part(s) could not be drawn: %s" % (len(log.failures), "; ".join(log.failures)))
        return 1
    return 0
