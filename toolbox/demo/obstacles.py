"""Obstacles inferred from where the body rests above the floor: axis-aligned boxes.

Evidence: the rests (:mod:`toolbox.demo.rests`; found without bridging interruptions, so that a
hand pausing at two heights on one rail gives two rests) of the tagged body parts that can bear
a contact and whose contact point (the rest's median marker position less the part's marker offset) is
more than :data:`MIN_RISE` above the floor. Two rests are on one surface when their contact
heights differ by at most :data:`LEVEL_TOL` and they are at most :data:`LINK_XY` apart
horizontally (and so, in chains, are the rests linked to them). Each surface is a box:

- **top**: the median of its rests' contact heights;
- **extent** (x, y): centred on the median of the rests' positions, half-sizes :data:`PADS` (the
  largest among the parts resting on it), grown to cover every rest's position by
  :data:`COVER`; the treads a foot stands on (``step<k>``) that overlap across (y) are one
  flight, each as wide as the flight: every foot rest on any of them padded across (a stair or
  a ladder is as wide on each step);
- **name and height**: a box a foot rests on is ``step<k>`` (k by height), one only hands hold
  is ``<l|r>_hold<k>`` (one hand) or ``hold<k>`` (both), all a :data:`BOARD` thick (a ladder's
  tread or rail, which the legs pass behind and below); any other (knees or elbows rest on it)
  is ``table`` (then ``table2``, ...), a block down to the floor.

The boxes come in that order: steps, tables, holds; the first is the one a scenario's
``environment.boxes: {scaled: {front_x}}`` places at ``front_x``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from toolbox.demo.model import DemoBox, Demonstration
from toolbox.demo.rests import Rest, rest_bears

__all__ = ["MIN_RISE", "LEVEL_TOL", "LINK_XY", "PADS", "COVER", "BOARD", "InferredBox", "infer_boxes",
           "compare_boxes"]

#: [m] a contact point less than this above the floor is on the floor
MIN_RISE = 0.05
#: [m] rests whose contact heights differ by at most this can be on one surface (one hand's
#: grips on one rail of the CMU ladder spread 6 cm)
LEVEL_TOL = 0.08
#: [m] and at most this far apart horizontally (about a forearm)
LINK_XY = 0.3
#: [m] half-sizes (x, y) of the patch a resting part needs: a foot the 0.14 m tread of a step
#: ladder (the ball of the foot fits on it) and 0.15 m to each side; a hand, knee or elbow a
#: 0.2 m square (a hold COMAN's palm fits on once scaled)
PADS = {"ankle": (0.07, 0.15), "wrist": (0.10, 0.10), "knee": (0.10, 0.10), "elbow": (0.10, 0.10)}
#: [m] a box covers each of its rests' positions by at least this
COVER = 0.03
#: [m] thickness of a step or a hold
BOARD = 0.03


@dataclass
class InferredBox:
    """A box (``box``: name, centre, size [m], obstacle frame), its ``kind`` (step, table,
    hold) and the ``rests`` it was fitted to."""

    box: DemoBox
    kind: str
    rests: list[Rest]

    @property
    def parts(self) -> list[str]:
        return sorted({r.part for r in self.rests})

    def to_side(self) -> dict:
        """``{name, center, size}`` as the side file's ``obstacles`` hold them (mm rounded)."""
        return {"name": self.box.name, "center": [round(float(v), 3) for v in self.box.offset],
                "size": [round(float(v), 3) for v in self.box.size]}


def _components(ev: list[tuple[Rest, float]]) -> list[list[int]]:
    """Indices of ``ev`` grouped by the linking rule (connected components)."""
    parent = list(range(len(ev)))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, (ri, hi) in enumerate(ev):
        for j in range(i + 1, len(ev)):
            rj, hj = ev[j]
            if abs(hi - hj) <= LEVEL_TOL and np.hypot(*(ri.position[:2] - rj.position[:2])) <= LINK_XY:
                parent[root(i)] = root(j)
    groups: dict[int, list[int]] = {}
    for i in range(len(ev)):
        groups.setdefault(root(i), []).append(i)
    return list(groups.values())


