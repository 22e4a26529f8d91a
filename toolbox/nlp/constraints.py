"""Constraint terms of the stage NLP. Each gives (g, lower, upper) at a knot; names as reported
after a solve (a multi-knot problem appends ``@k<i>``).

Contact terms take a contact site and share that contact's surface parameters
(``contact.<site>.surface_point``, ``.normal``, ``.t1``, ``.t2``, ``.half_extent`` [m], ``.mu``,
``.margin`` [m]), bound from the surface the stage puts the site on.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from toolbox.kinematics.collision import CORNER_SIGNS, CollisionBox, CollisionSphere, box_frame, edge_grid
from toolbox.nlp.term import ConstraintTerm, ParameterSpec, StageInputs

__all__ = ["QuaternionNorm", "OnSurface", "Held", "HeldYaw", "Coincident", "Lifted", "Flat", "Upright", "InsideSurface", "edge_boxes", "box_point_grid", "FrictionCone", "Grip", "MinLoad",
           "CopMargin", "StaticEquilibrium", "TorqueLimits", "CollisionGeometry", "RowSelection", "FloorCollision", "BoxCollision",
           "SelfCollision", "Priority", "surface_specs", "bind_surface", "worst_text"]

_SURFACE = {"surface_point": 3, "normal": 3, "t1": 3, "t2": 3, "half_extent": 2, "mu": 1, "margin": 1}


def worst_text(worst, limit: int | None = None) -> str:
    """'name (violation), ...' of a solve's worst-violated rows. A box's and the self-collision
    rows are squared distances (d^2 - r^2 >= 0): their violations get their unit, m^2, so that
    6.25e-4 (a corner with 2.5 cm of clearance at distance 0, e.g. stuck inside the box) is not
    read as 0.6 mm; every other row is in the unit of its own quantity (m, N, N m, rad)."""
    def unit(label: str) -> str:
        squared = label.startswith("self_collision") or (label.startswith("collision.")
                                                        and not label.startswith("collision.floor"))
        return " m^2" if squared else ""
    rows = list(worst)[:limit] if limit else list(worst)
    return ", ".join(f"{k} ({v:.2e}{unit(k)})" for k, v in rows)


def surface_specs(site: str) -> dict[str, ParameterSpec]:
    """The shared parameters of the surface a contact site is on, by short name."""
    docs = {"surface_point": "a point of the surface plane [m]", "normal": "outward unit normal",
            "t1": "first tangent axis", "t2": "second tangent axis", "half_extent": "half-sizes along t1, t2 [m]",
            "mu": "friction coefficient", "margin": "force points kept this far inside the bounds [m]"}
    return {k: ParameterSpec(f"contact.{site}.{k}", n, doc=docs[k]) for k, n in _SURFACE.items()}


def bind_surface(inputs: StageInputs, site: str, keys) -> dict:
    """Values of ``contact.<site>.<key>`` for ``keys`` from the surface the site is on."""
    s = inputs.surfaces[inputs.contact(site).surface]
    values = {"surface_point": s.point, "normal": s.normal, "t1": s.t1, "t2": s.t2,
              "half_extent": np.minimum(s.half_extent, 1e3), "mu": s.friction * (1.0 - inputs.friction_margin),
              "margin": inputs.margin}
    return {f"contact.{site}.{k}": values[k] for k in keys}


class _SurfaceTerm(ConstraintTerm):
    """A contact term that uses some of its surface's parameters (``uses``)."""

    uses: tuple[str, ...] = ()
    suffix: str = ""

    def __init__(self, site):
        self.site = site  # a ContactSite
        self.name = f"contact.{site.name}.{self.suffix}"
        self.surface = {k: v for k, v in surface_specs(site.name).items() if k in self.uses}

    def parameters(self) -> list[ParameterSpec]:
        return list(self.surface.values())

    def bind(self, inputs: StageInputs) -> dict:
        return bind_surface(inputs, self.site.name, self.uses)

    def s(self, knot, key):
        return knot.param(self.surface[key])


class QuaternionNorm(ConstraintTerm):
    """|q_quat|^2 = 1 (the floating base's orientation is a unit quaternion)."""

    name = "quaternion_norm"

    def constraint(self, knot):
        return ca.sumsqr(knot.q[3:7]), 1.0, 1.0

    def reference(self, nk):
        return [nk.q[3:7] @ nk.q[3:7]]


class OnSurface(_SurfaceTerm):
    """n . (p - p0) = 0: the contact frame on the surface plane [m]."""

    uses, suffix = ("surface_point", "normal"), "on_surface"

    def constraint(self, knot):
        pc = knot.position(self.site.frame)
        return ca.dot(self.s(knot, "normal"), pc - self.s(knot, "surface_point")), 0.0, 0.0

    def reference(self, nk):
        s = nk.surface(self.site.name)
        return [s.normal @ (nk.pos(self.site.frame) - s.point)]


