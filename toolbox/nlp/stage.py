"""The whole-body stage NLP: one statically stable posture for a set of contacts.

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
  come ``contact_slack`` (3 mm) closer to it, so they do not duplicate the contact constraints.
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

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..collision import collision_model
from .problem import StageProblem

__all__ = ["StageStructure", "StageBuilder", "LIMB_PAIRS"]

LIMB_PAIRS = {("left_leg", "right_leg"), ("left_arm", "right_arm"), ("left_arm", "left_leg"),
              ("right_arm", "right_leg"), ("left_arm", "right_leg"), ("right_arm", "left_leg")}


@dataclass(frozen=True)
class StageStructure:
    """What decides the NLP's graph: the contacts (site, surface kind, held) and the boxes.

    Surface geometry, references, previous positions, weights and limits are parameters."""

    contacts: tuple[tuple[str, bool], ...]  # (site, held)
    surfaces: tuple[str, ...]               # surface name of each contact (decides which box it sits on)
    boxes: tuple[str, ...]
    self_collision: bool = True
    collision: bool = True
    statics: bool = True   # False: kinematics only (no forces, equilibrium, friction, torques)


@dataclass
class BuiltStage:
    problem: StageProblem
    structure: StageStructure
    force_points: list[tuple[str, str]] = field(default_factory=list)  # (site, frame)
    force_scale: float = 1.0  # [N] per unit of the force variables (the robot's weight)
    functions: dict = field(default_factory=dict)


def _softplus(x, beta):
    """log(1 + exp(beta x)) / beta, written so that large |x| never overflows."""
    bx = beta * x
    return (ca.fmax(bx, 0) + ca.log1p(ca.exp(-ca.fabs(bx)))) / beta


class StageBuilder:
    """Builds (and caches by structure) stage NLPs for one robot."""

    def __init__(self, robot, kin, smoothing_beta: float = 300.0, clearance: float = 0.005,
                 contact_slack: float = 0.003):
        self.robot = robot
        self.contact_slack = contact_slack
        self.kin = kin
        self.beta = smoothing_beta
        self.clearance = clearance
        self.spheres, self.boxes = collision_model(robot)
        self.weight = robot.total_mass * float(np.linalg.norm(kin.gravity_vector))
        self._cache: dict[StageStructure, BuiltStage] = {}
        self.joint_names = robot.joint_names

    def get(self, structure: StageStructure) -> BuiltStage:
        if structure not in self._cache:
            self._cache[structure] = self.build(structure)
        return self._cache[structure]

    @property
    def cache_size(self) -> int:
        return len(self._cache)

    # ------------------------------------------------------------------
    def build(self, st: StageStructure) -> BuiltStage:
        robot, kin = self.robot, self.kin
        P = StageProblem("stance")
        nq = robot.model.nq
        q = P.variable("q", nq, robot.q_lower, robot.q_upper)
        sites = [robot.contact_site(s) for s, _ in st.contacts]
        points = [(s.name, f) for s in sites for f in s.force_frames] if st.statics else []
        fr = P.variable("f", 3 * len(points))
        F = fr * self.weight

        # one kinematics evaluation for everything the stage needs
        frames = sorted({s.frame for s in sites} | {f for s in sites for f in s.force_frames} | {s.support_mass for s in sites}
                        | {c.link for c in self.spheres} | {b.link for b in self.boxes})
        outs = []
        for name in frames:
            R, p = kin.frame_placement_expr(name)
            outs += [p, ca.vec(R)]
        fk = ca.Function("fk", [kin.q], outs + [kin.potential_energy_expr(), ca.vec(kin.tangent_map)])
        res = fk(q)
        pos = {n: res[2 * i] for i, n in enumerate(frames)}
        rot = {n: ca.reshape(res[2 * i + 1], 3, 3) for i, n in enumerate(frames)}
        U = res[-2]
        Q = ca.reshape(res[-1], nq, robot.model.nv)

        # parameters
        w_stab = P.parameter("w_stability", 1, 1.0)
        w_track = P.parameter("w_tracking", 1, 10.0)
        w_post = P.parameter("w_posture", 1, 0.01)
        w_force = P.parameter("w_force", 1, 0.01)
        q_ref = P.parameter("q_ref", nq, robot.q_home)
        tau_max = P.parameter("tau_max", len(self.joint_names), [robot.torque_limits[j] for j in self.joint_names])
        floor_z = P.parameter("floor_z", 1, 0.0)
        box_c = {b: P.parameter(f"box.{b}.center", 3) for b in st.boxes}
        box_h = {b: P.parameter(f"box.{b}.half_size", 3, 0.1) for b in st.boxes}

        P.add_constraint("quaternion_norm", ca.sumsqr(q[3:7]), 1.0, 1.0)

        stab = ca.SX.zeros(2)
        track = {"legs": ca.SX(0), "arms": ca.SX(0)}
        work = U
        k = 0
        for (site_name, held), site, surf in zip(st.contacts, sites, st.surfaces):
            pre = f"contact.{site_name}"
            sp = P.parameter(f"{pre}.surface_point", 3)
            n = P.parameter(f"{pre}.normal", 3, [0, 0, 1])
            t1 = P.parameter(f"{pre}.t1", 3, [1, 0, 0])
            t2 = P.parameter(f"{pre}.t2", 3, [0, 1, 0])
            half = P.parameter(f"{pre}.half_extent", 2, 1e3)
            mu = P.parameter(f"{pre}.mu", 1, 0.5)
            margin = P.parameter(f"{pre}.margin", 1, 0.01)
            ref = P.parameter(f"{pre}.reference", 3)
            w = P.parameter(f"{pre}.weight", 1, 1.0)
            pc, R = pos[site.frame], rot[site.frame]
            P.add_constraint(f"{pre}.on_surface", ca.dot(n, pc - sp), 0.0, 0.0)
            if held:
                # the transition constraint: stay at the previous point (within hold_tol along the
                # surface; the normal direction is the on_surface equality). Inequalities, so two held
                # contacts of one chain do not stack dependent equalities (the paper's eq. 4 rank loss).
                prev = P.parameter(f"{pre}.previous_position", 3)
                tol = P.parameter(f"{pre}.hold_tol", 1, 5e-4)
                d = pc - prev
                P.add_constraint(f"{pre}.held", ca.vertcat(ca.dot(t1, d) - tol, ca.dot(t2, d) - tol,
                                                           ca.dot(t1, d) + tol, ca.dot(t2, d) + tol),
                                 [-np.inf, -np.inf, 0.0, 0.0], [0.0, 0.0, np.inf, np.inf])
                if site.kind == "surface":
                    # the frame's x-axis in the surface plane: both components (one alone leaves
                    # the mirror yaw free)
                    prev_x = P.parameter(f"{pre}.previous_x_axis", 2)
                    x_axis = ca.vertcat(ca.dot(R[:, 0], t1), ca.dot(R[:, 0], t2))
                    P.add_constraint(f"{pre}.held_yaw", ca.vertcat(x_axis - prev_x - tol, x_axis - prev_x + tol),
                                     [-np.inf, -np.inf, 0.0, 0.0], [0.0, 0.0, np.inf, np.inf])
            else:
                track["legs" if "leg" in site.chain else "arms"] += w * ca.sumsqr(pc - ref)
            if site.kind == "surface":
                P.add_constraint(f"{pre}.flat", ca.vertcat(ca.dot(R[:, 2], t1), ca.dot(R[:, 2], t2)), 0.0, 0.0)
                P.add_constraint(f"{pre}.upright", ca.dot(R[:, 2], n), 0.5, np.inf)
            inside, fric = [], []
            for frame in site.force_frames:
                d = pos[frame] - sp
                inside += [ca.dot(t1, d) / (half[0] - margin), ca.dot(t2, d) / (half[1] - margin)]
                if not st.statics:
                    continue
                f = F[3 * k:3 * k + 3]
                fn, f1, f2 = ca.dot(n, f), ca.dot(t1, f), ca.dot(t2, f)
                m = mu / np.sqrt(2.0)
                fric += [fn, m * fn - f1, m * fn + f1, m * fn - f2, m * fn + f2]
                work -= ca.dot(f, pos[frame])
                k += 1
            P.add_constraint(f"{pre}.inside", ca.vertcat(*inside), -1.0, 1.0)
            if st.statics:
                P.add_constraint(f"friction.{site_name}", ca.vertcat(*fric) / self.weight, 0.0, np.inf)
            stab += (pos[site.support_mass] - pc)[:2]

        if st.statics:
            tau = (ca.jacobian(work, q) @ Q).T
            P.add_constraint("static_equilibrium", tau[:6] / self.weight, 0.0, 0.0)
            P.add_constraint("torque_limits", tau[6:] / tau_max, -1.0, 1.0)

        if st.collision:
            self._collisions(P, st, pos, rot, floor_z, box_c, box_h)
        if st.self_collision:
            pairs, labels = [], []
            for i, a in enumerate(self.spheres):
                for j, b in enumerate(self.spheres[i + 1:], start=i + 1):
                    if (a.limb, b.limb) in LIMB_PAIRS or (b.limb, a.limb) in LIMB_PAIRS:
                        ca_ = pos[a.link] + rot[a.link] @ ca.DM(a.center)
                        cb_ = pos[b.link] + rot[b.link] @ ca.DM(b.center)
                        pairs.append(ca.sumsqr(ca_ - cb_) - (a.radius + b.radius) ** 2)
                        labels.append(f"{self._sphere_label(i)}~{self._sphere_label(j)}")
            P.add_constraint("self_collision", ca.vertcat(*pairs), 0.0, np.inf, labels=labels)

        P.add_cost("stability", ca.sumsqr(stab), w_stab)
        w_legs = P.parameter("w_tracking_legs", 1, 1.0)
        w_arms = P.parameter("w_tracking_arms", 1, 1.0)
        P.add_cost("tracking_legs", track["legs"], w_track * w_legs)
        P.add_cost("tracking_arms", track["arms"], w_track * w_arms)
        # hard priorities (lexicographic second pass): the higher group's tracking kept at its optimum
        sel_legs = P.parameter("priority.select_legs", 1, 0.0)
        sel_arms = P.parameter("priority.select_arms", 1, 0.0)
        bound = P.parameter("priority.bound", 1, 1e9)
        P.add_constraint("priority", sel_legs * track["legs"] + sel_arms * track["arms"] - bound, -np.inf, 0.0)
        P.add_cost("posture", ca.sumsqr(q[7:] - q_ref[7:]), w_post)
        P.add_cost("force", ca.sumsqr(fr), w_force)
        built = BuiltStage(P, st, points, force_scale=self.weight)
        built.functions["frames"] = ca.Function("frames", [q], [ca.vertcat(*[pos[f] for _, f in points])])
        return built

    def _sphere_label(self, i: int) -> str:
        s = self.spheres[i]
        k = sum(1 for t in self.spheres[:i] if t.link == s.link)
        return f"{s.link}#{k}"

    def _collisions(self, P, st, pos, rot, floor_z, box_c, box_h):
        contact_links = {}
        for (site_name, _), surf in zip(st.contacts, st.surfaces):
            link = self.robot._frame_link(self.robot.contact_site(site_name).frame)
            node = link
            links = set()
            while True:  # the contact's link and the links fixed to it
                links.add(node)
                parent = self.robot._parent_of.get(node)
                if parent is None or parent[2] != "fixed":
                    break
                node = parent[0]
            contact_links.setdefault(surf.split(".")[0], set()).update(links)
        floor_g, floor_l = [], []
        box_g, box_l = {b: [] for b in st.boxes}, {b: [] for b in st.boxes}
        slack = self.contact_slack
        for i, s in enumerate(self.spheres):
            c = pos[s.link] + rot[s.link] @ ca.DM(s.center)
            # spheres of a link in contact with that surface may touch it: give them a little slack,
            # so they stay inactive (and independent of the contact constraints) when flat on it
            r_floor = s.radius - (slack if s.link in contact_links.get("floor", set()) else 0.0)
            floor_g.append(c[2] - floor_z - r_floor)
            floor_l.append(self._sphere_label(i))
            for b in st.boxes:
                r = s.radius - (slack if s.link in contact_links.get(b, set()) else 0.0)
                a = ca.sqrt((c - box_c[b]) ** 2 + 1e-8) - box_h[b]
                box_g[b].append(ca.sumsqr(_softplus(a, self.beta)) - r ** 2)
                box_l[b].append(self._sphere_label(i))
        for bx in self.boxes:
            R, p = rot[bx.link], pos[bx.link]
            for k, corner in enumerate(bx.corners):
                c = p + R @ ca.DM(corner)
                if bx.link not in contact_links.get("floor", set()):
                    floor_g.append(c[2] - floor_z - self.clearance)
                    floor_l.append(f"{bx.link}.corner{k}")
                for b in st.boxes:
                    if bx.link in contact_links.get(b, set()):
                        continue
                    a = ca.sqrt((c - box_c[b]) ** 2 + 1e-8) - box_h[b]
                    box_g[b].append(ca.sumsqr(_softplus(a, self.beta)) - self.clearance ** 2)
                    box_l[b].append(f"{bx.link}.corner{k}")
        P.add_constraint("collision.floor", ca.vertcat(*floor_g), 0.0, np.inf, labels=floor_l)
        for b, g in box_g.items():
            P.add_constraint(f"collision.{b}", ca.vertcat(*g), 0.0, np.inf, labels=box_l[b])
