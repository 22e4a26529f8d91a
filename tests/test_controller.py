"""The motion's joint gains scheduled per segment for a loop that sees the state 2 ms late
(toolbox.io.controller.scheduled_gains), judged by the eigenvalues of the discrete closed loop with
that latency: the contact-constrained inverse inertia computed here independently, from the KKT
matrix of the joint-space dynamics with the held contacts, not from the design's formula."""
from __future__ import annotations

import numpy as np

from toolbox.io.controller import DESIGN_LATENCY_S, default_gains, gain_arrays, held_contact_jacobian, scheduled_gains
from toolbox.io.motion_block import read_motion

DT = 1e-3


def kkt_mobility(robot, q, sites) -> np.ndarray:
    """Joint block of the top-left block of [[M, J^T], [J, 0]]^-1 (the held contacts' rows only)."""
    import pinocchio as pin

    model, data = robot.model, robot.model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    J = held_contact_jacobian(robot, data, q, sites)  # the same contact rows; the inversion differs
    if len(J):  # independent combinations of the rows only, so that the KKT matrix is regular
        u, sv, _ = np.linalg.svd(J, full_matrices=False)
        J = u[:, sv > 1e-9 * sv[0]].T @ J
    n, m = model.nv, len(J)
    K = np.block([[M, J.T], [J, np.zeros((m, m))]])
    return np.linalg.inv(K)[:n, :n][6:, 6:]


def closed_loop_radius(G, kp, kd, delay_steps: int) -> float:
    """Largest |eigenvalue| (exact integrators of the held directions left out) of
    v+ = v - dt G (kp q_{k-d} + kd v_{k-d}),  q+ = q + dt v+  (semi-implicit Euler, d steps late)."""
    n, d = len(kp), delay_steps
    size = 2 * n * (d + 1)
    A = np.zeros((size, size))
    late = slice(2 * n * d, 2 * n * d + 2 * n)
    A[n:2 * n, n:2 * n] = np.eye(n)
    A[n:2 * n, late] += -DT * np.hstack([G * kp[None, :], G * kd[None, :]])
    A[:n, :n] = np.eye(n)
    A[:n, :] += DT * A[n:2 * n, :]
    for k in range(1, d + 1):
        A[2 * n * k:2 * n * (k + 1), 2 * n * (k - 1):2 * n * k] = np.eye(2 * n)
    lam = np.linalg.eigvals(A)
    return float(np.abs(lam[np.abs(lam - 1.0) > 1e-7]).max())


def test_the_planned_motion_carries_a_schedule_stable_with_2ms_latency(shift_weight_plan):
    from toolbox.model.robot import plan_with_robot

    plan, robot = plan_with_robot(shift_weight_plan)
    m = read_motion(plan, robot)
    assert m.schedule is not None and len(m.schedule) == len(m.segments)
    assert plan["motion"]["controller"]["design_latency_s"] == DESIGN_LATENCY_S
    old_kp, old_kd = gain_arrays(default_gains(robot), robot.joint_names)
    old_worst = 0.0
    for seg, (kp, kd) in zip(m.segments, m.schedule):
        k = min(int(np.searchsorted(m.t, 0.5 * (seg["t0"] + seg["t1"]))), len(m.t) - 1)
        G = kkt_mobility(robot, m.q[k], seg["contacts"])
        for steps in (0, 1, 2):
            assert closed_loop_radius(G, kp, kd, steps) < 1.0, (seg["name"], steps)
        old_worst = max(old_worst, closed_loop_radius(G, old_kp, old_kd, 2))
    assert old_worst > 1.0  # the holds' gains are not: 2 ms late they diverge (why the schedule exists)


def test_a_lifted_foot_gets_the_free_limbs_gains_and_the_stance_leg_keeps_its_stiffness():
    from toolbox.model.robot import Robot

    robot = Robot.load()
    q = robot.q_home  # standing, soles flat on the floor
    segs = [{"name": "both", "t0": 0.0, "t1": 1.0, "contacts": ["l_foot", "r_foot"]},
            {"name": "left", "t0": 1.0, "t1": 2.0, "contacts": ["l_foot"]}]
    both, left = scheduled_gains(robot, [0.0, 1.0, 2.0], np.tile(q, (3, 1)), segs)
    assert [both["segment"], left["segment"]] == ["both", "left"]
    assert left["kp"]["RAnkSag"] < 0.2 * both["kp"]["RAnkSag"]  # the swinging foot: its own inertia only
    assert left["kp"]["LAnkSag"] == both["kp"]["LAnkSag"] == 6 * robot.torque_limits["LAnkSag"]
    assert left["kp"]["RShYaw"] < 30.0 < 300.0 == default_gains(robot)["kp"]["RShYaw"]


