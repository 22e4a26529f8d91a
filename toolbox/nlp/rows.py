"""Collision rows by distance: a motion segment keeps only the collision rows that come near
contact along its initial guess, and every row is checked at the solution (the same formulas as
the terms, with numpy); violated rows are added and the segment solved again, so the returned
motion satisfies every collision row, as a stance does."""
from __future__ import annotations

import casadi as ca
import numpy as np

from toolbox.kinematics.collision import box_frame
from toolbox.nlp.constraints import RowSelection, box_point_grid
from toolbox.nlp.stage import self_collision_limbs

__all__ = ["CollisionRows"]


def _softplus(x, beta):
    bx = beta * x
    return (np.maximum(bx, 0) + np.log1p(np.exp(-np.abs(bx)))) / beta


def _smooth_sq(x, centre, half, beta):
    """The smoothed squared distance of points x to a box (the terms' formula, numpy)."""
    a = np.sqrt((x - centre) ** 2 + 1e-8) - half
    return np.sum(_softplus(a, beta) ** 2, axis=1)


def _exact(x, centre, half):
    """The signed distance of points x to a box [m]."""
    d = np.abs(x - centre) - half
    return np.linalg.norm(np.maximum(d, 0.0), axis=1) + np.minimum(d.max(axis=1), 0.0)


