"""Units and axes of a recording that does not state them, inferred from the skeleton.

Used when neither the file (C3D ``POINT:UNITS`` / ``Y_SCREEN`` / ``X_SCREEN``) nor the side file
(``units``, ``up_axis``, ``forward_axis``) says; BVH files never say. Rules:

- **up axis** (gravity): the signed file axis along which the head is highest and the feet
  lowest: the 95th percentile over frames of (head - mean of the feet) along it is the largest
  of the six signed axes, at least 1.5 times that of the other two axes (a high percentile, so
  that standing frames decide, not kneeling or crawling ones). The body parts are found by the marker conventions of
  :mod:`toolbox.demo.conventions` (the head, the ankles or feet).
- **units**: the candidate (:data:`UNIT_CANDIDATES`: mm, cm, m, inch, CMU's 0.0254 / 0.45 m)
  that makes the standing skeleton 1.4-2.1 m tall (:data:`HUMAN_HEIGHT`); the skeleton's height
  is the 95th percentile over frames of the top of the head (the highest head marker or head end site;
  the highest marker when no head is found) above the lowest marker, along the up axis. The
  candidates are at least 2.2 times apart, so at most one fits.
- **forward axis** (direction of travel): the horizontal file axis (signed) along which the
  hips (or, without them, the markers' mean) move most between the first and the last tenth of
  the recording, when that is at least 0.25 m and 1.5 times the other horizontal component;
  otherwise the direction the subject faces (left hip and shoulder minus right, crossed with
  up), when the body's sides are found; otherwise none (the cyclic default of
  :mod:`toolbox.demo.axes`).

:func:`infer_frame` returns what it inferred and the warning text saying so and naming the
side-file keys that override it.
"""
from __future__ import annotations

import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from toolbox.demo.axes import CMU_UNITS

__all__ = ["UNIT_CANDIDATES", "HUMAN_HEIGHT", "Inferred", "infer_frame", "skeleton_height", "body_labels",
           "inferred_warning"]

#: (name, metres per unit) tried for a recording without units
UNIT_CANDIDATES: tuple[tuple[str, float], ...] = (
    ("mm", 0.001), ("cm", 0.01), ("m", 1.0), ("in", 0.0254), ("CMU's 0.0254 / 0.45 m", CMU_UNITS))
#: a standing adult's height range [m]
HUMAN_HEIGHT = (1.4, 2.1)
_AXIS = "xyz"


@dataclass
class Inferred:
    """What :func:`infer_frame` found: ``units`` [m per file unit] and ``unit_name`` (None: no
    candidate fits), ``height_m`` the skeleton's height with those units, ``up`` / ``forward``
    signed axis names (None: not inferred), ``notes`` one phrase per inferred item (for the
    warning), ``heights`` [m] per candidate unit."""

    units: float | None = None
    unit_name: str | None = None
    height_m: float | None = None
    up: str | None = None
    forward: str | None = None
    notes: list[str] = field(default_factory=list)
    heights: dict[str, float] = field(default_factory=dict)


def body_labels(labels) -> dict[str, list[str]]:
    """Labels standing for the ``head`` (the mapped head plus every label containing 'head',
    end sites included), the ``feet`` (mapped ankles), ``hips``, ``left`` and ``right`` (hip and
    shoulder of each side), by the best marker convention."""
    from toolbox.demo.conventions import suggest_mapping

    labels = list(labels)
    mapping, _ = suggest_mapping(labels)
    head = [mapping["head"]] if "head" in mapping else []
    head += [lab for lab in labels if "head" in lab.lower() and lab not in head]
    pick = lambda *parts: [mapping[p] for p in parts if p in mapping]  # noqa: E731
    return {"head": head, "feet": pick("l_ankle", "r_ankle"), "hips": pick("l_hip", "r_hip"),
            "left": pick("l_hip", "l_shoulder"), "right": pick("r_hip", "r_shoulder")}


def _mean(raw: dict[str, np.ndarray], names: list[str]) -> np.ndarray | None:
    """(T, 3) per-frame mean of these markers (NaN-aware), or None without any."""
    arrs = [raw[n] for n in names if n in raw]
    if not arrs:
        return None
    with np.errstate(invalid="ignore"), _quiet_nan():
        return np.nanmean(np.stack(arrs), axis=0)


