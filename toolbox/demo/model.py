"""The demonstration data model: marker trajectories, contact events, contact stages.

Conventions: positions in metres, world frame Z up, time in seconds. Missing samples
(occlusions) are NaN. The obstacle frame has its origin at the obstacle reference marker and the
world's axes; :class:`Obstacle` gives the box in that frame.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from toolbox.errors import DemonstrationError

__all__ = ["FORMATS", "MarkerData", "ContactEvent", "ContactStage", "Obstacle", "DemoBox", "Demonstration", "fill_gaps"]

#: file suffix -> recording format read by toolbox.demo.io.load_demonstration
FORMATS = {".mcap": "mcap", ".csv": "motive-csv", ".c3d": "c3d", ".bvh": "bvh"}


@dataclass
class MarkerData:
    """Marker trajectories: ``times`` (T,) [s] strictly increasing; ``positions[name]`` (T, 3) [m].

    ``other``: points of the file that are not marker positions (a C3D's model outputs: angles,
    forces, moments, powers), (T, 3) in the file's own units and axes, never used as markers;
    ``other_kinds[label]`` says which (``"angles"``, ``"forces"``, ...)."""

    times: np.ndarray
    positions: dict[str, np.ndarray]
    rate_hz: float
    source: str = "<memory>"
    other: dict[str, np.ndarray] = field(default_factory=dict)
    other_kinds: dict[str, str] = field(default_factory=dict)

    def __post_init__(self):
        self.times = np.asarray(self.times, dtype=float)
        if self.times.ndim != 1 or self.times.size < 2:
            raise DemonstrationError(self.source, "times", f"expected at least 2 samples, got shape {self.times.shape}")
        if not np.all(np.isfinite(self.times)):
            bad = int(np.flatnonzero(~np.isfinite(self.times))[0])
            raise DemonstrationError(self.source, "times", f"non-finite timestamp at frame {bad}")
        d = np.diff(self.times)
        if np.any(d == 0):
            k = int(np.flatnonzero(d == 0)[0])
            raise DemonstrationError(self.source, "times", f"duplicate timestamp {self.times[k]:.6f} s at frames {k} and {k + 1}")
        if np.any(d < 0):
            k = int(np.flatnonzero(d < 0)[0])
            raise DemonstrationError(self.source, "times",
                                     f"timestamps not sorted: frame {k + 1} ({self.times[k + 1]:.6f} s) "
                                     f"comes before frame {k} ({self.times[k]:.6f} s)")
        for name, arr in list(self.positions.items()):
            arr = np.asarray(arr, dtype=float)
            if arr.shape != (self.times.size, 3):
                raise DemonstrationError(self.source, f"marker '{name}'",
                                         f"expected shape ({self.times.size}, 3), got {arr.shape}")
            if np.all(np.isnan(arr)):
                raise DemonstrationError(self.source, f"marker '{name}'", "has no valid sample (all NaN)")
            self.positions[name] = arr

    @property
    def names(self) -> list[str]:
        return list(self.positions)

    def marker(self, name: str) -> np.ndarray:
        if name not in self.positions:
            raise DemonstrationError(self.source, f"marker '{name}'",
                                     f"not in the recording; markers: {', '.join(self.names)}")
        return self.positions[name]

    def require(self, names) -> None:
        missing = [n for n in names if n not in self.positions]
        if missing:
            raise DemonstrationError(self.source, "markers",
                                     f"missing {', '.join(missing)}; the recording has {', '.join(self.names)}")


@dataclass(frozen=True)
class ContactEvent:
    """A tag: at ``time`` [s] the body part ``part`` (a marker name) makes or breaks contact."""

    time: float
    part: str
    kind: str  # "make" | "break"
    surface: str = ""

    def __post_init__(self):
        if self.kind not in ("make", "break"):
            raise DemonstrationError("events", f"event for '{self.part}' at {self.time} s",
                                     f"kind must be 'make' or 'break', got {self.kind!r}")


@dataclass
class ContactStage:
    """A contact stage: from ``t_start`` to ``t_end`` [s], the active ``contacts`` (body parts),
    the surface each touches, and each one's reference position [m] in the obstacle frame (the
    median marker position over the stage's quiet part)."""

    index: int
    t_start: float
    t_end: float
    contacts: tuple[str, ...]
    surfaces: dict[str, str]
    references: dict[str, np.ndarray]
    made: tuple[str, ...] = ()
    broken_before_next: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        return {"index": self.index, "t_start": self.t_start, "t_end": self.t_end,
                "contacts": list(self.contacts), "surfaces": dict(self.surfaces),
                "references": {k: [float(x) for x in v] for k, v in self.references.items()},
                "made": list(self.made), "broken_before_next": list(self.broken_before_next)}