def _extent(rests: list[Rest]) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) xy corners [m] of the box over ``rests``."""
    xy = np.array([r.position[:2] for r in rests])
    pad = np.max([PADS.get(r.part.split("_")[-1], (0.10, 0.10)) for r in rests], axis=0)
    centre = np.median(xy, axis=0)
    return np.minimum(centre - pad, xy.min(axis=0) - COVER), np.maximum(centre + pad, xy.max(axis=0) + COVER)


def _kind(rests: list[Rest]) -> str:
    parts = {r.part for r in rests}
    if any(p.endswith("ankle") for p in parts):
        return "step"
    if all(p.endswith("wrist") for p in parts):
        return "hold"
    return "table"


def _widen_flights(found: list[dict]) -> None:
    """Steps overlapping across (y) are one flight: each takes the flight's lateral extent, that
    of every foot rest on it padded across (and the steps' own)."""
    steps = [f for f in found if f["kind"] == "step"]
    flights: list[list[dict]] = []
    for f in sorted(steps, key=lambda f: f["lo"][1]):
        if flights and f["lo"][1] <= max(g["hi"][1] for g in flights[-1]):
            flights[-1].append(f)
        else:
            flights.append([f])
    for flight in flights:
        ys = [r.position[1] for f in flight for r in f["rests"]]
        pad = max(PADS.get(r.part.split("_")[-1], (0.10, 0.10))[1] for f in flight for r in f["rests"])
        lo = min(min(ys) - pad, *(f["lo"][1] for f in flight))
        hi = max(max(ys) + pad, *(f["hi"][1] for f in flight))
        for f in flight:
            f["lo"][1], f["hi"][1] = lo, hi


def _named(found: list[dict], floor: float) -> list[InferredBox]:
    out = []
    order = {"step": 0, "table": 1, "hold": 2}
    counts: dict[str, int] = {}
    for f in sorted(found, key=lambda f: (order[f["kind"]], f["side"], f["top"])):
        stem = {"step": "step", "table": "table", "hold": f"{f['side']}_hold" if f["side"] else "hold"}[f["kind"]]
        counts[stem] = counts.get(stem, 0) + 1
        k = counts[stem]
        name = f"{stem}{k}" if f["kind"] != "table" or k > 1 else "table"
        height = BOARD if f["kind"] != "table" else f["top"] - floor
        centre = np.array([*(0.5 * (f["lo"] + f["hi"])), f["top"] - height / 2])
        size = np.array([*(f["hi"] - f["lo"]), height])
        out.append(InferredBox(DemoBox(name, centre, size), f["kind"], f["rests"]))
    return out


def infer_boxes(demo: Demonstration, rests: dict[str, list[Rest]], offsets: dict[str, float],
                parts: list[str]) -> tuple[list[InferredBox], list[tuple[Rest, str]]]:
    """The boxes the rests of ``parts`` above the floor imply (the module's rules), and the rests
    left out with the reason (a rest that cannot bear a contact)."""
    floor = float(demo.obstacle.floor_z)
    ev: list[tuple[Rest, float]] = []
    left_out = []
    for part in parts:
        for r in rests.get(part, []):
            h = r.z - offsets.get(part, 0.0)
            if h - floor <= MIN_RISE:
                continue
            why = rest_bears(demo, r, offsets)
            if why is None:
                ev.append((r, h))
            else:
                left_out.append((r, why))
    found = []
    for idx in _components(ev):
        rs = [ev[i][0] for i in idx]
        lo, hi = _extent(rs)
        kind = _kind(rs)
        found.append({"kind": kind, "rests": rs, "lo": lo, "hi": hi, "top": float(np.median([ev[i][1] for i in idx])),
                      "side": rs[0].part[0] if kind == "hold" and len({r.part for r in rs}) == 1 else ""})
    _widen_flights(found)
    return _named(found, floor), left_out


def compare_boxes(inferred: list[DemoBox], stated: list[DemoBox]) -> list[dict]:
    """Per stated box, the inferred box of the same name (else the one whose centre is nearest)
    and the differences [m]: ``top`` (inferred - stated), ``lower`` / ``upper`` (x, y corners)
    and ``size`` (x, y, z), ``worst`` the largest absolute one of top and corners."""
    rows = []
    for s in stated:
        if not inferred:
            rows.append({"stated": s.name, "inferred": None})
            continue
        same = [b for b in inferred if b.name == s.name]
        b = same[0] if same else min(inferred, key=lambda b: float(np.linalg.norm(b.offset - s.offset)))
        lower = (b.offset[:2] - b.size[:2] / 2) - (s.offset[:2] - s.size[:2] / 2)
        upper = (b.offset[:2] + b.size[:2] / 2) - (s.offset[:2] + s.size[:2] / 2)
        top = b.top_z - s.top_z
        rows.append({"stated": s.name, "inferred": b.name, "top": float(top), "lower": lower.tolist(),
                     "upper": upper.tolist(), "size": (b.size - s.size).tolist(),
                     "worst": float(max(abs(top), *np.abs(lower), *np.abs(upper)))})
    return rows
