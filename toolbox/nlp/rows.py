"""Collision rows by distance: a motion segment keeps only the collision rows that come near
contact along its initial guess, and every row is checked at the solution (the same formulas as
the terms, with numpy); violated rows are added and the segment solved again, so the returned
motion satisfies every collision row, as a stance does."""
from __future__ import annotations

import casadi as ca
import numpy as np

from toolbox.nlp.constraints import RowSelection
from toolbox.nlp.stage import self_collision_limbs

__all__ = ["CollisionRows"]


def _softplus(x, beta):
    bx = beta * x
    return (np.maximum(bx, 0) + np.log1p(np.exp(-np.abs(bx)))) / beta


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
            for c in b.corners:
                outs.append(p + R @ ca.DM(c))
        self._fn = ca.Function("collision_points", [kin.q], [ca.horzcat(*outs)])
        self.ns = len(geo.spheres)
        self.corner_ids = [(b, k) for b, bx in enumerate(geo.boxes) for k in range(len(bx.corners))]
        sp = geo.spheres
        limbs = self_collision_limbs(builder.robot)
        self.pairs = [(i, j) for i in range(len(sp)) for j in range(i + 1, len(sp))
                      if sp[i].limb != sp[j].limb and sp[i].limb in limbs and sp[j].limb in limbs]
        self.radius = np.array([s.radius for s in sp])
        self.sphere_link = [s.link for s in sp]
        self.corner_link = [geo.boxes[b].link for b, _ in self.corner_ids]

    def _points(self, q):
        pts = np.array(self._fn(q))
        return pts[:, :self.ns].T, pts[:, self.ns:].T

    def values(self, q, env, links: dict, swing=None) -> dict:
        """Row values at q as the terms compute them (>= 0 satisfied): {"floor": (spheres,
        corners), box: (spheres, corners), "self": pairs}; corners of links in contact with a
        body are NaN for that body (the term leaves them out); also "gap": the plain distances [m].
        ``swing``: (links, clearance [m]) that those links keep more from every surface, or None."""
        geo = self.geo
        c, k = self._points(q)
        out, gap = {}, {}
        slack = geo.contact_slack
        s_links, s_extra = swing if swing else (frozenset(), 0.0)
        sphere_extra = np.array([s_extra if lk in s_links else 0.0 for lk in self.sphere_link])
        clear = geo.clearance + np.array([s_extra if lk in s_links else 0.0 for lk in self.corner_link])
        fl = links.get("floor", set())
        r = self.radius - np.array([slack if lk in fl else 0.0 for lk in self.sphere_link]) + sphere_extra
        cz = k[:, 2] - env.floor_z - clear
        cz[np.array([lk in fl for lk in self.corner_link], dtype=bool)] = np.nan
        out["floor"] = (c[:, 2] - env.floor_z - r, cz)
        gap["floor"] = (c[:, 2] - env.floor_z - r, cz)
        for b in env.boxes:
            bl = links.get(b.name, set())
            rb = self.radius - np.array([slack if lk in bl else 0.0 for lk in self.sphere_link]) + sphere_extra
            half = b.size / 2

            def smooth(x):
                a = np.sqrt((x - b.center) ** 2 + 1e-8) - half
                return np.sum(_softplus(a, geo.beta) ** 2, axis=1)

            def exact(x):
                d = np.abs(x - b.center) - half
                return np.linalg.norm(np.maximum(d, 0.0), axis=1) + np.minimum(d.max(axis=1), 0.0)

            sk = smooth(k) - clear ** 2
            ek = exact(k) - clear
            skip = np.array([lk in bl for lk in self.corner_link], dtype=bool)  # (0,) for a robot without boxes
            sk[skip] = np.nan
            ek[skip] = np.nan
            out[b.name] = (smooth(c) - rb ** 2, sk)
            gap[b.name] = (exact(c) - rb, ek)
        i, j = np.array(self.pairs).T
        d2 = np.sum((c[i] - c[j]) ** 2, axis=1)
        out["self"] = d2 - (self.radius[i] + self.radius[j]) ** 2
        gap["self"] = np.sqrt(d2) - self.radius[i] - self.radius[j]
        out["gap"] = gap
        return out

    def select(self, qs, env, links_per_knot: list[dict], near: float, swing_per_knot=None) -> dict:
        """The rows whose distance is below ``near`` [m] at any of the configurations ``qs``
        (``swing_per_knot``: each knot's ``swing`` of :meth:`values`, or None)."""
        rows = {"floor": RowSelection(set(), set()), "self": set()}
        for b in env.boxes:
            rows[b.name] = RowSelection(set(), set())
        for q, links, swing in zip(qs, links_per_knot, swing_per_knot or [None] * len(qs)):
            v = self.values(q, env, links, swing)["gap"]
            self._add(rows, v, lambda x: x < near)
        return rows

    def violated(self, qs, env, links_per_knot: list[dict], tol: float = 1e-7, swing_per_knot=None) -> dict:
        """Every row violated (value < -tol) at any of ``qs``, in the same form as :meth:`select`."""
        rows = {"floor": RowSelection(set(), set()), "self": set()}
        for b in env.boxes:
            rows[b.name] = RowSelection(set(), set())
        for q, links, swing in zip(qs, links_per_knot, swing_per_knot or [None] * len(qs)):
            v = self.values(q, env, links, swing)
            self._add(rows, {k: v[k] for k in v if k != "gap"}, lambda x: x < -tol)
        return rows

    def _add(self, rows, v, pick):
        for body, sel in rows.items():
            if body == "self":
                sel.update(p for p, x in zip(self.pairs, v["self"]) if pick(x))
                continue
            spheres, corners = v[body]
            sel.spheres.update(int(i) for i in np.nonzero(pick(spheres))[0])
            with np.errstate(invalid="ignore"):
                sel.corners.update(self.corner_ids[int(i)] for i in np.nonzero(pick(np.nan_to_num(corners, nan=1e9)))[0])

    @staticmethod
    def merge(a: dict, b: dict) -> dict:
        out = {}
        for body in a:
            if body == "self":
                out[body] = set(a[body]) | set(b.get(body, set()))
            else:
                out[body] = RowSelection(a[body].spheres | b[body].spheres, a[body].corners | b[body].corners)
        return out

    @staticmethod
    def count(rows: dict) -> int:
        return sum(len(v) if k == "self" else len(v.spheres) + len(v.corners) for k, v in rows.items())
