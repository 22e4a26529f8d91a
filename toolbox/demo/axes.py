"""Length units and axis conventions of recordings, and the change to the toolbox's frame.

The toolbox's world frame is right-handed, **x forward, y left, z up**, in metres. A recording
states (or its side file states) which of its axes points up (``up_axis``) and which forward
(``forward_axis``), each as a signed axis name: ``"x"``, ``"+y"``, ``"-z"``. When only the up
axis is known, the forward axis is the next axis cyclically (up z -> forward x, up y ->
forward z, up x -> forward y), which keeps a right-handed recording right-handed; Motive's and
BVH's Y-up frames (X, Y, Z) thus become (x, y, z) = (Z, X, Y).
"""
from __future__ import annotations

import numpy as np

from toolbox.errors import DemonstrationError

__all__ = ["LENGTH_UNITS", "CMU_UNITS", "length_scale", "parse_axis", "axes_matrix", "to_toolbox"]

#: metres per unit, by the unit names recordings use (lower case)
LENGTH_UNITS: dict[str, float] = {
    "m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0,
    "cm": 0.01, "centimeter": 0.01, "centimeters": 0.01, "centimetre": 0.01, "centimetres": 0.01,
    "mm": 0.001, "millimeter": 0.001, "millimeters": 0.001, "millimetre": 0.001, "millimetres": 0.001,
    "in": 0.0254, "inch": 0.0254, "inches": 0.0254, "ft": 0.3048, "feet": 0.3048,
}

#: metres per unit of the CMU database's BVH conversions (0.45 units per inch)
CMU_UNITS = 0.0254 / 0.45

_AXES = {"x": 0, "y": 1, "z": 2}


def length_scale(value, source: str, key: str) -> float:
    """Metres per unit of ``value``: a unit name (``"mm"``, NUL or space padding ignored) or a
    positive number (metres per unit, e.g. CMU's 0.0254 / 0.45)."""
    if isinstance(value, bool):
        raise DemonstrationError(source, key, f"expected a length unit ({', '.join(sorted(set(LENGTH_UNITS)))}) "
                                              f"or metres per unit, got {value!r}")
    if isinstance(value, (int, float)):
        if not np.isfinite(value) or value <= 0:
            raise DemonstrationError(source, key, f"expected a positive number of metres per unit, got {value!r}")
        return float(value)
    name = str(value).replace("\x00", "").strip().lower()
    if name not in LENGTH_UNITS:
        import difflib

        close = difflib.get_close_matches(name, list(LENGTH_UNITS), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise DemonstrationError(source, key, f"unknown units {value!r}{hint}; expected mm, cm, m, in, ft "
                                              "or a number of metres per unit")
    return LENGTH_UNITS[name]


def parse_axis(value, source: str, key: str) -> tuple[int, float]:
    """``"+y"`` -> (1, +1.0); ``"-z"`` -> (2, -1.0); case-insensitive."""
    text = str(value).replace("\x00", "").strip().lower()
    sign = -1.0 if text.startswith("-") else 1.0
    text = text.lstrip("+-")
    if text not in _AXES:
        raise DemonstrationError(source, key, f"expected an axis x, y or z (optionally signed, e.g. '+y', '-z'), "
                                              f"got {value!r}")
    return _AXES[text], sign


def axes_matrix(up: str = "z", forward: str | None = None, source: str = "<memory>",
                keys: tuple[str, str] = ("up_axis", "forward_axis")) -> np.ndarray:
    """The rotation R (3x3) with ``p_toolbox = R @ p_recording``: row 0 is the recording's
    forward axis, row 2 its up axis, row 1 = up x forward (left)."""
    iu, su = parse_axis(up, source, keys[0])
    if forward is None:
        i_f, sf = (iu + 1) % 3, 1.0
    else:
        i_f, sf = parse_axis(forward, source, keys[1])
        if i_f == iu:
            raise DemonstrationError(source, keys[1], f"forward axis {forward!r} is along the up axis {up!r}; "
                                                      "expected a perpendicular axis")
    R = np.zeros((3, 3))
    R[0, i_f] = sf
    R[2, iu] = su
    R[1] = np.cross(R[2], R[0])
    return R


def to_toolbox(points: np.ndarray, R: np.ndarray, scale: float) -> np.ndarray:
    """(..., 3) recording coordinates -> toolbox coordinates [m]."""
    return scale * (np.asarray(points, float) @ R.T)
