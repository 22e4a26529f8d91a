"""Terms that couple the knots of a motion segment, and the swing's lift-off / approach terms.

They follow the stage terms' pattern (declare parameters, bind from inputs, build), but build
over the segment's list of knots: ``build(knots)``.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from toolbox.nlp.term import ParameterSpec

__all__ = ["Smoothness", "ForceSmoothness", "LiftOff", "Approach"]


class _Coupling:
    name = ""

    def parameters(self) -> list[ParameterSpec]:
        return []

    def bind(self, values: dict) -> dict:
        return {}


class Smoothness(_Coupling):
    """sum_k ||q_k+1 - q_k||^2 (velocity) weighted ``w_velocity`` and sum_k ||q_k+1 - 2 q_k +
    q_k-1||^2 (acceleration) weighted ``w_acceleration`` [rad^2, m^2], over the whole q."""

    name = "smoothness"

    def __init__(self):
        self.wv = ParameterSpec("w_velocity", 1, doc="weight of joint-velocity smoothness")
        self.wa = ParameterSpec("w_acceleration", 1, doc="weight of joint-acceleration smoothness")

    def parameters(self):
        return [self.wv, self.wa]

    def bind(self, values):
        return {"w_velocity": values["w_velocity"], "w_acceleration": values["w_acceleration"]}

    def build(self, knots) -> None:
        P = knots[0].problem
        vel = sum((ca.sumsqr(b.q - a.q) for a, b in zip(knots, knots[1:])), ca.SX(0))
        acc = sum((ca.sumsqr(c.q - 2 * b.q + a.q) for a, b, c in zip(knots, knots[1:], knots[2:])), ca.SX(0))
        P.add_cost("velocity", vel, knots[0].param(self.wv))
        P.add_cost("acceleration", acc, knots[0].param(self.wa))


class ForceSmoothness(_Coupling):
    """sum_k ||f~_k+1 - f~_k||^2 of the scaled forces (same contact set at every knot), weighted
    ``w_force_rate``: the load moves gradually from one contact to another."""

    name = "force_rate"

    def __init__(self):
        self.w = ParameterSpec("w_force_rate", 1, doc="weight of force-rate smoothness")

    def parameters(self):
        return [self.w]

    def bind(self, values):
        return {"w_force_rate": values["w_force_rate"]}

    def build(self, knots) -> None:
        P = knots[0].problem
        expr = sum((ca.sumsqr(b.f - a.f) for a, b in zip(knots, knots[1:])), ca.SX(0))
        P.add_cost(self.name, expr, knots[0].param(self.w))


class _Clearance(_Coupling):
    """A contact frame near a point of a surface (tangential offset within ``tol`` [m]) and at
    least ``height`` [m] above that surface's plane, at one knot."""

    prefix = ""

    def __init__(self, site, surface: str, knot_index: int):
        self.site, self.surface, self.k = site, surface, knot_index
        self.name = f"{self.prefix}.{site.name}"
        pre = f"{self.prefix}.{site.name}"
        self.point = ParameterSpec(f"{pre}.point", 3, doc="where the contact leaves or arrives [m]")
        self.normal = ParameterSpec(f"{pre}.normal", 3, doc="that surface's normal")
        self.t1 = ParameterSpec(f"{pre}.t1", 3)
        self.t2 = ParameterSpec(f"{pre}.t2", 3)
        self.height = ParameterSpec(f"{pre}.height", 1, doc="clearance above the surface [m]")
        self.tol = ParameterSpec(f"{pre}.tol", 1, doc="tangential tolerance [m]")

    def parameters(self):
        return [self.point, self.normal, self.t1, self.t2, self.height, self.tol]

    def bind(self, values):
        s, point = values[self.name]
        return {self.point.name: point, self.normal.name: s.normal, self.t1.name: s.t1, self.t2.name: s.t2,
                self.height.name: values["swing_height"], self.tol.name: values["swing_tol"]}

    def build(self, knots) -> None:
        knot = knots[self.k]
        d = knot.position(self.site.frame) - knot.param(self.point)
        tol = knot.param(self.tol)
        u, v = ca.dot(knot.param(self.t1), d), ca.dot(knot.param(self.t2), d)
        g = ca.vertcat(ca.dot(knot.param(self.normal), d) - knot.param(self.height), u + tol, tol - u, v + tol, tol - v)
        knot.add_constraint(self.name, g, np.zeros(5), np.full(5, np.inf), labels=["height", "u-", "u+", "v-", "v+"])


class LiftOff(_Clearance):
    """The swing's second knot: the leaving contact straight above where it was (along the
    normal), ``height`` clear of the surface."""

    prefix = "lift"


class Approach(_Clearance):
    """The swing's second-to-last knot: the arriving contact straight above its target."""

    prefix = "approach"


class StepLimits(_Coupling):
    """Between consecutive knots every joint moves at most ``step_joint`` [rad], the base position
    at most ``step_base`` [m] per axis, and every contact's summed normal force changes at most
    ``step_force`` [N]: with step = speed limit x max_knot_dt, the time scaling never needs an
    interval longer than max_knot_dt, and no limb passes through an obstacle between two knots
    (the collision rows are checked at the knots only)."""

    name = "step_limits"

    def __init__(self, robot, points):
        self.robot, self.points = robot, list(points)
        self.sj = ParameterSpec("step_joint", 1, doc="largest joint change between knots [rad]")
        self.sb = ParameterSpec("step_base", 1, doc="largest base displacement between knots [m]")
        self.sf = ParameterSpec("step_force", 1, doc="largest change of a contact's load between knots [N]")

    def parameters(self):
        return [self.sj, self.sb, self.sf]

    def bind(self, values):
        return {"step_joint": values["step_joint"], "step_base": values["step_base"], "step_force": values["step_force"]}

    def build(self, knots) -> None:
        k0 = knots[0]
        sj, sb, sf = k0.param(self.sj), k0.param(self.sb), k0.param(self.sf)
        sites = sorted({s for s, _ in self.points})
        for i, (a, b) in enumerate(zip(knots, knots[1:])):
            dq = b.q - a.q
            rows = [dq[7:] / sj, dq[:3] / sb]
            for site in sites:
                fa = sum((a.force(site, f)[2] for s, f in self.points if s == site), ca.SX(0))
                fb = sum((b.force(site, f)[2] for s, f in self.points if s == site), ca.SX(0))
                rows.append((fb - fa) / sf)
            g = ca.vertcat(*rows)
            a.problem.add_constraint(f"{self.name}@k{i}", g, -np.ones(g.numel()), np.ones(g.numel()))
