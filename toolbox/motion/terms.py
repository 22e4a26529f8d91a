"""Terms that couple the knots of a motion segment, and the swing's lift-off / approach terms.

The coupling terms see a segment through its differences between knots (:class:`Differences`):
``dq`` the joint-space steps q_k+1 - q_k, ``ddq`` their changes (q_k+1 - 2 q_k + q_k-1), ``df`` the
steps of the scaled forces, each a matrix with one column per interval. Every solver shape hands
them the differences it has: the all-knot SX problem and Ipopt's shape every interval at once,
fatrop's shape one stage's columns at a time (its controls are the steps). A coupling cost is
``weight * ||difference||^2``; :class:`StepLimits` bounds each interval's step. Each term carries a
numpy reference (``reference``) of its value on a knot matrix, which the tests and the evaluation
after a solve use.

The list of coupling terms, in the order they enter a segment NLP, is :data:`COUPLING`; adding one
is its class here and one line there.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from toolbox.nlp.term import ParameterSpec

__all__ = ["Differences", "CouplingCost", "Velocity", "Acceleration", "ForceRate", "StepLimits", "LiftOff", "Approach",
           "COUPLING", "CouplingEntry", "coupling_terms", "coupling_weights", "coupling_table", "knot_differences",
           "matrix_differences"]


@dataclass
class Differences:
    """The differences between knots a shape offers (None: not available there). Columns are
    intervals: ``dq`` [nq x m] joint-space steps [rad, m], ``ddq`` [nq x m'] their changes, ``df``
    [nf x m''] steps of the forces scaled by the robot's weight M g (dimensionless)."""

    dq: object = None
    ddq: object = None
    df: object = None


def matrix_differences(Q, F) -> Differences:
    """The differences of knot matrices Q [nq x n] and F [nf x n] (SX, MX or numpy), every interval."""
    n = Q.shape[1]
    dQ = Q[:, 1:] - Q[:, :-1]
    return Differences(dQ, dQ[:, 1:] - dQ[:, :-1] if n >= 3 else None, F[:, 1:] - F[:, :-1])


def knot_differences(knots) -> Differences:
    """The differences of a list of :class:`~toolbox.nlp.knot.Knot` (the all-knot SX problem)."""
    return matrix_differences(ca.horzcat(*[k.q for k in knots]), ca.horzcat(*[k.f for k in knots]))


class _Coupling:
    name = ""

    def parameters(self) -> list[ParameterSpec]:
        return []

    def bind(self, values: dict) -> dict:
        """Values of this term's parameters from the segment's coupling values (by parameter name)."""
        return {spec.name: values[spec.name] for spec in self.parameters()}


class CouplingCost(_Coupling):
    """``||D||^2`` of one difference ``D`` of :class:`Differences` (``difference``: its name), weighted
    by the parameter ``w_<name>`` (scenario key ``motion.weights.<name>``)."""

    difference = ""
    doc = ""

    def __init__(self):
        self.w = ParameterSpec(f"w_{self.name}", 1, doc=self.doc)

    @classmethod
    def make(cls, points, force_scale: float) -> "CouplingCost":
        return cls()

    def parameters(self):
        return [self.w]

    def value(self, diffs: Differences):
        """``||D||^2`` of the differences given (unweighted), or None when the shape has none of them."""
        D = getattr(diffs, self.difference)
        return None if D is None else ca.sumsqr(D)

    def reference(self, Q: np.ndarray, F: np.ndarray) -> float:
        """``||D||^2`` on knot matrices Q [nq x n], F [nf x n] (numpy; unweighted)."""
        D = getattr(matrix_differences(np.asarray(Q, float), np.asarray(F, float)), self.difference)
        return 0.0 if D is None else float(np.sum(D ** 2))

    def build(self, knots) -> None:
        """Into the all-knot SX problem of ``knots``: cost ``name``, weight ``w_<name>``."""
        value = self.value(knot_differences(knots))
        if value is not None:
            knots[0].problem.add_cost(self.name, value, knots[0].param(self.w))


class Velocity(CouplingCost):
    """sum_k ||q_k+1 - q_k||^2 [rad^2, m^2] over the whole q: joint-velocity smoothness."""

    name, difference, doc = "velocity", "dq", "weight of joint-velocity smoothness"


class Acceleration(CouplingCost):
    """sum_k ||q_k+1 - 2 q_k + q_k-1||^2 [rad^2, m^2]: joint-acceleration smoothness."""

    name, difference, doc = "acceleration", "ddq", "weight of joint-acceleration smoothness"


class ForceRate(CouplingCost):
    """sum_k ||f~_k+1 - f~_k||^2 of the scaled forces (same contact set at every knot): the load moves
    gradually from one contact to another."""

    name, difference, doc = "force_rate", "df", "weight of force-rate smoothness"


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
    (the collision rows are checked at the knots only). Rows ``step / limit`` in [-1, 1].

    ``points``: the segment's force points (site, frame), in the order of the force variables;
    ``force_scale``: M g [N], the scale of the force variables."""

    name = "step_limits"

    def __init__(self, points, force_scale: float):
        self.points, self.force_scale = list(points), float(force_scale)
        sites = sorted({s for s, _ in self.points})
        #: per contact site (sorted by name), the indices of its force points
        self.site_points = [[j for j, (s, _) in enumerate(self.points) if s == site] for site in sites]
        self.sj = ParameterSpec("step_joint", 1, doc="largest joint change between knots [rad]")
        self.sb = ParameterSpec("step_base", 1, doc="largest base displacement between knots [m]")
        self.sf = ParameterSpec("step_force", 1, doc="largest change of a contact's load between knots [N]")

    @classmethod
    def make(cls, points, force_scale: float) -> "StepLimits":
        return cls(points, force_scale)

    def parameters(self):
        return [self.sj, self.sb, self.sf]

    def rows(self, dq, df, limits) -> object:
        """One interval's rows: joint and base steps of ``dq`` (a column, or None), then each site's
        load change of ``df`` (a column of scaled-force steps, or None); ``limits`` (step_joint,
        step_base, step_force)."""
        sj, sb, sf = limits
        rows = [] if dq is None else [dq[7:] / sj, dq[:3] / sb]
        if df is not None:
            w = self.force_scale
            rows += [w * sum((df[3 * j + 2] for j in js), ca.SX(0)) / sf for js in self.site_points]
        return ca.vertcat(*rows)

    def reference(self, Q: np.ndarray, F: np.ndarray, values: dict) -> np.ndarray:
        """[rows x intervals] of step / limit on knot matrices Q [nq x n], F [nf x n] (numpy)."""
        d = matrix_differences(np.asarray(Q, float), np.asarray(F, float))
        load = np.array([self.force_scale * d.df[[3 * j + 2 for j in js]].sum(axis=0) for js in self.site_points])
        load = load.reshape(-1, d.dq.shape[1])
        return np.vstack([d.dq[7:] / values["step_joint"], d.dq[:3] / values["step_base"], load / values["step_force"]])

    def build(self, knots) -> None:
        """Into the all-knot SX problem of ``knots``: one constraint per interval, ``step_limits@kI``."""
        k0 = knots[0]
        limits = (k0.param(self.sj), k0.param(self.sb), k0.param(self.sf))
        d = knot_differences(knots)
        for i in range(len(knots) - 1):
            g = self.rows(d.dq[:, i], d.df[:, i], limits)
            k0.problem.add_constraint(f"{self.name}@k{i}", g, -np.ones(g.numel()), np.ones(g.numel()))


@dataclass(frozen=True)
class CouplingEntry:
    """A coupling term of the segment NLPs: its class and, for a cost, its default weight (the option
    ``motion.weights.<name>``; None for a constraint); ``active`` False: never built."""

    cls: type
    weight: float | None = None
    active: bool = True


#: the coupling terms of a segment NLP by name, in the order they enter it (their parameters in this
#: order make the segment's coupling parameter block); adding one is its class and one line here
COUPLING: dict[str, CouplingEntry] = {
    "velocity": CouplingEntry(Velocity, 1.0),
    "force_rate": CouplingEntry(ForceRate, 1.0),
    "acceleration": CouplingEntry(Acceleration, 10.0),
    "step_limits": CouplingEntry(StepLimits),
}


def coupling_terms(points, force_scale: float) -> list:
    """The active coupling terms of a segment with force points ``points`` (:data:`COUPLING`)."""
    return [e.cls.make(points, force_scale) for e in COUPLING.values() if e.active]


def coupling_weights() -> dict[str, tuple[float, str]]:
    """{cost: (default weight, doc)} of the coupling costs, for MotionSettings' weight fields."""
    return {name: (e.weight, e.cls.doc) for name, e in COUPLING.items() if e.weight is not None}


def coupling_table() -> list[tuple[str, type, float | None]]:
    """(name, class, default weight) of every coupling term, for the term list in the docs."""
    return [(name, e.cls, e.weight) for name, e in COUPLING.items()]
