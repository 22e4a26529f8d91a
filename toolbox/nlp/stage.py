"""The whole-body stage NLP: one statically stable posture for a set of contacts, assembled from
the term classes of :mod:`toolbox.nlp.constraints` and :mod:`toolbox.nlp.costs` by
:func:`stage_terms` (the list of terms of a structure).

Decision variables: q (Pinocchio layout, see docs/kinematics.md) and the contact forces, scaled
by the robot's weight (f = M g f~), three per force point (corner points of soles and palms,
the contact point of knees and elbows).

Constraints (names as reported after a solve):

- ``quaternion_norm``: |q_quat|^2 = 1.
- ``contact.<site>.on_surface``: n . (p - p0) = 0 for the contact frame; ``.flat``: the contact
  frame's z-axis along the surface normal (surface contacts); ``.inside``: every force point
  within the surface bounds less a margin; ``.held``: a contact kept from the previous stage stays
  where it was (position, and yaw for a surface contact): the transition constraint.
- ``friction.<site>``: each force inside the inner friction pyramid of mu (n . f >= 0,
  |t_i . f| <= mu/sqrt(2) n . f).
- ``static_equilibrium``: the floating-base rows of tau = g(q) - sum_k J_k^T f_k vanish (force and
  moment balance of the whole robot), divided by M g.
- ``torque_limits``: |tau_j| <= tau_max_j for every actuated joint.
- ``collision.<box>`` / ``collision.floor``: every collision sphere outside every box (a smoothed
  box distance >= radius) and above the floor; box corners of links not in contact with that
  surface outside it by ``clearance`` (5 mm); spheres of a link in contact with a surface may
  come ``contact_slack`` (``planner.contact_slack``, 5 mm) closer to it, so they do not duplicate the
  contact constraints.
- ``self_collision``: spheres of different limbs (legs vs legs, arms vs arms, arms vs legs) apart.

Costs (weights are parameters):

- ``stability`` (the paper's cost): || sum_j (s_j - c_j)_xy ||^2, s_j the support-mass frame
  above contact j (hip over foot/knee, shoulder over hand/elbow), c_j the contact frame; the
  square of the paper's norm (same minimisers, smooth). Reported as the norm.
- ``tracking_legs`` / ``tracking_arms``: sum_j w_j || c_j - r_j ||^2 over the legs' / arms'
  contacts not held, r_j the demonstrated reference, w_j = 1 / 0.1 by precedence within a chain;
  each group weighted by its phase priority (toolbox.nlp.priorities).
- ``priority`` (constraint): in the second pass of the lexicographic mode, the higher group's
  tracking stays at its first-pass optimum.
- ``posture``: || q_joints - q_ref_joints ||^2; ``force``: || f~ ||^2.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import casadi as ca
import numpy as np

from toolbox.kinematics.collision import collision_model
from toolbox.errors import ToolboxError
from toolbox.nlp import constraints as C
from toolbox.nlp import costs
from toolbox.nlp.knot import Knot
from toolbox.nlp.problem import StageProblem
from toolbox.nlp.term import StageInputs, Term

__all__ = ["StageStructure", "rows_key", "rows_selection", "rows_count", "BuiltStage", "StageBuilder", "stage_terms", "constraint_terms", "stage_frames", "contact_links", "unload_terms", "UNLOAD",
           "corner_coordinates", "bind_terms", "knot_terms"]


RowsKey = tuple  # (("floor", spheres, corners), (<box>, spheres, corners), ..., ("self", pairs)), sorted


def rows_key(selection: dict | None) -> RowsKey | None:
    """The hashable, canonical form of a collision-row selection ({"floor" | box: RowSelection,
    "self": set of sphere pairs}, as :class:`toolbox.nlp.rows.CollisionRows` gives it)."""
    if selection is None:
        return None
    out = []
    for body in sorted(selection):
        sel = selection[body]
        if body == "self":
            out.append(("self", tuple(sorted((int(i), int(j)) for i, j in sel))))
        else:
            out.append((body, tuple(sorted(int(i) for i in sel.spheres)),
                        tuple(sorted((int(b), int(k)) for b, k in sel.corners))))
    return tuple(out)


def rows_selection(key: RowsKey | None) -> dict | None:
    """The selection of a :func:`rows_key` (the inverse)."""
    if key is None:
        return None
    out: dict = {}
    for item in key:
        if item[0] == "self":
            out["self"] = set(item[1])
        else:
            out[item[0]] = C.RowSelection(set(item[1]), set(item[2]))
    return out


def rows_count(key: RowsKey | None) -> int | None:
    """Collision rows a selection keeps (None: all)."""
    if key is None:
        return None
    return sum(len(item[1]) if item[0] == "self" else len(item[1]) + len(item[2]) for item in key)


@dataclass(frozen=True)
class StageStructure:
    """What decides the NLP's graph: the contacts (site, held), the surface each is on, the boxes,
    which term groups are on, and the collision rows kept (``rows``: a :func:`rows_key`; None keeps
    every row; the planner keeps those near contact and checks all of them after the solve).

    Surface geometry, references, previous positions, weights and limits are parameters."""

    contacts: tuple[tuple[str, bool], ...]  # (site, held)
    surfaces: tuple[str, ...]               # surface name of each contact (decides which box it sits on)
    boxes: tuple[str, ...]
    self_collision: bool = True
    collision: bool = True
    statics: bool = True   # False: kinematics only (no forces, equilibrium, friction, torques)
    cop_margin: bool = False  # the centre-of-pressure margin term on surface contacts
    rows: RowsKey | None = None  # collision rows kept (None: all)
    unload: tuple[str, ...] = ()  # look-ahead: a second knot with these contacts unloaded in place
    lifted: tuple[tuple[str, str], ...] = ()  # (site, surface) broken since the stance before: kept clear
    pads: bool = False  # a point contact on a collision sphere (a knee) touches with the sphere's lowest point

    def to_dict(self) -> dict:
        d = asdict(self)
        d["contacts"] = [[s, bool(h)] for s, h in self.contacts]
        d["surfaces"], d["boxes"] = list(self.surfaces), list(self.boxes)
        d["unload"] = list(self.unload)
        d["lifted"] = [list(x) for x in self.lifted]
        d["rows"] = None if self.rows is None else {
            item[0]: ([list(p) for p in item[1]] if item[0] == "self"
                      else {"spheres": list(item[1]), "corners": [list(c) for c in item[2]]})
            for item in self.rows}
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "StageStructure":
        try:
            rows = d.get("rows")
            if rows is not None:
                sel = {body: ({tuple(p) for p in v} if body == "self"
                              else C.RowSelection(set(v["spheres"]), {tuple(c) for c in v["corners"]}))
                       for body, v in rows.items()}
                rows = rows_key(sel)
            return cls(tuple((str(s), bool(h)) for s, h in d["contacts"]), tuple(d["surfaces"]), tuple(d["boxes"]),
                       bool(d["self_collision"]), bool(d["collision"]), bool(d["statics"]), bool(d.get("cop_margin", False)),
                       rows, tuple(str(u) for u in d.get("unload", ())),
                       tuple((str(a), str(b)) for a, b in d.get("lifted", ())), bool(d.get("pads", False)))
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise ToolboxError(f"stage structure: expected contacts, surfaces, boxes, self_collision, collision, "
                               f"statics, cop_margin, rows, unload, lifted, pads; got {d!r} ({exc})") from None

    def relaxed(self) -> "StageStructure":
        """The same stage without (self-)collision terms."""
        return StageStructure(self.contacts, self.surfaces, self.boxes, False, False, self.statics, self.cop_margin,
                              unload=self.unload, lifted=self.lifted, pads=self.pads)

    def unloaded(self) -> "StageStructure":
        """The look-ahead knot's structure: the contacts that keep a load (none held to a
        parameter; they are held to the stance knot instead), no look-ahead of its own."""
        from dataclasses import replace

        keep = [(i, (s, False)) for i, (s, _) in enumerate(self.contacts) if s not in self.unload]
        return replace(self, contacts=tuple(c for _, c in keep), surfaces=tuple(self.surfaces[i] for i, _ in keep),
                       unload=())

    def with_rows(self, selection: dict | None) -> "StageStructure":
        """The same stage keeping only the collision rows of ``selection`` (None: all)."""
        from dataclasses import replace

        return replace(self, rows=rows_key(selection))

    def row_selection(self) -> dict | None:
        """The collision rows kept, as {"floor" | box: RowSelection, "self": pairs} (None: all)."""
        return rows_selection(self.rows)


@dataclass
class BuiltStage:
    problem: StageProblem
    structure: StageStructure
    terms: list[Term] = field(default_factory=list)
    force_points: list[tuple[str, str]] = field(default_factory=list)  # (site, frame)
    force_scale: float = 1.0  # [N] per unit of the force variables (the robot's weight)
    functions: dict = field(default_factory=dict)

    unload_terms: list[Term] = field(default_factory=list)  # the look-ahead knot's (structure.unload)
    unload_points: list[tuple[str, str]] = field(default_factory=list)

    def bind(self, inputs: StageInputs) -> np.ndarray:
        """The parameter vector from the stage's inputs: every term binds its own parameters; a
        required one left unbound raises (naming it)."""
        values = bind_terms(self.terms, inputs)
        if self.unload_terms:
            values.update(bind_terms(self.unload_terms, inputs, UNLOAD))
        return self.problem.pack_parameters(values)

    def term_names(self) -> list[str]:
        return [t.name for t in self.terms]


def bind_terms(terms, inputs: StageInputs, suffix: str = "", per_knot: set | None = None) -> dict:
    """{parameter name: value} from every term's ``bind``; two terms binding one shared parameter
    to different values is an error (it would mean two views of one surface)."""
    values: dict = {}
    for t in terms:
        specs = {p.name: p for p in t.parameters()}
        for name, v in t.bind(inputs).items():
            full = name + (suffix if specs.get(name) is not None and specs[name].per_knot else "")
            if full in values and not np.array_equal(np.asarray(values[full], float), np.asarray(v, float)):
                raise ToolboxError(f"term '{t.name}' binds parameter '{full}' to {np.asarray(v).tolist()}, "
                                   f"another term to {np.asarray(values[full]).tolist()}")
            values[full] = v
    return values


def corner_coordinates(robot, site) -> np.ndarray:
    """(n, 2) coordinates [m] of a surface site's force points in its contact frame's x-y plane
    (rigid: computed once at the neutral configuration)."""
    import pinocchio as pin

    d = robot.model.createData()
    pin.framesForwardKinematics(robot.model, d, pin.neutral(robot.model))
    M = d.oMf[robot.frame_id(site.frame)]
    return np.array([M.actInv(d.oMf[robot.frame_id(p)]).translation[:2] for p in site.force_frames])


def stage_frames(robot, geometry: C.CollisionGeometry, sites) -> list[str]:
    """Every frame whose placement the terms of a stage use."""
    return sorted({s.frame for s in sites} | {f for s in sites for f in s.force_frames} | {s.support_mass for s in sites}
                  | {c.link for c in geometry.spheres} | {b.link for b in geometry.boxes})


def contact_links(robot, st: StageStructure) -> dict[str, set[str]]:
    """Surface body (floor or box name) -> links in contact with it: each contact's link and the
    links it hangs from through fixed joints."""
    out: dict[str, set[str]] = {}
    for (site_name, _), surf in zip(st.contacts, st.surfaces):
        link = robot.link_of_frame(robot.contact_site(site_name).frame)
        out.setdefault(surf.split(".")[0], set()).update(robot.fixed_ancestors(link))
    return out


def constraint_terms(robot, st: StageStructure, geometry: C.CollisionGeometry,
                     extra_contact_links: dict[str, set[str]] | None = None, rows: dict | None = None) -> list[Term]:
    """The constraint terms of one knot with structure ``st``, in the order they enter the NLP.
    ``extra_contact_links``: surface body -> links that may touch it besides the contacts' own
    (a limb arriving at or leaving a surface in a motion segment); ``rows``: the collision rows
    kept ({"floor" | box: RowSelection, "self": set of sphere pairs}; None: the structure's
    ``rows``, all rows if it has none)."""
    rows = rows if rows is not None else (st.row_selection() or {})
    sites = [robot.contact_site(s) for s, _ in st.contacts]
    terms: list[Term] = [C.QuaternionNorm()]
    for (name, held), site in zip(st.contacts, sites):
        terms.append(C.OnSurface(site))
        if held:
            terms.append(C.Held(site))
            if site.kind == "surface":
                terms.append(C.HeldYaw(site))
        if site.kind == "surface":
            terms += [C.Flat(site), C.Upright(site)]
        terms.append(C.InsideSurface(site))
        if st.statics:
            terms.append(C.FrictionCone(site))
            if site.kind == "surface" and st.cop_margin:
                terms.append(C.CopMargin(site, corner_coordinates(robot, site)))
    links = contact_links(robot, st)
    for body, extra in (extra_contact_links or {}).items():
        links.setdefault(body, set()).update(extra)
    return terms + _body_terms(robot, st, geometry, links, rows)


def _body_terms(robot, st: StageStructure, geometry: C.CollisionGeometry, links: dict, rows: dict) -> list[Term]:
    """The whole-body constraints of a knot: statics (equilibrium, torque limits) and the
    collisions with the floor, the boxes and between limbs (``links``: surface body -> links that
    may touch it)."""
    terms: list[Term] = []
    if st.statics:
        terms += [C.StaticEquilibrium(), C.TorqueLimits(robot.joint_names)]
    if st.collision:
        terms.append(C.FloorCollision(geometry, links.get("floor", set()), rows.get("floor")))
        terms += [C.BoxCollision(geometry, b, links.get(b, set()), rows.get(b)) for b in st.boxes]
    if st.self_collision:
        terms.append(C.SelfCollision(geometry, self_collision_limbs(robot), rows.get("self")))
    return terms


UNLOAD = "@unload"  # the suffix of the look-ahead knot's variables and terms


def unload_terms(robot, st: StageStructure, geometry: C.CollisionGeometry, anchor: Knot) -> list[Term]:
    """The terms of a stance's look-ahead knot (``st.unload`` not empty): every contact of the
    stance where the stance knot ``anchor`` puts it (on its surface, flat, tangent position and yaw
    within the hold tolerance of the anchor's), the contacts of ``st.unload`` without force (the
    limb that breaks contact next can be unloaded in place), the others with friction (and the
    centre-of-pressure margin), static equilibrium, torque limits, collisions; costs: posture and
    force regularisation."""
    rows = st.row_selection() or {}
    terms: list[Term] = [C.QuaternionNorm()]
    for name, _ in st.contacts:
        site = robot.contact_site(name)
        terms += [C.OnSurface(site), C.Coincident(site, anchor)]
        if site.kind == "surface":
            terms += [C.Flat(site), C.Upright(site)]
        if st.statics and name not in st.unload:
            terms.append(C.FrictionCone(site))
            if site.kind == "surface" and st.cop_margin:
                terms.append(C.CopMargin(site, corner_coordinates(robot, site)))
    terms += _body_terms(robot, st, geometry, contact_links(robot, st), rows)
    return terms + [costs.Posture(robot.model.nq), costs.ForceRegularisation()]


def self_collision_limbs(robot) -> set[str]:
    """The chains whose spheres are kept apart: every leg and arm chain."""
    return {c.name for c in robot.chains.values() if c.group in ("leg", "arm")}


def stage_terms(robot, st: StageStructure, geometry: C.CollisionGeometry) -> list[Term]:
    """The terms of a stance with structure ``st``: its constraints (:func:`constraint_terms`),
    then the costs (stability, tracking per group with the priority constraint, posture, force)."""
    sites = [robot.contact_site(s) for s, _ in st.contacts]
    terms = constraint_terms(robot, st, geometry)
    terms += [C.Lifted(robot.contact_site(s), surface) for s, surface in st.lifted]
    free = [site for (_, held), site in zip(st.contacts, sites) if not held]
    legs = costs.Tracking("legs", [s for s in free if robot.group_of_site(s.name) == "leg"])
    arms = costs.Tracking("arms", [s for s in free if robot.group_of_site(s.name) != "leg"])
    terms += [costs.Stability(sites), legs, arms, C.Priority(legs, arms), costs.Posture(robot.model.nq),
              costs.ForceRegularisation()]
    return terms


class StageBuilder:
    """Builds (and caches by structure) stage NLPs for one robot."""

    def __init__(self, robot, kin, smoothing_beta: float = 300.0, clearance: float = 0.005,
                 contact_slack: float = 0.003):
        self.robot, self.kin = robot, kin
        spheres, boxes = collision_model(robot)
        self.geometry = C.CollisionGeometry(spheres, boxes, smoothing_beta, clearance, contact_slack)
        self.weight = robot.total_mass * float(np.linalg.norm(kin.gravity_vector))
        self._cache: dict[StageStructure, BuiltStage] = {}
        self._kin_fn: dict[tuple, ca.Function] = {}
        self.joint_names = robot.joint_names

    @property
    def settings(self) -> dict:
        """The builder's constants (stored with results, so a rebuild uses the same)."""
        g = self.geometry
        return {"smoothing_beta": g.beta, "clearance": g.clearance, "contact_slack": g.contact_slack}

    def get(self, structure: StageStructure) -> BuiltStage:
        if structure not in self._cache:
            self._cache[structure] = self.build(structure)
        return self._cache[structure]

    @property
    def cache_size(self) -> int:
        return len(self._cache)

    def kinematics_function(self, frames: list[str]) -> ca.Function:
        """q -> (position, vec(rotation)) of every frame, potential energy, vec(dq/dv): one
        evaluation for everything a knot needs."""
        key = tuple(frames)
        if key not in self._kin_fn:
            outs = []
            for name in frames:
                R, p = self.kin.frame_placement_expr(name)
                outs += [p, ca.vec(R)]
            self._kin_fn[key] = ca.Function("fk", [self.kin.q], outs + [self.kin.potential_energy_expr(),
                                                                       ca.vec(self.kin.tangent_map)])
        return self._kin_fn[key]

    def force_points(self, st: StageStructure) -> list[tuple[str, str]]:
        sites = [self.robot.contact_site(s) for s, _ in st.contacts]
        return [(s.name, f) for s in sites for f in s.force_frames] if st.statics else []

    def knot(self, P: StageProblem, st: StageStructure, suffix: str = "", extra_sites=()) -> Knot:
        """New variables q{suffix}, f{suffix} in ``P`` and their knot (whose kinematics also cover
        the frames of ``extra_sites``, contact sites that are not in contact there)."""
        robot = self.robot
        q = P.variable("q" + suffix, robot.model.nq, robot.q_lower, robot.q_upper)
        points = self.force_points(st)
        f = P.variable("f" + suffix, 3 * len(points))
        sites = [robot.contact_site(s) for s, _ in st.contacts] + [robot.contact_site(s) for s in extra_sites]
        return Knot(P, self, q, f, points, stage_frames(robot, self.geometry, sites), suffix,
                    robot.pads if st.pads else None)

    # ------------------------------------------------------------------
    def build(self, st: StageStructure) -> BuiltStage:
        P = StageProblem("stance")
        knot = self.knot(P, st, extra_sites=[site for site, _ in st.lifted])
        terms = stage_terms(self.robot, st, self.geometry)
        for t in terms:
            t.build(knot)
        built = BuiltStage(P, st, terms, knot.points, force_scale=self.weight)
        if st.unload:
            unknown = set(st.unload) - {s for s, _ in st.contacts}
            if unknown:
                raise ToolboxError(f"stage structure: unload site(s) {', '.join(sorted(unknown))} not among its "
                                   f"contacts ({', '.join(s for s, _ in st.contacts)})")
            ahead = self.knot(P, st.unloaded(), UNLOAD, extra_sites=st.unload)
            built.unload_terms = unload_terms(self.robot, st, self.geometry, knot)
            for t in built.unload_terms:
                t.build(ahead)
            built.unload_points = ahead.points
        built.functions["frames"] = ca.Function("frames", [knot.q], [ca.vertcat(*[knot.position(f) for _, f in knot.points])])
        return built





def knot_terms(robot, structure, geometry, touching: dict | None, rows: dict | None, arrive_site: str | None):
    """The terms of one knot of a motion segment: the stance constraints of its contacts, the posture
    and force costs, and (``arrive_site``) the arriving contact on its target, inside, unloaded."""
    terms = constraint_terms(robot, structure, geometry, touching, rows)
    terms += [costs.Posture(robot.model.nq), costs.ForceRegularisation()]
    if arrive_site is not None:
        site = robot.contact_site(arrive_site)
        terms += [C.OnSurface(site), C.Held(site), C.InsideSurface(site)]
        if site.kind == "surface":
            terms += [C.HeldYaw(site), C.Flat(site), C.Upright(site)]
    return terms
