"""The environment: a floor and boxes, each face a contact surface.

A :class:`Surface` is a planar rectangle: a point on it, its outward unit normal, two tangent
axes, bounds along the tangents [m] and a friction coefficient. The top face of a box is named
after the box (``"table"``); its other faces are ``"<box>.front"`` (-x), ``".back"`` (+x),
``".left"`` (+y), ``".right"`` (-y), ``".bottom"``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from toolbox.errors import ToolboxError, UnknownNameError

__all__ = ["Surface", "Box", "Environment", "SurfaceNotFoundError", "EnvironmentConfigError", "boxes_from_config",
           "BOX_KEYS"]


class SurfaceNotFoundError(UnknownNameError):
    kind = "surface"


class EnvironmentConfigError(ToolboxError):
    """A box list in a configuration file that does not describe valid boxes: carries the file,
    the key path (``environment.boxes[1].size``) and what was expected."""

    def __init__(self, path, key: str, reason: str):
        self.path, self.key, self.reason = path, key, reason
        super().__init__(f"{path}: {key}: {reason}")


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
    """An axis-aligned box obstacle: ``center`` and ``size`` [m]; ``grasp``: its top is a rail or
    rung a hand closes around (a palm on it may pull as well as push: :func:`toolbox.scene.contacts.grasping`)."""

    name: str
    center: np.ndarray
    size: np.ndarray
    friction: float = 0.5
    grasp: bool = False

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
        d = {"name": self.name, "center": self.center.tolist(), "size": self.size.tolist(), "friction": self.friction}
        return {**d, "grasp": True} if self.grasp else d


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

    def grasped(self, surface: str) -> bool:
        """Whether ``surface`` is the top of a box a hand grasps (``Box.grasp``)."""
        return any(b.grasp and b.name == surface for b in self.boxes)

    def box(self, name: str) -> Box:
        for b in self.boxes:
            if b.name == name:
                return b
        raise UnknownNameError(name, [b.name for b in self.boxes], "the environment's boxes")

    def to_dict(self) -> dict:
        return {"floor_z": self.floor_z, "friction": self.friction, "boxes": [b.to_dict() for b in self.boxes]}


#: keys of one entry of ``environment.boxes`` -> meaning
BOX_KEYS = {"name": "surface name of the top face (the sides are <name>.front, ...)",
            "center": "[x, y, z] of the box centre [m]", "size": "[depth x, width y, height z] [m]",
            "yaw": "rotation about z [rad]; only 0 is supported (boxes are axis-aligned)",
            "friction": "friction coefficient of its faces (default: environment.friction)"}


def _vec3(v, path, key: str, positive: bool = False) -> np.ndarray:
    ok = isinstance(v, (list, tuple)) and len(v) == 3 and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
    arr = np.asarray(v, float) if ok else None
    if arr is None or not np.all(np.isfinite(arr)):
        raise EnvironmentConfigError(path, key, f"expected three numbers [m], got {v!r}")
    if positive and np.any(arr <= 0):
        raise EnvironmentConfigError(path, key, f"expected three positive lengths [m], got {v!r}")
    return arr


def boxes_from_config(items, path, key: str = "environment.boxes", default_friction: float = 0.5) -> list[Box]:
    """Boxes from a configuration list ``[{name, center, size, yaw?, friction?}]`` [m].

    Every problem raises :class:`EnvironmentConfigError` naming ``path``, the key path
    (``environment.boxes[2].size``) and what was expected: not a list, an entry that is not a
    mapping, a missing or unknown key ("did you mean"), a name that is empty, contains '.', is
    ``floor`` or repeats, a centre or size that is not three numbers (sizes positive), a
    non-zero yaw (boxes are axis-aligned throughout: surfaces, collisions, plots), a friction
    that is not positive. Boxes whose interiors overlap are accepted with a warning naming both."""
    import difflib
    import warnings

    if not isinstance(items, list):
        raise EnvironmentConfigError(path, key, f"expected a list of {{{', '.join(BOX_KEYS)}}}, got {type(items).__name__}")
    boxes: list[Box] = []
    for i, it in enumerate(items):
        k = f"{key}[{i}]"
        if not isinstance(it, dict):
            raise EnvironmentConfigError(path, k, f"expected a mapping {{name, center, size, yaw?, friction?}}, got {it!r}")
        for extra in it:
            if extra not in BOX_KEYS:
                close = difflib.get_close_matches(str(extra), list(BOX_KEYS), n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise EnvironmentConfigError(path, f"{k}.{extra}", f"unknown key{hint}; keys: {', '.join(BOX_KEYS)}")
        for req in ("name", "center", "size"):
            if req not in it:
                raise EnvironmentConfigError(path, f"{k}.{req}", f"missing: {BOX_KEYS[req]}")
        name = it["name"]
        if not isinstance(name, str) or not name or "." in name or name == "floor":
            raise EnvironmentConfigError(path, f"{k}.name", f"expected a non-empty name without '.', not 'floor'; got {name!r}")
        if name in [b.name for b in boxes]:
            raise EnvironmentConfigError(path, f"{k}.name", f"duplicate box name '{name}'")
        center = _vec3(it["center"], path, f"{k}.center")
        size = _vec3(it["size"], path, f"{k}.size", positive=True)
        yaw = it.get("yaw", 0.0)
        if isinstance(yaw, bool) or not isinstance(yaw, (int, float)):
            raise EnvironmentConfigError(path, f"{k}.yaw", f"expected an angle [rad], got {yaw!r}")
        if yaw != 0:
            raise EnvironmentConfigError(path, f"{k}.yaw", f"rotated boxes are not supported (got {yaw} rad): surfaces, "
                                                           "collisions and figures use axis-aligned boxes; give yaw 0 "
                                                           "or leave it out")
        fr = it.get("friction", default_friction)
        if fr is None:
            fr = default_friction
        if isinstance(fr, bool) or not isinstance(fr, (int, float)) or not fr > 0:
            raise EnvironmentConfigError(path, f"{k}.friction", f"expected a positive friction coefficient, got {fr!r}")
        box = Box(name, center, size, float(fr))
        for other in boxes:
            if np.all(np.minimum(box.upper, other.upper) - np.maximum(box.lower, other.lower) > 1e-9):
                warnings.warn(f"{path}: {k}: box '{name}' overlaps box '{other.name}'", stacklevel=2)
        boxes.append(box)
    return boxes
