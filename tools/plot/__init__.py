"""Figures and a report for sltune output folders (`sltune plot DIR`).

Run as `/usr/bin/python3 tools/plot DIR` (or `python3 -m plot DIR` with tools/ on the path).
DIR holds, in folders of any name at any depth (DIR itself included):
  - simulation folders (summary.json and <case>.csv, from `sltune simulate`), labelled by their
    path ("paper", "tuned", ...);
  - tune folders (report.json, condition21_slice.csv, from `sltune tune`) and fronts (front.json,
    from `sltune tune --front`);
  - compare.json (from `sltune compare`) and verify.json (from `sltune verify`).

The runs of one problem give DIR/figures/ (PNG figures, 1600x1000 px), DIR/report.md and
DIR/report.html (the figures linked). Runs of several problems give one report per problem, in
HOME/report_PROBLEM/, HOME the folder that holds that problem's runs (inputs.by_problem says which
run goes where). Everything is read from the JSON and CSV files the C++ side writes; a part whose
input is missing is skipped. Exit codes: 0 success, 1 some part could not be drawn from a
malformed input (the rest is still written), 2 nothing to plot, DIR is not a folder, or runs that
cannot go into one report per problem (one line on stderr, nothing written).

Modules: inputs (the runs under DIR, their problems, what a report shows), style (figure size
and look), sim_figures (the paper's figures per gain set and case, overlays), compare_figures
(validation ECDFs, summary bars), tune_figures (convergence, the condition (21) slice),
verify_figures (the worst case over the box), report (report.md and report.html), app (main).
Only matplotlib (Agg backend), numpy and the standard library are used.
"""