class Held(_SurfaceTerm):
    """The transition constraint: a contact kept from the previous stage stays where it was,
    within ``hold_tol`` [m] along each tangent (the normal direction is ``on_surface``).
    Inequalities, so two held contacts of one chain do not stack dependent equalities (the
    paper's eq. 4 rank loss)."""

    uses, suffix = ("t1", "t2"), "held"

    def __init__(self, site):
        super().__init__(site)
        self.previous = ParameterSpec(f"contact.{site.name}.previous_position", 3, doc="where the contact was [m]")
        self.tol = ParameterSpec(f"contact.{site.name}.hold_tol", 1, (5e-4,), "hold tolerance [m]")

    def parameters(self):
        return super().parameters() + [self.previous, self.tol]

    def bind(self, inputs):
        return {**super().bind(inputs), self.previous.name: inputs.held[self.site.name][0]}

    def constraint(self, knot):
        t1, t2, tol = self.s(knot, "t1"), self.s(knot, "t2"), knot.param(self.tol)
        d = knot.position(self.site.frame) - knot.param(self.previous)
        return (ca.vertcat(ca.dot(t1, d) - tol, ca.dot(t2, d) - tol, ca.dot(t1, d) + tol, ca.dot(t2, d) + tol),
                [-np.inf, -np.inf, 0.0, 0.0], [0.0, 0.0, np.inf, np.inf])

    def reference(self, nk):
        s, (prev, _) = nk.surface(self.site.name), nk.inputs.held[self.site.name]
        d, tol = nk.pos(self.site.frame) - prev, self.tol.default[0]
        return [s.t1 @ d - tol, s.t2 @ d - tol, s.t1 @ d + tol, s.t2 @ d + tol]


class HeldYaw(Held):
    """A held surface contact keeps its yaw: the frame's x-axis in the surface plane (both
    components, since one alone leaves the mirror yaw free) within ``hold_tol``."""

    suffix = "held_yaw"

    def __init__(self, site):
        super().__init__(site)
        self.previous = ParameterSpec(f"contact.{site.name}.previous_x_axis", 2,
                                      doc="the frame's x-axis in (t1, t2) before")

    def bind(self, inputs):
        return {**bind_surface(inputs, self.site.name, self.uses), self.previous.name: inputs.held[self.site.name][1]}

    def constraint(self, knot):
        t1, t2, tol = self.s(knot, "t1"), self.s(knot, "t2"), knot.param(self.tol)
        R = knot.rotation(self.site.frame)
        x_axis = ca.vertcat(ca.dot(R[:, 0], t1), ca.dot(R[:, 0], t2))
        prev = knot.param(self.previous)
        return (ca.vertcat(x_axis - prev - tol, x_axis - prev + tol),
                [-np.inf, -np.inf, 0.0, 0.0], [0.0, 0.0, np.inf, np.inf])

    def reference(self, nk):
        s, (_, prev) = nk.surface(self.site.name), nk.inputs.held[self.site.name]
        R, tol = nk.rot(self.site.frame), self.tol.default[0]
        x_axis = np.array([R[:, 0] @ s.t1, R[:, 0] @ s.t2])
        return np.concatenate([x_axis - prev - tol, x_axis - prev + tol])


class Coincident(Held):
    """A contact stays where it is at another knot of the same problem (``anchor``): within
    ``hold_tol`` [m] along each tangent of that knot's contact frame position (the normal direction
    is ``on_surface``), and for a surface contact with that knot's yaw (the x-axis orthogonal to the
    anchor's y-axis, within ``hold_tol``). The stance's look-ahead knot keeps every contact where the
    stance puts it (:func:`toolbox.nlp.stage.unload_terms`)."""

    suffix = "coincident"

    def __init__(self, site, anchor):
        super().__init__(site)
        self.anchor = anchor

    def parameters(self):
        return [p for p in super().parameters() if p is not self.previous]

    def bind(self, inputs):
        return bind_surface(inputs, self.site.name, self.uses)

    def constraint(self, knot):
        t1, t2, tol = self.s(knot, "t1"), self.s(knot, "t2"), knot.param(self.tol)
        frame = self.site.frame
        d = knot.position(frame) - self.anchor.position(frame)
        rows = [ca.dot(t1, d), ca.dot(t2, d)]
        if self.site.kind == "surface":
            rows.append(ca.dot(knot.rotation(frame)[:, 0], self.anchor.rotation(frame)[:, 1]))
        g = ca.vertcat(*rows)
        return ca.vertcat(g - tol, g + tol), [-np.inf] * len(rows) + [0.0] * len(rows), [0.0] * len(rows) + [np.inf] * len(rows)

    def reference(self, nk):
        """Needs ``nk.anchor``, the stance knot's NumericKnot."""
        s, frame, tol = nk.surface(self.site.name), self.site.frame, self.tol.default[0]
        d = nk.pos(frame) - nk.anchor.pos(frame)
        rows = [s.t1 @ d, s.t2 @ d]
        if self.site.kind == "surface":
            rows.append(nk.rot(frame)[:, 0] @ nk.anchor.rot(frame)[:, 1])
        return np.concatenate([np.array(rows) - tol, np.array(rows) + tol])


