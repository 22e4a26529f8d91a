"""What a swing needs beyond the quasi-static plan: the moving limb's clearance from every surface
(``motion.swing_clearance``) and a feed-forward from the path's inverse dynamics
(toolbox.check.statics.dynamic_feed_forward). Both judged independently: the clearance from the
plan's knots with Pinocchio's forward kinematics and the URDF's collision primitives, the
feed-forward by Pinocchio's forward dynamics (ABA) reproducing the path's accelerations."""
from __future__ import annotations

import numpy as np
import pytest

from toolbox.check.statics import mean_rates, contact_torques, dynamic_feed_forward
from toolbox.io.motion_block import read_motion
from toolbox.kinematics.collision import collision_model
from toolbox.motion.settings import MotionSettings


@pytest.fixture(scope="module")
def planned(shift_weight_plan):
    from toolbox.model.robot import plan_with_robot

    return plan_with_robot(shift_weight_plan)


def test_the_swinging_foot_keeps_the_swing_clearance_from_the_floor(planned):
    import pinocchio as pin

    plan, robot = planned
    clearance = MotionSettings().swing_clearance
    assert clearance >= 0.02  # centimetres, not millimetres (issue "Any scenario climbs")
    swing = next(s for s in plan["motion_plan"]["segments"] if s["kind"] == "swing")
    rec = swing["swing_clearance"]
    assert rec["clearance_m"] == clearance and "RFoot" in rec["links"] and "LFoot" not in rec["links"]
    assert len(rec["knots"]) >= 2 and 0 not in rec["knots"] and swing["n_knots"] - 1 not in rec["knots"]
    spheres, boxes = collision_model(robot)
    model, data = robot.model, robot.model.createData()
    lowest = []
    for k in rec["knots"]:
        q = np.asarray(swing["knots"]["q"][k], float)
        pin.framesForwardKinematics(model, data, q)
        z = []
        for s in spheres:
            if s.link in rec["links"]:
                M = data.oMf[model.getFrameId(s.link)]
                z.append((M.translation + M.rotation @ s.center)[2] - s.radius)
        for b in boxes:
            if b.link in rec["links"]:
                M = data.oMf[model.getFrameId(b.link)]
                z.append(float(np.min((M.rotation @ b.corners.T).T[:, 2] + M.translation[2])) - 0.005)
        lowest.append(min(z))
    floor = plan["environment"].get("floor_z", 0.0)
    assert min(lowest) - floor >= clearance - 1e-4, lowest
    # the knots outside the window are allowed lower: the lift-off knot itself is at swing_height (2 cm)
    q_lift = np.asarray(swing["knots"]["q"][rec["knots"][0] - 1], float)
    pin.framesForwardKinematics(model, data, q_lift)
    assert data.oMf[robot.frame_id("r_sole")].translation[2] - floor < clearance + 0.005


def test_feed_forward_reproduces_the_paths_accelerations(planned):
    """tau_ff with the corrected forces, fed to forward dynamics, gives back the path's acceleration
    (base included: the correction balances the base's momentum rate)."""
    import pinocchio as pin

    plan, robot = planned
    m = read_motion(plan, robot)
    assert plan["motion"]["feed_forward"]["model"] == "inverse_dynamics"
    window = plan["motion"]["feed_forward"]["accel_window_s"]
    tau, df = dynamic_feed_forward(robot, m.t, m.q, m.points, m.vectors, window)
    assert np.allclose(tau, m.tau_ff, atol=1e-6)  # what plan.json carries
    v, a = mean_rates(robot.model, m.t, m.q, window)
    model, data = robot.model, robot.model.createData()
    k = int(np.argmax(np.abs(a[:, 6:]).sum(axis=1)))  # the sample that accelerates most
    assert np.abs(a[k]).max() > 0.05
    pin.computeJointJacobians(model, data, m.q[k])
    pin.framesForwardKinematics(model, data, m.q[k])
    gen = np.concatenate([np.zeros(6), tau[k]])
    for i, (_, frame) in enumerate(m.points):
        gen += robot.contact_point(data, frame)[1].T @ (m.vectors[k, i] + df[k, i])
    acc = pin.aba(model, data, m.q[k], v[k], gen)
    assert np.allclose(acc, a[k], atol=1e-6 * (1 + np.abs(a[k]).max()))
    # the planned (static) forces alone would not: their base rows leave the momentum rate unbalanced
    static = contact_torques(robot, m.q[k], [(f, m.vectors[k, i]) for i, (_, f) in enumerate(m.points)])
    assert np.abs(static[:6]).max() < 1e-3 < np.abs(df[k]).max()


def test_at_rest_the_feed_forward_is_the_static_one(planned):
    plan, robot = planned
    m = read_motion(plan, robot)
    q = np.tile(m.q[0], (5, 1))
    tau, df = dynamic_feed_forward(robot, np.arange(5) * 0.02, q, m.points, np.repeat(m.vectors[:1], 5, axis=0))
    static = contact_torques(robot, m.q[0], [(f, m.vectors[0, i]) for i, (_, f) in enumerate(m.points)])
    assert np.allclose(tau, static[6:], atol=1e-6) and np.abs(df).max() < 1e-6
