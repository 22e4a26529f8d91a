"""MuJoCo as a second simulator (toolbox.sim.mujoco_world): the same robot (masses, kinematics) and
world, contacts carrying the robot's weight, the shift-weight motion's forces as in PyBullet, bad
simulator names refused."""
from __future__ import annotations

import json

import numpy as np
import pytest

from toolbox.errors import ToolboxError
from toolbox.sim.execute import ExecuteSettings


mujoco = pytest.importorskip("mujoco", reason="mujoco not installed")

ENV = {"floor_z": 0.0, "friction": 0.5, "boxes": [{"name": "table", "center": [0.6, 0.0, 0.15], "size": [0.4, 0.8, 0.3]}]}


def test_the_same_robot_in_mujoco(robot):
    import pinocchio as pin

    from toolbox.sim.mujoco_world import MujocoWorld

    with MujocoWorld(robot, ENV, 1e-3) as w:
        assert w.total_mass() == pytest.approx(robot.total_mass, rel=1e-9)  # the root link's mass is not lost
        q = robot.random_configuration(np.random.default_rng(2), 0.4)
        q[:3] = [0.1, -0.2, 0.7]
        w.set_state(q)
        np.testing.assert_allclose(w.q(), q, atol=1e-12)
        d = robot.model.createData()
        pin.framesForwardKinematics(robot.model, d, q)
        for link in ("LFoot", "RSoftHand", "LLowLeg", "Waist", "DWYTorso"):
            np.testing.assert_allclose(w.data.body(link).xpos, d.oMf[robot.frame_id(link)].translation, atol=1e-9)
        w.scale_masses(1.1)
        assert w.total_mass() == pytest.approx(1.1 * robot.total_mass, rel=1e-9)


def test_standing_at_home_the_feet_carry_the_weight(robot):
    """The home posture held with the default gains and gravity compensation: after 0.5 s both
    feet touch the floor and carry the weight (within 5 %), the table touches nothing."""
    import pinocchio as pin

    from toolbox.io.controller import default_gains, gain_arrays
    from toolbox.sim.mujoco_world import MujocoWorld

    kp, kd = gain_arrays(default_gains(robot), robot.joint_names)
    q0 = robot.q_home.copy()
    tau_g = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q0)[6:]
    with MujocoWorld(robot, ENV, 1e-3) as w:
        w.set_state(q0)
        for _ in range(500):
            qj, vj = w.joint_state()
            w.apply_torques(kp * (q0[7:] - qj) - kd * vj + 0.5 * tau_g)
            w.step()
        contacts = w.contacts()
    feet = {k: v for k, v in contacts.items() if k[1] == "floor"}
    assert {link for link, _ in feet} == {"LFoot", "RFoot"}
    assert sum(feet.values()) == pytest.approx(robot.total_mass * 9.81, rel=0.05)
    assert not any(body == "table" for _, body in contacts)


@pytest.fixture
def shift_plan(shift_weight_plan):
    return shift_weight_plan


def test_shift_weight_forces_agree_between_the_simulators(shift_plan):
    """The weight shift's realised normal forces per foot, mean over the segment, in MuJoCo and in
    PyBullet: each within 12 % of the robot's weight of the planned ones and of each other; both
    simulators say executed (the single-foot final hold included)."""
    from toolbox.app.report import execute_plan_file

    pb, _ = execute_plan_file(shift_plan, figures=False)
    mj, paths = execute_plan_file(shift_plan, figures=False, simulator="mujoco")
    check = json.loads(paths[0].read_text())
    for key, block in (("execution", pb), ("execution_mujoco", mj)):
        assert check[key]["max_base_deviation_m"] == block["max_base_deviation_m"]
        assert check[key]["executed"] == block["executed"]
    assert mj["settings"]["simulator"] == "mujoco" and pb["settings"]["simulator"] == "pybullet"
    weight = 31.46 * 9.81
    for a, b in zip(pb["segments"], mj["segments"]):
        assert a["name"] == b["name"]
        if a["kind"] != "shift":
            continue
        for site, c in a["contacts"].items():
            m = b["contacts"][site]
            assert abs(c["realised_normal_N"] - c["planned_normal_N"]) < 0.12 * weight
            assert abs(m["realised_normal_N"] - m["planned_normal_N"]) < 0.12 * weight
            assert abs(m["realised_normal_N"] - c["realised_normal_N"]) < 0.12 * weight
    assert mj["segments"][0]["max_base_deviation_m"] < 0.02 and pb["segments"][0]["max_base_deviation_m"] < 0.02
    assert pb["executed"] and mj["executed"], (pb["reasons"], mj["reasons"])  # the two verdicts agree


def test_bad_simulator_names_are_refused(shift_plan, capsys):
    from toolbox.cli import main

    with pytest.raises(ToolboxError, match=r"execution.simulator: expected pybullet or mujoco, got 'bullet'"):
        ExecuteSettings(simulator="bullet")
    assert main(["execute", str(shift_plan), "--sim", "mujocoo"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "execution.simulator" in err[0]


def test_scenario_simulators_are_checked(tmp_path):
    from toolbox.app.scenario import ScenarioError, load_scenario

    from conftest import scenario_copy

    bad = scenario_copy(tmp_path, "shift_weight", "execution:\n  simulators: [pybullet, gazebo]\n")
    with pytest.raises(ScenarioError, match=r"execution.simulators.*expected a list of pybullet, mujoco"):
        load_scenario(bad)
