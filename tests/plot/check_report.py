"""Checks what `sltune plot ROOT` wrote against the list of figures of docs/outputs.md, derived from the
inputs in ROOT: per simulation folder and case the four figures, overlays of the cases two or
more folders share, the comparison figures with compare/compare.json, the tuning figures with
tune/report.json and tune/condition21_slice.csv, a front figure per DIR/front*/front.json
(front.png, front_settled.png for settled allowances). Every expected PNG must exist, decode and be
1600x1000 px; report.md and report.html must show each one and reference nothing else that is
missing; the report's verdicts must agree with compare.json.

Usage: check_report.py ROOT KIND... (KIND: sim, overlay, compare, tune, verify, front: kinds
that must occur)
"""

import base64
import io
import json
import os
import re
import sys

KINDS = ("q", "gains", "dhat", "u")
root, required = sys.argv[1], set(sys.argv[2:])
failed = False


def check(cond, msg):
    global failed
    print(("ok: " if cond else "FAIL: ") + msg)
    failed |= not cond


try:
    from PIL import Image

    def png_size(data):
        with Image.open(io.BytesIO(data)) as im:
            im.load()
            return im.size
except ImportError:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg

    def png_size(data):
        a = mpimg.imread(io.BytesIO(data), format="png")
        return a.shape[1], a.shape[0]


def decode(data, what):
    try:
        return png_size(data)
    except Exception as exc:
        check(False, "%s does not decode: %s" % (what, exc))
        return None


def load(*parts):
    path = os.path.join(root, *parts)
    return json.load(open(path, encoding="utf-8")) if os.path.isfile(path) else None


# The figures the inputs call for, by kind.
expected = {"sim": [], "overlay": [], "compare": [], "tune": [], "verify": [], "front": []}
sets = {}
for name in sorted(os.listdir(root)):
    summary = load(name, "summary.json")
    if summary:
        sets[name] = [c["case"] for c in summary["cases"]]
        expected["sim"] += ["figures/%s_%s_%s.png" % (name, c, k) for c in sets[name] for k in KINDS]
cases = [c for cs in sets.values() for c in cs]
for c in dict.fromkeys(cases):
    if cases.count(c) > 1:
        expected["overlay"] += ["figures/overlay_%s_%s.png" % (c, k) for k in KINDS]
comparisons = load("compare", "compare.json") or []
if comparisons:
    validation = [c for c in comparisons if c["plants"] > 1]
    expected["compare"].append("figures/compare_summary.png")
    for c in validation[0]["cases"] if validation else []:
        expected["compare"].append("figures/validation_cost_%s.png" % c)
if load("tune", "report.json"):
    expected["tune"].append("figures/convergence.png")
if os.path.isfile(os.path.join(root, "tune", "condition21_slice.csv")):
    expected["tune"].append("figures/condition21.png")
# Fronts: front.json in ROOT, ROOT/tune or a folder ROOT/front*, the first of each kind.
kinds = []
for name in [".", "tune"] + sorted(d for d in os.listdir(root) if d.startswith("front")):
    front = load(name, "front.json")
    kind = front.get("front_of", "peak") if isinstance(front, dict) else None
    if kind in ("peak", "settled") and kind not in kinds:
        kinds.append(kind)
        expected["front"].append("figures/front_settled.png" if kind == "settled"
                                 else "figures/front.png")
verification = load("verify", "verify.json")
if verification:
    expected["verify"].append("figures/verify_worst_case.png")
for kind in sorted(required):
    check(len(expected[kind]) > 0, "the inputs call for %s figures (%d)" % (kind, len(expected[kind])))
figures = [f for kind in expected.values() for f in kind]

for rel in figures:
    path = os.path.join(root, rel)
    if not os.path.isfile(path):
        check(False, "%s exists" % rel)
        continue
    size = decode(open(path, "rb").read(), rel)
    if size is not None:
        check(size == (1600, 1000), "%s exists, decodes, is %dx%d px" % (rel, size[0], size[1]))