class Lifted(ConstraintTerm):
    """A contact the stance before had and this stance breaks stays clear of its old surface: every
    force point of the site ``lift_clearance`` [m] or more above that surface's plane (a limb left
    just above the floor touches it again under the slightest tracking error)."""

    doc = "n . (p - p0) >= lift_clearance for the force points of a site no longer in contact"

    label = "lifted.<site>"

    def __init__(self, site, surface: str):
        self.site, self.surface = site, surface
        self.name = f"lifted.{site.name}"
        self.point = ParameterSpec(f"lifted.{site.name}.surface_point", 3, doc="a point of the old surface [m]")
        self.normal = ParameterSpec(f"lifted.{site.name}.normal", 3, doc="the old surface's normal")
        self.h = ParameterSpec("lift_clearance", 1, doc="clearance above the old surface [m]")

    def parameters(self):
        return [self.point, self.normal, self.h]

    def bind(self, inputs):
        s = inputs.surfaces[self.surface]
        return {self.point.name: s.point, self.normal.name: s.normal, self.h.name: inputs.lift_clearance}

    def constraint(self, knot):
        n, p0, h = knot.param(self.normal), knot.param(self.point), knot.param(self.h)
        frames = list(self.site.force_frames) or [self.site.frame]
        g = ca.vertcat(*[ca.dot(n, knot.position(f) - p0) - h for f in frames])
        return g, 0.0, np.inf, frames

    def reference(self, nk):
        s = nk.inputs.surfaces[self.surface]
        frames = list(self.site.force_frames) or [self.site.frame]
        return [s.normal @ (nk.pos(f) - s.point) - nk.inputs.lift_clearance for f in frames]


class Flat(_SurfaceTerm):
    """A surface contact lies flat: its frame's z-axis has no tangent component."""

    uses, suffix = ("t1", "t2"), "flat"

    def constraint(self, knot):
        R = knot.rotation(self.site.frame)
        return ca.vertcat(ca.dot(R[:, 2], self.s(knot, "t1")), ca.dot(R[:, 2], self.s(knot, "t2"))), 0.0, 0.0

    def reference(self, nk):
        s, R = nk.surface(self.site.name), nk.rot(self.site.frame)
        return [R[:, 2] @ s.t1, R[:, 2] @ s.t2]


class Upright(_SurfaceTerm):
    """... and faces the surface (z-axis . n >= 0.5, not the mirror solution)."""

    uses, suffix = ("normal",), "upright"

    def constraint(self, knot):
        return ca.dot(knot.rotation(self.site.frame)[:, 2], self.s(knot, "normal")), 0.5, np.inf

    def reference(self, nk):
        return [nk.rot(self.site.frame)[:, 2] @ nk.surface(self.site.name).normal]


class InsideSurface(_SurfaceTerm):
    """Every force point of the contact within the surface's bounds less ``margin``: each
    tangent coordinate over (half extent - margin) in [-1, 1]."""

    uses, suffix = ("surface_point", "t1", "t2", "half_extent", "margin"), "inside"

    def constraint(self, knot):
        sp, t1, t2 = self.s(knot, "surface_point"), self.s(knot, "t1"), self.s(knot, "t2")
        half, margin = self.s(knot, "half_extent"), self.s(knot, "margin")
        rows = []
        for frame in self.site.force_frames:
            d = knot.position(frame) - sp
            rows += [ca.dot(t1, d) / (half[0] - margin), ca.dot(t2, d) / (half[1] - margin)]
        return ca.vertcat(*rows), -1.0, 1.0

    def reference(self, nk):
        s = nk.surface(self.site.name)
        h = np.minimum(s.half_extent, 1e3) - nk.inputs.margin
        return np.concatenate([[s.t1 @ (nk.pos(f) - s.point) / h[0], s.t2 @ (nk.pos(f) - s.point) / h[1]]
                               for f in self.site.force_frames])


