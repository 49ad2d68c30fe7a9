"""report.md and a self-contained report.html: the problem, the optimiser, tuned against the
problem's own gains, the comparison tables (from compare.json) and every figure. A report is a
list of blocks (heading, paragraph, list, table, image) rendered to Markdown and to HTML."""

import html
import json
import os
import re

from .style import write_atomic
from .inputs import DESIGN_KEYS, diverged_text, fmt, num, plural, rel, result_name, unique


def h(level, text):
    return ("h", level, text)


def para(text):
    return ("p", text)


def items(lst):
    return ("ul", list(lst))


def table(header, rows):
    return ("table", list(header), [list(r) for r in rows])


def image(path, caption):
    return ("img", path, caption)


# ----------------------------------------------------------------------------------------------
# rendering


def md_cell(s):
    return str(s).replace("\n", " ").replace("|", "\\|")


def render_markdown(blocks):
    out = []
    for b in blocks:
        if b[0] == "h":
            out.append("#" * b[1] + " " + b[2] + "\n")
        elif b[0] == "p":
            out.append(b[1] + "\n")
        elif b[0] == "ul":
            out.append("\n".join("- " + x for x in b[1]) + "\n")
        elif b[0] == "table":
            lines = ["| " + " | ".join(md_cell(c) for c in b[1]) + " |",
                     "|" + "---|" * len(b[1])]
            lines += ["| " + " | ".join(md_cell(c) for c in r) + " |" for r in b[2]]
            out.append("\n".join(lines) + "\n")
        elif b[0] == "img":
            out.append("![%s](%s)\n\n*%s*\n" % (os.path.basename(b[1]), b[1], b[2]))
    return "\n".join(out)


def inline_html(text):
    """Escapes text; `code` spans become <code>."""
    parts = re.split(r"`([^`]*)`", text)
    return "".join(html.escape(p) if i % 2 == 0 else "<code>%s</code>" % html.escape(p)
                   for i, p in enumerate(parts))


CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif;
       max-width: 1250px; margin: 2em auto; padding: 0 1.5em; color: #222; line-height: 1.45; }