# report.md: Markdown images ![..](path) and any <img src="...">.
md_path = os.path.join(root, "report.md")
check(os.path.isfile(md_path), "report.md exists")
md = open(md_path, encoding="utf-8").read() if os.path.isfile(md_path) else ""
refs = re.findall(r"!\[[^\]]*\]\(([^)\s]+)[^)]*\)", md) + \
    re.findall(r"<img[^>]*\bsrc=[\"']([^\"']+)[\"']", md)
missing = [r for r in refs if not os.path.isfile(os.path.join(root, r))]
check(not missing, "every image report.md references exists%s"
      % ("" if not missing else " (missing: %s)" % ", ".join(missing)))
for rel in figures:
    check(rel in refs, "report.md shows %s" % rel)

# report.html: every <img> is an embedded PNG (data URI) or a file that exists; its data-file
# names the figure it embeds, which must exist too.
html_path = os.path.join(root, "report.html")
check(os.path.isfile(html_path), "report.html exists")
page = open(html_path, encoding="utf-8").read() if os.path.isfile(html_path) else ""
shown, bad = [], []
for tag in re.findall(r"<img\b[^>]*>", page):
    src = re.search(r"\bsrc=\"([^\"]*)\"", tag)
    src = src.group(1) if src else ""
    named = re.search(r"\bdata-file=\"([^\"]*)\"", tag)
    named = named.group(1) if named else None
    if src.startswith("data:"):
        m = re.match(r"data:image/png;base64,(.*)$", src, re.S)
        if (decode(base64.b64decode(m.group(1)), "embedded %s" % named) if m else None) is None:
            bad.append(named or src[:40])
    elif not os.path.isfile(os.path.join(root, src)):
        bad.append(src)
    if named is not None:
        if not os.path.isfile(os.path.join(root, named)):
            bad.append(named)
        shown.append(named)
check(not bad, "every image in report.html decodes or exists%s"
      % ("" if not bad else " (bad: %s)" % ", ".join(bad)))
check(not re.search(r"<(img|link|script)\b[^>]*\b(src|href)=\"(https?:)?//", page),
      "report.html loads nothing from outside")
for rel in figures:
    check(rel in shown, "report.html embeds %s" % rel)
check("<table>" in page, "report.html has HTML tables")

# The comparison tables come from compare.json: each verdict is stated as compare.json has it,
# in the report's section of that plant set.
for c in comparisons:
    heading = "#### %s (%d plant%s)\n" % (c["plant_set"], c["plants"], "" if c["plants"] == 1 else "s")
    start = md.find(heading)
    check(start >= 0, "report.md has a section '%s'" % heading.strip())
    end = md.find("\n#### ", start + 1)
    section = md[start:end if end >= 0 else len(md)]
    for v in c["dominance"]:
        at = section.find("##### %s against %s\n" % (v["set"], v["reference"]))
        check(at >= 0, "report.md has the verdict of %s against %s" % (v["set"], v["reference"]))
        verdict = section[at:section.find("\n##### ", at + 1)]
        verb = "dominates" if v["dominates_everywhere"] else "does not dominate"
        sentence = "%s %s %s in every case and mode" % (v["set"], verb, v["reference"])
        check(sentence in verdict, "report.md states '%s' (%s)" % (sentence, c["plant_set"]))
        for row in v["per_case_mode"]:
            cell = "| %s, %s |" % (row["case"], row["mode"])
            line = next((l for l in verdict.splitlines() if l.startswith(cell)), "")
            check(line.rstrip().endswith("| %s |" % ("yes" if row["dominates"] else "no")),
                  "report.md: %s on %s, %s is %s" % (v["set"], row["case"], row["mode"],
                                                    "dominant" if row["dominates"] else "not"))
# The verification table states each worst case as verify.json has it.
for row in (verification or {}).get("rows", []):
    for target, w in row["sets"][verification["sets"][0]]["worst"].items():
        start = "| %s | %s | %s |" % (row["case"], row["mode"], target)
        line = next((l for l in md.splitlines() if l.startswith(start)), "")
        text = "diverges" if w["diverged"] else "%.4g" % w["value"]
        check(line.startswith(start + " " + text + " |"),
              "report.md: %s of %s on %s, %s is %s" % (target, verification["sets"][0], row["case"],
                                                        row["mode"], text))
sys.exit(1 if failed else 0)
