"""SymbolicKinematics: CasADi functions of q for frames, Jacobians, CoM and gravity.

q follows Pinocchio's layout: for a free-flyer root, base position [m] in the world, then the
base orientation as a quaternion (x, y, z, w), then the joint angles [rad]. v (tangent, size nv)
follows Pinocchio too: base linear and angular velocity in the base frame, then joint rates.

Derivatives use CasADi's AD: d/dq of an expression, mapped to the tangent space by
Q = d(q (+) v)/dv at v = 0, so Jacobians are directly comparable with Pinocchio's.
"""
from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from toolbox.errors import FrameNotFoundError, UnknownNameError
from toolbox.kinematics.backend import get_backend

__all__ = ["SymbolicKinematics"]


class SymbolicKinematics:
    """Symbolic kinematics of a :class:`pinocchio.Model` with a chosen backend.

    Every ``*_function`` returns a :class:`casadi.Function` of q; call it with numbers or with
    CasADi symbols to embed it in a larger graph. ``*_expr`` return SX expressions of ``self.q``.
    """

    def __init__(self, model, backend: str = "transcribed"):
        self.model = model
        self.backend_name = backend
        self.backend = get_backend(backend)(model)
        self.nq, self.nv = model.nq, model.nv
        self.q = ca.SX.sym("q", self.nq)
        v = ca.SX.sym("v", self.nv)
        self._oMi = self.backend.joint_placements(self.q)
        self.tangent_map = ca.substitute(ca.jacobian(self.backend.retract(self.q, v), v), v, ca.DM.zeros(self.nv))
        self.frame_names = [f.name for f in model.frames]
        self.total_mass = float(sum(model.inertias[i].mass for i in range(1, model.njoints)))
        self.gravity_vector = np.array(model.gravity.linear, dtype=float)
        self._functions: dict[str, ca.Function] = {}

    # ------------------------------------------------------------------ expressions
    def frame_index(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise FrameNotFoundError(name, self.frame_names, "the kinematic model")
        return self.model.getFrameId(name)

    @lru_cache(maxsize=None)
    def frame_placement_expr(self, name: str):
        """(R, p): world rotation and position [m] of frame ``name`` as SX of q."""
        f = self.model.frames[self.frame_index(name)]
        Rp, pp = self._oMi[f.parentJoint]
        return Rp @ ca.DM(f.placement.rotation), pp + Rp @ ca.DM(f.placement.translation)

    def _body_coms(self):
        """World centres of mass [m] and masses [kg] of every joint's body."""
        out = []
        for jid in range(1, self.model.njoints):
            inertia = self.model.inertias[jid]
            if inertia.mass > 0:
                R, p = self._oMi[jid]
                out.append((jid, inertia.mass, p + R @ ca.DM(inertia.lever)))
        return out

    @lru_cache(maxsize=None)
    def com_expr(self):
        """Whole-body centre of mass [m]: sum_i m_i c_i / M."""
        coms = self._body_coms()
        return sum(m * c for _, m, c in coms) / sum(m for _, m, _ in coms)

    def subtree_joints(self, joint_id: int) -> list[int]:
        return list(self.model.subtrees[joint_id])

    @lru_cache(maxsize=None)
    def subtree_com_expr(self, name: str):
        """Centre of mass [m] of the bodies moved by the parent joint of frame ``name`` (the subtree
        rooted at that joint): the "mass above" a support link. A joint name is accepted too."""
        jid = self._joint_of(name)
        members = set(self.subtree_joints(jid))
        coms = [(m, c) for j, m, c in self._body_coms() if j in members]
        if not coms:
            raise UnknownNameError(name, self.frame_names, "frames whose subtree has mass")
        return sum(m * c for m, c in coms) / sum(m for m, _ in coms)

    def subtree_mass(self, name: str) -> float:
        members = set(self.subtree_joints(self._joint_of(name)))
        return float(sum(self.model.inertias[j].mass for j in members))

    def _joint_of(self, name: str) -> int:
        if self.model.existJointName(name):
            return self.model.getJointId(name)
        return self.model.frames[self.frame_index(name)].parentJoint

    @lru_cache(maxsize=None)
    def potential_energy_expr(self):
        """U(q) = -sum_i m_i g . c_i [J]."""
        g = ca.DM(self.gravity_vector)
        return -sum(m * ca.dot(g, c) for _, m, c in self._body_coms())

    @lru_cache(maxsize=None)
    def gravity_expr(self):
        """Generalised gravity g(q) = dU/dv (size nv) [N, N m], as Pinocchio's computeGeneralizedGravity."""
        return (ca.jacobian(self.potential_energy_expr(), self.q) @ self.tangent_map).T

    def tangent_jacobian(self, expr):
        """d expr / dv at v = 0 (rows of expr x nv)."""
        return ca.jacobian(expr, self.q) @ self.tangent_map

    @lru_cache(maxsize=None)
    def frame_jacobian_expr(self, name: str):
        """6 x nv Jacobian in Pinocchio's LOCAL_WORLD_ALIGNED convention: rows 0-2 the linear
        velocity of the frame origin, rows 3-5 the angular velocity, both in world axes."""
        R, p = self.frame_placement_expr(name)
        Jp = self.tangent_jacobian(p)
        dR = [[self.tangent_jacobian(R[a, b]) for b in range(3)] for a in range(3)]
        # [w]x = dR R^T  ->  w_x = (dR R^T)[2,1], w_y = [0,2], w_z = [1,0]
        wx = sum(dR[2][k] * R[1, k] for k in range(3))
        wy = sum(dR[0][k] * R[2, k] for k in range(3))
        wz = sum(dR[1][k] * R[0, k] for k in range(3))
        return ca.vertcat(Jp, wx, wy, wz)

    # ------------------------------------------------------------------ functions
    def _function(self, key: str, outputs: list, names: list[str]) -> ca.Function:
        if key not in self._functions:
            self._functions[key] = ca.Function(key, [self.q], outputs, ["q"], names)
        return self._functions[key]

    def frame_placement_function(self, name: str) -> ca.Function:
        """q -> (p [m], R) of frame ``name``."""
        R, p = self.frame_placement_expr(name)
        return self._function(f"placement_{name}", [p, R], ["p", "R"])

    def frame_position_function(self, name: str) -> ca.Function:
        return self._function(f"position_{name}", [self.frame_placement_expr(name)[1]], ["p"])

    def frame_jacobian_function(self, name: str) -> ca.Function:
        return self._function(f"jacobian_{name}", [self.frame_jacobian_expr(name)], ["J"])

    def com_function(self) -> ca.Function:
        return self._function("com", [self.com_expr()], ["com"])

    def subtree_com_function(self, name: str) -> ca.Function:
        return self._function(f"subtree_com_{name}", [self.subtree_com_expr(name)], ["com"])

    def gravity_function(self) -> ca.Function:
        return self._function("gravity", [self.gravity_expr()], ["g"])

    def frames_function(self, names: list[str], jacobians: bool = True) -> ca.Function:
        """One function q -> stacked positions (3n) [and stacked 6n x nv Jacobians] of ``names``."""
        outs = [ca.vertcat(*[self.frame_placement_expr(n)[1] for n in names])]
        labels = ["p"]
        if jacobians:
            outs.append(ca.vertcat(*[self.frame_jacobian_expr(n) for n in names]))
            labels.append("J")
        return ca.Function("frames", [self.q], outs, ["q"], labels)
