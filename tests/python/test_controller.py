"""sltune.Controller, the deployed controller from Python: its u is the sampled rollout's
(Problem.simulate's trace) every bit; a URDF of another hash (hashlib's) and inputs of another
length are refused."""
import hashlib
import os

import numpy as np
import pytest

import sltune
from conftest import ROOT

TINY_URDF = os.path.join(ROOT, "tests", "data", "tiny_urdf_tune.yaml")
UR5E = os.path.join(ROOT, "problems", "ur5e_robust.yaml")
ARM2 = os.path.join(ROOT, "robots", "arm2.urdf")


def gain_file(tmp_path, problem, case):
    path = tmp_path / "gains.yaml"
    sltune.write_gains(path, problem.gains()[case], problem=problem)
    return path


@pytest.mark.parametrize("problem, case", [(TINY_URDF, "swing"), (UR5E, "pick_place")])
def test_controller_is_the_sampled_rollout_bit_for_bit(tmp_path, problem, case):
    p = sltune.load_problem(problem)
    c = sltune.Controller(gain_file(tmp_path, p, case), case=case)
    assert c.dof == len(p.coordinates) and c.sample_time == p.step
    run = p.simulate(case, mode="sampled")
    assert not run["diverged"]
    r, rd, rdd = p.reference(case, np.arange(len(run["t"])) * p.step)
    assert np.array_equal(r, run["reference"])
    for k in range(len(run["t"])):
        assert c.k1 == run["k1"][k] and c.k2 == run["k2"][k], k
        assert np.array_equal(c.dhat, run["dhat"][k]), k
        u = c.step(run["q"][k], run["qdot"][k], r[k], rd[k], rdd[k])
        assert np.array_equal(u, run["u"][k]), k
    c.reset()
    assert c.k1 == p.gains()[case]["k1_0"] and not c.dhat.any()


def test_write_gains_for_a_tune_problem_records_its_modes_and_overrides(tmp_path):
    tp = sltune.load_tune_problem(TINY_URDF)
    sltune.write_gains(tmp_path / "g.yaml", tp.problem.gains()["swing"], problem=tp)
    meta = sltune.read_gains(tmp_path / "g.yaml")["metadata"]
    assert meta["modes"] == "continuous, sampled"  # the objective's (tiny_urdf_tune.yaml)
    assert meta["nominal.links.link2.mass"] == "1.2" and meta["urdf_payload_link"] == "tip"


def test_a_urdf_of_another_hash_is_refused(tmp_path):
    p = sltune.load_problem(TINY_URDF)
    g = gain_file(tmp_path, p, "swing")
    meta = sltune.read_gains(g)["metadata"]
    with open(ARM2, "rb") as f:
        original = f.read()
    assert meta["urdf_sha256"] == hashlib.sha256(original).hexdigest()
    assert meta["sample_time"] == "0.01" and meta["modes"] == "sampled"
    copy = tmp_path / "arm2.urdf"
    copy.write_bytes(original + b"<!-- edited -->\n")
    with pytest.raises(sltune.ConfigError) as e:
        sltune.Controller(g, urdf=copy)
    text = str(e.value)
    assert e.value.file == str(g) and "\n" not in text
    for s in (str(copy), hashlib.sha256(copy.read_bytes()).hexdigest(), meta["urdf_sha256"]):
        assert s in text
    same = tmp_path / "same.urdf"
    same.write_bytes(original)
    assert sltune.Controller(g, urdf=same).dof == 2


def test_inputs_of_another_length_raise_value_error(tmp_path):
    p = sltune.load_problem(TINY_URDF)
    c = sltune.Controller(gain_file(tmp_path, p, "swing"))
    two = np.zeros(2)
    with pytest.raises(ValueError, match="qdot has 3 numbers; expected 2"):
        c.step(two, np.zeros(3), two, two, two)
    with pytest.raises(ValueError, match="expected 1-D arrays of 2 numbers"):
        c.step(np.zeros((1, 2)), two, two, two, two)
    with pytest.raises(sltune.ConfigError, match="no case 'hold'"):
        sltune.Controller(gain_file(tmp_path, p, "swing"), case="hold")