@contextmanager
def _quiet_nan():
    """numpy's "Mean of empty slice" / "All-NaN slice" warnings silenced (frames where every
    marker of a group is missing give NaN, which is handled)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def _up_axis(raw: dict[str, np.ndarray], parts: dict[str, list[str]]) -> tuple[str, float] | None:
    """(signed axis, head-above-feet distance in file units) or None when unclear: the signed
    axis with the largest 95th percentile over frames of (head - mean of the feet) along it (a
    high percentile: the standing frames, not the kneeling or crawling ones), at least 1.5 times
    that of any other axis."""
    head, feet = _mean(raw, parts["head"][:1]), _mean(raw, parts["feet"])
    if head is None or feet is None:
        return None
    d = head - feet
    d = d[np.all(np.isfinite(d), axis=1)]
    if d.shape[0] == 0:
        return None
    reach = np.concatenate([np.percentile(d, 95, axis=0), np.percentile(-d, 95, axis=0)])  # +x +y +z -x -y -z
    k = int(np.argmax(reach))
    others = [reach[j] for j in range(6) if j % 3 != k % 3]
    if not reach[k] > 0 or reach[k] < 1.5 * max(others):
        return None
    return ("+" if k < 3 else "-") + _AXIS[k % 3], float(reach[k])


def skeleton_height(raw: dict[str, np.ndarray], head: list[str], up: str) -> float:
    """The standing height: the 95th percentile over frames of the top of the head (or the
    highest marker) above the lowest marker, along the signed file axis ``up``, in file units
    (a high percentile, since crouching and climbing frames are shorter)."""
    k, sign = _AXIS.index(up.lstrip("+-").lower()), (-1.0 if up.startswith("-") else 1.0)
    z_all = np.stack([sign * p[:, k] for p in raw.values()])  # (markers, T)
    tops = [sign * raw[n][:, k] for n in head if n in raw]
    with _quiet_nan():
        top = np.nanmax(np.stack(tops), axis=0) if tops else np.nanmax(z_all, axis=0)
        h = np.nanpercentile(top - np.nanmin(z_all, axis=0), 95)
    return float(h) if np.isfinite(h) else 0.0


def _units(height_units: float) -> tuple[str, float] | None:
    lo, hi = HUMAN_HEIGHT
    for name, scale in UNIT_CANDIDATES:
        if lo <= height_units * scale <= hi:
            return name, scale
    return None


def _forward(raw: dict[str, np.ndarray], parts: dict[str, list[str]], up: str, scale: float) -> tuple[str, str] | None:
    """(signed horizontal axis, why) from the travel, else the facing direction; None."""
    iu = _AXIS.index(up.lstrip("+-").lower())
    su = -1.0 if up.startswith("-") else 1.0
    horiz = [i for i in range(3) if i != iu]
    root = _mean(raw, parts["hips"]) if parts["hips"] else _mean(raw, list(raw))
    if root is not None and root.shape[0] >= 10:
        n = max(1, root.shape[0] // 10)
        with _quiet_nan():
            d = (np.nanmedian(root[-n:], axis=0) - np.nanmedian(root[:n], axis=0)) * scale
        h = np.abs(d[horiz])
        if np.all(np.isfinite(h)) and h.max() >= 0.25 and h.max() >= 1.5 * h.min():
            k = horiz[int(np.argmax(h))]
            return ("+" if d[k] > 0 else "-") + _AXIS[k], f"the direction of travel: {h.max():.2f} m"
    left, right = _mean(raw, parts["left"]), _mean(raw, parts["right"])
    if left is not None and right is not None and parts["left"] and parts["right"]:
        with _quiet_nan():
            lr = np.nanmedian(left - right, axis=0)
        up_vec = np.zeros(3)
        up_vec[iu] = su
        f = np.cross(lr, up_vec)  # x = y cross z: forward = left cross up
        h = np.abs(f[horiz])
        if np.all(np.isfinite(h)) and h.max() > 2.0 * h.min():
            k = horiz[int(np.argmax(h))]
            return ("+" if f[k] > 0 else "-") + _AXIS[k], "the direction the subject faces; little travel"
    return None


def infer_frame(raw: dict[str, np.ndarray], units: float | None = None, up: str | None = None,
                forward: str | None = None, default_up: str = "y", default_units: float = 1.0) -> Inferred:
    """Infer what is None among ``units`` (metres per file unit), ``up`` and ``forward`` (signed
    file axes) from ``raw``: {label: (T, 3) positions in the file's units and axes}. A given
    value is kept; ``default_up`` is used for the height when the up axis is neither given nor
    inferred (then ``Inferred.up`` stays None), ``default_units`` [m per unit] for the travel
    when the units are neither given nor inferred."""
    parts = body_labels(raw)
    out = Inferred(units=units)
    up_used = up
    if up is None:
        got = _up_axis(raw, parts)
        if got is not None:
            out.up = up_used = got[0]
            out.notes.append(f"up axis {got[0]} (the head highest, the feet lowest)")
    up_used = up_used or default_up
    h_units = skeleton_height(raw, parts["head"], up_used)
    out.heights = {name: h_units * s for name, s in UNIT_CANDIDATES}
    if units is None:
        fit = _units(h_units)
        if fit is not None:
            out.unit_name, out.units = fit
            out.notes.append(f"units {fit[0]} (the skeleton is then {h_units * fit[1]:.2f} m tall; "
                             + ", ".join(f"{n} would give {h:.3g} m" for n, h in out.heights.items() if n != fit[0])
                             + ")")
    if out.units is not None:
        out.height_m = h_units * out.units
    if forward is None:
        got = _forward(raw, parts, up_used, out.units or default_units)
        if got is not None:
            out.forward = got[0]
            out.notes.append(f"forward axis {got[0]} ({got[1]})")
    return out


def inferred_warning(source: str, inf: Inferred) -> str | None:
    """The warning for what ``inf`` inferred (None when nothing was), naming the side-file keys."""
    if not inf.notes:
        return None
    keys = [k for k, v in (("units", inf.unit_name), ("up_axis", inf.up), ("forward_axis", inf.forward)) if v]
    return (f"{source}: the recording does not state {', '.join(keys)}; inferred " + "; ".join(inf.notes)
            + f". Set {', '.join(keys)} in the side file (<name>.demo.yaml) to override")
