"""Figures and a report for sltune output folders (`sltune plot DIR`).

Run as `/usr/bin/python3 tools/plot DIR` (or `python3 -m plot DIR` with tools/ on the path).
DIR may hold, in any combination:
  - simulation folders (DIR itself or any subfolder with summary.json and <case>.csv, from
    `sltune simulate`); the folder name is the gain set's label ("paper", "tuned", ...);
  - DIR/tune/report.json and DIR/tune/condition21_slice.csv (from `sltune tune`);
  - DIR/compare/compare.json (from `sltune compare`).

It writes PNG figures (1600x1000 px) under DIR/figures/ and DIR/report.md plus a self-contained
DIR/report.html (the figures linked, beside it in DIR/figures/). Everything is read from the JSON and CSV files the
C++ side writes; a part whose input is missing is skipped. Exit codes: 0 success, 1 some part
could not be drawn from a malformed input (the rest is still written), 2 nothing to plot (or
DIR is not a folder).

Modules: inputs (reading DIR), style (figure size and look), sim_figures (the paper's figures
per gain set and case, overlays), compare_figures (validation ECDFs, summary bars),
tune_figures (convergence, the condition (21) slice), report (report.md and report.html).
Only matplotlib (Agg backend), numpy and the standard library are used.
"""
