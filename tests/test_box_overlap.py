"""The statics check's box overlap: exact (separating axes) against PyBullet's own box-box
distance, and it sees a board through a foot that every frame and corner of the foot misses."""
from __future__ import annotations

import numpy as np
import pytest

from toolbox.check.statics import StaticsTolerance, box_overlap, box_penetration, check_posture
from toolbox.scene.environment import Box, Environment


def _random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]), [x, y, z, w]


def test_box_penetration_agrees_with_pybullet():
    """Random pairs of boxes (one axis-aligned, like an environment box): where PyBullet finds them
    overlapping by more than 1 mm the overlap is positive and at most 1.5 mm more than PyBullet's
    penetration depth, never less (measured: 0.03-0.83 mm more over 386 pairs; the separating-axis
    overlap is the exact least translation of two boxes, Bullet rounds its boxes' edges by its
    collision margin); where
    PyBullet finds them apart by more than 1 mm it is negative and no more than that distance."""
    import pybullet as pb

    cid = pb.connect(pb.DIRECT)
    try:
        rng = np.random.default_rng(3)
        seen = {"in": 0, "out": 0}
        for _ in range(300):
            h1, h2 = rng.uniform(0.01, 0.15, 3), rng.uniform(0.005, 0.3, 3)
            R, quat = _random_rotation(rng)
            c1, c2 = rng.uniform(-0.2, 0.2, 3), np.zeros(3)
            a = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_BOX, halfExtents=h1.tolist(), physicsClientId=cid),
                                   basePosition=c1.tolist(), baseOrientation=quat, physicsClientId=cid)
            b = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_BOX, halfExtents=h2.tolist(), physicsClientId=cid),
                                   basePosition=c2.tolist(), physicsClientId=cid)
            pts = pb.getClosestPoints(a, b, 1.0, physicsClientId=cid)
            d = min(p[8] for p in pts)
            ours = box_penetration(c1, R, h1, c2, np.eye(3), h2)
            pb.removeBody(a, physicsClientId=cid)
            pb.removeBody(b, physicsClientId=cid)
            if d < -1e-3:
                seen["in"] += 1
                assert ours > 0 and -1e-6 <= ours + d < 1.5e-3, (ours, d)
            elif d > 1e-3:
                seen["out"] += 1
                assert ours < 0 and -ours <= d + 1e-6, (ours, d)
        assert seen["in"] > 30 and seen["out"] > 30, seen
    finally:
        pb.disconnect(cid)


def _posture(robot, q):
    from toolbox.kinematics.floating_base import joint_dict

    return {"base": {"position": q[:3].tolist(), "quaternion": q[3:7].tolist()},
            "joints": joint_dict(robot.model, q), "contacts": []}


def test_a_board_through_the_foot_is_an_overlap_the_frame_check_misses(robot):
    """An 18 mm board through the lower half of COMAN's 4 cm foot box, no foot frame or box corner
    inside it: the statics check's frame depth passes, box_overlap is the board's overlap with the
    sole (2 cm along the vertical); 10 cm lower the board is apart (negative); a foot standing on
    the board's top touches it and is not counted. (box_overlap is not judged by the statics check:
    two shipped plans overlap, docs/verification.md.)"""
    import pinocchio as pin
    from toolbox.kinematics.collision import box_frame, collision_model

    q = robot.q_home.copy()
    q[2] += 0.3
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    foot = next(b for b in collision_model(robot)[1] if b.link == "LFoot")
    centre, axes, half = box_frame(foot.corners)
    M = data.oMf[robot.frame_id("LFoot")]
    at = M.translation + M.rotation @ centre - [0.0, 0.0, 0.009]  # below the ankle's F/T sensor frame
    size = np.array([0.4, 0.08, 0.018])  # narrower than the foot: clear of the other foot
    env = Environment(-1.0, 0.5, [Box("board", at, size)])
    m = check_posture(robot, env, _posture(robot, q))
    assert m["deepest_frame_m"] <= StaticsTolerance().deepest_frame_m, m["deepest_frame"]
    depth, pair = box_overlap(robot, data, env, [])
    assert pair == "LFoot@board" and depth == pytest.approx(half[2] + size[2] / 2 - 0.009, abs=1e-6)
    low, _ = box_overlap(robot, data, Environment(-1.0, 0.5, [Box("board", at - [0, 0, 0.1], size)]), [])
    assert low < 0
    # standing on the board: the sole touches its top; the foot is in contact with it, not counted
    top = at + [0, 0, 0.009] - [0, 0, half[2] + size[2] / 2]
    env = Environment(-1.0, 0.5, [Box("board", top, size)])
    _, pair = box_overlap(robot, data, env, [{"site": "l_foot", "surface": "board", "points": []}])
    assert pair != "LFoot@board"
    depth_free, pair_free = box_overlap(robot, data, env, [])
    assert pair_free == "LFoot@board" and depth_free == pytest.approx(0.0, abs=1e-6)