def test_motion_gains_follow_the_segments(shift_weight_plan):
    from toolbox.model.robot import plan_with_robot

    plan, robot = plan_with_robot(shift_weight_plan)
    m = read_motion(plan, robot)
    for seg, gains in zip(m.segments, m.schedule):
        assert m.gains(0.5 * (seg["t0"] + seg["t1"]))[0] is gains[0]
    assert m.gains(m.duration + 1.0)[0] is m.schedule[-1][0]  # the final hold keeps the last segment's


def test_a_lightly_loaded_sole_gets_the_gains_of_a_foot_that_can_roll():
    """A sole planned below LIGHT_SOLE_SHARE of the weight can tip onto an edge or a corner: its
    ankle must stay stable 2 ms late with the foot held at a single point (free to turn)."""
    import pinocchio as pin

    from toolbox.io.controller import LIGHT_SOLE_SHARE
    from toolbox.model.robot import Robot

    robot = Robot.load()
    q = robot.q_home
    w = robot.weight
    t = [0.0, 1.0, 2.0]
    seg = [{"name": "lean right", "t0": 0.0, "t1": 2.0, "contacts": ["l_foot", "r_foot"]}]
    light = 0.5 * LIGHT_SOLE_SHARE * w
    normal = (["l_foot", "r_foot"], [[0.5 * w, 0.5 * w], [light, w - light], [0.5 * w, 0.5 * w]])
    (rolled,) = scheduled_gains(robot, t, np.tile(q, (3, 1)), seg, normal=normal)
    (rigid,) = scheduled_gains(robot, t, np.tile(q, (3, 1)), seg)
    (loaded,) = scheduled_gains(robot, t, np.tile(q, (3, 1)), seg, normal=(normal[0], [[0.5 * w, 0.5 * w]] * 3))
    assert rolled["rolling"] == ["l_foot"] and rigid["rolling"] == loaded["rolling"] == []
    assert loaded["kp"] == rigid["kp"]
    assert rolled["kp"]["RAnkSag"] == rigid["kp"]["RAnkSag"] == 6 * robot.torque_limits["RAnkSag"]

    # the left sole on one point, the right one rigid: the KKT mobility from Pinocchio's frame Jacobians
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)

    def jac(site):
        return pin.getFrameJacobian(model, data, robot.frame_id(robot.contact_site(site).frame), pin.LOCAL_WORLD_ALIGNED)

    J = np.vstack([jac("l_foot")[:3], jac("r_foot")])
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    n, m = model.nv, len(J)
    G = np.linalg.inv(np.block([[M, J.T], [J, np.zeros((m, m))]]))[:n, :n][6:, 6:]
    names = robot.joint_names
    arrays = {k: (np.array([g["kp"][j] for j in names]), np.array([g["kd"][j] for j in names]))
              for k, g in (("rolled", rolled), ("rigid", rigid))}
    for steps in (0, 1, 2):
        assert closed_loop_radius(G, *arrays["rolled"], steps) < 1.0, steps
    assert closed_loop_radius(G, *arrays["rigid"], 2) > 1.0  # the rigid sole's ankle gains diverge on a corner


def test_the_execution_blends_from_one_segments_gains_to_the_next(shift_weight_plan):
    """No step in the gains at a segment boundary: each segment starts on the previous one's gains
    and reaches its own after min(blend, its duration), linearly."""
    from toolbox.model.robot import plan_with_robot
    from toolbox.sim.execute import ExecuteSettings

    plan, robot = plan_with_robot(shift_weight_plan)
    m = read_motion(plan, robot)
    blend = ExecuteSettings().gain_blend_s
    assert blend > 0
    changed = 0
    for i in range(1, len(m.segments)):
        seg, (kp0, kd0), (kp1, kd1) = m.segments[i], m.schedule[i - 1], m.schedule[i]
        w = min(blend, seg["t1"] - seg["t0"])
        before, start = m.gains(seg["t0"] - 1e-6, blend), m.gains(seg["t0"], blend)
        np.testing.assert_allclose(before[0], kp0, atol=1e-6 * kp0.max())
        np.testing.assert_allclose(start[0], kp0, atol=1e-6 * kp0.max())
        np.testing.assert_allclose(start[1], kd0, atol=1e-6 * kd0.max())
        np.testing.assert_allclose(m.gains(seg["t0"] + 0.5 * w, blend)[0], 0.5 * (kp0 + kp1), rtol=1e-9)
        assert all(g is h for g, h in zip(m.gains(seg["t0"] + w + 1e-9, blend), (kp1, kd1)))
        assert m.gains(seg["t0"], 0.0)[0] is kp1  # blend 0: the step of before
        changed += bool(np.abs(kp1 - kp0).max() > 1.0)
    assert changed  # the motion's schedule does change between segments
