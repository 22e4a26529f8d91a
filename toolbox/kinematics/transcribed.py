"""The default kinematics backend: Pinocchio's model tree transcribed into CasADi SX.

pip's ``pin`` wheels have no ``pinocchio.casadi`` (Pinocchio issue #2759), so this backend reads
the numeric model (joint placements, joint types and axes) and rebuilds the forward kinematics
with CasADi operations. Supported joint types are listed in :data:`SUPPORTED`.

Quaternions (free-flyer, spherical) are ordered (x, y, z, w) as in Pinocchio. The rotation is
computed with the scale-invariant formula R(q) = I + 2/|q|^2 (w [v]x + [v]x^2), which equals
Pinocchio's for unit quaternions and stays a rotation for any non-zero q (friendlier to an NLP
that keeps |q| = 1 as a constraint).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from toolbox.errors import UnsupportedJointError
from toolbox.kinematics.backend import KinematicsBackend

__all__ = ["TranscribedBackend", "SUPPORTED", "quat_to_rot", "rot_axis"]

SUPPORTED = (
    "JointModelFreeFlyer", "JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned",
    "JointModelRUBX", "JointModelRUBY", "JointModelRUBZ", "JointModelPX", "JointModelPY", "JointModelPZ",
    "JointModelPrismaticUnaligned", "JointModelSpherical", "JointModelTranslation",
)
_AXES = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]), "Z": np.array([0.0, 0.0, 1.0])}


def _skew(v):
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0))


def quat_to_rot(quat):
    """Rotation matrix of a quaternion (x, y, z, w); scale invariant."""
    v, w = quat[0:3], quat[3]
    n2 = ca.sumsqr(quat)
    K = _skew(v)
    return ca.SX.eye(3) + (2.0 / n2) * (w * K + K @ K)


def rot_axis(axis: np.ndarray, c, s):
    """Rotation by angle theta about a unit ``axis`` given c = cos(theta), s = sin(theta)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    K = ca.SX(_skew(ca.DM(a)))
    return ca.SX.eye(3) + s * K + (1 - c) * (K @ K)


def _quat_mul_pure(quat, omega):
    """quat (x) (omega, 0) for quaternions ordered (x, y, z, w)."""
    v, w = quat[0:3], quat[3]
    return ca.vertcat(w * omega + ca.cross(v, omega), -ca.dot(v, omega))


class TranscribedBackend(KinematicsBackend):
    name = "transcribed"

    def __init__(self, model):
        super().__init__(model)
        for jid in range(1, model.njoints):
            short = model.joints[jid].shortname()
            if short not in SUPPORTED:
                raise UnsupportedJointError(model.names[jid], short, SUPPORTED)

    def _joint_motion(self, jid: int, q):
        """(R, p) of joint ``jid``'s motion for configuration q."""
        j = self.model.joints[jid]
        short = j.shortname()
        qj = q[j.idx_q:j.idx_q + j.nq]
        zero = ca.SX.zeros(3, 1)
        if short == "JointModelFreeFlyer":
            return quat_to_rot(qj[3:7]), qj[0:3]
        if short == "JointModelSpherical":
            return quat_to_rot(qj[0:4]), zero
        if short == "JointModelTranslation":
            return ca.SX.eye(3), qj[0:3]
        if short in ("JointModelRX", "JointModelRY", "JointModelRZ"):
            return rot_axis(_AXES[short[-1]], ca.cos(qj[0]), ca.sin(qj[0])), zero
        if short == "JointModelRevoluteUnaligned":
            return rot_axis(np.array(j.extract().axis).reshape(3), ca.cos(qj[0]), ca.sin(qj[0])), zero
        if short in ("JointModelRUBX", "JointModelRUBY", "JointModelRUBZ"):
            return rot_axis(_AXES[short[-1]], qj[0], qj[1]), zero
        if short in ("JointModelPX", "JointModelPY", "JointModelPZ"):
            return ca.SX.eye(3), ca.SX(ca.DM(_AXES[short[-1]])) * qj[0]
        if short == "JointModelPrismaticUnaligned":
            return ca.SX.eye(3), ca.SX(ca.DM(np.array(j.extract().axis).reshape(3))) * qj[0]
        raise UnsupportedJointError(self.model.names[jid], short, SUPPORTED)  # pragma: no cover

    def joint_placements(self, q):
        model = self.model
        placements = [(ca.SX.eye(3), ca.SX.zeros(3, 1))]
        for jid in range(1, model.njoints):
            M = model.jointPlacements[jid]
            Rj, pj = self._joint_motion(jid, q)
            Rp, pp = placements[model.parents[jid]]
            R0 = Rp @ ca.DM(M.rotation)
            p0 = pp + Rp @ ca.DM(M.translation)
            placements.append((R0 @ Rj, p0 + R0 @ pj))
        return placements

    def retract(self, q, v):
        model = self.model
        parts = []
        for jid in range(1, model.njoints):
            j = model.joints[jid]
            short = j.shortname()
            qj = q[j.idx_q:j.idx_q + j.nq]
            vj = v[j.idx_v:j.idx_v + j.nv]
            if short == "JointModelFreeFlyer":
                R = quat_to_rot(qj[3:7])
                parts.append(ca.vertcat(qj[0:3] + R @ vj[0:3], qj[3:7] + 0.5 * _quat_mul_pure(qj[3:7], vj[3:6])))
            elif short == "JointModelSpherical":
                parts.append(qj + 0.5 * _quat_mul_pure(qj, vj))
            elif short.startswith("JointModelRUB"):
                parts.append(ca.vertcat(qj[0] - qj[1] * vj[0], qj[1] + qj[0] * vj[0]))
            else:
                parts.append(qj + vj)
        return ca.vertcat(*parts)
