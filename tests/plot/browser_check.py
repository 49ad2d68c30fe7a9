"""The report in a real browser: DIR/report.html opened in headless Chromium (Debian's
`chromium`, which tools/setup installs). Three checks: every image loads (complete, with a
width), nothing is logged to the console (the page has no script of its own: any console line
is an error), and a screenshot of the first screen is not blank (its pixels are not all one
colour, and some are the dark of text).

The images are checked by a copy of the page with a script appended, beside the page so that
its relative links resolve, removed afterwards. Usage: browser_check.py DIR"""
import json
import os
import re
import subprocess
import sys
import tempfile

import matplotlib.image

CHROMIUM = ["chromium", "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
            "--window-size=1280,900", "--virtual-time-budget=10000",
            "--enable-logging=stderr", "--v=0"]
PROBE = """<script>
window.addEventListener("load", () => {
  const bad = [...document.images].filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src);
  document.body.setAttribute("data-images", String(document.images.length));
  document.body.setAttribute("data-bad-images", JSON.stringify(bad));
});
</script>"""

root = sys.argv[1]
page = os.path.join(root, "report.html")
failures = []
with tempfile.TemporaryDirectory() as tmp:
    # 1. Every image loads.
    probe = os.path.join(root, ".browser_check.html")
    with open(page, encoding="utf-8") as f:
        text = f.read()
    with open(probe, "w", encoding="utf-8") as f:
        f.write(text.replace("</body>", PROBE + "\n</body>"))
    try:
        dom = subprocess.run(CHROMIUM + ["--user-data-dir=" + os.path.join(tmp, "a"), "--dump-dom",
                                         "file://" + os.path.abspath(probe)],
                             capture_output=True, text=True, timeout=120)
    finally:
        os.remove(probe)
    count = re.search(r'data-images="(\d+)"', dom.stdout)
    bad = re.search(r'data-bad-images="([^"]*)"', dom.stdout)
    if not count or not bad:
        failures.append("the page did not finish loading (no probe result)")
    else:
        n = int(count.group(1))
        broken = json.loads(bad.group(1).replace("&quot;", '"'))
        if n == 0 or n != text.count("<img"):
            failures.append(f"{n} images loaded, the page has {text.count('<img')}")
        if broken:
            failures.append("images that do not load: " + ", ".join(broken))
    # 2. Nothing on the console, and 3. the first screen is not blank.
    shot = os.path.join(tmp, "first_screen.png")
    r = subprocess.run(CHROMIUM + ["--user-data-dir=" + os.path.join(tmp, "b"),
                                   "--screenshot=" + shot, "file://" + os.path.abspath(page)],
                       capture_output=True, text=True, timeout=120)
    console = [l for l in (dom.stderr + r.stderr).splitlines() if ":CONSOLE" in l]
    if console:
        failures.append("console: " + " | ".join(console))
    if not os.path.isfile(shot):
        failures.append("no screenshot: " + r.stderr[-300:])
    else:
        pixels = matplotlib.image.imread(shot)[..., :3]
        if pixels.std() < 0.01 or (pixels.max(axis=2) < 0.4).mean() < 0.001:
            failures.append("the first screen is blank")

for f in failures:
    print("FAIL: browser: " + f)
if not failures:
    print("ok: browser: every image of report.html loads, the console is empty, the first screen is not blank")
sys.exit(1 if failures else 0)
