"""Every error type and its position: ConfigError (a ValueError) with the CLI's message, file,
line and column; OutputError (an OSError); ValueError for a bad design, never a crash."""
import numpy as np
import pytest

import sltune
from conftest import PAPER, TINY, run_cli


def broken(tmp_path, old, new):
    text = open(TINY).read()
    assert old in text
    path = tmp_path / "broken.yaml"
    path.write_text(text.replace(old, new, 1))
    return str(path)


def test_config_error_has_the_clis_message_and_position(tmp_path):
    path = broken(tmp_path, "step: 0.05", "step: -0.05")
    cli = run_cli("check", path, check=False)
    assert cli.returncode == 2
    with pytest.raises(sltune.ConfigError) as e:
        sltune.load_problem(path)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == cli.stderr.strip()
    line = open(path).read().splitlines().index("  step: -0.05") + 1
    assert (e.value.file, e.value.line, e.value.column) == (path, line, 9)
    assert str(e.value) == f"{path}:{line}:9: {e.value.message}"
    with pytest.raises(sltune.ConfigError):
        sltune.load_tune_problem(path)


def test_config_error_in_the_tuning_sections(tmp_path):
    path = broken(tmp_path, "max_evals: 40", "max_evals: 0")
    cli = run_cli("tune", path, "--out", tmp_path / "o", check=False)
    with pytest.raises(sltune.ConfigError) as e:
        sltune.load_tune_problem(path)
    assert str(e.value) == cli.stderr.strip().splitlines()[-1]
    assert e.value.line is not None and e.value.column is not None


def test_missing_file_has_no_position(tmp_path):
    with pytest.raises(sltune.ConfigError) as e:
        sltune.load_problem(tmp_path / "none.yaml")
    assert e.value.file == str(tmp_path / "none.yaml") and e.value.line is None


def test_bad_options_raise_config_error():
    with pytest.raises(sltune.ConfigError) as e:
        sltune.tune(TINY, stages=["nlopt:NO_SUCH"], max_evals=3)
    assert "NO_SUCH" in str(e.value)
    with pytest.raises(ValueError):
        sltune.tune(TINY, resume=True)


def test_gain_file_error_position(tmp_path):
    g = tmp_path / "g.yaml"
    g.write_text("sl_controller:\n  ros__parameters:\n    k1d: 1.0\n    k2d: nope\n"
                 "    alpha1: 1.0\n    alpha2: 1.0\n    alpha_d: 1.0\n    k1_0: 1.0\n    k2_0: 1.0\n")
    with pytest.raises(sltune.ConfigError) as e:
        sltune.read_gains(g)
    assert (e.value.line, e.value.column) == (4, 10)
    cli = run_cli("check", PAPER, "--gains", g, check=False)
    assert str(e.value) == cli.stderr.strip()


def test_output_error_is_an_os_error(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(sltune.OutputError) as e:
        sltune.write_gains(tmp_path / "file" / "g.yaml", [1] * 7)
    assert isinstance(e.value, OSError)
    assert str(e.value).startswith(str(tmp_path / "file"))
    with pytest.raises(sltune.OutputError):
        sltune.tune(TINY, tmp_path / "file" / "out", max_evals=2)


@pytest.mark.parametrize("design", [
    [1, 2, 3], np.ones((2, 6)), np.ones((2, 3, 7)), [1, 1, 1, 1, np.nan, 1, 1],
    [1, 1, 1, np.inf, 1, 1, 1], {"k1d": 1}, {"k1d": 1, "bogus": 2}, "seven", np.ones((0, 7)),
    np.vstack([np.ones(7), [1, 1, 1, 1, 1, 1, np.nan]]),
])
def test_bad_designs_raise_value_error(design):
    tp = sltune.load_tune_problem(TINY)
    with pytest.raises(ValueError):
        tp.evaluate(design)


def test_bad_arguments_raise_value_error():
    p = sltune.load_problem(TINY)
    with pytest.raises(ValueError):
        p.simulate("no_such_case")
    with pytest.raises(ValueError):
        p.simulate("wave", mode="fast")
    with pytest.raises(ValueError):
        p.simulate("wave", gains=[1, 2])
    with pytest.raises(ValueError):
        sltune.load_tune_problem(TINY).plants("test")
    with pytest.raises(ValueError):
        sltune.compare(TINY, gains=[], paper=False)