@dataclass(frozen=True)
class DemoBox:
    """One box of a demonstration's obstacles, in the obstacle frame: ``offset`` its centre,
    ``size`` [m] (depth along x, width along y, height along z). Its top is a surface named
    ``name``."""

    name: str
    offset: np.ndarray
    size: np.ndarray

    @property
    def top_z(self) -> float:
        return float(self.offset[2] + self.size[2] / 2)

    @property
    def front_top(self) -> np.ndarray:
        """Centre of the top front edge (-x side) [m], obstacle frame."""
        return np.array([self.offset[0] - self.size[0] / 2, self.offset[1], self.top_z])


@dataclass
class Obstacle:
    """The demonstration's obstacles in the obstacle frame.

    The obstacle frame has the world's axes and its origin at the reference marker ``marker``
    (the synthetic table's top front edge centre) or, when ``marker`` is None, at the
    recording's world origin. The first box is ``name`` with ``size`` and ``offset`` (its centre)
    [m]; ``others`` are further boxes (:class:`DemoBox`), e.g. the steps of a ladder. The floor
    lies at z = ``floor_z``. An obstacle without boxes (``size`` None) is a bare floor: a
    recording imported without a side file."""

    marker: Optional[str]
    size: Optional[np.ndarray] = None
    offset: Optional[np.ndarray] = None
    floor_z: float = 0.0
    name: str = "table"
    others: tuple = ()

    @property
    def boxes(self) -> list[DemoBox]:
        first = [DemoBox(self.name, np.asarray(self.offset, float), np.asarray(self.size, float))] \
            if self.size is not None else []
        return first + list(self.others)

    @property
    def top_z(self) -> float:
        """Top of the first box [m], obstacle frame (the floor's height without boxes)."""
        boxes = self.boxes
        return boxes[0].top_z if boxes else float(self.floor_z)

    def surfaces(self) -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
        """name -> (height z, xy lower bound, xy upper bound) of horizontal surfaces, obstacle frame."""
        out = {}
        for b in self.boxes:
            out[b.name] = (b.top_z, b.offset[:2] - b.size[:2] / 2, b.offset[:2] + b.size[:2] / 2)
        out["floor"] = (float(self.floor_z), np.full(2, -np.inf), np.full(2, np.inf))
        return out

    def to_dict(self) -> dict:
        d: dict = {"marker": self.marker, "floor_z": float(self.floor_z)}
        if self.size is not None:
            d.update(size=[float(x) for x in self.size], offset=[float(x) for x in self.offset])
            if self.name != "table":
                d["name"] = self.name
        if self.others:
            d["boxes"] = [{"name": b.name, "size": [float(x) for x in b.size], "offset": [float(x) for x in b.offset]}
                          for b in self.others]
        return d

    @classmethod
    def from_dict(cls, d: dict, source: str = "metadata") -> "Obstacle":
        """``{marker, size, offset, floor_z, name?, boxes?: [{name, size, offset}]}``."""
        try:
            others = tuple(DemoBox(str(b["name"]), np.asarray(b["offset"], float).reshape(3),
                                   np.asarray(b["size"], float).reshape(3)) for b in d.get("boxes") or [])
            size = np.asarray(d["size"], float).reshape(3) if d.get("size") is not None else None
            offset = np.asarray(d["offset"], float).reshape(3) if size is not None else None
            marker = d["marker"]
            return cls(None if marker is None else str(marker), size, offset, float(d["floor_z"]),
                       str(d.get("name", "table")), others)
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise DemonstrationError(source, "obstacle", f"expected marker, size, offset, floor_z; got {d!r} ({exc})") from None