def test_gravity_is_the_law_at_rest_on_the_reference(tmp_path):
    """At rest on the reference (no error, no reference velocity or acceleration, d_hat = 0) the
    law (8) is gravity compensation: u = g(q), and g is the UR5e's weight, not zero."""
    p = sltune.load_problem(UR5E)
    c = sltune.Controller(gain_file(tmp_path, p, "pick_place"), case="pick_place")
    zero = np.zeros(6)
    for q in (np.linspace(-1, 1, 6), np.array([0.3, -1.2, 1.5, -0.4, 0.9, 0.0])):
        g = c.gravity(q)
        c.reset()
        assert np.array_equal(c.step(q, zero, q, zero, zero), g)
        assert np.abs(g[1]).max() > 10  # N m: the shoulder holds the arm's weight
    with pytest.raises(ValueError, match="gravity: q has 5 numbers; expected 6"):
        c.gravity(np.zeros(5))


def test_on_a_real_loop_the_controller_steps_on_what_it_read(tmp_path):
    """The Panda's problem has a real loop (docs/real-arm.md): the deployed controller stepped
    on the read signals (q_meas, qdot_meas) gives the trace's u to the bit; the encoders' reads
    are whole multiples of their resolution; the joints never get more than their effort."""
    panda = os.path.join(ROOT, "problems", "panda_robust.yaml")
    p = sltune.load_problem(panda)
    c = sltune.Controller(gain_file(tmp_path, p, "pick_place"), case="pick_place")
    run = p.simulate("pick_place")
    assert not run["diverged"] and "q_meas" in run
    r, rd, rdd = p.reference("pick_place", np.arange(len(run["t"])) * p.step)
    for k in range(len(run["t"])):
        u = c.step(run["q_meas"][k], run["qdot_meas"][k], r[k], rd[k], rdd[k])
        assert np.array_equal(u, run["u"][k]), k
    resolution = 1.1984e-5
    assert np.array_equal(run["q_meas"], resolution * np.round(run["q_meas"] / resolution))
    assert not np.array_equal(run["q_meas"], run["q"])
    effort = np.array([87, 87, 87, 87, 12, 12, 12])
    assert (np.abs(run["torque"]) <= effort).all()


@pytest.mark.parametrize("problem, case", [(UR5E, "pick_place"),
                                           (os.path.join(ROOT, "problems", "panda_robust.yaml"),
                                            "pick_place")])
def test_the_controller_driving_the_robot_is_the_simulated_run_bit_for_bit(tmp_path, problem, case):
    """deploy.md's Python loop against sltune.Robot: read, step the controller, write. The UR5e
    is the ideal sampled loop, the Panda its real one (delay, encoders, filtered velocity, drive,
    elastic joints): every u, q and q' is simulate's, and the run ends with the case's horizon."""
    p = sltune.load_problem(problem)
    c = sltune.Controller(gain_file(tmp_path, p, case), case=case)
    robot = sltune.Robot(p, case)
    run = p.simulate(case, mode="sampled")
    assert robot.substeps == run["summary"]["substeps"] and robot.sample_time == p.step
    h, k = c.sample_time, 0
    while True:
        assert np.array_equal(robot.q, run["q"][k]) and np.array_equal(robot.qdot, run["qdot"][k]), k
        q, qd = robot.read()
        r, rd, rdd = (a[0] for a in p.reference(case, k * h))
        u = c.step(q, qd, r, rd, rdd)
        assert np.array_equal(u, run["u"][k]), k
        if not robot.running():
            break
        robot.write(u)
        k += 1
    assert k == p.steps and not robot.diverged
    robot.reset()
    assert robot.sample == 0 and np.array_equal(robot.q, run["q"][0])


def test_a_robot_of_another_plant_and_its_refusals():
    """A plant of the box (a heavier part) moves otherwise under the same torque; unknown
    parameters, cases and torques of another length are refused in one line."""
    p = sltune.load_problem(UR5E)
    true, heavy = sltune.Robot(p, "track"), sltune.Robot(p, "track", {"payload.mass": 5.0})
    u = np.full(6, 10.0)
    for r in (true, heavy):
        r.read()
        r.step(u)
    assert not np.array_equal(true.q, heavy.q)
    with pytest.raises(ValueError, match=r"no parameter 'payload\.mas'.*did you mean 'payload\.mass'"):
        sltune.Robot(p, "track", {"payload.mas": 1.0})
    with pytest.raises(ValueError, match="no case 'trak'"):
        sltune.Robot(p, "trak")
    with pytest.raises(ValueError, match="u has 5 numbers; expected 6"):
        true.step(np.zeros(5))
