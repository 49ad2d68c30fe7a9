#!/usr/bin/env bash
# Test of tools/plot.py: simulate the paper's three cases, plot them, and check that every
# per-case figure exists, decodes and is 1600x1000 px, and that report.md and report.html
# reference only images that exist. Also checks that a folder with nothing to plot exits 2.
#
# Usage: tests/plot/plot_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: $0 BUILD_DIR SOURCE_DIR" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
py=/usr/bin/python3

work=$(mktemp -d "${TMPDIR:-/tmp}/sltune_plot_test.XXXXXX")
trap 'rm -rf "$work"' EXIT

fail=0
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fail=1; }

if "$py" -c 'import matplotlib, numpy' 2>/dev/null; then
  ok "$py has matplotlib and numpy"
else
  bad "$py lacks matplotlib or numpy (apt-get install python3-matplotlib)"
  exit 1
fi

if (cd "$src" && "$build/sltune" simulate problems/ppr_paper.yaml --out "$work/paper") \
    >"$work/simulate.log" 2>&1; then
  ok "sltune simulate problems/ppr_paper.yaml --out $work/paper"
else
  bad "sltune simulate failed:"; cat "$work/simulate.log"
  exit 1
fi

if "$py" "$src/tools/plot.py" "$work" >"$work/plot.log" 2>&1; then
  ok "plot.py exited 0: $(tail -n 1 "$work/plot.log")"
else
  bad "plot.py exited non-zero:"; cat "$work/plot.log"
  exit 1
fi

# Every per-case figure, and the report references.
if ! "$py" - "$work" <<'EOF'
import base64, io, json, os, re, sys

root = sys.argv[1]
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
    decoder = "PIL"
except ImportError:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg

    def png_size(data):
        a = mpimg.imread(io.BytesIO(data), format="png")
        return a.shape[1], a.shape[0]
    decoder = "matplotlib.image.imread"
print("ok: decoding PNGs with " + decoder)


def decode(data, what):
    try:
        return png_size(data)
    except Exception as exc:
        check(False, "%s does not decode: %s" % (what, exc))
        return None


summary = json.load(open(os.path.join(root, "paper", "summary.json")))
cases = [c["case"] for c in summary["cases"]]
check(len(cases) == 3, "summary.json has 3 cases: %s" % ", ".join(cases))
expected = ["figures/paper_%s_%s.png" % (c, k) for c in cases for k in ("q", "gains", "dhat", "u")]
check(len(expected) == 12, "12 per-case figures expected")
for rel in expected:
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
check(len(refs) > 0, "report.md references %d image(s)" % len(refs))
missing = [r for r in refs if not os.path.isfile(os.path.join(root, r))]
check(not missing, "every image report.md references exists%s"
      % ("" if not missing else " (missing: %s)" % ", ".join(missing)))
for rel in expected:
    check(rel in refs, "report.md shows %s" % rel)

# report.html: every <img> is an embedded PNG (data URI) or a file that exists; its data-file
# names the figure it embeds, which must exist too.
html_path = os.path.join(root, "report.html")
check(os.path.isfile(html_path), "report.html exists")
page = open(html_path, encoding="utf-8").read() if os.path.isfile(html_path) else ""
imgs = re.findall(r"<img\b[^>]*>", page)
check(len(imgs) > 0, "report.html has %d <img>" % len(imgs))
shown, bad_imgs = [], []
for tag in imgs:
    src = re.search(r"\bsrc=\"([^\"]*)\"", tag)
    src = src.group(1) if src else ""
    named = re.search(r"\bdata-file=\"([^\"]*)\"", tag)
    named = named.group(1) if named else None
    if src.startswith("data:"):
        m = re.match(r"data:image/png;base64,(.*)$", src, re.S)
        size = decode(base64.b64decode(m.group(1)), "embedded image %s" % named) if m else None
        if size is None:
            bad_imgs.append(named or src[:40])
    elif not os.path.isfile(os.path.join(root, src)):
        bad_imgs.append(src)
    if named is not None:
        if not os.path.isfile(os.path.join(root, named)):
            bad_imgs.append(named)
        shown.append(named)
check(not bad_imgs, "every image in report.html decodes or exists%s"
      % ("" if not bad_imgs else " (bad: %s)" % ", ".join(bad_imgs)))
check(not re.search(r"<(img|link|script)\b[^>]*\b(src|href)=\"(https?:)?//", page),
      "report.html loads nothing from outside")
for rel in expected:
    check(rel in shown, "report.html embeds %s" % rel)
check("<table>" in page, "report.html has HTML tables")
sys.exit(1 if failed else 0)
EOF
then
  fail=1
fi

# A folder with nothing to plot: one line, exit 2.
mkdir -p "$work/empty"
set +e
out=$("$py" "$src/tools/plot.py" "$work/empty" 2>&1)
rc=$?
set -e
if [[ $rc -eq 2 && $(printf '%s\n' "$out" | wc -l) -eq 1 ]]; then
  ok "an empty folder: exit 2, one line ($out)"
else
  bad "an empty folder: expected exit 2 and one line, got exit $rc and: $out"
fi

if [[ $fail -ne 0 ]]; then
  echo "plot_test: FAILED"
  exit 1
fi
echo "plot_test: all checks passed"
