"""Figures of compare.json: per case the ECDF of the per-plant ISE on the validation set (one
panel per mode, one line per gain set, the true plant dotted) and a bar summary of mean ISE."""

import math
import os

import numpy as np

from .inputs import fmt, num, plural, safe_name, unique
from .style import FIGSIZE, colour, plain_log_ticks, plt, save, suptitle


def split_comparisons(comparisons):
    """(validation comparison, true-plant comparison) by plant count; either may be None."""
    val = next((c for c in comparisons if c.get("plants") != 1), None)
    true = next((c for c in comparisons if c.get("plants") == 1), None)
    return val, true


def set_colours(comparisons):
    labels = unique(lab for c in comparisons for lab in c.get("sets", []))
    return {lab: colour(i) for i, lab in enumerate(labels)}


def find_row(comparison, case, mode):
    if comparison is None:
        return None
    return next((r for r in comparison.get("rows", [])
                 if r.get("case") == case and r.get("mode") == mode), None)


def plot_validation_cost(comparisons, case, colours, path):
    """ECDF of per-plant ISE on the validation plants, one subplot per mode, one line per set;
    the true plant's ISE as dotted vertical lines."""
    val, true = split_comparisons(comparisons)
    rows = [r for r in val.get("rows", []) if r.get("case") == case]
    fig, axes = plt.subplots(1, len(rows), figsize=FIGSIZE, sharey=True, squeeze=False)
    axes = axes[0]
    for ax, row in zip(axes, rows):
        mode = row.get("mode")
        true_row = find_row(true, case, mode)
        for label in val.get("sets", []):
            cell = row.get("sets", {}).get(label, {})
            per_plant = [num(v) for v in cell.get("ise_per_plant", [])]
            n = len(per_plant)
            ok = np.sort([v for v in per_plant if math.isfinite(v) and v > 0])
            ndiv = int(cell.get("diverged", n - len(ok)))
            c = colours.get(label, "C0")
            if n and len(ok):
                y = np.arange(1, len(ok) + 1) / n
                ax.step(np.concatenate([[ok[0]], ok]), np.concatenate([[0.0], y]), where="post",
                        color=c, lw=2.5, label="%s (%d diverged)" % (label, ndiv))
            else:
                ax.plot([], [], color=c, lw=2.5, label="%s (%d diverged of %d)" % (label, ndiv, n))
            if true_row is not None:
                tcell = true_row.get("sets", {}).get(label, {})
                tv = [num(v) for v in tcell.get("ise_per_plant", [])]
                if tv and math.isfinite(tv[0]) and tv[0] > 0:
                    ax.axvline(tv[0], color=c, ls=":", lw=2,
                               label="%s on the true plant (ISE %s)" % (label, fmt(tv[0], 3)))
                elif tcell:
                    ax.plot([], [], color=c, ls=":", lw=2,
                            label="%s on the true plant: diverged" % label)
        ax.set_xscale("log")
        plain_log_ticks(ax, *ax.get_xlim())
        ax.set_ylim(0, 1.02)
        ax.set_title("%s mode" % mode)
        ax.set_xlabel("ISE per plant, $\\sum_i w_i \\int e_i^2\\,dt$ (SI)")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=12, ncol=1)
    axes[0].set_ylabel("fraction of the %d plants with ISE ≤ x\n(diverged plants never count)"
                       % val.get("plants", 0))
    suptitle(fig, "%s: per-plant tracking cost on the %s — gain sets %s"
                 % (case, val.get("plant_set", "validation set"), ", ".join(val.get("sets", []))))
    return save(fig, path)


def plot_compare_summary(comparisons, colours, path):
    """Grouped bars of mean ISE (over the plants where every set converges) per case/mode and
    set, one panel per plant set; diverged plants written above the bars."""
    panels = [c for c in comparisons if c.get("rows")]
    fig, axes = plt.subplots(len(panels), 1, figsize=FIGSIZE, squeeze=False)
    axes = axes[:, 0]
    for ax, cmp in zip(axes, panels):
        rows = cmp["rows"]
        sets = cmp.get("sets", [])
        width = 0.8 / max(1, len(sets))
        x = np.arange(len(rows))
        tops, notes = [], []
        for j, label in enumerate(sets):
            vals = [num(r.get("sets", {}).get(label, {}).get("ise_mean")) for r in rows]
            xs = x - 0.4 + width * (j + 0.5)
            good = [(xi, v) for xi, v in zip(xs, vals) if math.isfinite(v) and v > 0]
            if good:
                ax.bar([g[0] for g in good], [g[1] for g in good], width * 0.95,
                       color=colours.get(label, "C0"), label=label)
                tops.extend(g[1] for g in good)
            else:
                ax.bar([], [], color=colours.get(label, "C0"), label=label)
            for xi, v, r in zip(xs, vals, rows):
                cell = r.get("sets", {}).get(label, {})
                d = int(cell.get("diverged", 0) or 0)
                text = ("%d div." % d) if d else ""
                if not (math.isfinite(v) and v > 0):
                    text = (text + "\n" if text else "") + "n/a"
                if text:
                    notes.append((xi, v if math.isfinite(v) and v > 0 else None, text))
        if tops:
            lo, hi = min(tops), max(tops)
            ax.set_yscale("log")
            ax.set_ylim(lo / 3, hi * 6)
            for xi, v, text in notes:
                ax.text(xi, (v if v else lo / 2.5) * 1.15, text, ha="center", va="bottom",
                        fontsize=11)
        ax.set_xticks(x)
        ax.set_xticklabels(["%s\n%s (%s)" % (r.get("case"), r.get("mode"),
                                             plural(r.get("common_plants", "?"), "plant"))
                            for r in rows])
        ax.set_ylabel("mean ISE\n(common plants)")
        ax.set_title("%s (%s)" % (cmp.get("plant_set"), plural(cmp.get("plants"), "plant")))
        ax.legend(loc="upper left", ncol=max(1, len(sets)))
    suptitle(fig, "Mean ISE per case and mode over the plants where every set converges — gain sets "
                 + ", ".join(colours))
    return save(fig, path)


def draw(comparisons, fig_dir, log):
    """validation_cost_CASE.png per case of the validation comparison, compare_summary.png."""
    comparisons = [c for c in comparisons if c.get("sets") and
                   any(isinstance(r, dict) and r.get("sets") for r in c.get("rows", []))]
    records = []
    colours = set_colours(comparisons)
    val, _ = split_comparisons(comparisons)
    if val is not None:
        for case in val.get("cases") or unique(r.get("case") for r in val.get("rows", [])):
            path = os.path.join(fig_dir, "validation_cost_%s.png" % safe_name(case))
            if log.guarded(path, plot_validation_cost, comparisons, case, colours, path):
                records.append({"path": path, "group": "compare", "caption":
                                "%s: empirical CDF of the per-plant ISE on the %s, per mode and "
                                "gain set (dotted: the problem's true plant)."
                                % (case, val.get("plant_set"))})
    path = os.path.join(fig_dir, "compare_summary.png")
    if comparisons and log.guarded(path, plot_compare_summary, comparisons, colours, path):
        records.insert(0, {"path": path, "group": "compare", "caption":
                           "Mean ISE per case and mode for each gain set (log scale), over the "
                           "plants where every set converges; diverged plants noted above the bars."})
    return records
