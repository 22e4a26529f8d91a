"""The floating-base conversions, checked independently in PyBullet."""
from __future__ import annotations

import numpy as np

from toolbox.kinematics.floating_base import from_pybullet_base, joint_dict, quat_to_matrix, to_pybullet_base


def test_quat_matrix_matches_pinocchio(rng):
    import pinocchio as pin

    for _ in range(20):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        ref = pin.Quaternion(quat[3], quat[0], quat[1], quat[2]).toRotationMatrix()
        assert np.abs(quat_to_matrix(quat) - ref).max() < 1e-12


def test_pybullet_link_frames_match_pinocchio(robot, rng):
    import pinocchio as pin
    import pybullet

    cid = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(robot.urdf_path), physicsClientId=cid)
        inertial = pybullet.getDynamicsInfo(body, -1, physicsClientId=cid)[3:5]
        n = pybullet.getNumJoints(body, physicsClientId=cid)
        info = [pybullet.getJointInfo(body, i, physicsClientId=cid) for i in range(n)]
        data = robot.model.createData()
        for _ in range(10):
            q = robot.random_configuration(rng)
            pos, quat = to_pybullet_base(q, *inertial)
            pybullet.resetBasePositionAndOrientation(body, pos, quat, physicsClientId=cid)
            angles = joint_dict(robot.model, q)
            for i, ji in enumerate(info):
                if ji[2] != pybullet.JOINT_FIXED:
                    pybullet.resetJointState(body, i, angles[ji[1].decode()], physicsClientId=cid)
            pin.framesForwardKinematics(robot.model, data, q)
            for i, ji in enumerate(info):
                link = ji[12].decode()
                state = pybullet.getLinkState(body, i, computeForwardKinematics=True, physicsClientId=cid)
                ref = data.oMf[robot.frame_id(link)].translation
                assert np.abs(np.array(state[4]) - ref).max() < 1e-6, link
            back_pos, back_quat = from_pybullet_base(*pybullet.getBasePositionAndOrientation(body, physicsClientId=cid),
                                                     *inertial)
            assert np.abs(back_pos - q[:3]).max() < 1e-6
            assert min(np.abs(back_quat - q[3:7]).max(), np.abs(back_quat + q[3:7]).max()) < 1e-6
    finally:
        pybullet.disconnect(cid)
