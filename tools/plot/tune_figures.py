"""Figures of a tuning run: convergence (best objective against evaluations, from report.json)
and the condition (21) margin on the (alpha_d, k1d) slice (condition21_slice.csv), with the
tuned points and the problem's own gains."""

import math
import os

import numpy as np
from matplotlib import colors as mcolors
from matplotlib import ticker
from matplotlib.lines import Line2D

from .inputs import fmt, num, read_csv, result_name
from .style import FIGSIZE, PALETTE, colour, plain_log_ticks, plt, save, suptitle


def plot_convergence(report, path):
    """Best objective against the evaluation number, one line per result; the value of every
    evaluation as faint dots (hollow when infeasible); stage changes as dashed lines."""
    results = [r for r in report.get("results", []) if r.get("history")]
    fig, ax = plt.subplots(figsize=FIGSIZE)
    all_vals = []
    boundaries = {}
    n_max = 1
    for i, res in enumerate(results):
        c = colour(i)
        hist = res["history"]
        n = np.arange(1, len(hist) + 1)
        best = np.array([num(h.get("best")) for h in hist])
        value = np.array([num(h.get("value")) for h in hist])
        feas = np.array([bool(h.get("feasible")) for h in hist])
        name = result_name(res, i, len(results))
        ax.plot(n, best, color=c, lw=2.5, drawstyle="steps-post", label="%s: best (incumbent)" % name)
        ax.scatter(n[feas], value[feas], color=c, alpha=0.35, s=28,
                   label="%s: evaluation (feasible)" % name)
        ax.scatter(n[~feas], value[~feas], facecolors="none", edgecolors=c, alpha=0.6,
                   s=28, lw=1.2, label="%s: evaluation (infeasible)" % name)
        n_max = max(n_max, len(hist))
        all_vals.extend(v for v in np.concatenate([best, value]) if math.isfinite(v))
        stages = [h.get("stage") for h in hist]
        for k in range(len(stages)):
            if k == 0 or stages[k] != stages[k - 1]:
                boundaries.setdefault((k + 1, stages[k]), c)
    for j, (pos, stage) in enumerate(sorted(boundaries)):
        if pos > 1:
            ax.axvline(pos - 0.5, color="0.35", ls="--", lw=1.5)
        ax.text(pos - 0.5, 0.985 - 0.05 * (j % 2), " stage: %s" % stage, color="0.2",
                transform=ax.get_xaxis_transform(), ha="left", va="top", fontsize=12)
    ax.set_xlim(0.5, n_max + 0.5)
    ax.xaxis.set_major_locator(ticker.MaxNLocator(integer=True))
    if all_vals and min(all_vals) > 0:
        ax.set_yscale("log")
        lo, hi = min(all_vals), max(all_vals)
        ax.set_ylim(lo / 1.5, hi * (4 if hi / lo > 3 else 1.6))
        plain_log_ticks(ax, lo / 1.5, hi * 4, axis="y")
    elif all_vals:
        lo, hi = min(all_vals), max(all_vals)
        span = (hi - lo) or 1.0
        ax.set_ylim(lo - 0.05 * span, hi + 0.25 * span)
    ax.set_xlabel("evaluation number (within each result)")
    ax.set_ylabel("objective (1 = as good as the problem's gains)"
                  if report.get("normalise") == "problem_gains" else "objective")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=12)
    opt = report.get("optimizer", {})
    suptitle(fig, "Tuning convergence: %s — %s, %s evaluations in %s s (feasible: %s)"
                 % (report.get("problem", "?"), " → ".join(opt.get("stages", [])),
                    report.get("evaluations", "?"), fmt(num(report.get("seconds")), 3),
                    fmt(report.get("feasible"))))
    return save(fig, path)


def read_slice(path):
    d = read_csv(path)
    a, k, m = d["alpha_d"], d["k1d"], d["margin"]
    A, K = np.unique(a), np.unique(k)
    M = np.full((len(K), len(A)), np.nan)
    M[np.searchsorted(K, k), np.searchsorted(A, a)] = m
    return A, K, M


def grouped(points):
    """[((alpha_d, k1d), labels, margins)]: gain sets sharing one point become one marker."""
    groups = []
    for label, g, m in points:
        key = (num(g.get("alpha_d")), num(g.get("k1d")))
        for grp in groups:
            if grp[0] == key:
                grp[1].append(label)
                grp[2].append(m)
                break
        else:
            groups.append([key, [label], [m]])
    return groups


