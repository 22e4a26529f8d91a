"""The floating-base parametrisation and conversions.

The toolbox's q is Pinocchio's q: ``[x, y, z, qx, qy, qz, qw, joints...]`` with the base
position [m] and orientation (unit quaternion, x-y-z-w) of the root link in the world (Z up).
NLPs keep the quaternion on the unit sphere with an equality constraint |quat|^2 = 1.

PyBullet places a body's *inertial* frame (the root link's CoM), not its link frame, with
``resetBasePositionAndOrientation``; :func:`to_pybullet_base` does that conversion.
"""
from __future__ import annotations

import numpy as np

__all__ = ["quat_to_matrix", "to_pinocchio_q", "to_pybullet_base", "from_pybullet_base", "joint_dict", "posture_q"]


def quat_to_matrix(quat) -> np.ndarray:
    """Rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def to_pinocchio_q(model, base_position, base_quaternion, joints: dict) -> np.ndarray:
    """Pinocchio's q from a base pose and a {joint name: angle [rad]} mapping (missing joints: 0)."""
    import pinocchio as pin

    q = pin.neutral(model)
    q[:3] = base_position
    quat = np.asarray(base_quaternion, dtype=float)
    q[3:7] = quat / np.linalg.norm(quat)
    for name, value in joints.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    return q


def posture_q(model, posture: dict) -> np.ndarray:
    """Pinocchio q of a plan.json posture (``{"base": {"position", "quaternion"}, "joints": {...}}``)."""
    return to_pinocchio_q(model, posture["base"]["position"], posture["base"]["quaternion"], posture["joints"])


def joint_dict(model, q) -> dict:
    """{joint name: angle [rad]} of the 1-dof joints in q."""
    return {model.names[j]: float(q[model.joints[j].idx_q]) for j in range(1, model.njoints)
            if model.joints[j].nq == 1}


def to_pybullet_base(q, root_inertial_xyz, root_inertial_quat=(0.0, 0.0, 0.0, 1.0)):
    """(position, quaternion) of the root's inertial frame, for ``resetBasePositionAndOrientation``.

    ``root_inertial_xyz``/``quat``: the root link's <inertial><origin> (PyBullet's
    ``getDynamicsInfo(body, -1)[3:5]``)."""
    R = quat_to_matrix(q[3:7])
    pos = np.asarray(q[:3], dtype=float) + R @ np.asarray(root_inertial_xyz, dtype=float)
    quat = _quat_mul(np.asarray(q[3:7], dtype=float), np.asarray(root_inertial_quat, dtype=float))
    return pos, quat / np.linalg.norm(quat)


def from_pybullet_base(position, quaternion, root_inertial_xyz, root_inertial_quat=(0.0, 0.0, 0.0, 1.0)):
    """Inverse of :func:`to_pybullet_base`: the root link's (position, quaternion)."""
    inv = np.array([-root_inertial_quat[0], -root_inertial_quat[1], -root_inertial_quat[2], root_inertial_quat[3]])
    quat = _quat_mul(np.asarray(quaternion, dtype=float), inv)
    quat = quat / np.linalg.norm(quat)
    pos = np.asarray(position, dtype=float) - quat_to_matrix(quat) @ np.asarray(root_inertial_xyz, dtype=float)
    return pos, quat


def _quat_mul(a, b):
    """Hamilton product of xyzw quaternions, in scalars (called at every simulation step: numpy's
    cross and concatenate on 3-vectors cost more than the arithmetic)."""
    ax, ay, az, aw = (float(v) for v in a)
    bx, by, bz, bw = (float(v) for v in b)
    return np.array([aw * bx + bw * ax + (ay * bz - az * by),
                     aw * by + bw * ay + (az * bx - ax * bz),
                     aw * bz + bw * az + (ax * by - ay * bx),
                     aw * bw - (ax * bx + ay * by + az * bz)])
