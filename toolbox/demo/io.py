"""Load a demonstration from any supported file, and write all formats at once.

MCAP logs carry everything. Motive CSV, C3D and BVH carry only markers (or joints); what they
cannot say comes from a small YAML side file (``<name>.demo.yaml``, keys :data:`SIDE_KEYS`): the
marker mapping, axes and units where the file does not state them, the obstacles, the marker
offsets, the subject and the tags (or a path to a tags file). Import and plotting need no side
file; tagging and planning do.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import yaml

from toolbox.errors import DemonstrationError
from toolbox.demo.model import FORMATS, Demonstration, DemoBox, MarkerData, Obstacle, fill_gaps

__all__ = ["load_demonstration", "write_all_formats", "FORMATS", "SIDE_KEYS", "write_side_file", "read_side_file",
           "read_markers", "check_side_keys", "obstacle_from_side"]

#: side-file key -> what it holds (docs/demonstrations.md); any other key is an error
SIDE_KEYS: dict[str, str] = {
    "markers": "{body part: label in the file}, e.g. {l_knee: LKNE}",
    "up_axis": "the file's up axis: x, y or z, optionally signed",
    "forward_axis": "the file's forward (climbing) axis",
    "units": "length unit of the file (mm, cm, m, in) or metres per unit",
    "obstacle": "{marker, size, offset, floor_z}: one box relative to an obstacle marker",
    "obstacles": "[{name, center, size}] boxes in the recording's frame [m]",
    "floor_z": "floor height in the recording's frame [m] (with obstacles)",
    "marker_offsets": "{body part: height [m] of its marker above a surface it touches}",
    "subject_height": "[m]",
    "leg_length": "hip to floor [m]",
    "events": "tags: a list of {time, part, kind, surface} or a tags YAML file",
    "tagging": "options of suggest_events: rest_speed, height_tol, min_rest_s, window_s, bridge_s, parts",
    "source": "where the recording comes from", "attribution": "credit the recording's authors",
    "license": "the recording's license", "notes": "free text",
}
_TAGGING = ("rest_speed", "height_tol", "min_rest_s", "window_s", "bridge_s", "parts")


def _side_path(path: Path) -> Path:
    return path.with_name(path.name.rsplit(".", 1)[0] + ".demo.yaml")


def read_side_file(path: Path, meta: Path | None = None, required: bool = False) -> dict:
    """The side file of ``path`` (``meta`` or ``<name>.demo.yaml`` beside it) as a dict, keys
    checked against :data:`SIDE_KEYS`; ``{}`` when there is none and none is ``required``."""
    given = meta is not None
    meta = meta or _side_path(path)
    if not meta.is_file():
        if given or required:
            raise DemonstrationError(str(path), "side file",
                                     f"{meta} not found: a {path.suffix} file needs the obstacle, marker offsets and tags "
                                     "in a .demo.yaml side file (see docs/demonstrations.md)")
        return {}
    try:
        data = yaml.safe_load(meta.read_text()) or {}
    except yaml.YAMLError as exc:
        raise DemonstrationError(str(meta), "YAML", str(exc)) from None
    if not isinstance(data, dict):
        raise DemonstrationError(str(meta), "side file", f"expected a mapping of keys, got {type(data).__name__}")
    check_side_keys(data, str(meta))
    data["_path"] = meta
    return data


def check_side_keys(data: dict, source: str, prefix: str = "") -> None:
    """Unknown side-file keys raise, with "did you mean"."""
    from toolbox.demo.mapping import did_you_mean

    for k in data:
        if k not in SIDE_KEYS and not str(k).startswith("_"):
            raise DemonstrationError(source, f"{prefix}{k}", f"unknown key{did_you_mean(k, SIDE_KEYS)}; "
                                                             f"side-file keys: {', '.join(SIDE_KEYS)}")
    if "obstacle" in data and "obstacles" in data:
        raise DemonstrationError(source, f"{prefix}obstacles", "give either 'obstacle' (one box at a marker) or "
                                                               "'obstacles' (boxes in the recording's frame), not both")
    tagging = data.get("tagging")
    if tagging is not None:
        if not isinstance(tagging, dict):
            raise DemonstrationError(source, f"{prefix}tagging", f"expected {{{', '.join(_TAGGING)}}}, got {tagging!r}")
        for k in tagging:
            if k not in _TAGGING:
                raise DemonstrationError(source, f"{prefix}tagging.{k}",
                                         f"unknown option{did_you_mean(k, _TAGGING)}; options: {', '.join(_TAGGING)}")


def obstacle_from_side(side: dict, source: str) -> Obstacle:
    """Obstacle from ``obstacle`` (legacy: one box at a marker), ``obstacles`` (boxes in the
    recording's frame) or neither (a bare floor at ``floor_z``)."""
    if "obstacle" in side:
        return Obstacle.from_dict(side["obstacle"], source)
    floor = side.get("floor_z", 0.0)
    if isinstance(floor, bool) or not isinstance(floor, (int, float)):
        raise DemonstrationError(source, "floor_z", f"expected a height [m], got {floor!r}")
    items = side.get("obstacles") or []
    if not isinstance(items, list):
        raise DemonstrationError(source, "obstacles", f"expected a list of {{name, center, size}}, got {items!r}")
    boxes = []
    for i, it in enumerate(items):
        key = f"obstacles[{i}]"
        if not isinstance(it, dict) or not {"name", "center", "size"} <= set(it) or set(it) - {"name", "center", "size"}:
            raise DemonstrationError(source, key, f"expected {{name, center: [x, y, z], size: [dx, dy, dz]}} [m], got {it!r}")
        vals = {}
        for k in ("center", "size"):
            try:
                v = np.asarray(it[k], dtype=float)
            except (TypeError, ValueError):
                v = np.zeros(0)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise DemonstrationError(source, f"{key}.{k}", f"expected three numbers [m], got {it[k]!r}")
            vals[k] = v
        if np.any(vals["size"] <= 0):
            raise DemonstrationError(source, f"{key}.size", f"expected positive lengths [m], got {it['size']!r}")
        name = str(it["name"])
        if name == "floor" or name in [b.name for b in boxes]:
            raise DemonstrationError(source, f"{key}.name", f"'{name}' is taken (the floor, or an earlier box)")
        boxes.append(DemoBox(name, vals["center"], vals["size"]))
    if not boxes:
        return Obstacle(None, None, None, float(floor))
    return Obstacle(None, boxes[0].size, boxes[0].offset, float(floor), boxes[0].name, tuple(boxes[1:]))


def _number(side: dict, key: str, default: float, source: str) -> float:
    v = side.get(key, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0:
        raise DemonstrationError(source, key, f"expected a length [m] >= 0, got {v!r}")
    return float(v)


def _read_bvh_inferred(path: Path, units, up, forward) -> MarkerData:
    """A BVH file's joints [m, toolbox axes]: the side file's units and axes where given, the
    others inferred from the skeleton (:mod:`toolbox.demo.infer`) with a warning saying what
    and how to override; metres when no unit makes the skeleton human-sized (warned)."""
    from toolbox.demo.axes import CMU_UNITS, length_scale, parse_axis
    from toolbox.demo.bvh import bvh_markers, bvh_positions, looks_like_cmu, parse_bvh
    from toolbox.demo.infer import HUMAN_HEIGHT, infer_frame, inferred_warning

    for value, key in ((up, "up_axis"), (forward, "forward_axis")):
        if value is not None:
            parse_axis(value, str(path), key)  # a bad axis is an error before anything is inferred
    motion = parse_bvh(path)
    raw = bvh_positions(motion)
    scale = None if units is None else length_scale(units, str(path), "units")
    inf = infer_frame(raw, scale, up, forward, default_up="y")
    cmu = looks_like_cmu(motion.names)
    if scale is None and inf.units is None and cmu:
        inf.units, inf.unit_name = CMU_UNITS, "CMU's 0.0254 / 0.45 m"
        inf.notes.append("units CMU's 0.0254 / 0.45 m per unit (the CMU skeleton's joint names)")
    msg = inferred_warning(str(path), inf)
    if msg:
        if cmu and inf.unit_name and inf.unit_name.startswith("CMU"):
            msg += " (the joint names are the CMU skeleton's: CMU's 0.0254 / 0.45 m per unit)"
        warnings.warn(msg, stacklevel=4)
    if scale is None and inf.units is None:
        lo, hi = HUMAN_HEIGHT
        heights = ", ".join(f"{n}: {h:.3g} m" for n, h in inf.heights.items())
        warnings.warn(f"{path}: BVH files do not state their units and no side file gives 'units'; no unit makes the "
                      f"skeleton {lo:g}-{hi:g} m tall ({heights}); assuming metres (the skeleton is then "
                      f"{inf.heights['m']:.3g} m tall). Set units in the side file", stacklevel=4)
    if up is None and inf.up is None:
        warnings.warn(f"{path}: BVH files do not state their up axis and it could not be inferred (no head and "
                      "feet among the joint names); assuming +y, as most BVH exporters write. Set up_axis in the "
                      "side file if it is not", stacklevel=4)
    return bvh_markers(motion, scale or inf.units or 1.0, up or inf.up or "y", forward or inf.forward, raw)


def read_markers(path: Path, fmt: str, side: dict) -> MarkerData:
    """The recording's markers [m, toolbox axes] with the side file's units, axes and mapping."""
    from toolbox.demo.mapping import apply_mapping

    src = str(side.get("_path", path))
    mapping = side.get("markers") or {}
    if not isinstance(mapping, dict):
        raise DemonstrationError(src, "markers", f"expected {{body part: label}}, got {mapping!r}")
    up, forward, units = side.get("up_axis"), side.get("forward_axis"), side.get("units")
    if fmt == "c3d":
        from toolbox.demo.c3d_io import read_c3d

        markers = read_c3d(path, up, forward, units, keep=[str(v) for v in mapping.values()])
    elif fmt == "bvh":
        markers = _read_bvh_inferred(path, units, up, forward)
    elif fmt == "motive-csv":
        from toolbox.demo.motive_csv import read_motive_csv

        if any(k in side for k in ("up_axis", "forward_axis", "units")):
            raise DemonstrationError(src, "up_axis", "a Motive CSV states its units and axes (Y up); "
                                                     "up_axis, forward_axis and units apply to C3D and BVH files")
        markers = read_motive_csv(path)
    else:
        from toolbox.demo.mcap_log import read_demo_mcap

        markers = read_demo_mcap(path).markers
    return apply_mapping(markers, mapping, src)


def load_demonstration(path: Path | str, fmt: str | None = None, meta: Path | str | None = None,
                       events: Path | str | None = None, max_gap_s: float = 0.25,
                       overrides: dict | None = None, require_side: bool = False,
                       side: dict | None = None) -> Demonstration:
    """Read a demonstration; short marker gaps are filled (with a warning).

    The recording says what it can (points, rate, units, first frame, axes where it states
    them); the side file (``meta``, default ``<name>.demo.yaml``; optional unless
    ``require_side``) adds what it cannot: the marker mapping, axes, units, obstacles, marker
    offsets and tags. ``side`` gives a side file's keys directly (read from no file; a ``_path``
    key says where relative paths start). ``overrides`` (e.g. a scenario's ``demonstration``
    keys) replace side-file keys. Without a side file the obstacle is a bare floor at z = 0 and
    there are no tags. An MCAP log carries everything; a side file given for it (``meta``,
    ``side``) or ``overrides`` replace the log's keys (obstacles, offsets, tags, subject, markers)."""
    path = Path(path)
    fmt = fmt or FORMATS.get(path.suffix.lower())
    if fmt not in FORMATS.values():
        raise DemonstrationError(str(path), "format",
                                 f"unknown format {fmt or path.suffix!r}; expected one of {', '.join(FORMATS.values())}")
    if not path.is_file():
        raise DemonstrationError(str(path), "file", "not found")
    if overrides:
        check_side_keys(overrides, "overrides")
    if side is not None:
        side = dict(side)
        check_side_keys(side, str(side.get("_path", path)))
        side.setdefault("_path", _side_path(path))
    if fmt == "mcap":
        from toolbox.demo.mcap_log import read_demo_mcap

        demo = read_demo_mcap(path)
        if side is None:
            side = read_side_file(path, Path(meta), True) if meta else {}
        side.update(overrides or {})
        if side:
            demo = _log_with_side(demo, side, str(side.get("_path", "overrides")))
    else:
        if side is None:
            side = read_side_file(path, Path(meta) if meta else None, require_side)
        side.update(overrides or {})
        demo = _from_side(path, fmt, side)
    if events is not None:
        from toolbox.demo.tagging import read_events_yaml

        demo.events = read_events_yaml(events)
    if demo.obstacle.marker is not None:
        demo.markers.require([demo.obstacle.marker])
    demo.markers = fill_gaps(demo.markers, max_gap_s)
    demo.check_events()
    return demo


def _side_events(side: dict, path: Path) -> list:
    """The side file's tags: inline, or the tags file it names (relative to the side file, or to
    the recording ``path`` without one)."""
    from toolbox.demo.tagging import events_from_list, read_events_yaml

    tags = side.get("events", [])
    if isinstance(tags, str):
        return read_events_yaml(Path(side.get("_path", path)).parent / tags)
    return events_from_list(tags, str(side.get("_path", path))) if tags else []


def _offsets(side: dict, src: str) -> dict[str, float]:
    offsets = side.get("marker_offsets") or {}
    if not isinstance(offsets, dict):
        raise DemonstrationError(src, "marker_offsets", f"expected {{body part: height [m]}}, got {offsets!r}")
    return {k: float(v) for k, v in offsets.items()}


def _log_with_side(demo: Demonstration, side: dict, src: str) -> Demonstration:
    """An MCAP log's demonstration with a side file's keys in place of the log's."""
    if any(k in side for k in ("up_axis", "forward_axis", "units")):
        raise DemonstrationError(src, next(k for k in ("up_axis", "forward_axis", "units") if k in side),
                                 "an MCAP log is in metres in the toolbox's frame; up_axis, forward_axis and units "
                                 "apply to C3D and BVH files")
    if side.get("markers"):
        from toolbox.demo.mapping import apply_mapping

        demo.markers = apply_mapping(demo.markers, side["markers"], src)
    if any(k in side for k in ("obstacle", "obstacles", "floor_z")):
        demo.obstacle = obstacle_from_side(side, src)
    if "events" in side:
        demo.events = _side_events(side, Path(demo.markers.source))
    if "marker_offsets" in side:
        demo.marker_offsets = _offsets(side, src)
    if "subject_height" in side:
        demo.subject_height = _number(side, "subject_height", 1.75, src)
    if "leg_length" in side:
        demo.leg_length = _number(side, "leg_length", 0.0, src)
    demo.meta.update({k: v for k, v in side.items() if k in ("tagging", "source", "attribution", "license")})
    _check_offset_parts(demo, src)
    return demo


def _check_offset_parts(demo: Demonstration, src: str) -> None:
    for part in demo.marker_offsets:
        if part not in demo.markers.positions:
            from toolbox.demo.mapping import did_you_mean

            raise DemonstrationError(src, f"marker_offsets.{part}", f"no marker '{part}' in the recording"
                                                                     f"{did_you_mean(part, demo.markers.names)}; map it "
                                                                     "with 'markers' or remove it")


def _from_side(path: Path, fmt: str, side: dict) -> Demonstration:
    """A Motive CSV, C3D or BVH recording with its side file's keys (a dict)."""
    src = str(side.get("_path", path))
    markers = read_markers(path, fmt, side)
    tags_events = _side_events(side, path)
    offsets = _offsets(side, src)
    obstacle = obstacle_from_side(side, src)
    if not any(k in side for k in ("obstacle", "obstacles", "floor_z")):
        z = np.concatenate([p[:, 2] for p in markers.positions.values()])
        low = float(np.nanpercentile(z, 1))
        if low < -0.05:  # the recording's origin is not on the floor
            obstacle = Obstacle(None, None, None, low)
            warnings.warn(f"{path}: no floor_z given and markers reach {low:.3f} m below the recording's origin; "
                          f"the floor is taken at z = {low:.3f} m (the lowest 1% of marker heights). "
                          "Set floor_z (and up_axis) in the side file", stacklevel=3)
    demo = Demonstration(markers, obstacle, tags_events, offsets,
                         _number(side, "subject_height", 1.75, src), _number(side, "leg_length", 0.0, src),
                         meta={k: v for k, v in side.items() if k in ("tagging", "source", "attribution", "license")})
    _check_offset_parts(demo, src)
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
    from toolbox.demo.c3d_io import write_c3d
    from toolbox.demo.mcap_log import write_demo_mcap
    from toolbox.demo.motive_csv import write_motive_csv

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"mcap": write_demo_mcap(demo, out / f"{name}.mcap", stages),
             "motive-csv": write_motive_csv(demo.markers, out / f"{name}.csv"),
             "c3d": write_c3d(demo.markers, out / f"{name}.c3d")}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        paths["side"] = write_side_file(demo, out / f"{name}.demo.yaml")
    return paths
