"""cmake --install puts the package into the interpreter's site-packages under the prefix, and
it imports and runs from there."""
import os
import subprocess
import sys

import sltune
from conftest import PAPER


def test_installed_package_imports_and_simulates(tmp_path):
    build = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(sltune.__file__))))
    subprocess.run(["cmake", "--install", build, "--prefix", tmp_path], check=True,
                   capture_output=True)
    v = sys.version_info
    sites = [p for p in (tmp_path / "lib").glob(f"python{v.major}.{v.minor}/*-packages/sltune")]
    assert len(sites) == 1, list((tmp_path / "lib").rglob("sltune"))
    site = sites[0].parent
    assert {"__init__.py", "__init__.pyi", "py.typed"} <= set(os.listdir(sites[0]))
    code = ("import sltune; p = sltune.load_problem(%r); print(sltune.__file__, "
            "p.simulate('case_I')['u'].shape)" % PAPER)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"} | {"PYTHONPATH": str(site)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout
    assert out.startswith(str(site)) and out.strip().endswith("(1401, 3)")
