"""Load a demonstration from any supported file, and write all formats at once.

MCAP logs carry everything. Motive CSV and C3D carry only markers, so they come with a small
YAML side file (``<name>.demo.yaml``) giving the obstacle, the marker offsets, the subject and
the tags (or a path to a tags file).
"""
from __future__ import annotations

import warnings
from pathlib import Path

import yaml

from ..errors import DemonstrationError
from .model import Demonstration, Obstacle, fill_gaps

__all__ = ["load_demonstration", "write_all_formats", "FORMATS", "write_side_file"]

FORMATS = {".mcap": "mcap", ".csv": "motive-csv", ".c3d": "c3d"}


def _side_file(path: Path, meta: Path | None) -> dict:
    meta = meta or path.with_name(path.name.rsplit(".", 1)[0] + ".demo.yaml")
    if not meta.is_file():
        raise DemonstrationError(str(path), "side file",
                                 f"{meta} not found: a {path.suffix} file needs the obstacle, marker offsets and tags "
                                 "in a .demo.yaml side file (see docs/demonstrations.md)")
    try:
        data = yaml.safe_load(meta.read_text()) or {}
    except yaml.YAMLError as exc:
        raise DemonstrationError(str(meta), "YAML", str(exc)) from None
    if "obstacle" not in data:
        raise DemonstrationError(str(meta), "obstacle", "missing: {marker, size, offset, floor_z}")
    data["_path"] = meta
    return data


def load_demonstration(path: Path | str, fmt: str | None = None, meta: Path | str | None = None,
                       events: Path | str | None = None, max_gap_s: float = 0.25) -> Demonstration:
    """Read a demonstration; short marker gaps are filled (with a warning)."""
    from .c3d_io import read_c3d
    from .mcap_log import read_demo_mcap
    from .motive_csv import read_motive_csv
    from .tagging import read_events_yaml

    path = Path(path)
    fmt = fmt or FORMATS.get(path.suffix.lower())
    if fmt not in FORMATS.values():
        raise DemonstrationError(str(path), "format",
                                 f"unknown format {fmt or path.suffix!r}; expected one of {', '.join(FORMATS.values())}")
    if not path.is_file():
        raise DemonstrationError(str(path), "file", "not found")
    if fmt == "mcap":
        demo = read_demo_mcap(path)
    else:
        side = _side_file(path, Path(meta) if meta else None)
        markers = read_motive_csv(path) if fmt == "motive-csv" else read_c3d(path)
        tags = side.get("events", [])
        if isinstance(tags, str):
            tags_events = read_events_yaml(Path(side["_path"]).parent / tags)
        else:
            tmp = Path(side["_path"])
            tags_events = read_events_yaml(tmp) if tags else []
        demo = Demonstration(markers, Obstacle.from_dict(side["obstacle"], str(side["_path"])), tags_events,
                             {k: float(v) for k, v in (side.get("marker_offsets") or {}).items()},
                             float(side.get("subject_height", 1.75)), float(side.get("leg_length", 0.0)))
    if events is not None:
        demo.events = read_events_yaml(events)
    demo.markers.require([demo.obstacle.marker])
    demo.markers = fill_gaps(demo.markers, max_gap_s)
    demo.check_events()
    return demo


def write_side_file(demo: Demonstration, path: Path | str) -> Path:
    path = Path(path)
    path.write_text(yaml.safe_dump({
        "obstacle": demo.obstacle.to_dict(), "marker_offsets": demo.marker_offsets,
        "subject_height": demo.subject_height, "leg_length": demo.leg_length,
        "events": [{"time": e.time, "part": e.part, "kind": e.kind, "surface": e.surface} for e in demo.events],
    }, sort_keys=False))
    return path


def write_all_formats(demo: Demonstration, out_dir: Path | str, name: str = "table_climb", stages=None) -> dict:
    """MCAP + Motive CSV + C3D (+ side files) of one demonstration."""
    from .c3d_io import write_c3d
    from .mcap_log import write_demo_mcap
    from .motive_csv import write_motive_csv

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"mcap": write_demo_mcap(demo, out / f"{name}.mcap", stages),
             "motive-csv": write_motive_csv(demo.markers, out / f"{name}.csv"),
             "c3d": write_c3d(demo.markers, out / f"{name}.c3d")}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        paths["side"] = write_side_file(demo, out / f"{name}.demo.yaml")
    return paths
