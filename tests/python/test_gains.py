"""Gain files from Python: what write_gains writes the CLI reads (per case too), read_gains reads
back exactly; plot draws the figures of a folder as `sltune plot` does."""
import numpy as np
import pytest

import sltune
from conftest import TINY, run_cli


def test_per_case_gains_round_trip_and_the_cli_reads_them(tmp_path):
    p = sltune.load_problem(TINY)
    wave = dict(zip(sltune.DESIGN_NAMES, [1.1, 2.2, 0.3, 0.4, 1.5, 1.6, 1.7]))
    hold = dict(zip(sltune.DESIGN_NAMES, [1 / 3, 2.0, 0.1, 0.2, 1.0, 1.0, 1.0]))
    sltune.write_gains(tmp_path / "g.yaml", {"wave": wave, "hold": hold}, problem=p)
    g = sltune.read_gains(tmp_path / "g.yaml", p)
    assert g["all"] is None and g["cases"] == {"wave": wave, "hold": hold}  # every bit
    assert g["metadata"]["problem"] == "tiny_tune"
    cli = run_cli("check", TINY, "--gains", tmp_path / "g.yaml").stdout
    for case, m in p.check(g).items():
        assert f"{case:<12} margin {m:12.6g}" in cli
    assert np.array_equal(p.simulate("hold", gains=g)["trace"],
                          p.simulate("hold", gains=hold)["trace"])
    with pytest.raises(sltune.ConfigError):  # per-case gains need the problem to be checked
        sltune.read_gains(tmp_path / "g.yaml")
    with pytest.raises(ValueError):
        sltune.write_gains(tmp_path / "h.yaml", {"wave": wave}, problem=p)  # hold missing


def test_plot_draws_the_folders_figures(tmp_path):
    run_cli("simulate", TINY, "--out", tmp_path)
    figures = sltune.plot(tmp_path)
    assert figures and all(f.endswith(".png") for f in figures)
    assert (tmp_path / "report.html").exists()
    with pytest.raises(sltune.ConfigError):
        sltune.plot(tmp_path / "none")