class FrictionCone(_SurfaceTerm):
    """Each force of the contact inside the inner friction pyramid of mu: n . f >= 0 and
    |t_i . f| <= mu / sqrt(2) n . f, where mu is the surface's friction less the planner's
    friction margin ((1 - friction_margin) mu, so |f_t| <= (1 - friction_margin) mu n . f); rows
    divided by the robot's weight."""

    uses = ("normal", "t1", "t2", "mu")

    label = "friction.<site>"

    def __init__(self, site):
        super().__init__(site)
        self.name = f"friction.{site.name}"

    def constraint(self, knot):
        n, t1, t2 = self.s(knot, "normal"), self.s(knot, "t1"), self.s(knot, "t2")
        m = self.s(knot, "mu") / np.sqrt(2.0)
        rows = []
        for frame in self.site.force_frames:
            f = knot.force(self.site.name, frame)
            fn, f1, f2 = ca.dot(n, f), ca.dot(t1, f), ca.dot(t2, f)
            rows += [fn, m * fn - f1, m * fn + f1, m * fn - f2, m * fn + f2]
        return ca.vertcat(*rows) / knot.weight, 0.0, np.inf

    def reference(self, nk):
        s = nk.surface(self.site.name)
        m = s.friction * (1.0 - nk.inputs.friction_margin) / np.sqrt(2.0)
        rows = []
        for f in self.site.force_frames:
            v = nk.force(self.site.name, f)
            fn, f1, f2 = s.normal @ v, s.t1 @ v, s.t2 @ v
            rows += [fn, m * fn - f1, m * fn + f1, m * fn - f2, m * fn + f2]
        return np.array(rows) / nk.weight


class Grip(ConstraintTerm):
    """A hand that grasps its surface (a rail or rung: ``StageStructure.grasps``): each of its force
    points carries a force of any direction, pulling included, of at most ``contact.<site>.grip``
    [N] = (1 - friction_margin) grip_force / (number of points), the site's ``grip_force`` of
    robot.yaml with the planner's friction margin kept as for a pressing contact:
    grip^2 - |f_i|^2 >= 0, divided by the robot's weight squared. The friction cone, the least
    load and the centre-of-pressure margin do not apply to a grasp."""

    label = "contact.<site>.grip"

    def __init__(self, site):
        if site.grip_force is None:
            raise ValueError(f"contact site '{site.name}' has no grip_force: it cannot grasp")
        self.site = site
        self.name = f"contact.{site.name}.grip"
        self.grip = ParameterSpec(self.name, 1, doc="largest force per force point of a grasp [N]")

    def parameters(self):
        return [self.grip]

    def per_point(self, inputs: StageInputs) -> float:
        """The bound [N] on each force point's magnitude."""
        return self.site.grip_force * (1.0 - inputs.friction_margin) / len(self.site.force_frames)

    def bind(self, inputs):
        return {self.grip.name: self.per_point(inputs)}

    def constraint(self, knot):
        g = knot.param(self.grip)
        rows = [g ** 2 - ca.sumsqr(knot.force(self.site.name, f)) for f in self.site.force_frames]
        return ca.vertcat(*rows) / knot.weight ** 2, 0.0, np.inf

    def reference(self, nk):
        g = self.per_point(nk.inputs)
        return np.array([g ** 2 - float(nk.force(self.site.name, f) @ nk.force(self.site.name, f))
                         for f in self.site.force_frames]) / nk.weight ** 2


class MinLoad(ConstraintTerm):
    """A held contact carries at least ``contact.<site>.min_load`` [N] along its surface normal (the
    sum over its force points): the support stays a polygon, not a line through the contacts that
    happen to carry the weight, so a perturbation is met by shifting load rather than by tipping
    about that line. 0 for a contact being loaded or unloaded (StageInputs.min_load_exempt, per
    knot: a motion segment's contact being placed is exempt up to its last knot, so that the next
    segment starts from a load the bound allows); rows divided by the robot's weight."""

    label = "contact.<site>.min_load"

    def __init__(self, site):
        self.site = site
        self.name = f"contact.{site.name}.min_load"
        self.load = ParameterSpec(f"contact.{site.name}.min_load", 1, (0.0,), doc="least normal load [N]", per_knot=True)
        self.normal = surface_specs(site.name)["normal"]

    def parameters(self):
        return [self.load, self.normal]

    def bind(self, inputs):
        value = 0.0 if self.site.name in inputs.min_load_exempt else inputs.min_load
        return {self.load.name: value, **bind_surface(inputs, self.site.name, ["normal"])}

    def constraint(self, knot):
        n = knot.param(self.normal)
        fn = sum(ca.dot(n, knot.force(self.site.name, f)) for f in self.site.force_frames)
        return (fn - knot.param(self.load)) / knot.weight, 0.0, np.inf

    def reference(self, nk):
        s = nk.surface(self.site.name)
        fn = sum(s.normal @ nk.force(self.site.name, f) for f in self.site.force_frames)
        exempt = self.site.name in nk.inputs.min_load_exempt
        return np.array([fn - (0.0 if exempt else nk.inputs.min_load)]) / nk.weight