h1, h2, h3, h4 { color: #1a3a5c; }
h2 { border-bottom: 2px solid #d0d8e0; padding-bottom: 0.2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.8em 0 1.2em; font-size: 0.92em; }
th, td { border: 1px solid #c8ced6; padding: 0.3em 0.7em; text-align: right; }
th { background: #eef2f6; }
td:first-child, th:first-child { text-align: left; }
tr:nth-child(even) td { background: #f8fafc; }
figure { margin: 1.2em 0 2em; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.92em; color: #555; margin-top: 0.3em; }
code { background: #f2f4f7; padding: 0 0.25em; border-radius: 3px; }
"""


def render_html(blocks, root, title):
    out = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
           "<title>%s</title>" % html.escape(title), "<style>%s</style>" % CSS, "</head>",
           "<body>"]
    for b in blocks:
        if b[0] == "h":
            out.append("<h%d>%s</h%d>" % (b[1], inline_html(b[2]), b[1]))
        elif b[0] == "p":
            out.append("<p>%s</p>" % inline_html(b[1]))
        elif b[0] == "ul":
            out.append("<ul>%s</ul>" % "".join("<li>%s</li>" % inline_html(x) for x in b[1]))
        elif b[0] == "table":
            rows = ["<tr>%s</tr>" % "".join("<th>%s</th>" % html.escape(str(c)) for c in b[1])]
            rows += ["<tr>%s</tr>" % "".join("<td>%s</td>" % html.escape(str(c)) for c in r)
                     for r in b[2]]
            out.append("<table>%s</table>" % "\n".join(rows))
        elif b[0] == "img":  # linked: the PNGs sit beside the page (figures/)
            out.append('<figure><img src="%s" alt="%s" data-file="%s">'
                       "<figcaption>%s</figcaption></figure>"
                       % (html.escape(b[1]), html.escape(os.path.basename(b[1])),
                          html.escape(b[1]), html.escape(b[2])))
    out += ["</body>", "</html>", ""]
    return "\n".join(out)


# ----------------------------------------------------------------------------------------------
# sections


def problem_section(data):
    sim_sets, report, comparisons = data.sim_sets, data.report or {}, data.comparisons
    lst = []
    names = unique([s.problem for s in sim_sets] + [report.get("problem")])
    if names:
        lst.append("problem(s): " + ", ".join("`%s`" % n for n in names))
    if report.get("description"):
        lst.append("description: " + report["description"])
    sources = unique([s.summary.get("source") for s in sim_sets] + [report.get("problem_file")])
    if sources:
        lst.append("problem file(s): " + ", ".join("`%s`" % s for s in sources))
    if sim_sets:
        s = sim_sets[0]
        lst.append("coordinates: %s (SI: m for lengths, rad for angles; the figures show angles "
                   "in degrees)" % ", ".join(s.coord_names))
        lst.append("simulation: step %s s, horizon %s s" % (fmt(num(s.summary.get("step"))),
                                                            fmt(s.horizon)))
        lst.append("simulation folders (gain sets): " + ", ".join(
            "`%s` (%s)" % (x.label, ", ".join("%s %s" % (c.get("case"), c.get("mode"))
                                               for c, _ in x.cases)) for x in sim_sets))
    for key, what in (("training", "training plants"), ("validation", "validation plants"),
                      ("aggregate", "aggregate over plants")):
        if report.get(key) is not None:
            lst.append("%s: %s" % (what, report[key]))
    if report.get("modes"):
        lst.append("modes scored: " + ", ".join(report["modes"]))
    if comparisons:
        lst.append("comparison plant sets: " + ", ".join(
            "%s (%s)" % (c.get("plant_set"), plural(c.get("plants"), "plant")) for c in comparisons))
    return [h(2, "Problem"), items(lst)] if lst else []


def optimiser_section(report):
    if not report:
        return []
    opt = report.get("optimizer", {})
    lst = ["stages: " + " → ".join(opt.get("stages", []))]
    lst += ["%s: %s" % (k, fmt(v) if not isinstance(v, (list, dict)) else json.dumps(v))
            for k, v in opt.items() if k != "stages"]
    for k in ("evaluations", "seconds", "interrupted", "feasible"):
        if k in report:
            v = report[k]
            lst.append("%s: %s" % (k, fmt(v) if not isinstance(v, (int, float)) or
                                   isinstance(v, bool) else fmt(float(v), 6)))
    blocks = [h(2, "Optimiser"), items(lst)]
    if report.get("terminations"):
        blocks += [para("Stages ended:"), items(report["terminations"])]
    return blocks


def gains_columns(data):
    """[(column title, gains dict, condition (21) margin)] of the paper's per-case gains and the
    tuned ones (or, without a tune report, of the other simulation folders)."""
    cols = []
    paper = data.paper_set()
    if paper is not None:
        cols += [("paper: %s" % c.get("case"), c.get("gains") or {},
                  num(c.get("condition21_margin_initial"))) for c, _ in paper.cases]
    results = data.results()
    cols += [(result_name(r, i, len(results)), r.get("design", {}), num(r.get("condition21_margin")))
             for i, r in enumerate(results)]
    if results:
        return cols
    for s in data.sim_sets:
        if s is paper:
            continue
        seen = []
        for case, _ in s.cases:
            g = case.get("gains") or {}
            if g not in [x[1] for x in seen]:
                seen.append((case.get("case"), g, num(case.get("condition21_margin_initial"))))
        for cname, g, m in seen:
            cols.append((s.label if len(seen) == 1 else "%s: %s" % (s.label, cname), g, m))
    return cols


def constraints_table(report):
    results = report.get("results", [])
    tol = num(report.get("constraint_tolerance", 0.0))
    rows = [["objective"] + [fmt(num(r.get("objective"))) for r in results],
            ["diverged training rollouts"] + [fmt(r.get("training_diverged")) for r in results]]
    for k in unique(k for r in results for k in r.get("constraints", {})):
        cells = []
        for r in results:
            v = r.get("constraints", {}).get(k)
            cells.append("–" if v is None else "%s %s" % (fmt(num(v)),
                                                          "(met)" if num(v) <= tol else "(VIOLATED)"))
        rows.append([k] + cells)
    names = [result_name(r, i, len(results)) for i, r in enumerate(results)]
    return [h(3, "Objective and constraints (a constraint is met when its value is ≤ 0, to the "
                 "tuner's tolerance)"), table(["quantity"] + names, rows)]


def gains_section(data):
    cols = gains_columns(data)
    if not cols:
        return []
    rows = [[k] + [fmt(num(g.get(k))) for _, g, _ in cols] for k in DESIGN_KEYS]
    rows.append(["condition (21) margin at k1_0, k2_0"] + [fmt(m) for _, _, m in cols])
    blocks = [h(2, "Gains"), para("The tuned design parameters against the paper's (the problem's "
                                  "own per-case gains, from the `paper` simulation folder)."),
              table(["parameter"] + [c[0] for c in cols], rows)]
    if data.results():
        blocks += constraints_table(data.report)
    return blocks


def simulation_table(sim_sets):
    names = sim_sets[0].coord_names
    header = ["gain set", "case", "mode", "status"] + \
             ["settled RMS e:%s" % c for c in names] + ["peak |u:%s|" % c for c in names] + \
             ["final k1", "final k2", "min (21) margin"]
    rows = []
    for s in sim_sets:
        for case, _ in s.cases:
            rms = (case.get("settled") or {}).get("rms") or {}
            pu = case.get("peak_abs_u") or {}
            rows.append([s.label, case.get("case"), case.get("mode"),
                         diverged_text(case) or "ok"] +
                        [fmt(num(rms.get(c))) for c in names] + [fmt(num(pu.get(c))) for c in names] +
                        [fmt(num(case.get("final_k1"))), fmt(num(case.get("final_k2"))),
                         fmt(num(case.get("condition21_margin_min")))])
    return [para("Per gain set and case (SI units: m, rad, N, N m; settled statistics after the "
                 "problem's settling time)."), table(header, rows)]


def title_of(cmp):
    return "%s (%s)" % (cmp.get("plant_set"), plural(cmp.get("plants"), "plant"))


def numbers(values, coords, digits):
    return " / ".join(fmt(num((values or {}).get(c)), digits) for c in coords)


def compare_overview(cmp):
    sets = cmp.get("sets", [])
    header = ["case", "mode", "common plants"] + \
             ["%s: ISE mean / worst (diverged)" % s for s in sets]
    rows = []
    for r in cmp.get("rows", []):
        cells = [r.get("case"), r.get("mode"), fmt(r.get("common_plants"))]
        none = r.get("common_plants") == 0  # no plant where every set converges
        for s in sets:
            c = r.get("sets", {}).get(s, {})
            cells.append("%s / %s (%s)" % (fmt(num(c.get("ise_mean"))),
                                          "–" if none else fmt(num(c.get("ise_worst"))),
                                          fmt(c.get("diverged"))))
        rows.append(cells)
    return [h(3, "Overview: " + title_of(cmp)), table(header, rows)]


def with_ci(d, key):
    """A ratio with its 95 % interval from compare.json ('key' and 'key_ci95')."""
    v, ci = fmt(num(d.get(key)), 3), d.get(key + "_ci95")
    if isinstance(ci, list) and len(ci) == 2 and ci[0] is not None and ci[0] != ci[1]:
        v += " [%s, %s]" % (fmt(num(ci[0]), 3), fmt(num(ci[1]), 3))
    return v


def compare_verdicts(cmp):
    """Every set against the reference (compare.json's dominance)."""
    coords = cmp.get("coordinates", [])
    blocks = []
    for v in cmp.get("dominance", []):
        a, ref = v.get("set"), v.get("reference")
        rows = [["%s, %s" % (d.get("case"), d.get("mode")),
                 "%s / %s" % (d.get("diverged"), d.get("diverged_reference")),
                 with_ci(d, "ise_ratio"), with_ci(d, "worst_ise_ratio"),
                 with_ci(d, "rms_settled_ratio"), numbers(d.get("peak_abs_u_ratio"), coords, 4),
                 fmt(bool(d.get("dominates")))] for d in v.get("per_case_mode", [])]
        blocks += [h(5, "%s against %s" % (a, ref)),
                   table(["case, mode", "diverged", "mean ISE ratio", "worst-plant ISE ratio",
                          "settled RMS ratio", "peak |u| ratio (%s)" % "/".join(coords),
                          "%s dominates" % a], rows),
                   para("%s %s %s in every case and mode (no divergence, lower mean ISE, no higher "
                        "peak |u| on any coordinate; ratios over the plants where every set "
                        "converges)." % (a, "dominates" if v.get("dominates_everywhere")
                                         else "does not dominate", ref))]
    return blocks


def compare_metrics(cmp):
    """Per (case, mode) every set's metrics (compare.json's rows)."""
    sets, coords = cmp.get("sets", []), cmp.get("coordinates", [])
    per = "/".join(coords)
    metrics = [("diverged plants", lambda c: fmt(c.get("diverged"))),
               ("ISE mean", lambda c: fmt(num(c.get("ise_mean")))),
               ("ISE worst", lambda c: fmt(num(c.get("ise_worst")))),
               ("RMS e settled (%s)" % per, lambda c: numbers(c.get("rms_settled"), coords, 3)),
               ("max |e| settled (%s)" % per, lambda c: numbers(c.get("max_settled"), coords, 3)),
               ("peak |u| (%s)" % per, lambda c: numbers(c.get("peak_abs_u"), coords, 3))]
    pulse = [("pulse: peak |e| mean / worst", ("pulse_peak_mean", "pulse_peak_worst")),
             ("pulse: recovery s mean / worst", ("recovery_mean", "recovery_worst"))]
    blocks = []
    for r in cmp.get("rows", []):
        cells = [r.get("sets", {}).get(s, {}) for s in sets]
        rows = [[name] + [f(c) for c in cells] for name, f in metrics]
        if cells and "pulse_peak_mean" in cells[0]:
            rows += [[name] + [" / ".join(fmt(num(c.get(k)), 3) for k in keys) for c in cells]
                     for name, keys in pulse]
        rows.append(["min (21) margin"] + [fmt(num(c.get("condition21_margin_min"))) for c in cells])
        blocks += [h(5, "%s, %s (ISE and errors over the %s plants where every set converges)"
                     % (r.get("case"), r.get("mode"), r.get("common_plants"))),
                   table(["metric"] + sets, rows)]
    return blocks


def comparison_section(comparisons, records, root):
    if not comparisons:
        return []
    blocks = [h(2, "Comparison")]
    for cmp in comparisons:
        blocks += compare_overview(cmp)
    blocks += figure_blocks(records, root)
    blocks.append(h(3, "Comparison tables (compare.json)"))
    for cmp in comparisons:
        blocks += [h(4, title_of(cmp))] + compare_verdicts(cmp) + compare_metrics(cmp)
    return blocks


def worst_text(w):
    """A worst case's value for a table: 'diverges' where the set diverges there."""
    if not isinstance(w, dict):
        return "–"
    if w.get("diverged"):
        return "diverges"
    return fmt(num(w.get("value")), 4)


def verify_section(ver, records, root):
    """verify/verify.json: the worst case over the box per (case, mode) and the certificate."""
    if not ver or not ver.get("rows"):
        return []
    sets = ver.get("sets", [])
    ref = ver.get("reference")
    search = ver.get("search", {})
    corners = search.get("corners")
    sobol = search.get("sobol_points", "?")
    searched = ("its corners and Sobol points" if corners is None
                else "its %s corners and %s Sobol points" % (corners, sobol) if corners
                else "%s Sobol points, no corners" % sobol)
    blocks = [h(2, "Worst case over the uncertainty box (sltune verify)"),
              para("The box: %s. Searched: %s plants (%s), then a "
                   "compass search per target; peaks and ISE over the plants where the set "
                   "converges, `divergence` the costliest plant found (a diverging one above "
                   "all). The ratio is each set's worst case over the reference's (%s)."
                   % (", ".join("%s %s–%s" % (b.get("name"), fmt(num(b.get("min")), 4),
                                              fmt(num(b.get("max")), 4))
                                for b in ver.get("box", [])),
                      search.get("plants", "?"), searched, ref))]
    blocks += figure_blocks(records, root)
    rows = []
    for r in ver["rows"]:
        per = r.get("sets", {})
        targets = list((per.get(sets[0], {}) or {}).get("worst", {}).keys()) if sets else []
        for t in targets:
            cells = [worst_text(per.get(x, {}).get("worst", {}).get(t)) for x in sets]
            ratios = [fmt(num(per.get(x, {}).get("worst", {}).get(t, {}).get("ratio_to_reference")), 3)
                      for x in sets[:-1]]
            rows.append([r.get("case"), r.get("mode"), t] + cells + ratios)
    blocks.append(table(["case", "mode", "target"] + sets + ["%s / %s" % (x, ref) for x in sets[:-1]],
                        rows))
    cert = ver.get("certificate", {})
    conditions = cert.get("conditions", ["divergence", "relative_peak"])
    violates = "the set diverges on it"
    if "absolute_peak" in conditions:
        violates += ", or a peak |u_i| exceeds its absolute limit"
    if "relative_peak" in conditions:
        violates += (", or a peak |u_i| exceeds %s × the reference's worst case over the box"
                     % fmt(num(cert.get("budget")), 3))
    else:
        violates += " (no relative peak budget)"
    blocks.append(para(
        "Certificate: %s plants drawn i.i.d. uniform in the box (ε = %s, β = %s). A plant violates "
        "when %s. With k violations, P(violation) ≤ ε(k) at confidence "
        "1 − β (one-sided Clopper–Pearson); the bound assumes plants drawn independently and "
        "uniformly from the box, and is a statement about these gains, not about the tuner."
        % (cert.get("plants"), fmt(num(cert.get("epsilon")), 3), fmt(num(cert.get("beta")), 3),
           violates)))
    rows = []
    for x in sets:
        for r in ver["rows"]:
            c = (r.get("sets", {}).get(x) or {}).get("certificate", {})
            rows.append([x, r.get("case"), r.get("mode"), fmt(c.get("diverged")),
                         fmt(c.get("over_budget")), fmt(num(c.get("bound")), 3)])
    blocks.append(table(["set", "case", "mode", "diverged", "over a peak limit", "ε(k)"], rows))
    return blocks


def verdict_section(report, tune_md="tune/report.md"):
    """The tune report's verdict (report.json): adopt or not, why, and the summaries."""
    v = (report or {}).get("verdict")
    if not isinstance(v, dict):
        return []
    blocks = [h(2, "Verdict: " + ("adopt the tuned gains" if v.get("adopt")
                                  else "do not adopt the tuned gains as they are"))]
    if v.get("reasons"):
        blocks.append(items(v["reasons"]))
    rows = []
    for c in v.get("comparisons", []):
        s = c.get("summary") or {}
        rows.append([c.get("plant_set"), fmt(num(s.get("ise_ratio_mean")), 3),
                     fmt(num(s.get("ise_ratio_max")), 3), fmt(num(s.get("worst_ise_ratio_max")), 3),
                     fmt(num(s.get("rms_settled_ratio_max")), 3),
                     fmt(num(s.get("peak_abs_u_ratio_max")), 4), fmt(s.get("diverged"))])
    blocks += [table(["tuned against the problem's own gains on", "mean ISE ratio (mean)",
                      "mean ISE ratio (largest)", "worst-plant ISE ratio (largest)",
                      "settled RMS ratio (largest)", "peak |u| ratio (largest)", "diverged"], rows),
               para("Largest and mean over case and mode; per case and mode in the tuning "
                    "report (`%s`) and the comparison below." % tune_md)]
    return blocks


def front_section(front):
    """front.json as a table: per budget the verdict summaries."""
    if not front:
        return []
    settled = front.get("front_of") == "settled"
    rows = []
    for p in sorted(front.get("front", []), key=lambda p: num(p.get("budget"))):
        cells = [fmt(num(p.get("budget")), 3)]
        for plant_set in ("validation", "the problem's true plant"):
            s = next((c.get("summary") or {} for c in (p.get("verdict") or {}).get("comparisons", [])
                      if str(c.get("plant_set", "")).startswith(plant_set)), {})
            cells += [fmt(num(s.get("ise_ratio_max")), 3), fmt(num(s.get("peak_abs_u_ratio_max")), 4),
                      fmt(num(s.get("rms_settled_ratio_max")), 3), fmt(s.get("diverged"))]
        cells.append(fmt(bool((p.get("verdict") or {}).get("adopt"))))
        rows.append(cells)
    head = []
    for where in ("validation", "true plant"):
        head += [where + ": mean ISE ratio (largest)", where + ": peak ratio",
                 where + ": settled RMS ratio", where + ": diverged"]
    return [h(2, "Trade-off front against %s (front.json)"
              % ("settled error" if settled else "actuator force")),
            table(["settled allowance" if settled else "peak budget"] + head + ["adopt"], rows)]


def figure_blocks(records, root):
    return [image(os.path.relpath(r["path"], root).replace(os.sep, "/"), r["caption"])
            for r in records if os.path.isfile(r["path"])]


def build(data, figs, out, note=""):
    """The report's title and blocks; its figures linked relative to `out`, where it is written."""
    root, sim_sets = out, data.sim_sets
    title = "sltune report"
    names = sorted({s.problem for s in sim_sets} |
                   ({data.report["problem"]} if data.report and data.report.get("problem") else set()))
    if names:
        title += ": " + ", ".join(names)
    blocks = [h(1, title),
              para("Written by `tools/plot` from `%s`.%s" % (os.path.abspath(data.root), note))]
    blocks += verdict_section(data.report, rel(os.path.join(data.tune_dir, "report.md"), data.root)
                              if data.tune_dir else "tune/report.md")
    # One figure under the verdict: the tuned gains against the others on a case, the
    # configuration's figure of the last case (the paper's large pulse) where there is one.
    lead = [r for r in figs["overlay"] if r["path"].endswith("_q.png")][-1:]
    blocks += figure_blocks(lead, root)
    blocks += problem_section(data)
    blocks += optimiser_section(data.report)
    blocks += gains_section(data)
    for front in data.fronts:
        blocks += front_section(front)
    if figs["tune"]:
        blocks += [h(2, "Tuning figures")] + figure_blocks(figs["tune"], root)
    blocks += comparison_section(data.comparisons, figs["compare"], root)
    blocks += verify_section(data.verify, figs["verify"], root)
    if sim_sets:
        blocks += [h(2, "Simulations")] + simulation_table(sim_sets)
        if figs["overlay"]:
            blocks += [h(3, "All gain sets overlaid")] + figure_blocks(figs["overlay"], root)
        for s in sim_sets:
            recs = [r for r in figs["sim"] if r["group"] == s.label]
            if recs:
                blocks += [h(3, "Gain set '%s'" % s.label)] + figure_blocks(recs, root)
    return title, blocks


def write(out, data, figs, note=""):
    """Writes OUT/report.md and OUT/report.html (OUT: DIR, or a problem's report folder)."""
    title, blocks = build(data, figs, out, note)
    markdown = render_markdown(blocks).encode("utf-8")
    page = render_html(blocks, out, title).encode("utf-8")
    write_atomic(os.path.join(out, "report.md"), lambda f: f.write(markdown))
    write_atomic(os.path.join(out, "report.html"), lambda f: f.write(page))
