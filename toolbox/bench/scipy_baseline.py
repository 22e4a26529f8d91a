"""A side-by-side baseline: a stance NLP written with Pinocchio numerics and solved by
``scipy.optimize.minimize(method="SLSQP")`` with finite-difference derivatives, the way one
would write it by hand. Same variables (q, forces / weight), same costs and the same constraints
as the toolbox's stage NLP built without collision terms, so the two can be compared at equal
constraint tolerance."""
from __future__ import annotations

import numpy as np

__all__ = ["ScipyStance"]


class ScipyStance:
    def __init__(self, robot, planner, contacts, q_ref, weights):
        import pinocchio as pin

        self.pin = pin
        self.robot, self.model = robot, robot.model
        self.data = self.model.createData()
        self.contacts = contacts
        self.surfaces = planner.surfaces
        self.sites = [robot.contact_site(c.site) for c in contacts]
        self.points = [f for s in self.sites for f in s.force_frames]
        self.nq = self.model.nq
        self.weight = robot.total_mass * np.linalg.norm(self.model.gravity.linear)
        self.q_ref = q_ref
        self.w = weights  # soft weights per site
        o = planner.options
        self.opt = o
        self.limits = np.array([robot.torque_limits[j] for j in robot.joint_names])
        self.v_index = [self.model.joints[self.model.getJointId(j)].idx_v for j in robot.joint_names]

    def _fk(self, x):
        q = x[:self.nq]
        self.pin.framesForwardKinematics(self.model, self.data, q)
        return q, x[self.nq:].reshape(-1, 3) * self.weight

    def _pos(self, frame):
        return self.data.oMf[self.robot.frame_id(frame)]

    def objective(self, x):
        q, F = self._fk(x)
        stab = np.zeros(2)
        track = 0.0
        for c, s in zip(self.contacts, self.sites):
            pc = self._pos(s.frame).translation
            stab += (self._pos(s.support_mass).translation - pc)[:2]
            if c.reference is not None:
                track += self.w[c.site] * np.sum((pc - c.reference) ** 2)
        o = self.opt
        return (o.w_stability * stab @ stab + o.w_tracking * track
                + o.w_posture * np.sum((q[7:] - self.q_ref[7:]) ** 2) + o.w_force * np.sum(x[self.nq:] ** 2))

    def equalities(self, x):
        q, F = self._fk(x)
        out = [q[3:7] @ q[3:7] - 1.0]
        for c, s in zip(self.contacts, self.sites):
            surf = self.surfaces[c.surface]
            M = self._pos(s.frame)
            out.append(surf.normal @ (M.translation - surf.point))
            if s.kind == "surface":
                out += [M.rotation[:, 2] @ surf.t1, M.rotation[:, 2] @ surf.t2]
        out += list(self.tau(q, F)[:6] / self.weight)
        return np.array(out)

    def tau(self, q, F):
        pin = self.pin
        pin.computeJointJacobians(self.model, self.data, q)
        tau = pin.computeGeneralizedGravity(self.model, self.data, q).copy()
        for frame, f in zip(self.points, F):
            J = pin.getFrameJacobian(self.model, self.data, self.robot.frame_id(frame), pin.LOCAL_WORLD_ALIGNED)[:3]
            tau -= J.T @ f
        return tau

    def inequalities(self, x):
        q, F = self._fk(x)
        out = []
        k = 0
        m = self.opt.margin
        for c, s in zip(self.contacts, self.sites):
            surf = self.surfaces[c.surface]
            half = np.minimum(surf.half_extent, 1e3)
            if s.kind == "surface":
                out.append(self._pos(s.frame).rotation[:, 2] @ surf.normal - 0.5)
            for frame in s.force_frames:
                d = self._pos(frame).translation - surf.point
                u, v = d @ surf.t1 / (half[0] - m), d @ surf.t2 / (half[1] - m)
                out += [1 - u, 1 + u, 1 - v, 1 + v]
                f = F[k]
                fn, f1, f2 = f @ surf.normal, f @ surf.t1, f @ surf.t2
                mu = surf.friction / np.sqrt(2.0)
                out += list(np.array([fn, mu * fn - f1, mu * fn + f1, mu * fn - f2, mu * fn + f2]) / self.weight)
                k += 1
        tau = self.tau(q, F)[self.v_index] / self.limits
        out += list(1 - tau) + list(1 + tau)
        return np.array(out)

    def solve(self, x0, tol: float = 1e-8, maxiter: int = 500):
        from scipy.optimize import minimize

        lo = np.concatenate([self.robot.q_lower, np.full(len(x0) - self.nq, -np.inf)])
        hi = np.concatenate([self.robot.q_upper, np.full(len(x0) - self.nq, np.inf)])
        bounds = [(None if not np.isfinite(a) else a, None if not np.isfinite(b) else b) for a, b in zip(lo, hi)]
        return minimize(self.objective, x0, method="SLSQP", bounds=bounds,
                        constraints=[{"type": "eq", "fun": self.equalities}, {"type": "ineq", "fun": self.inequalities}],
                        options={"ftol": tol, "maxiter": maxiter})
