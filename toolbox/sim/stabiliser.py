"""Balance feedback on top of the joint loop (``ExecuteSettings.stabiliser``): the centre of mass
pulled back to the plan's by a virtual horizontal force applied through the stance legs.

At every control step, with the state the controller sees (the joint loop's latency):

    F = kp (c_ref - c)_xy - kd (dc - dc_ref)_xy         [N], c the whole-body CoM (Pinocchio)
    tau += J_rel^T F,   J_rel = J_c,joints - J_c,base pinv(J_f,base) J_f,joints

J_c the CoM Jacobian, J_f the stacked 6-D Jacobians of the soles in contact in the current segment
(surface sites on leg chains): J_rel maps joint velocities to the CoM's velocity with those soles
held, so J_rel^T F is the joint torque that pushes the CoM with F against the held feet (a virtual
model). The velocities are finite differences, low-passed (time constant ``filter_s``). Segments
with no sole in contact get no correction. On by default (``ExecuteSettings.stabiliser``); the
scenario key ``execution.stabiliser: false`` or ``climb execute --no-stabiliser`` turns it off.
"""
from __future__ import annotations

import numpy as np

__all__ = ["CoMStabiliser"]


class CoMStabiliser:
    def __init__(self, robot, motion, kp: float, kd: float, time_step: float, filter_s: float = 0.01):
        import pinocchio as pin

        self.pin, self.robot, self.m = pin, robot, motion
        self.model = robot.model
        self.data = self.model.createData()
        self.kp, self.kd, self.dt = float(kp), float(kd), float(time_step)
        self.alpha = min(1.0, time_step / max(filter_s, time_step))
        self.prev = None
        self.rate = np.zeros(3)
        from toolbox.io.controller import rigid_site

        self.soles = {name: robot.frame_id(s.frame) for name, s in robot.contact_sites.items() if rigid_site(robot, name)}

    def _com(self, q):
        return self.pin.centerOfMass(self.model, self.data, q).copy()

    def torque(self, s: float, q: np.ndarray, q_ref: np.ndarray, contacts) -> np.ndarray:
        """The joint torques [N m] the feedback adds at time s [s] for the measured configuration q
        (base included), the planned q_ref and the segment's ``contacts``."""
        pin = self.pin
        c, c_ref = self._com(q), self._com(q_ref)
        error = c - c_ref
        if self.prev is not None:
            self.rate += self.alpha * ((error - self.prev) / self.dt - self.rate)
        self.prev = error
        feet = [self.soles[x] for x in contacts if x in self.soles]
        if not feet or (self.kp == 0 and self.kd == 0):
            return np.zeros(self.model.nv - 6)
        F = np.zeros(3)
        F[:2] = -self.kp * error[:2] - self.kd * self.rate[:2]
        pin.computeJointJacobians(self.model, self.data, q)
        pin.framesForwardKinematics(self.model, self.data, q)
        Jc = pin.jacobianCenterOfMass(self.model, self.data, q)
        Jf = np.vstack([pin.getFrameJacobian(self.model, self.data, f, pin.LOCAL_WORLD_ALIGNED) for f in feet])
        J_rel = Jc[:, 6:] - Jc[:, :6] @ np.linalg.pinv(Jf[:, :6]) @ Jf[:, 6:]
        return J_rel.T @ F