def slice_at_text(report):
    """The gains the slice was computed at (report.json's condition21_slice.at)."""
    at = ((report or {}).get("condition21_slice") or {}).get("at")
    if not isinstance(at, dict):
        return ""
    return "other gains at $k_{2d}$ = %s, $k_1(0)$ = %s, $k_2(0)$ = %s" % (
        fmt(num(at.get("k2d"))), fmt(num(at.get("k1_0"))), fmt(num(at.get("k2_0"))))


def plot_condition21(slice_path, report, own, path):
    """Margin of (21) on the log-log (alpha_d, k1d) slice, the zero contour, the tuned point(s)
    and the problem's own gains (`own`: [(label, gains, margin)])."""
    A, K, M = read_slice(slice_path)
    results = report.get("results", []) if report else []
    fig, ax = plt.subplots(figsize=FIGSIZE)
    ax.grid(False)
    finite = M[np.isfinite(M)]
    vmax = float(np.max(np.abs(finite))) if finite.size else 1.0
    lin = 1.0 if vmax > 10 else max(vmax / 10, 1e-6)
    norm = mcolors.SymLogNorm(linthresh=lin, vmin=-vmax, vmax=vmax, base=10)
    mesh = ax.pcolormesh(A, K, M, cmap="RdBu", norm=norm, shading="nearest")
    cb = fig.colorbar(mesh, ax=ax, pad=0.02)
    cb.set_label("margin of (21): $(k_2+\\alpha_d)(k_1+\\alpha_d k_{2d}) - k_{1d}\\alpha_d$"
                 "   (> 0: (21) holds)")
    handles = []
    if finite.size and finite.min() < 0 < finite.max():
        ax.contour(A, K, M, levels=[0.0], colors="k", linewidths=2.5)
        handles.append(Line2D([], [], color="k", lw=2.5, label="margin = 0 (boundary of (21))"))
    ax.set_xscale("log")
    ax.set_yscale("log")
    xs, ys = [A.min(), A.max()], [K.min(), K.max()]
    tuned = [(result_name(r, i, len(results)), r["design"], num(r.get("condition21_margin")))
             for i, r in enumerate(results) if r.get("design")]
    for kind, groups in (("tuned", grouped(tuned)), ("own", grouped(own))):
        for j, ((x, y), labels, margins) in enumerate(groups):
            if kind == "tuned":
                style = dict(marker="*", ms=24, color=PALETTE[(j + 1) % len(PALETTE)])
                what = "margin"
            else:
                style = dict(marker="osD^vP"[j % 6], ms=15, color="gold")
                what = "own margin"
            handles.append(ax.plot(x, y, ls="none", mec="k", mew=1.5, **style,
                                   label="%s: $\\alpha_d$ = %s, $k_{1d}$ = %s (%s %s)"
                                   % (", ".join(labels), fmt(x, 3), fmt(y, 3), what,
                                      " / ".join(fmt(m, 3) for m in margins)))[0])
            xs.append(x)
            ys.append(y)
    ax.set_xlim(min(xs) / 1.3, max(xs) * 1.3)
    ax.set_ylim(min(ys) / 1.3, max(ys) * 1.3)
    ax.set_xlabel("disturbance learning rate $\\alpha_d$ [1/s]")
    ax.set_ylabel("desired gain $k_{1d}$ [1/s$^2$]")
    if handles:
        ax.legend(handles=handles, loc="lower left", fontsize=12, framealpha=0.92)
    at = slice_at_text(report)
    name = report.get("problem", "?") if report else "?"
    suptitle(fig, "Stability condition (21) on the ($\\alpha_d$, $k_{1d}$) slice — %s%s"
                 % (name, (",\n" + at) if at else ""))
    return save(fig, path)


def front_summary(point, plant_set):
    """The verdict summary of a front point on the comparison whose plant set starts with
    `plant_set` ('validation', 'the problem's true plant')."""
    for c in (point.get("verdict") or {}).get("comparisons", []):
        if str(c.get("plant_set", "")).startswith(plant_set):
            return c.get("summary") or {}
    return {}


def front_axis(front):
    """What a front's budgets are: (summary key of its x axis, budget label, axis label, title)."""
    if front.get("front_of") == "settled":
        return ("rms_settled_ratio_max", "settled <=",
                "settled RMS error ratio to the problem's own gains (largest over case, mode)",
                "Tracking against settled error: one tuned design per settled-RMS allowance")
    return ("peak_abs_u_ratio_max", "budget",
            "peak |u| ratio to the problem's own gains (largest over case, mode, coordinate)",
            "Tracking against actuator force: one tuned design per peak budget")