class CopMargin(ConstraintTerm):
    """A robustness margin for a surface contact: its centre of pressure (the normal forces'
    weighted mean of the corner positions, in the contact frame) at least ``stability_margin``
    [m] inside the corners' rectangle, along both of the frame's tangent axes. Linear in the
    forces: sum_i fn_i (u_i - u_min - d) >= 0 and sum_i fn_i (u_max - d - u_i) >= 0 (same for v),
    divided by the weight; an unloaded contact satisfies it. The margin is capped at 45 % of the
    rectangle's half-size on each axis (so a small palm keeps a non-empty polygon)."""

    label = "contact.<site>.cop_margin"

    def __init__(self, site, corners_uv: np.ndarray):
        self.site = site
        self.name = f"contact.{site.name}.cop_margin"
        self.uv = np.asarray(corners_uv, float)  # (n, 2) corner coordinates in the contact frame [m]
        self.lo, self.hi = self.uv.min(axis=0), self.uv.max(axis=0)
        self.margin = ParameterSpec("stability_margin", 1, doc="centre of pressure kept this far inside [m]")
        self.normal = surface_specs(site.name)["normal"]

    def parameters(self):
        return [self.margin, self.normal]

    def bind(self, inputs):
        return {"stability_margin": inputs.stability_margin, **bind_surface(inputs, self.site.name, ["normal"])}

    def constraint(self, knot):
        n = knot.param(self.normal)
        d = knot.param(self.margin)
        cap = 0.45 * (self.hi - self.lo)
        du, dv = ca.fmin(d, cap[0]), ca.fmin(d, cap[1])
        rows = [ca.SX(0)] * 4
        for frame, (u, v) in zip(self.site.force_frames, self.uv):
            fn = ca.dot(n, knot.force(self.site.name, frame))
            rows[0] += fn * (u - self.lo[0] - du)
            rows[1] += fn * (self.hi[0] - du - u)
            rows[2] += fn * (v - self.lo[1] - dv)
            rows[3] += fn * (self.hi[1] - dv - v)
        return ca.vertcat(*rows) / knot.weight, 0.0, np.inf

    def reference(self, nk):
        """The corners re-measured in the contact frame with Pinocchio (not the stored ``uv``)."""
        s, M = nk.surface(self.site.name), nk.placement(self.site.frame)
        uv = np.array([M.actInv(nk.placement(f)).translation[:2] for f in self.site.force_frames])
        fn = np.array([s.normal @ nk.force(self.site.name, f) for f in self.site.force_frames])
        lo, hi = uv.min(axis=0), uv.max(axis=0)
        m = np.minimum(nk.inputs.stability_margin, 0.45 * (hi - lo))
        return np.array([fn @ (uv[:, 0] - lo[0] - m[0]), fn @ (hi[0] - m[0] - uv[:, 0]),
                         fn @ (uv[:, 1] - lo[1] - m[1]), fn @ (hi[1] - m[1] - uv[:, 1])]) / nk.weight


class StaticEquilibrium(ConstraintTerm):
    """The floating-base rows of tau = g(q) - sum_k J_k^T f_k vanish (force and moment balance of
    the whole robot), divided by the weight M g."""

    name = "static_equilibrium"

    def constraint(self, knot):
        return knot.tau[:6] / knot.weight, 0.0, 0.0

    def reference(self, nk):
        return nk.tau[:6] / nk.weight


class TorqueLimits(ConstraintTerm):
    """|tau_j| <= (1 - torque_margin) tau_max_j [N m] for every actuated joint: the effective
    limits less the planner's torque margin (the share kept for the controller's corrections)."""

    name = "torque_limits"

    def __init__(self, joint_names):
        self.joint_names = list(joint_names)
        self.tau_max = ParameterSpec("tau_max", len(self.joint_names), doc="torque limit per joint [N m]")

    def parameters(self):
        return [self.tau_max]

    def bind(self, inputs):
        return {"tau_max": [inputs.torque_limits[j] * (1.0 - inputs.torque_margin) for j in self.joint_names]}

    def constraint(self, knot):
        return knot.tau[6:] / knot.param(self.tau_max), -1.0, 1.0

    def reference(self, nk):
        inputs = nk.inputs
        limits = np.array([inputs.torque_limits[j] * (1.0 - inputs.torque_margin) for j in self.joint_names])
        return nk.tau[6:] / limits


def _softplus(x, beta):
    """log(1 + exp(beta x)) / beta, written so that large |x| never overflows."""
    bx = beta * x
    return (ca.fmax(bx, 0) + ca.log1p(ca.exp(-ca.fabs(bx)))) / beta


def _smooth_max(a, beta):
    """log(sum exp(beta a_i)) / beta, shifted by the largest a_i so that it never overflows."""
    top = ca.mmax(a)
    return top + ca.log(ca.sum1(ca.exp(beta * (a - top)))) / beta