@dataclass
class Demonstration:
    """A recording with its obstacle, tags and what the markers stand for.

    ``marker_offsets[name]``: height [m] of the marker above the surface when that body part is
    in contact (skin + marker radius), used to place contact references on the surface."""

    markers: MarkerData
    obstacle: Obstacle
    events: list[ContactEvent] = field(default_factory=list)
    marker_offsets: dict[str, float] = field(default_factory=dict)
    subject_height: float = 1.75
    leg_length: float = 0.0
    meta: dict = field(default_factory=dict)

    def obstacle_origin(self) -> np.ndarray:
        """(T, 3) positions of the obstacle marker (gaps filled); zeros when the obstacle frame is
        the recording's world frame (no marker)."""
        if self.obstacle.marker is None:
            return np.zeros((self.markers.times.size, 3))
        return self.markers.marker(self.obstacle.marker)

    def in_obstacle_frame(self, name: str) -> np.ndarray:
        origin = np.nanmedian(self.obstacle_origin(), axis=0)
        return self.markers.marker(name) - origin

    def check_events(self, events: Optional[list[ContactEvent]] = None) -> None:
        events = self.events if events is None else events
        t0, t1 = self.markers.times[0], self.markers.times[-1]
        for e in events:
            if not (t0 - 1e-9 <= e.time <= t1 + 1e-9):
                raise DemonstrationError(self.markers.source, f"event {e.kind} '{e.part}' at {e.time:.3f} s",
                                         f"outside the recording [{t0:.3f}, {t1:.3f}] s")
            if e.part not in self.markers.positions:
                raise DemonstrationError(self.markers.source, f"event {e.kind} '{e.part}' at {e.time:.3f} s",
                                         f"no marker named '{e.part}'; markers: {', '.join(self.markers.names)}")


def fill_gaps(markers: MarkerData, max_gap_s: float = 0.25) -> MarkerData:
    """Linear interpolation over NaN gaps no longer than ``max_gap_s``; warns with the count per
    marker. Longer gaps (and gaps at the ends) are left NaN, with a warning saying so."""
    out = {}
    t = markers.times
    for name, arr in markers.positions.items():
        arr = arr.copy()
        bad = np.isnan(arr).any(axis=1)
        if not bad.any():
            out[name] = arr
            continue
        filled = kept = 0
        idx = np.flatnonzero(bad)
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        good = np.flatnonzero(~bad)
        for run in runs:
            a, b = run[0], run[-1]
            inside = a > 0 and b < len(t) - 1
            if inside and t[b + 1] - t[a - 1] <= max_gap_s + 1e-9:
                for k in range(3):
                    arr[run, k] = np.interp(t[run], t[good], arr[good, k])
                filled += len(run)
            else:
                kept += len(run)
        if filled:
            warnings.warn(f"{markers.source}: marker '{name}': filled {filled} missing frame(s) by linear interpolation",
                          stacklevel=2)
        if kept:
            warnings.warn(f"{markers.source}: marker '{name}': {kept} missing frame(s) in gaps longer than "
                          f"{max_gap_s} s or at the ends left as NaN", stacklevel=2)
        out[name] = arr
    return MarkerData(t.copy(), out, markers.rate_hz, markers.source, dict(markers.other), dict(markers.other_kinds))