class CollisionRows:
    """Sphere centres and box corners of the robot at q, and the collision rows' values."""

    def __init__(self, builder):
        geo, kin = builder.geometry, builder.kin
        self.geo, self.robot = geo, builder.robot
        outs = []
        for s in geo.spheres:
            R, p = kin.frame_placement_expr(s.link)
            outs.append(p + R @ ca.DM(s.center))
        for b in geo.boxes:
            R, p = kin.frame_placement_expr(b.link)
            outs += [p, R]
        self._fn = ca.Function("collision_points", [kin.q], [ca.horzcat(*outs)])
        self.ns = len(geo.spheres)
        self.corner_ids = [(b, k) for b, bx in enumerate(geo.boxes) for k in range(len(bx.corners))]
        self.edge_point_ids = [(b, k) for b, bx in enumerate(geo.boxes) for k in range(len(bx.edge_points()))]
        self._corners = [np.asarray(bx.corners, float) for bx in geo.boxes]
        self._edge_points = [bx.edge_points() for bx in geo.boxes]
        self._frames = [box_frame(bx.corners) for bx in geo.boxes]
        sp = geo.spheres
        limbs = self_collision_limbs(builder.robot)
        self.pairs = [(i, j) for i in range(len(sp)) for j in range(i + 1, len(sp))
                      if sp[i].limb != sp[j].limb and sp[i].limb in limbs and sp[j].limb in limbs]
        self.radius = np.array([s.radius for s in sp])
        self.sphere_link = [s.link for s in sp]
        self.corner_link = [geo.boxes[b].link for b, _ in self.corner_ids]
        self.edge_point_link = [geo.boxes[b].link for b, _ in self.edge_point_ids]

    def _points(self, q):
        pts = np.array(self._fn(q))
        placements = [(pts[:, self.ns + 4 * b], pts[:, self.ns + 4 * b + 1:self.ns + 4 * b + 4])
                      for b in range(len(self.geo.boxes))]
        corners = [p + pc @ R.T for (p, R), pc in zip(placements, self._corners)]
        edges = [p + pc @ R.T for (p, R), pc in zip(placements, self._edge_points)]
        return (pts[:, :self.ns].T, np.vstack(corners) if corners else np.zeros((0, 3)),
                np.vstack(edges) if edges else np.zeros((0, 3)), placements)

    def values(self, q, env, links: dict, swing=None, edge_boxes: dict | None = None, edge_links=None) -> dict:
        """Row values at q as the terms compute them (>= 0 satisfied): {"floor": (spheres,
        corners, edges), box: (spheres, corners, edges), "self": pairs}; corners of links in
        contact with a body are NaN for that body (the term leaves them out); also "gap": the plain
        distances [m]. ``swing``: (links, clearance [m]) that those links keep more from every
        surface, or None. ``edge_boxes``: {box: edge counts} of the boxes with edge rows
        (:func:`toolbox.nlp.constraints.edge_boxes`): their "corners" are the robot boxes' edge
        points (ids :attr:`edge_point_ids`), their "edges" their own points inside each robot box
        ((robot box, point) ids, :meth:`edge_ids`); other bodies have no edges. ``edge_links``:
        the links whose boxes have edge rows (None: every box); the others' edge points beyond
        their corners and their edge rows are NaN (left out)."""
        geo, thin = self.geo, edge_boxes or {}
        plain = self._plain_boxes(edge_links)
        c, k, e, placements = self._points(q)
        out, gap = {}, {}
        slack = geo.contact_slack
        s_links, s_extra = swing if swing else (frozenset(), 0.0)
        sphere_extra = np.array([s_extra if lk in s_links else 0.0 for lk in self.sphere_link])
        clear_k = geo.clearance + np.array([s_extra if lk in s_links else 0.0 for lk in self.corner_link])
        clear_e = geo.clearance + np.array([s_extra if lk in s_links else 0.0 for lk in self.edge_point_link])
        fl = links.get("floor", set())
        r = self.radius - np.array([slack if lk in fl else 0.0 for lk in self.sphere_link]) + sphere_extra
        cz = k[:, 2] - env.floor_z - clear_k
        cz[np.array([lk in fl for lk in self.corner_link], dtype=bool)] = np.nan
        out["floor"] = (c[:, 2] - env.floor_z - r, cz, np.zeros(0))
        gap["floor"] = (c[:, 2] - env.floor_z - r, cz, np.zeros(0))
        for b in env.boxes:
            bl = links.get(b.name, set())
            rb = self.radius - np.array([slack if lk in bl else 0.0 for lk in self.sphere_link]) + sphere_extra
            half = b.size / 2
            counts = thin.get(b.name)
            pts, clear, plinks = (k, clear_k, self.corner_link) if counts is None else (e, clear_e, self.edge_point_link)
            sk = _smooth_sq(pts, b.center, half, geo.beta) - clear ** 2
            ek = _exact(pts, b.center, half) - clear
            skip = np.array([lk in bl for lk in plinks], dtype=bool)  # (0,) for a robot without boxes
            if counts is not None and plain:  # a box without edge rows keeps its corners only
                skip |= np.array([bi in plain and ki >= 8 for bi, ki in self.edge_point_ids], dtype=bool)
            sk[skip] = np.nan
            ek[skip] = np.nan
            se, ee = self._edge_values(b, counts, bl, placements, s_links, s_extra, plain)
            out[b.name] = (_smooth_sq(c, b.center, half, geo.beta) - rb ** 2, sk, se)
            gap[b.name] = (_exact(c, b.center, half) - rb, ek, ee)
        i, j = np.array(self.pairs).T
        d2 = np.sum((c[i] - c[j]) ** 2, axis=1)
        out["self"] = d2 - (self.radius[i] + self.radius[j]) ** 2
        gap["self"] = np.sqrt(d2) - self.radius[i] - self.radius[j]
        out["gap"] = gap
        return out

    def _plain_boxes(self, edge_links) -> set:
        """The robot boxes (indices) without edge rows: those whose link is not in ``edge_links``."""
        if edge_links is None:
            return set()
        return {i for i, bx in enumerate(self.geo.boxes) if bx.link not in edge_links}

    def _edge_values(self, box, counts, contact, placements, s_links, s_extra, no_edges=frozenset()):
        """A box's own points inside each robot box (smoothed rows and plain distances, NaN for a
        robot box whose link touches it or that has no edge rows), robot box by robot box as the
        term has them."""
        if counts is None:
            return np.zeros(0), np.zeros(0)
        pts = box.center + box_point_grid(counts) * (box.size / 2)
        smooth, plain = [], []
        for i, (bx, (p, R), (centre, axes, half)) in enumerate(zip(self.geo.boxes, placements, self._frames)):
            local = ((pts - p) @ R - centre) @ axes
            clear = self.geo.clearance + (s_extra if bx.link in s_links else 0.0)
            if bx.link in contact or i in no_edges:
                smooth.append(np.full(len(pts), np.nan))
                plain.append(np.full(len(pts), np.nan))
                continue
            smooth.append(_smooth_sq(local, 0.0, half, self.geo.beta) - clear ** 2)
            plain.append(_exact(local, 0.0, half) - clear)
        return np.concatenate(smooth), np.concatenate(plain)

    def edge_ids(self, counts) -> list[tuple[int, int]]:
        """(robot box, box point) ids of a box's edge rows, in :meth:`values`' order."""
        n = len(box_point_grid(counts))
        return [(b, j) for b in range(len(self.geo.boxes)) for j in range(n)]

    def select(self, qs, env, links_per_knot: list[dict], near: float, swing_per_knot=None, edge_boxes=None,
               edge_links=None, edge_near: float | None = None) -> dict:
        """The rows whose distance is below ``near`` [m] at any of the configurations ``qs``
        (``swing_per_knot``: each knot's ``swing`` of :meth:`values`, or None; ``edge_boxes`` and
        ``edge_links`` as there; the edge rows, the robot boxes' edge points beyond their corners
        included, below ``edge_near``, default ``near``)."""
        rows = self._empty(env)
        edge_near = near if edge_near is None else edge_near
        for q, links, swing in zip(qs, links_per_knot, swing_per_knot or [None] * len(qs)):
            v = self.values(q, env, links, swing, edge_boxes, edge_links)["gap"]
            self._add(rows, v, lambda x: x < near, edge_boxes, lambda x: x < edge_near)
        return rows

    def violated(self, qs, env, links_per_knot: list[dict], tol: float = 1e-7, swing_per_knot=None,
                 edge_boxes=None, edge_links=None) -> dict:
        """Every row violated (value < -tol) at any of ``qs``, in the same form as :meth:`select`."""
        rows = self._empty(env)
        for q, links, swing in zip(qs, links_per_knot, swing_per_knot or [None] * len(qs)):
            v = self.values(q, env, links, swing, edge_boxes, edge_links)
            self._add(rows, {k: v[k] for k in v if k != "gap"}, lambda x: x < -tol, edge_boxes)
        return rows

    @staticmethod
    def _empty(env) -> dict:
        rows = {"floor": RowSelection(set(), set()), "self": set()}
        for b in env.boxes:
            rows[b.name] = RowSelection(set(), set())
        return rows

    def _add(self, rows, v, pick, edge_boxes=None, pick_edge=None):
        thin, pick_edge = edge_boxes or {}, pick_edge or pick
        for body, sel in rows.items():
            if body == "self":
                sel.update(p for p, x in zip(self.pairs, v["self"]) if pick(x))
                continue
            spheres, corners, edges = v[body]
            ids = self.edge_point_ids if body in thin else self.corner_ids
            sel.spheres.update(int(i) for i in np.nonzero(pick(spheres))[0])
            corners = np.nan_to_num(corners, nan=np.inf)
            picked = pick(corners)
            if body in thin:  # a robot box's edge points beyond its corners are edge rows
                beyond = np.array([k >= 8 for _, k in ids], dtype=bool)
                picked = np.where(beyond, pick_edge(corners), picked)
            sel.corners.update(ids[int(i)] for i in np.nonzero(picked)[0])
            if body in thin:
                e_ids = self.edge_ids(thin[body])
                sel.edges.update(e_ids[int(i)] for i in np.nonzero(pick_edge(np.nan_to_num(edges, nan=np.inf)))[0])

    @staticmethod
    def merge(a: dict, b: dict) -> dict:
        out = {}
        for body in a:
            if body == "self":
                out[body] = set(a[body]) | set(b.get(body, set()))
            else:
                out[body] = RowSelection(a[body].spheres | b[body].spheres, a[body].corners | b[body].corners,
                                         a[body].edges | b[body].edges)
        return out

    @staticmethod
    def count(rows: dict) -> int:
        return sum(len(v) if k == "self" else len(v.spheres) + len(v.corners) + len(v.edges) for k, v in rows.items())