@dataclass
class CollisionGeometry:
    """The robot's collision primitives and how the collision terms treat them: ``beta`` the
    smoothing of the box distance [1/m], ``clearance`` [m] kept by box corners, ``contact_slack``
    [m] by which spheres of a link in contact with a surface may come closer to it."""

    spheres: list[CollisionSphere]
    boxes: list[CollisionBox]
    beta: float = 300.0
    clearance: float = 0.005
    contact_slack: float = 0.003

    def sphere_label(self, i: int) -> str:
        s = self.spheres[i]
        k = sum(1 for t in self.spheres[:i] if t.link == s.link)
        return f"{s.link}#{k}"

    @staticmethod
    def centre(knot, s: CollisionSphere):
        return knot.position(s.link) + knot.rotation(s.link) @ ca.DM(s.center)


@dataclass
class RowSelection:
    """Which rows a collision term keeps: sphere indices and (box index, corner index) pairs of the
    geometry (a box with edge rows: (box index, index into its edge points)), and for a box with
    edge rows (robot box index, index into that box's own points) pairs (None in a term: all rows). Used by motion
    segments and the planner's postures, which keep the rows near contact and check every row after
    the solve."""

    spheres: set
    corners: set
    edges: set = field(default_factory=set)


def box_point_grid(counts) -> np.ndarray:
    """An environment box's own points for its edge rows, in [-1, 1]^3 (scaled by its half-sizes about its centre): its 8
    corners, then :func:`toolbox.kinematics.collision.edge_grid` of ``counts``."""
    return np.vstack([CORNER_SIGNS, edge_grid(counts)])


def edge_boxes(boxes) -> tuple[tuple[str, tuple[int, int, int]], ...]:
    """(name, the points sampled on its edges: :func:`toolbox.kinematics.collision.edge_counts`)
    of each environment box, for its edge rows (StageStructure.edge_boxes)."""
    from toolbox.kinematics.collision import edge_counts

    return tuple((b.name, edge_counts(b.size)) for b in boxes)


#: the per-knot swing clearance of a moving limb's links [m] (StageInputs.swing_clearance)
SWING_CLEARANCE = ParameterSpec("swing_clearance", 1, (0.0,), "extra clearance of the moving limb's links [m]",
                                per_knot=True)


class _ObstacleCollision(ConstraintTerm):
    """Rows for every selected collision sphere and every selected box corner of a link not in
    contact with the obstacle (``rows``: a RowSelection, None for all). The spheres and corners of
    ``swing_links`` (a motion segment's moving limb) keep the knot's ``swing_clearance`` more."""

    geo: CollisionGeometry
    contact_links: set
    rows: "RowSelection | None"
    swing_links: frozenset = frozenset()

    def _swing_parameters(self):
        return [SWING_CLEARANCE] if self.swing_links else []

    def _extra(self, knot, link):
        return knot.param(SWING_CLEARANCE) if link in self.swing_links else 0.0

    def _bind_swing(self, values: dict, inputs) -> dict:
        if self.swing_links:
            values[SWING_CLEARANCE.name] = inputs.swing_clearance
        return values

    def _box_points(self, bx: CollisionBox):
        """The points of a robot box kept clear: its corners (with edge rows: its edge points)."""
        return bx.corners

    def _rows(self, knot, sphere_row, corner_row):
        geo = self.geo
        g, labels = [], []
        for i, s in enumerate(geo.spheres):
            if self.rows is not None and i not in self.rows.spheres:
                continue
            r = s.radius - (geo.contact_slack if s.link in self.contact_links else 0.0) + self._extra(knot, s.link)
            g.append(sphere_row(geo.centre(knot, s), r))
            labels.append(geo.sphere_label(i))
        for b, bx in enumerate(geo.boxes):
            if bx.link in self.contact_links:
                continue
            R, p = knot.rotation(bx.link), knot.position(bx.link)
            extra = self._extra(knot, bx.link)
            for k, corner in enumerate(self._box_points(bx)):
                if (k >= 8 and self.rows is None) or (self.rows is not None and (b, k) not in self.rows.corners):
                    continue  # an edge point beyond the corners only when a selection keeps it
                g.append(corner_row(p + R @ ca.DM(corner), geo.clearance + extra))
                labels.append(f"{bx.link}.corner{k}")
        return g, labels