def plot_front(front, path):
    """A trade-off front: per budget the validation peak (or settled-error) ratio against the
    mean-ISE ratio (worst and mean over case and mode), the true plant's too, and the problem's
    own gains at (1, 1)."""
    x_key, budget_label, x_label, title = front_axis(front)
    pts = sorted(front.get("front", []), key=lambda p: num(p.get("budget")))
    fig, ax = plt.subplots(figsize=FIGSIZE)
    series = [("validation", "validation: worst (case, mode)", "ise_ratio_max", "o", 0),
              ("validation", "validation: mean over (case, mode)", "ise_ratio_mean", "s", 1),
              ("the problem's true plant", "true plant: worst (case, mode)", "ise_ratio_max", "^", 2)]
    for plant_set, label, key, marker, ci in series:
        xs = [num(front_summary(p, plant_set).get(x_key)) for p in pts]
        ys = [num(front_summary(p, plant_set).get(key)) for p in pts]
        ax.plot(xs, ys, marker=marker, ms=11, lw=2.2, color=colour(ci), label=label)
        # A budget the tuner could not keep on the training plants: hollow, and said so.
        bad = [(x, y) for p, x, y in zip(pts, xs, ys) if p.get("feasible") is False]
        if bad:
            ax.plot(*zip(*bad), marker=marker, ms=11, ls="none", color=colour(ci), mfc="white",
                    mew=2.2)
        if ci == 0:
            for p, x, y in zip(pts, xs, ys):
                if math.isfinite(x) and math.isfinite(y):
                    infeasible = " (not met on training)" if p.get("feasible") is False else ""
                    ax.annotate("%s %s%s" % (budget_label, fmt(num(p.get("budget")), 3),
                                             infeasible), (x, y),
                                textcoords="offset points", xytext=(10, 8), fontsize=13)
    ax.plot([1.0], [1.0], marker="*", ms=22, color="black", ls="none",
            label="problem's own gains (the paper's)")
    ax.axhline(1.0, color="0.6", lw=1, ls=":")
    ax.axvline(1.0, color="0.6", lw=1, ls=":")
    ax.set_xlabel(x_label)
    ax.set_ylabel("ISE ratio to the problem's own gains (mean over plants)")
    ax.legend(loc="best")
    suptitle(fig, "%s — %s" % (title, front.get("problem", "?")))
    return save(fig, path)


def draw(data, fig_dir, log):
    """convergence.png (with a history in report.json), condition21.png (with the slice),
    front.png and front_settled.png (with a front.json of peak budgets or settled allowances)."""
    records = []
    for front in data.fronts:
        settled = front.get("front_of") == "settled"
        path = os.path.join(fig_dir, "front_settled.png" if settled else "front.png")
        what = ("ISE-settled error trade-off front (front.json): per settled-RMS allowance the "
                "tuned design's largest settled RMS error ratio" if settled else
                "ISE-peak trade-off front (front.json): per peak budget the tuned design's "
                "largest peak |u| ratio")
        if log.guarded(path, plot_front, front, path):
            records.append({"path": path, "group": "tune", "caption":
                            "The " + what + " on the validation plants against its mean-ISE "
                            "ratio (worst and mean over case and mode), and on the true plant; "
                            "the star is the problem's own gains; hollow: a budget the tuner "
                            "could not keep on its training plants."})
    report = data.report
    if report and any(r.get("history") for r in report.get("results", [])):
        path = os.path.join(fig_dir, "convergence.png")
        if log.guarded(path, plot_convergence, report, path):
            records.append({"path": path, "group": "tune", "caption":
                            "Tuning convergence: the incumbent objective (history 'best') against "
                            "the evaluation number, one line per result; faint dots are the "
                            "evaluations (hollow: infeasible); dashed lines mark optimiser "
                            "stages. While no point is feasible the incumbent may rise."})
    if data.slice_path:
        path = os.path.join(fig_dir, "condition21.png")
        if log.guarded(path, plot_condition21, data.slice_path, report,
                       data.problem_gain_points(), path):
            records.append({"path": path, "group": "tune", "caption":
                            "Margin of stability condition (21) on the log-log (alpha_d, k1d) "
                            "slice of condition21_slice.csv (the other gains fixed at the first "
                            "tuned result's); black: margin = 0. The problem's own gains are "
                            "marked at their (alpha_d, k1d) with the margin at their own gains."})
    return records
