"""A knot: one configuration q and its contact forces inside a problem, with the kinematics the
terms need evaluated once (frame positions and rotations, potential energy, the map from
velocities to dq), and the joint torques tau = g(q) - sum_k J_k^T f_k built on first use. A contact
frame that sits on a pad sphere (``pads``) is that sphere's lowest point.

Names the terms add get the knot's ``suffix`` (``""`` for a stance, ``"@k3"`` for knot 3 of a
segment); parameters are shared by every knot unless their spec says ``per_knot``.
"""
from __future__ import annotations

from typing import Callable

import casadi as ca

from toolbox.nlp.problem import StageProblem
from toolbox.nlp.term import ParameterSpec

__all__ = ["Knot"]


class Knot:
    """``q`` (nq SX), ``f`` the scaled force variables (3 per force point, f [N] = weight * f),
    ``points`` [(site, frame)] in the order of the force variables."""

    def __init__(self, problem: StageProblem, builder, q: ca.SX, f: ca.SX, points: list[tuple[str, str]],
                 frames: list[str], suffix: str = "", pads: dict | None = None):
        self.problem, self.builder, self.q, self.f, self.points = problem, builder, q, f, list(points)
        self.suffix = suffix
        self.robot, self.kin = builder.robot, builder.kin
        self.weight = builder.weight
        self.F = f * self.weight
        nq, nv = self.robot.model.nq, self.robot.model.nv
        res = builder.kinematics_function(frames)(q)
        self._pos = {n: res[2 * i] for i, n in enumerate(frames)}
        self._rot = {n: ca.reshape(res[2 * i + 1], 3, 3) for i, n in enumerate(frames)}
        self.U = res[-2]
        self.Q = ca.reshape(res[-1], nq, nv)
        self._cache: dict = {}
        # a contact frame on a pad sphere (a knee) is its sphere's lowest point: where it touches a
        # horizontal surface whatever the limb's tilt (Robot.contact_point is the same in numpy)
        self.pads = {fr: pad for fr, pad in (pads or {}).items() if fr in self._pos and pad.link in self._pos}
        for fr, pad in self.pads.items():
            self._pos[fr] = pad.lowest_point(self._pos[pad.link], self._rot[pad.link])

    # ---------------------------------------------------------------- kinematics
    def position(self, frame: str) -> ca.SX:
        """World position [m] of a frame."""
        return self._pos[frame]

    def rotation(self, frame: str) -> ca.SX:
        """World rotation (3x3) of a frame."""
        return self._rot[frame]

    def force(self, site: str, frame: str) -> ca.SX:
        """The contact force [N] (world frame) at a force point."""
        k = self.points.index((site, frame))
        return self.F[3 * k:3 * k + 3]

    @property
    def has_forces(self) -> bool:
        return bool(self.points)

    @property
    def tau(self) -> ca.SX:
        """Generalised forces g(q) - sum_k J_k^T f_k [N, N m] (nv), from the virtual work of gravity
        and the contact forces."""
        def make():
            work, frozen = self.U, []
            for k, (_, frame) in enumerate(self.points):
                F = self.F[3 * k:3 * k + 3]
                pad = self.pads.get(frame)
                if pad is None:
                    work -= ca.dot(F, self._pos[frame])
                    continue
                # the force acts on the sphere's link at the point now lowest: its virtual work is
                # that of the link point at R_bar^T (p - o) with R_bar frozen at the current R
                R = self._rot[pad.link]
                R_bar = ca.SX.sym(f"R_bar_{k}", 3, 3)
                frozen.append((R_bar, R))
                offset = ca.DM(pad.center) - R_bar.T @ ca.DM([0.0, 0.0, pad.radius])
                work -= ca.dot(F, self._pos[pad.link] + R @ offset)
            tau = (ca.jacobian(work, self.q) @ self.Q).T
            for R_bar, R in frozen:
                tau = ca.substitute(tau, ca.vec(R_bar), ca.vec(R))
            return tau
        return self.cached("tau", make)

    def cached(self, key: str, make: Callable):
        """``make()`` once per knot (shared sub-expressions between terms)."""
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    # ---------------------------------------------------------------- problem
    def param(self, spec: ParameterSpec) -> ca.SX:
        name = spec.name + (self.suffix if spec.per_knot else "")
        return self.problem.parameter(name, spec.size, spec.default, required=spec.required)

    def add_cost(self, name: str, expr, weight, doc: str = "") -> None:
        self.problem.add_cost(name + self.suffix, expr, weight, doc)

    def add_constraint(self, name: str, g, lower, upper, doc: str = "", labels=None) -> None:
        self.problem.add_constraint(name + self.suffix, g, lower, upper, doc, labels)
