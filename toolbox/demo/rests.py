"""Rests of body parts, whether a rest can bear a contact, and the contact heights (marker
offsets) inferred from the rests on the floor.

A **rest** of a body part is a run of frames during which its marker is still: speed below
``rest_speed`` [m/s] (a central difference over ``window_s``), interruptions up to ``bridge_s``
bridged, at least ``min_rest_s`` long: the rule :func:`toolbox.demo.tagging.suggest_events`
applies, without the surfaces.

A rest **can bear a contact** (:func:`rest_bears`) unless the limb's shape rules it out:

- a foot (``*_ankle``) stands on something only while its shank is steep: the knee at least half
  the shank's length above the ankle (a flat shank is a kneeling leg, whose ankle hangs free);
- a knee or an elbow rests on a surface only when the limb beyond it (ankle, wrist) does not go
  below that surface by more than :data:`LIMB_TOL` (a standing leg's knee, a hanging forearm's
  elbow are still but touch nothing);
- a hand (``*_wrist``) holds something only when the body moves relative to it during the rest
  (the hips by at least :data:`HAND_ANCHOR`): a hand still while the whole body is still (arms
  hanging at the start) tells nothing about a surface.

The **contact height** of a part (its marker's height above a surface it touches; the side file's
``marker_offsets``) is the lowest of its rests that can bear a contact and lie less than
:data:`MAX_FLOOR_OFFSET` above the floor; a part that never rests on the floor takes its mirror
part's (``l_`` / ``r_``; measured or stated), else :data:`ASSUMED_OFFSET` (said so in the warning). Offsets the side
file states are used as given.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from toolbox.demo.model import Demonstration

__all__ = ["CONTACT_PARTS", "ASSUMED_OFFSET", "MAX_FLOOR_OFFSET", "LIMB_TOL", "HAND_ANCHOR", "REST_DEFAULTS", "Rest",
           "half_window", "marker_speed", "find_rests", "rest_bears", "OffsetInference", "infer_offsets",
           "contact_parts", "mirror"]

#: the body parts that touch surfaces (robot.yaml's demonstration_markers of COMAN)
CONTACT_PARTS = ("l_ankle", "r_ankle", "l_knee", "r_knee", "l_wrist", "r_wrist", "l_elbow", "r_elbow")
#: [m] contact height of a part that never rests on the floor, nor its mirror: an ankle's
#: marker 7 cm above the sole; a knee's or an elbow's joint centre 3 cm above a surface it
#: kneels or leans on; a wrist's 4 cm above a surface the palm rests on or a rail the hand grips
ASSUMED_OFFSET = {"ankle": 0.07, "knee": 0.03, "wrist": 0.04, "elbow": 0.03}
#: [m] a marker resting higher than this above the floor does not touch it
MAX_FLOOR_OFFSET = 0.15
#: [m] how far the limb beyond a knee or an elbow may reach below the surface it rests on
LIMB_TOL = 0.03
#: [m] how far the hips must move relative to a resting hand for the hand to hold something
HAND_ANCHOR = 0.03
#: a foot bears weight while its knee is at least this fraction of the shank above it
STEEP_SHANK = 0.5
#: the rest detection's defaults (those of suggest_events)
REST_DEFAULTS = {"rest_speed": 0.05, "min_rest_s": 0.25, "window_s": 0.2, "bridge_s": 0.2}

_PROXIMAL = {"l_ankle": "l_knee", "r_ankle": "r_knee"}
_DISTAL = {"l_knee": "l_ankle", "r_knee": "r_ankle", "l_elbow": "l_wrist", "r_elbow": "r_wrist"}


@dataclass(frozen=True)
class Rest:
    """A rest of ``part``: frames ``i0``..``i1`` (``t0``..``t1`` [s]); ``position`` the median of
    its marker over them [m], obstacle frame."""

    part: str
    i0: int
    i1: int
    t0: float
    t1: float
    position: np.ndarray

    @property
    def z(self) -> float:
        return float(self.position[2])


def half_window(n_frames: int, rate_hz: float, window_s: float) -> int:
    """Half the velocity window in frames, at most what the recording holds."""
    return max(1, min(int(round(window_s * rate_hz / 2)), (n_frames - 1) // 2))


def marker_speed(p: np.ndarray, t: np.ndarray, half: int) -> np.ndarray:
    """(T,) speed [m/s] of positions ``p`` (T, 3): central differences over ``2 * half`` frames
    (the ends take the nearest value; two frames: one difference); NaN is infinite."""
    v = np.full(len(t), np.inf)
    if len(t) >= 2 * half + 1:
        v[half:-half] = np.linalg.norm(p[2 * half:] - p[:-2 * half], axis=1) / (t[2 * half:] - t[:-2 * half])
        v[:half], v[-half:] = v[half], v[-half - 1]
    else:  # two frames: one forward difference for both
        v[:] = np.linalg.norm(p[-1] - p[0]) / (t[-1] - t[0])
    return np.where(np.isnan(v), np.inf, v)


def find_rests(demo: Demonstration, part: str, rest_speed: float = 0.05, min_rest_s: float = 0.25,
               window_s: float = 0.2, bridge_s: float = 0.2, **_ignored) -> list[Rest]:
    """The rests of ``part`` (see the module's docstring); other tagging options are ignored."""
    m = demo.markers
    t = m.times
    origin = np.nanmedian(demo.obstacle_origin(), axis=0)
    p = m.marker(part) - origin
    still = np.flatnonzero(marker_speed(p, t, half_window(len(t), m.rate_hz, window_s)) < rest_speed)
    runs: list[list[int]] = []
    for k in still:
        if runs and (k == runs[-1][1] + 1 or t[k] - t[runs[-1][1]] <= bridge_s):
            runs[-1][1] = int(k)
        else:
            runs.append([int(k), int(k)])
    out = []
    for a, b in runs:
        if t[b] - t[a] >= min_rest_s and np.any(np.isfinite(p[a:b + 1, 2])):
            out.append(Rest(part, a, b, float(t[a]), float(t[b]), np.nanmedian(p[a:b + 1], axis=0)))
    return out


def mirror(part: str) -> str:
    """``l_knee`` <-> ``r_knee``; a part without a side is its own mirror."""
    return {"l_": "r_", "r_": "l_"}.get(part[:2], "") + part[2:] if part[:2] in ("l_", "r_") else part


def _median(a: np.ndarray) -> float:
    a = a[np.isfinite(a)]
    return float(np.median(a)) if a.size else float("nan")


def rest_bears(demo: Demonstration, rest: Rest, offsets: dict[str, float]) -> str | None:
    """None when ``rest`` can bear a contact, else why not (the rules of the module's
    docstring; a rule whose other markers the recording lacks is not applied)."""
    pos = demo.markers.positions
    seg = slice(rest.i0, rest.i1 + 1)
    part = rest.part
    if part in _PROXIMAL and _PROXIMAL[part] in pos:
        knee, ankle = pos[_PROXIMAL[part]], pos[part]
        shank = _median(np.linalg.norm(knee - ankle, axis=1))
        if not _median(knee[seg, 2] - ankle[seg, 2]) >= STEEP_SHANK * shank:
            return f"its shank lies flat ({_PROXIMAL[part]} not {STEEP_SHANK:g} shank above it): a kneeling leg"
    elif part in _DISTAL and _DISTAL[part] in pos:
        distal = _DISTAL[part]
        below = (rest.z - offsets.get(part, 0.0)) - (_median(pos[distal][seg, 2]) - offsets.get(distal, 0.0))
        if not below <= LIMB_TOL:
            return f"the {distal} hangs {below:.2f} m below the surface it would rest on"
    elif part.endswith("wrist") and {"l_hip", "r_hip"} <= set(pos):
        rel = 0.5 * (pos["l_hip"][seg] + pos["r_hip"][seg]) - pos[part][seg]
        rel = rel[np.all(np.isfinite(rel), axis=1)]
        moved = float(np.linalg.norm(rel.max(axis=0) - rel.min(axis=0))) if rel.size else 0.0
        if moved < HAND_ANCHOR:
            return f"the body is still around it (the hips move {moved * 100:.1f} cm): a hanging or idle hand"
    return None


def contact_parts(demo: Demonstration, parts=None) -> list[str]:
    """``parts`` (the side file's ``tagging.parts``), else the :data:`CONTACT_PARTS` the
    recording has."""
    if parts:
        return list(parts)
    return [p for p in CONTACT_PARTS if p in demo.markers.positions]


def _assumed(part: str) -> float:
    return ASSUMED_OFFSET.get(part.split("_")[-1], 0.03)


@dataclass
class OffsetInference:
    """The contact heights [m] per part (``parts``: those asked for; ``offsets`` also holds the
    parts their limb rules look at) and how each was found (``how``: ``stated``,
    ``measured``, ``mirror``, ``assumed``; ``why`` the phrase for the warning)."""

    offsets: dict[str, float]
    parts: list[str] = field(default_factory=list)
    how: dict[str, str] = field(default_factory=dict)
    why: dict[str, str] = field(default_factory=dict)

    @property
    def tagged(self) -> dict[str, float]:
        """The offsets of the parts asked for (those tagged): the side file's ``marker_offsets``."""
        return {p: self.offsets[p] for p in self.parts}

    def warning(self, source: str) -> str | None:
        """One line saying what was inferred and how to override it (None: all stated)."""
        inferred = [p for p in self.parts if self.how[p] != "stated"]
        if not inferred:
            return None
        items = "; ".join(f"{p} {self.offsets[p]:.3f} m ({self.why[p]})" for p in inferred)
        return (f"{source}: no marker_offsets for {', '.join(inferred)}; inferred the contact heights from the rests: "
                f"{items}. Set marker_offsets in the side file (<name>.demo.yaml) to override")


def infer_offsets(demo: Demonstration, parts: list[str], rests: dict[str, list[Rest]],
                  stated: dict[str, float] | None = None) -> OffsetInference:
    """Contact heights of ``parts`` (and of the parts their limb rules look at) from their
    ``rests`` (:func:`find_rests`); ``stated`` ones (the side file's) are kept as given."""
    stated = dict(stated or {})
    names = list(dict.fromkeys(list(parts) + [p for p in CONTACT_PARTS if p in demo.markers.positions]))
    provisional = {p: stated.get(p, _assumed(p)) for p in names}
    floor = float(demo.obstacle.floor_z)
    measured: dict[str, tuple[float, Rest]] = {}
    for p in names:
        if p in stated:
            continue
        on_floor = [r for r in rests.get(p, []) if r.z - floor < MAX_FLOOR_OFFSET
                    and rest_bears(demo, r, provisional) is None]
        if on_floor:
            low = min(on_floor, key=lambda r: r.z)
            measured[p] = (low.z - floor, low)
    out = OffsetInference({}, list(parts))
    for p in names:
        if p in stated:
            out.offsets[p], out.how[p], out.why[p] = float(stated[p]), "stated", "the side file's"
        elif p in measured:
            h, r = measured[p]
            out.offsets[p], out.how[p] = h, "measured"
            out.why[p] = f"its lowest rest on the floor, {r.t0:.2f}-{r.t1:.2f} s"
        elif mirror(p) in measured or mirror(p) in stated:
            m = mirror(p)
            out.offsets[p], out.how[p] = (measured[m][0] if m in measured else float(stated[m])), "mirror"
            out.why[p] = f"{m}'s: no rest on the floor"
        else:
            out.offsets[p], out.how[p] = _assumed(p), "assumed"
            out.why[p] = "assumed: neither it nor its mirror rests on the floor"
    return out
