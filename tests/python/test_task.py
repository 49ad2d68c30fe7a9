"""Task references from Python: the UR5e's pick-and-place through waypoints and its recorded weld
path (a CSV) as a notebook user loads and runs them, the fast path's evaluation of both, and the
warning of a fixed substep count too small for a stiff wrist."""
import os

import numpy as np
import pytest

import sltune
from conftest import ROOT

TASK = os.path.join(ROOT, "problems", "ur5e_task.yaml")
WELD = os.path.join(ROOT, "problems", "ur5e_weld_path.csv")


def test_waypoints_are_reached_and_the_recorded_path_followed():
    p = sltune.load_problem(TASK)
    assert p.cases == ["pick_place", "weld"]
    pick = p.simulate("pick_place", "sampled")
    assert not pick["diverged"]
    at = int(round(1.5 / p.step))  # the second waypoint, at t = 1.5 s
    assert np.array_equal(pick["reference"][at],
                          [-0.8, -1.3, 1.7, -1.97, -1.5708, -0.8])
    assert np.all(pick["reference"][-1] == pick["reference"][int(round(8.5 / p.step))])  # held
    weld = p.simulate("weld", "continuous")
    assert not weld["diverged"]
    samples = np.genfromtxt(WELD, delimiter=",", skip_header=1)
    # The CSV's 100 Hz samples are every fifth sample time at 500 Hz: the spline passes through
    # every one.
    every = int(round(0.01 / p.step))
    assert every == 5 and samples.shape[0] == weld["reference"][::every].shape[0]
    assert np.max(np.abs(weld["reference"][::every] - samples[:, 1:])) < 1e-12
    assert weld["summary"]["substeps"] == 1


def test_the_tune_problem_evaluates_both_tasks():
    tp = sltune.load_tune_problem(TASK, threads=2)
    r = tp.evaluate(tp.from_x(tp.to_x(tp.space.start)))
    # The baseline gains are the normaliser: each (case, mode) costs exactly 1.
    assert np.allclose(r["costs"], 1.0, rtol=1e-12)


def test_too_few_substeps_warn(tmp_path):
    urdf = tmp_path / "wrist.urdf"
    urdf.write_text("""<robot name="wrist"><link name="base"/>
  <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/></joint>
  <link name="upper"><inertial><origin xyz="0.2 0 0"/><mass value="2"/>
    <inertia ixx="0.01" iyy="0.03" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="wrist" type="continuous"><parent link="upper"/><child link="hand"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/><dynamics damping="0.5"/></joint>
  <link name="hand"><inertial><mass value="0.2"/>
    <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>
""")
    problem = tmp_path / "wrist.yaml"
    text = """name: wrist
plant: {model: urdf, file: wrist.urdf}
simulation: {step: 0.01, horizon: 1, mode: sampled, substeps: SUBSTEPS}
cases:
  - name: track
    reference: {shoulder: {constant: 0.1}, wrist: {sin: {amplitude: 0.5, omega: 2}}}
    gains: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}
"""
    problem.write_text(text.replace("SUBSTEPS", "1"))
    with pytest.warns(UserWarning, match=r"wrist\.yaml:3:.*'wrist'.*substeps: 3"):
        one = sltune.load_problem(problem)
    assert one.simulate("track")["diverged"]
    problem.write_text(text.replace("SUBSTEPS", "auto"))
    auto = sltune.load_problem(problem)
    run = auto.simulate("track")
    assert not run["diverged"] and run["summary"]["substeps"] == 3
