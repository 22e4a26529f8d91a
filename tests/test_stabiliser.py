"""The centre-of-mass feedback of toolbox.sim.stabiliser: which contacts it pushes against, and
that its torque moves the CoM the way it asks, judged by the contact-constrained dynamics
(Pinocchio, independent of the stabiliser's own Jacobian algebra)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from toolbox.io.controller import held_contact_jacobian
from toolbox.kinematics.floating_base import posture_q
from toolbox.sim.execute import ExecuteSettings
from toolbox.sim.stabiliser import CoMStabiliser

DATA = Path(__file__).parent / "data"
ON_THE_TABLE = ["l_knee", "r_knee", "l_hand", "r_hand"]  # the default climb's stage 5: no sole held


@pytest.fixture(scope="module")
def kneeling(robot):
    plan = json.loads((DATA / "reference_plan.json").read_text())
    return posture_q(robot.model, next(p for p in plan["postures"] if p["name"] == "stage5"))


def _default_stabiliser(robot) -> CoMStabiliser:
    """The stabiliser as an execution with the default settings makes it."""
    s = ExecuteSettings()
    return CoMStabiliser(robot, None, s.stabiliser_kp, s.stabiliser_kd, s.time_step,
                         (s.stabiliser_points_kp, s.stabiliser_points_kd))


def _com_acceleration_from_rest(robot, q, tau, sites):
    """The CoM's acceleration [m/s^2] the joint torques ``tau`` alone give from rest with ``sites``
    held (gravity is the joint loop's: superposed, it is left out): M a = S^T tau + J^T lambda, J a = 0."""
    model, data = robot.model, robot.model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    J = held_contact_jacobian(robot, data, q, sites)
    Minv = np.linalg.inv(M)
    MJ = Minv @ J.T
    Minv_held = Minv - MJ @ np.linalg.pinv(J @ MJ, rcond=1e-9) @ MJ.T
    a = Minv_held @ np.concatenate([np.zeros(6), tau])
    assert np.abs(J @ a).max() < 1e-8  # the held contacts do not move
    return pin.jacobianCenterOfMass(model, data, q) @ a


def test_with_no_sole_held_the_feedback_pushes_through_the_held_points(robot, kneeling):
    stab = _default_stabiliser(robot)
    s = ExecuteSettings()
    assert stab.support(ON_THE_TABLE) == (ON_THE_TABLE, s.stabiliser_points_kp, s.stabiliser_points_kd)
    assert s.stabiliser_points_kp > s.stabiliser_kp  # a line of two loaded points needs the stiffer loop
    behind = kneeling.copy()
    behind[0] -= 0.01  # the robot 1 cm behind its plan: F = kp x 1 cm forwards
    tau = stab.torque(0.0, behind, kneeling, ON_THE_TABLE)
    assert np.abs(tau).max() > 0.1
    acc = _com_acceleration_from_rest(robot, behind, tau, ON_THE_TABLE)
    assert acc[0] > 0.05 and acc[0] > 3 * abs(acc[1]), acc  # forwards, towards the plan's CoM


def test_a_sole_segment_pushes_through_its_soles_alone(robot, kneeling):
    stab, s = _default_stabiliser(robot), ExecuteSettings()
    assert stab.support(["l_foot", "l_hand", "r_foot", "r_hand"]) == (["l_foot", "r_foot"], s.stabiliser_kp,
                                                                        s.stabiliser_kd)


def test_a_grasping_hand_is_pushed_against_with_the_soles(robot, kneeling):
    """A hand closed around a box (the execution's grip constraint) is rigid like a sole: one foot
    and that hand are pushed against; a palm pressing on a box top is still left out."""
    stab, s = _default_stabiliser(robot), ExecuteSettings()
    assert stab.support(["l_foot", "l_hand", "r_hand"], grasping={"r_hand": "hold"}) == (
        ["l_foot", "r_hand"], s.stabiliser_kp, s.stabiliser_kd)
    # the default climb's stage 1 (standing, the palms on the table), 1 cm behind its plan, the
    # right hand held rigid: the torque made with the grasp moves the CoM forwards, to the plan
    plan = json.loads((DATA / "reference_plan.json").read_text())
    q = posture_q(robot.model, next(p for p in plan["postures"] if p["name"] == "stage1"))
    contacts = ["l_foot", "r_foot", "r_hand"]
    behind = q.copy()
    behind[0] -= 0.01
    soles_only = _default_stabiliser(robot).torque(0.0, behind, q, contacts)
    with_grasp = _default_stabiliser(robot).torque(0.0, behind, q, contacts, grasping={"r_hand": "hold"})
    assert np.abs(with_grasp - soles_only).max() > 1e-3
    acc = _com_acceleration_from_rest(robot, behind, with_grasp, contacts)
    assert acc[0] > 0.05 and acc[0] > 3 * abs(acc[1]), acc


def test_contacts_that_leave_the_base_free_get_no_correction(robot, kneeling):
    """One point, or two (a line the body can turn about), do not fix the floating base."""
    stab = _default_stabiliser(robot)
    behind = kneeling.copy()
    behind[0] -= 0.01
    for held in (["l_knee"], ["l_knee", "r_knee"]):
        assert not stab.torque(0.0, behind, kneeling, held).any(), held
    assert stab.torque(0.0, behind, kneeling, ON_THE_TABLE[:3]).any()  # three points fix it
