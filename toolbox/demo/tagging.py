"""Contact tags: read/write them as YAML (the mouse-click equivalent), suggest them from marker
kinematics, and measure how well a suggestion agrees with reference tags."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from toolbox.errors import DemonstrationError
from toolbox.demo.model import ContactEvent, Demonstration
from toolbox.demo.rests import contact_parts, find_rests, half_window, infer_offsets, marker_speed

__all__ = ["read_events_yaml", "events_from_list", "write_events_yaml", "suggest_events", "tag_demonstration",
           "compare_events"]


def read_events_yaml(path: Path | str) -> list[ContactEvent]:
    """A YAML list of ``{time: s, part: marker, kind: make|break, surface: name}`` (or a mapping
    with that list under ``events``)."""
    path = Path(path)
    if not path.is_file():
        raise DemonstrationError(str(path), "file", "not found")
    try:
        items = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise DemonstrationError(str(path), "YAML", str(exc)) from None
    if isinstance(items, dict):
        items = items.get("events")
    return events_from_list(items, str(path))


def events_from_list(items, source: str) -> list[ContactEvent]:
    """Tags from a list of ``{time, part, kind, surface}`` (errors name ``source``)."""
    if not isinstance(items, list):
        raise DemonstrationError(source, "events", "expected a list of {time, part, kind, surface}")
    out = []
    for i, it in enumerate(items):
        if not isinstance(it, dict) or not {"time", "part", "kind"} <= set(it):
            raise DemonstrationError(source, f"events[{i}]", f"expected keys time, part, kind (surface optional), got {it!r}")
        try:
            out.append(ContactEvent(float(it["time"]), str(it["part"]), str(it["kind"]), str(it.get("surface", ""))))
        except (TypeError, ValueError):
            raise DemonstrationError(source, f"events[{i}].time", f"not a number: {it['time']!r}") from None
        except DemonstrationError as exc:
            raise DemonstrationError(source, f"events[{i}].kind", exc.reason) from None
    return out


def write_events_yaml(events: list[ContactEvent], path: Path | str) -> Path:
    path = Path(path)
    path.write_text(yaml.safe_dump({"events": [{"time": e.time, "part": e.part, "kind": e.kind, "surface": e.surface}
                                               for e in events]}, sort_keys=False))
    return path


def suggest_events(demo: Demonstration, parts: list[str] | None = None, rest_speed: float = 0.05,
                   min_rest_s: float = 0.25, height_tol: float = 0.02, window_s: float = 0.2,
                   bridge_s: float = 0.2) -> list[ContactEvent]:
    """Tags from kinematics: a marker is in contact while it rests (speed below ``rest_speed``
    [m/s], from a central difference over ``window_s``) at its contact height (marker offset)
    above a surface (within ``height_tol`` [m] and inside the surface's bounds), for at least
    ``min_rest_s``; interruptions shorter than ``bridge_s`` (noise) are bridged. Contact start =
    make, end = break (none at the end of the recording)."""
    parts = parts or sorted(demo.marker_offsets)
    m = demo.markers
    if not parts:
        raise DemonstrationError(m.source, "marker_offsets", "no body parts to tag: give marker_offsets "
                                                             "(body part -> marker height above a surface [m]) in the side file")
    t = m.times
    # half-window in frames, at most what the recording holds (a recording shorter than the
    # window uses its whole length: central differences over fewer frames)
    half = half_window(len(t), m.rate_hz, window_s)
    origin = np.nanmedian(demo.obstacle_origin(), axis=0)
    surfaces = demo.obstacle.surfaces()
    events = []
    for part in parts:
        p = m.marker(part) - origin
        v = marker_speed(p, t, half)
        offset = demo.marker_offsets.get(part, 0.0)
        label = np.full(len(t), "", dtype=object)
        for name, (z, lo, hi) in surfaces.items():
            inside = np.all((p[:, :2] >= lo) & (p[:, :2] <= hi), axis=1)
            near = np.abs(p[:, 2] - z - offset) < height_tol
            label[(label == "") & inside & near & (v < rest_speed)] = name
        runs = []  # [start, end, label] of constant non-empty label
        for k in range(len(t)):
            if label[k] == "":
                continue
            if runs and runs[-1][2] == label[k] and t[k] - t[runs[-1][1]] <= bridge_s:
                runs[-1][1] = k
            else:
                runs.append([k, k, label[k]])
        for a, b, name in runs:
            if t[b] - t[a] >= min_rest_s:
                events.append(ContactEvent(float(t[a]), part, "make", str(name)))
                if b < len(t) - 1:
                    events.append(ContactEvent(float(t[b]), part, "break", str(name)))
    events.sort(key=lambda e: (e.time, e.part))
    return events


def tag_demonstration(demo: Demonstration) -> list[ContactEvent]:
    """``climb demo tag``: :func:`suggest_events` with the recording's tagging options (the side
    file's ``tagging``), on the parts ``tagging.parts`` names, else those ``marker_offsets``
    names, else every contact part the recording has. A part without a marker offset gets its
    contact height inferred from its rests (:func:`toolbox.demo.rests.infer_offsets`), said in
    a warning naming the side-file key that overrides it."""
    import dataclasses
    import warnings

    opts = dict(demo.meta.get("tagging") or {})
    parts = list(opts.get("parts") or sorted(demo.marker_offsets) or contact_parts(demo))
    if not parts:
        from toolbox.demo.rests import CONTACT_PARTS

        raise DemonstrationError(demo.markers.source, "markers",
                                 f"no body parts to tag: the recording has none of {', '.join(CONTACT_PARTS)}; map "
                                 "its labels with 'markers' in the side file (climb demo map FILE writes one), or "
                                 "name them in marker_offsets / tagging.parts")
    if any(p not in demo.marker_offsets for p in parts):
        names = set(parts) | set(contact_parts(demo))
        rests = {p: find_rests(demo, p, **opts) for p in names}
        inferred = infer_offsets(demo, parts, rests, demo.marker_offsets)
        warnings.warn(inferred.warning(demo.markers.source), stacklevel=2)
        demo = dataclasses.replace(demo, marker_offsets=inferred.tagged)
    opts["parts"] = parts
    return suggest_events(demo, **opts)


def compare_events(reference: list[ContactEvent], suggested: list[ContactEvent]) -> dict:
    """Match events by (part, kind) in time order; returns per-event time errors [s] and the
    unmatched ones."""
    matched, missing = [], []
    pool = list(suggested)
    for e in sorted(reference, key=lambda e: e.time):
        cands = [s for s in pool if s.part == e.part and s.kind == e.kind]
        if not cands:
            missing.append(e)
            continue
        best = min(cands, key=lambda s: abs(s.time - e.time))
        pool.remove(best)
        matched.append({"part": e.part, "kind": e.kind, "time": e.time, "suggested": best.time,
                        "error_s": best.time - e.time, "surface_ok": best.surface == e.surface or not e.surface})
    errors = np.array([abs(m["error_s"]) for m in matched]) if matched else np.zeros(0)
    return {"matched": matched, "missing": missing, "extra": pool,
            "max_abs_error_s": float(errors.max()) if errors.size else float("nan"),
            "median_abs_error_s": float(np.median(errors)) if errors.size else float("nan")}
