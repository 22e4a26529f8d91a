"""The canonical demonstration log: MCAP with JSON messages.

Topics:

- ``/markers`` — ``foxglove.SceneUpdate``: one entity per marker (id = marker name, one sphere)
  per capture frame; occluded markers are left out of that frame. Open the file in Foxglove's 3D
  panel to watch the markers move.
- ``/contact_events`` — ``toolbox.ContactEvent`` {time, part, kind, surface}.
- ``/log`` — ``foxglove.Log``: the same events as readable text.
- ``/stages`` — ``toolbox.ContactStage`` (when stages are given).
- metadata ``demonstration``: rate, obstacle, marker offsets, subject height and leg length.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from toolbox.errors import DemonstrationError
from toolbox.io.mcap_json import JsonMcapWriter, iter_json_messages, read_metadata, time_dict
from toolbox.demo.model import ContactEvent, Demonstration, MarkerData, Obstacle

__all__ = ["write_demo_mcap", "read_demo_mcap", "EVENT_SCHEMA", "STAGE_SCHEMA"]

EVENT_SCHEMA = {"title": "toolbox.ContactEvent", "type": "object",
                "properties": {"time": {"type": "number"}, "part": {"type": "string"},
                               "kind": {"enum": ["make", "break"]}, "surface": {"type": "string"}},
                "required": ["time", "part", "kind"]}
STAGE_SCHEMA = {"title": "toolbox.ContactStage", "type": "object",
                "properties": {"index": {"type": "integer"}, "t_start": {"type": "number"}, "t_end": {"type": "number"},
                               "contacts": {"type": "array", "items": {"type": "string"}},
                               "surfaces": {"type": "object"}, "references": {"type": "object"}}}
_COLORS = {"l_": {"r": 0.2, "g": 0.4, "b": 1.0, "a": 1.0}, "r_": {"r": 1.0, "g": 0.5, "b": 0.1, "a": 1.0}}


def write_demo_mcap(demo: Demonstration, path: Path | str, stages=None) -> Path:
    path = Path(path)
    m = demo.markers
    with JsonMcapWriter(path) as w:
        w.metadata("demonstration", {
            "rate_hz": m.rate_hz, "obstacle": demo.obstacle.to_dict(), "marker_offsets": demo.marker_offsets,
            "subject_height": demo.subject_height, "leg_length": demo.leg_length, "units": "m", "up_axis": "z",
            "source": m.source, **{f"meta.{k}": v for k, v in demo.meta.items()}})
        names = m.names
        for i, t in enumerate(m.times):
            entities = []
            for name in names:
                p = m.positions[name][i]
                if np.isnan(p).any():
                    continue
                color = _COLORS.get(name[:2], {"r": 0.6, "g": 0.6, "b": 0.6, "a": 1.0})
                entities.append({
                    "timestamp": time_dict(t), "frame_id": "world", "id": name, "lifetime": {"sec": 0, "nsec": 0},
                    "frame_locked": False, "metadata": [],
                    "spheres": [{"pose": {"position": {"x": float(p[0]), "y": float(p[1]), "z": float(p[2])},
                                          "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
                                 "size": {"x": 0.03, "y": 0.03, "z": 0.03}, "color": color}]})
            w.write("/markers", "foxglove.SceneUpdate", float(t),
                    {"deletions": [], "entities": entities, "frame": i, "time": float(t)})
        for e in demo.events:
            w.write("/contact_events", "toolbox.ContactEvent", e.time,
                    {"time": e.time, "part": e.part, "kind": e.kind, "surface": e.surface}, EVENT_SCHEMA)
            w.write("/log", "foxglove.Log", e.time,
                    {"timestamp": time_dict(e.time), "level": 2, "name": "tagging", "file": "", "line": 0,
                     "message": f"{e.kind} {e.part}" + (f" on {e.surface}" if e.surface else "")})
        for st in stages or []:
            w.write("/stages", "toolbox.ContactStage", st.t_start, st.to_dict(), STAGE_SCHEMA)
    return path


def read_demo_mcap(path: Path | str) -> Demonstration:
    path = Path(path)
    if not path.is_file():
        raise DemonstrationError(str(path), "file", "not found")
    try:
        meta = read_metadata(path, "demonstration")
        frames = list(iter_json_messages(path, ["/markers"]))
        events = [ContactEvent(float(msg["time"]), str(msg["part"]), str(msg["kind"]), str(msg.get("surface", "")))
                  for _, _, msg in iter_json_messages(path, ["/contact_events"])]
    except DemonstrationError:
        raise
    except Exception as exc:  # truncated or foreign files raise many mcap errors
        raise DemonstrationError(str(path), "MCAP", f"cannot be read ({type(exc).__name__}: {exc})") from None
    if meta is None:
        raise DemonstrationError(str(path), "metadata 'demonstration'", "missing: not a toolbox demonstration log")
    if not frames:
        raise DemonstrationError(str(path), "topic /markers", "has no messages")
    times = np.array([float(msg.get("time", t)) for _, t, msg in frames])
    names: list[str] = []
    for _, _, msg in frames:
        for ent in msg["entities"]:
            if ent["id"] not in names:
                names.append(ent["id"])
    pos = {n: np.full((len(frames), 3), np.nan) for n in names}
    for i, (_, _, msg) in enumerate(frames):
        for ent in msg["entities"]:
            p = ent["spheres"][0]["pose"]["position"]
            pos[ent["id"]][i] = (p["x"], p["y"], p["z"])
    markers = MarkerData(times, pos, float(meta["rate_hz"]), str(path))
    return Demonstration(markers, Obstacle.from_dict(meta["obstacle"], str(path)), events,
                         {k: float(v) for k, v in meta.get("marker_offsets", {}).items()},
                         float(meta.get("subject_height", 1.75)), float(meta.get("leg_length", 0.0)),
                         {k[5:]: v for k, v in meta.items() if k.startswith("meta.")})
