"""Ctrl-C during a Python tune: the run stops at the next evaluation, writes a complete gains
file and report (marked interrupted), as the CLI does, and raises KeyboardInterrupt."""
import signal
import subprocess
import textwrap

import sltune
from conftest import PYTHON, TINY, python_env

SCRIPT = textwrap.dedent("""
    import sys, sltune
    def progress(p):
        print("evals", p["evals"], flush=True)
    try:
        sltune.tune(sys.argv[1], sys.argv[2], max_evals=100000, stages=["nlopt:GN_ISRES", "nlopt:LN_COBYLA"], progress=progress)
    except KeyboardInterrupt as e:
        print("KeyboardInterrupt", e.result.interrupted, e.result.evaluations, flush=True)
        sys.exit(7)
    print("finished", flush=True)
""")


def test_sigint_stops_writes_the_gains_and_raises(tmp_path):
    out = tmp_path / "run"
    child = subprocess.Popen([PYTHON, "-c", SCRIPT, TINY, str(out)], stdout=subprocess.PIPE,
                             text=True, env=python_env())
    seen = 0
    for line in child.stdout:  # wait until the tune is under way
        if line.startswith("evals") and int(line.split()[1]) >= 5:
            seen = int(line.split()[1])
            break
    assert seen, "the tune never reported progress"
    child.send_signal(signal.SIGINT)
    rest, _ = child.communicate(timeout=60)
    assert child.returncode == 7, rest
    assert "KeyboardInterrupt True" in rest  # with the stopped run's result
    gains = sltune.read_gains(out / "gains.yaml", sltune.load_problem(TINY))
    assert gains["all"] is not None and len(gains["all"]) == 7
    report = (out / "report.json").read_text()
    assert '"interrupted": true' in report
    assert (out / "journal.jsonl").exists()


def test_an_exception_from_progress_stops_the_run_and_is_raised(tmp_path):
    class Enough(Exception):
        pass

    seen = []

    def progress(p):
        seen.append(p["evals"])
        if len(seen) == 2:
            raise Enough

    try:
        sltune.tune(TINY, tmp_path, max_evals=100000, stages=["nlopt:GN_ISRES", "nlopt:LN_COBYLA"],
                    progress=progress)
    except Enough as e:
        assert e.result.interrupted and e.result.gains == sltune.read_gains(
            tmp_path / "gains.yaml")["all"]
    else:
        raise AssertionError("the exception was not raised")
    assert sltune.read_gains(tmp_path / "gains.yaml")["all"] is not None
    assert '"interrupted": true' in (tmp_path / "report.json").read_text()
