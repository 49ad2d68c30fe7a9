"""The worst case over the uncertainty box (verify/verify.json): per (case, mode) the worst peak
|u_i| and ISE each gain set reaches on the plants the search found, with the divergences."""

import math
import os

import numpy as np

from .inputs import num
from .style import FIGSIZE, colour, plt, save, suptitle


def plot_worst(ver, path):
    rows = ver.get("rows", [])
    sets = ver.get("sets", [])
    targets = ["peak_u:%s" % c for c in ver.get("coordinates", [])] + ["ise"]
    ncol = max(1, len(ver.get("modes", [])))
    nrow = max(1, math.ceil(len(rows) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=FIGSIZE, squeeze=False)
    width = 0.8 / max(1, len(sets))
    x = np.arange(len(targets))
    for ax, row in zip(axes.flat, rows):
        notes, tops = [], []
        for j, label in enumerate(sets):
            worst = (row.get("sets", {}).get(label) or {}).get("worst", {})
            vals = [num((worst.get(t) or {}).get("value")) for t in targets]
            xs = x - 0.4 + width * (j + 0.5)
            good = [(xi, v) for xi, v in zip(xs, vals) if math.isfinite(v) and v > 0]
            ax.bar([g[0] for g in good], [g[1] for g in good], width * 0.95, color=colour(j),
                   label=label)
            tops += [g[1] for g in good]
            if (worst.get("divergence") or {}).get("diverged"):
                notes.append(label)
        ax.set_yscale("log")
        if tops:  # room above the bars for the legend
            ax.set_ylim(min(tops) / 2, max(tops) * 12)
        ax.set_ylabel("worst value")
        ax.set_xticks(x)
        ax.set_xticklabels([t.replace("peak_u:", "peak |u| ") for t in targets])
        title = "%s, %s" % (row.get("case"), row.get("mode"))
        if notes:
            title += "\ndiverges on a plant found: " + ", ".join(notes)
        ax.set_title(title, fontsize=13)
    for ax in list(axes.flat)[len(rows):]:
        ax.axis("off")
    axes.flat[0].legend(loc="upper left", ncol=max(1, len(sets)))
    suptitle(fig, "Worst case over the uncertainty box (log scale): the largest peak |u| per "
                  "coordinate and ISE each gain set reaches on any plant the search found")
    return save(fig, path)


def draw(ver, fig_dir, log):
    if not ver or not ver.get("rows"):
        return []
    path = os.path.join(fig_dir, "verify_worst_case.png")
    if not log.guarded(path, plot_worst, ver, path):
        return []
    return [{"path": path, "group": "verify", "caption":
             "Per case and mode, the worst peak |u_i| and ISE of each gain set over the "
             "uncertainty box (%d plants searched, then a compass search per target); "
             "verify/verify.md gives each worst plant's parameters."
             % ver.get("search", {}).get("plants", 0)}]