class FloorCollision(_ObstacleCollision):
    """Every collision sphere above the floor (by its radius, less ``contact_slack`` for links in
    contact with the floor) and every box corner of a link not on the floor above it by
    ``clearance`` [m]."""

    name = "collision.floor"

    def __init__(self, geometry: CollisionGeometry, contact_links: set[str], rows: RowSelection | None = None,
                 swing_links=frozenset()):
        self.geo, self.contact_links, self.rows = geometry, set(contact_links), rows
        self.swing_links = frozenset(swing_links)
        self.floor_z = ParameterSpec("floor_z", 1, doc="floor height [m]")

    def parameters(self):
        return [self.floor_z] + self._swing_parameters()

    def bind(self, inputs):
        return self._bind_swing({"floor_z": inputs.environment.floor_z}, inputs)

    def constraint(self, knot):
        z0 = knot.param(self.floor_z)
        g, labels = self._rows(knot, lambda c, r: c[2] - z0 - r, lambda c, clear: c[2] - z0 - clear)
        return ca.vertcat(*g), 0.0, np.inf, labels

    def reference(self, nk):
        geo, z0 = self.geo, nk.inputs.environment.floor_z

        def extra(link):
            return nk.inputs.swing_clearance if link in self.swing_links else 0.0
        rows = [nk.sphere_centre(s)[2] - z0 - (s.radius - (geo.contact_slack if s.link in self.contact_links else 0.0))
                - extra(s.link) for i, s in enumerate(geo.spheres) if self.rows is None or i in self.rows.spheres]
        for b, bx in enumerate(geo.boxes):
            if bx.link in self.contact_links:
                continue
            rows += [(nk.pos(bx.link) + nk.rot(bx.link) @ np.asarray(c, float))[2] - z0 - geo.clearance - extra(bx.link)
                     for k, c in enumerate(bx.corners) if self.rows is None or (b, k) in self.rows.corners]
        return rows


class BoxCollision(_ObstacleCollision):
    """Every collision sphere outside a box (a smoothed box distance >= radius, less
    ``contact_slack`` for links in contact with that box), every box corner of a link not in
    contact with it outside by ``clearance`` [m]; with edge rows (a motion segment's, for its
    moving limb: ``planner.edge_rows``) also the robot boxes' edge points, and the box's own corners
    and edge points out of every robot box (``<link><<box>.edge<j>``). Parameters ``box.<name>.center`` and
    ``.half_size`` [m]."""

    label = "collision.<box>"

    def __init__(self, geometry: CollisionGeometry, box: str, contact_links: set[str], rows: RowSelection | None = None,
                 swing_links=frozenset(), push_out: bool = False, edge_counts: tuple[int, int, int] | None = None):
        self.geo, self.box, self.contact_links, self.rows = geometry, box, set(contact_links), rows
        self.swing_links = frozenset(swing_links)
        self.push_out = bool(push_out)
        self.edge_counts = None if edge_counts is None else tuple(int(n) for n in edge_counts)
        self.name = f"collision.{box}"
        self.center = ParameterSpec(f"box.{box}.center", 3, doc="box centre [m]")
        self.half = ParameterSpec(f"box.{box}.half_size", 3, doc="box half-sizes [m]")

    def parameters(self):
        return [self.center, self.half] + self._swing_parameters()

    def bind(self, inputs):
        b = inputs.environment.box(self.box)
        return self._bind_swing({self.center.name: b.center, self.half.name: b.size / 2}, inputs)

    def _distance_sq(self, knot, c):
        a = ca.sqrt((c - knot.param(self.center)) ** 2 + 1e-8) - knot.param(self.half)
        d_sq = ca.sumsqr(_softplus(a, self.geo.beta))
        if self.push_out:
            d_sq = d_sq - _softplus(-_smooth_max(a, self.geo.beta), self.geo.beta) ** 2
        return d_sq

    def _box_points(self, bx: CollisionBox):
        return bx.corners if self.edge_counts is None else bx.edge_points()

    def edge_points(self, knot):
        """The box's own corners and edge points in the world (expressions of its parameters)."""
        return [knot.param(self.center) + knot.param(self.half) * ca.DM(s) for s in box_point_grid(self.edge_counts)]

    def constraint(self, knot):
        """d^2 - r^2 >= 0 per sphere and corner, d the smoothed distance to the box. A point deep
        inside has d ~ 0 with a vanishing gradient (its three softplus terms are ~ exp(beta a)), a
        stationary point of the violation where Ipopt stops, locally infeasible. With ``push_out``
        the row subtracts the squared (smoothed) depth to the nearest face, which is ~0 outside and
        has a gradient towards that face inside; the row is then never larger, so a point it
        accepts the plain row accepts too (the motion planner turns it on for a segment found
        locally infeasible with a link inside a box, ``motion.push_out``).

        With edge rows (``edge_counts``: the points on each of its edges) the box is kept clear of
        points along the robot boxes' edges, and its own corners and edge points are kept outside
        every robot box of a link not in contact with it by ``clearance`` (the smoothed distance in
        that box's frame), so that neither box's edge passes through the other (a board or a
        table's edge between a sole's corners). Which of these rows a segment keeps is its
        selection's (``rows``; the motion keeps them for its moving limb's boxes): without a
        selection (``rows`` None: every plain row) there are none, so a structure built without
        one (``Planner.structure`` alone) is an NLP of the usual size."""
        g, labels = self._rows(knot, lambda c, r: self._distance_sq(knot, c) - r ** 2,
                               lambda c, clear: self._distance_sq(knot, c) - clear ** 2)
        if self.edge_counts is not None:
            g2, labels2 = self._edge_rows(knot)
            g, labels = g + g2, labels + labels2
        return ca.vertcat(*g), 0.0, np.inf, labels

    def _edge_rows(self, knot):
        geo, g, labels = self.geo, [], []
        points = None
        for b, bx in enumerate(geo.boxes):
            if bx.link in self.contact_links:
                continue
            wanted = [j for j in range(len(box_point_grid(self.edge_counts)))
                      if self.rows is not None and (b, j) in self.rows.edges]
            if not wanted:
                continue
            points = points if points is not None else self.edge_points(knot)
            centre, axes, half = box_frame(bx.corners)
            R, p = knot.rotation(bx.link), knot.position(bx.link)
            clear = geo.clearance + self._extra(knot, bx.link)
            for j in wanted:
                local = ca.DM(axes.T) @ (R.T @ (points[j] - p) - ca.DM(centre))
                a = ca.sqrt(local ** 2 + 1e-8) - ca.DM(half)
                d_sq = ca.sumsqr(_softplus(a, geo.beta))
                if self.push_out:
                    d_sq = d_sq - _softplus(-_smooth_max(a, geo.beta), geo.beta) ** 2
                g.append(d_sq - clear ** 2)
                labels.append(f"{bx.link}<{self.box}.edge{j}")
        return g, labels

    def reference(self, nk):
        """None: the smoothed box distance has no closed form independent of the expression; its sign
        is checked against the true distance (tests/test_terms.py)."""
        return None


