"""The contact-wrench feedback of toolbox.sim.stabiliser (WrenchFeedback): the torque it adds
changes the held contacts' forces by its gain times the projected error and leaves their sum on the
base alone, judged by the contact-constrained dynamics from rest (Pinocchio, independent of the
feedback's own projection); and in an execution it brings the realised forces closer to the plan's."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from toolbox.sim.stabiliser import WrenchFeedback
from toolbox.sim.world import collision_link

FEET = ["l_foot", "r_foot"]


def _feedback(robot, gain=0.5, sites=FEET):
    points = [[s, f] for s in sites for f in robot.contact_site(s).force_frames]
    links = {s: collision_link(robot, robot.contact_site(s).frame) for s in robot.contact_sites}
    fb = WrenchFeedback(robot, SimpleNamespace(points=points), gain, 1e-3, links, filter_s=1e-3)  # no filter
    return fb, points, links


def _corners(robot, q, points):
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return [data.oMf[robot.frame_id(f)].translation.copy() for _, f in points]


def _forces_from_rest(robot, q, tau, sites):
    """The change of the held soles' wrenches (6 per sole, at their frames, world-aligned) and the
    generalised acceleration that joint torques ``tau`` alone give from rest with both soles rigid:
    M a = S^T tau + J^T lambda, J a = 0."""
    model, data = robot.model, robot.model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    J = np.vstack([pin.getFrameJacobian(model, data, robot.frame_id(robot.contact_site(s).frame),
                                        pin.LOCAL_WORLD_ALIGNED) for s in sites])
    rhs = np.concatenate([np.zeros(6), tau])
    K = np.block([[M, -J.T], [J, np.zeros((J.shape[0], J.shape[0]))]])
    sol = np.linalg.solve(K, np.concatenate([rhs, np.zeros(J.shape[0])]))
    return sol[model.nv:], sol[:model.nv]


def test_a_foot_carrying_too_much_hands_its_excess_to_the_other_foot(robot):
    """Standing at home, planned 50/50; measured: the left foot carries 60 % (each foot's CoP at its
    centre). The torque shifts load from the left sole to the right one, exactly by gain x the
    projected error, with no base acceleration (the CoM feedback owns the sum)."""
    q = robot.q_home.copy()
    gain = 0.5
    fb, points, links = _feedback(robot, gain)
    corners = _corners(robot, q, points)
    W = robot.weight
    per = {s: len(robot.contact_site(s).force_frames) for s in FEET}
    planned = np.array([[0.0, 0.0, 0.5 * W / per[s]] for s, _ in points])
    share = {"l_foot": 0.6, "r_foot": 0.4}
    measured = [(links[s], "floor", c, np.array([0.0, 0.0, 1.0]), share[s] * W / per[s])
                for (s, _), c in zip(points, corners)]
    tau = fb.torque(q, planned, FEET, [], measured)
    assert np.abs(tau).max() > 1.0
    dl, a = _forces_from_rest(robot, q, tau, FEET)
    assert np.abs(a).max() < 1e-6  # nothing moves: only the distribution changes
    assert dl[2] < -3.0 and dl[8] > 3.0, dl  # left sole's normal force down, right's up
    assert abs(dl[2] + dl[8]) < 1e-6
    # the whole change is gain x the error's part the base does not feel (its complement, the sum,
    # is the CoM feedback's): the error from the planned and measured wrenches computed here
    e = np.zeros(12)
    for i, s in enumerate(FEET):
        o = corners[i * per["l_foot"]:(i + 1) * per["l_foot"]]
        centre = np.mean(o, axis=0)
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q)
        origin = data.oMf[robot.frame_id(robot.contact_site(s).frame)].translation
        df = (0.5 - share[s]) * W
        e[6 * i + 2] = df
        e[6 * i + 3:6 * i + 6] = np.cross(centre - origin, [0.0, 0.0, df])
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    Jb = np.vstack([pin.getFrameJacobian(robot.model, data, robot.frame_id(robot.contact_site(s).frame),
                                         pin.LOCAL_WORLD_ALIGNED)[:, :6] for s in FEET])
    N = np.linalg.svd(Jb.T)[2][6:].T  # an orthonormal basis of the wrenches the base does not feel
    np.testing.assert_allclose(dl, gain * N @ (N.T @ e), atol=1e-6)


def test_as_planned_or_in_single_support_it_adds_nothing(robot):
    q = robot.q_home.copy()
    fb, points, links = _feedback(robot)
    corners = _corners(robot, q, points)
    W = robot.weight
    per = len(robot.contact_site("l_foot").force_frames)
    planned = np.array([[0.0, 0.0, 0.5 * W / per]] * len(points))
    measured = [(links[s], "floor", c, np.array([0.0, 0.0, 1.0]), 0.5 * W / per) for (s, _), c in zip(points, corners)]
    assert np.abs(fb.torque(q, planned, FEET, [], measured)).max() < 1e-6
    wrong = [(lk, b, p, n, 2 * f if lk == links["l_foot"] else 0.0) for lk, b, p, n, f in measured]
    assert not fb.torque(q, planned, ["l_foot"], [], wrong).any()  # one sole: its wrench is the sum's
    off, _, _ = _feedback(robot, gain=0.0)
    assert not off.torque(q, planned, FEET, [], wrong).any()


@pytest.mark.parametrize("simulator", ["pybullet", "mujoco"])
def test_the_shift_is_executed_closer_to_the_planned_forces(shift_weight_plan, simulator):
    """The shift-weight motion's double-support shift: the RMS difference between each sole's
    realised and planned normal force falls with the feedback on (measured 2026-12-24 with the
    default gain 0.25: PyBullet 17.5 -> 15.2 N, MuJoCo 19 -> 17 N; at 0.5 PyBullet 12 N; a sign
    error raises it)."""
    if simulator == "mujoco":
        pytest.importorskip("mujoco", reason="mujoco not installed")
    from toolbox.model.robot import plan_with_robot
    from toolbox.sim.execute import ExecuteSettings, execute_motion

    plan, robot = plan_with_robot(shift_weight_plan)
    rms = {}
    for gain in (0.0, ExecuteSettings().stabiliser_force_gain):
        r = execute_motion(plan, robot, ExecuteSettings(simulator=simulator, stabiliser_force_gain=gain))
        assert r["executed"], r["reasons"]
        shift = next(s for s in r["segments"] if s["kind"] == "shift")
        rms[gain] = max(c["rms_normal_error_N"] for c in shift["contacts"].values())
    assert ExecuteSettings().stabiliser_force_gain > 0
    assert rms[ExecuteSettings().stabiliser_force_gain] < 0.95 * rms[0.0], rms
