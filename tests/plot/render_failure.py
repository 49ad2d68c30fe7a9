"""A figure whose rendering fails, in whichever process renders it (the figures are rendered by
one process per core, each taking every width-th): `sltune plot` goes on with the others, names
each failed figure once on stderr, leaves it out of report.md and exits 1.

Usage: render_failure.py SOURCE_DIR ROOT (ROOT: a folder `sltune plot` has drawn; redrawn here)
"""

import contextlib
import io
import os
import sys

src, root = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(src, "tools"))
from plot import app, style  # noqa: E402

names = sorted(os.listdir(os.path.join(root, "figures")))
# Two figures drawn one after the other (sim figures of one set and case, in KINDS order) are
# rendered by two processes on a machine with two cores or more.
prefix = next(n for n in names if n.endswith("_q.png") and not n.startswith("overlay"))[:-5]
broken = {prefix + "q.png", prefix + "gains.png"}
assert broken <= set(names), names
write_atomic = style.write_atomic


def failing(path, write):
    if os.path.basename(path) in broken:
        raise RuntimeError("broken on purpose")
    write_atomic(path, write)


style.write_atomic = failing
for n in broken:
    os.remove(os.path.join(root, "figures", n))
err = io.StringIO()
with contextlib.redirect_stderr(err):
    rc = app.main(["plot", root])
lines = err.getvalue().splitlines()
failed = False
for n in broken:
    said = [line for line in lines if "could not draw" in line and n in line and "broken on purpose" in line]
    ok = len(said) == 1 and not os.path.exists(os.path.join(root, "figures", n))
    ok = ok and n not in open(os.path.join(root, "report.md"), encoding="utf-8").read()
    print(("ok: " if ok else "FAIL: ") + "%s: named once (%d), absent from the folder and report.md" % (n, len(said)))
    failed |= not ok
others = [n for n in names if n not in broken]
ok = all(os.path.exists(os.path.join(root, "figures", n)) for n in others) and rc == 1
print(("ok: " if ok else "FAIL: ") + "the other %d figures drawn, exit %d (expected 1)" % (len(others), rc))
failed |= not ok
if failed:
    print("\n".join(lines))
sys.exit(1 if failed else 0)
