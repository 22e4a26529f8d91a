"""The environment: a floor and boxes, each face a contact surface.

A :class:`Surface` is a planar rectangle: a point on it, its outward unit normal, two tangent
axes, bounds along the tangents [m] and a friction coefficient. The top face of a box is named
after the box (``"table"``); its other faces are ``"<box>.front"`` (-x), ``".back"`` (+x),
``".left"`` (+y), ``".right"`` (-y), ``".bottom"``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import ToolboxError, UnknownNameError

__all__ = ["Surface", "Box", "Environment", "SurfaceNotFoundError"]


class SurfaceNotFoundError(UnknownNameError):
    kind = "surface"


@dataclass(frozen=True)
class Surface:
    name: str
    point: np.ndarray       # a point of the plane (the rectangle's centre) [m]
    normal: np.ndarray      # outward unit normal
    t1: np.ndarray          # first tangent axis
    t2: np.ndarray          # second tangent axis
    half_extent: np.ndarray  # half-sizes along t1, t2 [m] (inf for the floor)
    friction: float

    def local(self, p) -> np.ndarray:
        """(u, v, h): tangent coordinates from the centre and height above the plane [m]."""
        d = np.asarray(p, float) - self.point
        return np.array([d @ self.t1, d @ self.t2, d @ self.normal])

    def contains(self, p, margin: float = 0.0, tol: float = 1e-3) -> bool:
        u, v, h = self.local(p)
        return abs(h) <= tol and abs(u) <= self.half_extent[0] - margin + 1e-12 and abs(v) <= self.half_extent[1] - margin + 1e-12

    def to_dict(self) -> dict:
        return {"name": self.name, "normal": self.normal.tolist(), "friction": self.friction}


@dataclass(frozen=True)
class Box:
    """An axis-aligned box obstacle: ``center`` and ``size`` [m]."""

    name: str
    center: np.ndarray
    size: np.ndarray
    friction: float = 0.5

    def __post_init__(self):
        object.__setattr__(self, "center", np.asarray(self.center, float).reshape(3))
        object.__setattr__(self, "size", np.asarray(self.size, float).reshape(3))
        if np.any(self.size <= 0):
            raise ToolboxError(f"box '{self.name}': size must be positive, got {self.size.tolist()}")

    @property
    def lower(self) -> np.ndarray:
        return self.center - self.size / 2

    @property
    def upper(self) -> np.ndarray:
        return self.center + self.size / 2

    def faces(self) -> list[Surface]:
        c, h = self.center, self.size / 2
        ex, ey, ez = np.eye(3)
        mk = lambda suffix, n, t1, t2, e1, e2: Surface(  # noqa: E731
            self.name + suffix, c + n * (h @ np.abs(n)), n, t1, t2, np.array([e1, e2]), self.friction)
        return [mk("", ez, ex, ey, h[0], h[1]), mk(".front", -ex, ey, ez, h[1], h[2]),
                mk(".back", ex, ey, ez, h[1], h[2]), mk(".left", ey, ex, ez, h[0], h[2]),
                mk(".right", -ey, ex, ez, h[0], h[2]), mk(".bottom", -ez, ex, ey, h[0], h[1])]

    def signed_distance(self, p) -> float:
        """Signed distance [m] from a point to the box (negative inside)."""
        d = np.abs(np.asarray(p, float) - self.center) - self.size / 2
        return float(np.linalg.norm(np.maximum(d, 0.0)) + min(d.max(), 0.0))

    def to_dict(self) -> dict:
        return {"name": self.name, "center": self.center.tolist(), "size": self.size.tolist()}


@dataclass
class Environment:
    """A floor at height ``floor_z`` [m] with friction ``friction``, and boxes."""

    floor_z: float = 0.0
    friction: float = 0.5
    boxes: list[Box] = field(default_factory=list)

    def surfaces(self) -> dict[str, Surface]:
        ex, ey, ez = np.eye(3)
        out = {"floor": Surface("floor", np.array([0.0, 0.0, self.floor_z]), ez, ex, ey,
                                np.array([np.inf, np.inf]), self.friction)}
        for b in self.boxes:
            for s in b.faces():
                out[s.name] = s
        return out

    def surface(self, name: str) -> Surface:
        surfaces = self.surfaces()
        if name not in surfaces:
            raise SurfaceNotFoundError(name, list(surfaces), "the environment")
        return surfaces[name]

    def box(self, name: str) -> Box:
        for b in self.boxes:
            if b.name == name:
                return b
        raise UnknownNameError(name, [b.name for b in self.boxes], "the environment's boxes")

    def to_dict(self) -> dict:
        return {"floor_z": self.floor_z, "friction": self.friction, "boxes": [b.to_dict() for b in self.boxes]}
