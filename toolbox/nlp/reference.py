"""A knot evaluated with Pinocchio numerics, for the terms' numpy references (``Term.reference``):
the values a term's CasADi expression must reproduce, computed without CasADi."""
from __future__ import annotations

import numpy as np

__all__ = ["NumericKnot"]


class NumericKnot:
    """One configuration ``q`` (Pinocchio layout) with its contact forces ``forces`` {(site, frame):
    [N]} and the stage's ``inputs`` (StageInputs); ``weight`` M g [N] scales the force variables;
    ``anchor``: another NumericKnot of the same problem (the stance knot of a look-ahead knot)."""

    def __init__(self, robot, inputs, q, forces: dict | None = None, weight: float = 1.0, anchor=None):
        import pinocchio as pin

        self.robot, self.inputs, self.q = robot, inputs, np.asarray(q, float)
        self.forces, self.weight, self.anchor = dict(forces or {}), float(weight), anchor
        self.data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, self.data, self.q)
        self._tau = None

    def placement(self, frame: str):
        return self.data.oMf[self.robot.frame_id(frame)]

    def pos(self, frame: str) -> np.ndarray:
        return self.placement(frame).translation

    def rot(self, frame: str) -> np.ndarray:
        return self.placement(frame).rotation

    def surface(self, site: str):
        """The surface the contact ``site`` is on in this stage."""
        return self.inputs.surfaces[self.inputs.contact(site).surface]

    def force(self, site: str, frame: str) -> np.ndarray:
        return np.asarray(self.forces.get((site, frame), np.zeros(3)), float)

    def sphere_centre(self, s) -> np.ndarray:
        return self.pos(s.link) + self.rot(s.link) @ np.asarray(s.center, float)

    @property
    def tau(self) -> np.ndarray:
        """g(q) - sum_k J_k^T f_k [N m] (Pinocchio's gravity torques and frame Jacobians)."""
        if self._tau is None:
            import pinocchio as pin

            model = self.robot.model
            d = model.createData()
            pin.computeJointJacobians(model, d, self.q)
            pin.framesForwardKinematics(model, d, self.q)
            tau = pin.computeGeneralizedGravity(model, d, self.q).copy()
            for (site, frame), f in self.forces.items():
                J = pin.getFrameJacobian(model, d, self.robot.frame_id(frame), pin.LOCAL_WORLD_ALIGNED)[:3]
                tau -= J.T @ np.asarray(f, float)
            self._tau = tau
        return self._tau