class SelfCollision(ConstraintTerm):
    """Spheres of different limbs apart (|c_a - c_b|^2 >= (r_a + r_b)^2 [m^2]): every pair of
    spheres on two different chains whose group is leg or arm."""

    name = "self_collision"

    def __init__(self, geometry: CollisionGeometry, limbs: set[str], pairs: set | None = None):
        self.geo = geometry
        sp = geometry.spheres
        self.pairs = [(i, j) for i in range(len(sp)) for j in range(i + 1, len(sp))
                      if sp[i].limb != sp[j].limb and sp[i].limb in limbs and sp[j].limb in limbs
                      and (pairs is None or (i, j) in pairs)]

    def constraint(self, knot):
        geo = self.geo
        g, labels = [], []
        for i, j in self.pairs:
            a, b = geo.spheres[i], geo.spheres[j]
            g.append(ca.sumsqr(geo.centre(knot, a) - geo.centre(knot, b)) - (a.radius + b.radius) ** 2)
            labels.append(f"{geo.sphere_label(i)}~{geo.sphere_label(j)}")
        return ca.vertcat(*g), 0.0, np.inf, labels

    def reference(self, nk):
        sp = self.geo.spheres
        return [np.sum((nk.sphere_centre(sp[i]) - nk.sphere_centre(sp[j])) ** 2) - (sp[i].radius + sp[j].radius) ** 2
                for i, j in self.pairs]


class Priority(ConstraintTerm):
    """The second pass of the lexicographic (hard) priorities: the higher group's tracking cost
    stays at its first-pass optimum (``priority.bound``); inactive (bound 1e9, no group selected)
    otherwise."""

    name = "priority"

    def __init__(self, legs, arms):
        self.tracking = {"legs": legs, "arms": arms}
        self.select = {g: ParameterSpec(f"priority.select_{g}", 1, doc=f"1 to bound the {g}' tracking")
                       for g in ("legs", "arms")}
        self.bound = ParameterSpec("priority.bound", 1, doc="bound on the selected group's tracking [m^2]")

    def parameters(self):
        return list(self.select.values()) + [self.bound]

    def bind(self, inputs):
        pr = inputs.priority
        out = {spec.name: float(pr is not None and pr["group"] == g) for g, spec in self.select.items()}
        out[self.bound.name] = pr["bound"] if pr is not None else 1e9
        return out

    def constraint(self, knot):
        expr = sum((knot.param(self.select[g]) * knot.cached(t.name, lambda t=t: t.expression(knot))
                    for g, t in self.tracking.items()), ca.SX(0))
        return expr - knot.param(self.bound), -np.inf, 0.0

    def reference(self, nk):
        pr = nk.inputs.priority
        value = sum(float(pr is not None and pr["group"] == g) * t.reference(nk)[0] for g, t in self.tracking.items())
        return [value - (pr["bound"] if pr is not None else 1e9)]


