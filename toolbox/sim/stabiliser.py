"""Balance feedback on top of the joint loop (``ExecuteSettings.stabiliser``): the centre of mass
pulled back to the plan's by a virtual horizontal force applied through the contacts held.

At every control step, with the state the controller sees (the joint loop's latency):

    F = kp (c_ref - c)_xy - kd (dc - dc_ref)_xy         [N], c the whole-body CoM (Pinocchio)
    tau += J_rel^T F,   J_rel = J_c,joints - J_c,base pinv(J_f,base) J_f,joints

J_c the CoM Jacobian, J_f the stacked Jacobians of the contacts held in the current segment:
J_rel maps joint velocities to the CoM's velocity with those contacts held, so J_rel^T F is the
joint torque that pushes the CoM with F against them (a virtual model). Which contacts, and
which gains:

- a segment that holds a sole (a surface site on a leg chain, :func:`~toolbox.io.controller.rigid_site`):
  the soles alone, as rigid 6-D contacts, with ``kp``, ``kd`` (``stabiliser_kp``/``_kd``,
  500 N/m, 200 N s/m). The hands a sole segment holds are left out: through them, the torque
  lands on the light arm joints, and with 2 ms of latency a stiff loop there goes unstable
  (measured: the scaled climb falls 4.5 s in, in a segment with both feet and both palms held,
  with 5000 N/m through every contact).
- a segment that holds no sole (knees, elbows and palms on the table): every held contact as a
  3-D point, with ``points_gains`` (``stabiliser_points_kp``/``_kd``; their defaults are
  :class:`~toolbox.sim.execute.ExecuteSettings`'s: 5000 N/m, 800 N s/m, critically damped for
  COMAN's 31.5 kg). On a line of two loaded points (a knee and the
  opposite elbow, the palms planned at 0.2-0.4 N) the CoM tips about that line unless the third
  contacts take load: the 0.32 m table's right-knee swing falls with 500 N/m and executes with
  2000-10000 (with the joint gains of 2026-12-22, 2000 and 3000 fell too); 10000 holds the scaled
  climb's right wrist at its torque limit through the final hold (docs/verification.md).

A segment whose held contacts do not fix the floating base (rank of J_f,base below 6: no contact,
one point, points on a line) gets no correction. The velocities are finite differences,
low-passed (time constant ``filter_s``). On by default (``ExecuteSettings.stabiliser``); the
scenario key ``execution.stabiliser: false`` or ``climb execute --no-stabiliser`` turns it off.
"""
from __future__ import annotations

import numpy as np

__all__ = ["CoMStabiliser"]


class CoMStabiliser:
    def __init__(self, robot, motion, kp: float, kd: float, time_step: float,
                 points_gains: tuple[float, float], filter_s: float = 0.01):
        import pinocchio as pin

        from toolbox.io.controller import rigid_site

        self.pin, self.robot, self.m = pin, robot, motion
        self.model = robot.model
        self.data = self.model.createData()
        self.kp, self.kd, self.dt = float(kp), float(kd), float(time_step)
        self.points_kp, self.points_kd = (float(g) for g in points_gains)
        self.alpha = min(1.0, time_step / max(filter_s, time_step))
        self.prev = None
        self.rate = np.zeros(3)
        self.soles = {name for name in robot.contact_sites if rigid_site(robot, name)}

    def _com(self, q):
        return self.pin.centerOfMass(self.model, self.data, q).copy()

    def support(self, contacts) -> tuple[list[str], float, float]:
        """The contacts the feedback pushes against in a segment holding ``contacts``, and its
        gains (kp [N/m], kd [N s/m]): the soles if any is held, else every held contact."""
        held = [x for x in contacts if x in self.robot.contact_sites]
        soles = [x for x in held if x in self.soles]
        if soles:
            return soles, self.kp, self.kd
        return held, self.points_kp, self.points_kd

    def torque(self, s: float, q: np.ndarray, q_ref: np.ndarray, contacts) -> np.ndarray:
        """The joint torques [N m] the feedback adds at time s [s] for the measured configuration q
        (base included), the planned q_ref and the segment's ``contacts``."""
        from toolbox.io.controller import held_contact_jacobian

        pin = self.pin
        c, c_ref = self._com(q), self._com(q_ref)
        error = c - c_ref
        if self.prev is not None:
            self.rate += self.alpha * ((error - self.prev) / self.dt - self.rate)
        self.prev = error
        sites, kp, kd = self.support(contacts)
        none = np.zeros(self.model.nv - 6)
        if not sites or (kp == 0 and kd == 0):
            return none
        Jf = held_contact_jacobian(self.robot, self.data, q, sites)
        if np.linalg.matrix_rank(Jf[:, :6], tol=1e-6) < 6:
            return none
        F = np.zeros(3)
        F[:2] = -kp * error[:2] - kd * self.rate[:2]
        Jc = pin.jacobianCenterOfMass(self.model, self.data, q)
        J_rel = Jc[:, 6:] - Jc[:, :6] @ np.linalg.pinv(Jf[:, :6]) @ Jf[:, 6:]
        return J_rel.T @ F
