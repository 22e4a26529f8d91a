"""A recording in, a scenario out (``climb demo scenario RECORDING --out SCENARIO.yaml``): the
marker offsets, the obstacles and the tags inferred, written to a side file, and a scenario that
retargets the demonstration to a robot on the inferred boxes.

What the recording's side file (or, for an MCAP log, the log) says about the recording itself is
kept: the marker mapping (suggested from the labels' convention when it gives none), units and
axes (for a BVH file the inferred ones when it gives none), the floor height, stated marker
offsets (which override the inferred ones), the subject, the tagging options and the credits.
Its obstacles and tags are not used: they are inferred again (:mod:`toolbox.demo.obstacles`,
:func:`toolbox.demo.tagging.suggest_events` on the inferred boxes) and compared with the
stated ones (:func:`toolbox.demo.obstacles.compare_boxes`).
"""
from __future__ import annotations

import dataclasses
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from toolbox.errors import DemonstrationError
from toolbox.demo.model import FORMATS, DemoBox, Demonstration, Obstacle
from toolbox.demo.obstacles import InferredBox, infer_boxes
from toolbox.demo.rests import OffsetInference, Rest, contact_parts, find_rests, infer_offsets

__all__ = ["KEPT_KEYS", "TREAD_MARGIN", "InferredDemo", "WrittenScenario", "infer_demonstration", "write_scenario"]

#: side-file keys describing the recording, kept from its side file (or log)
KEPT_KEYS = ("source", "attribution", "license", "notes", "markers", "units", "up_axis", "forward_axis", "floor_z",
             "marker_offsets", "subject_height", "leg_length", "tagging")
#: [m] a tread a robot's foot stands on is at least its sole plus this before and behind
#: (the hand-written CMU scenario's 0.26 m treads for COMAN's 0.20 m sole)
TREAD_MARGIN = 0.03


@dataclass
class InferredDemo:
    """The recording with what was inferred: ``demo`` (obstacles in the recording's frame,
    offsets of the tagged parts, tags), ``side`` (the side file stating them), the ``offsets``
    and ``boxes`` inferred with their evidence, the rests ``left_out`` (and why), the boxes the
    recording's own side file or log ``stated`` (recording's frame), and ``notes`` (what else
    was inferred: mapping, units, subject), the keys ``kept`` from the recording's side file or
    log (``given_from``)."""

    recording: Path
    demo: Demonstration
    side: dict
    offsets: OffsetInference
    boxes: list[InferredBox]
    left_out: list[tuple[Rest, str]]
    stated: list[DemoBox] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    kept: list[str] = field(default_factory=list)
    given_from: str = "side file"


def _given_side(path: Path, fmt: str, meta: Path | None) -> tuple[dict, list[DemoBox], str | None]:
    """(the kept keys of the recording's side file or log, the boxes it states, the marker their
    frame is relative to: None for the recording's frame)."""
    from toolbox.demo.io import load_demonstration, obstacle_from_side, read_side_file

    if fmt == "mcap":
        log = load_demonstration(path, meta=meta)
        origin = np.nanmedian(log.obstacle_origin(), axis=0)
        stated = [DemoBox(b.name, b.offset + origin, b.size) for b in log.obstacle.boxes]
        kept = {k: v for k, v in log.meta.items() if k in KEPT_KEYS}
        kept.update(floor_z=round(float(origin[2] + log.obstacle.floor_z), 6), subject_height=log.subject_height)
        if log.leg_length:
            kept["leg_length"] = log.leg_length
        if log.marker_offsets:
            kept["marker_offsets"] = dict(log.marker_offsets)
        return kept, stated, None
    given = read_side_file(path, meta)
    ob = obstacle_from_side(given, str(given.get("_path", path))) if given else Obstacle(None)
    return {k: v for k, v in given.items() if k in KEPT_KEYS}, ob.boxes, ob.marker


def _bvh_frame(path: Path, side: dict, notes: list[str]) -> None:
    """A BVH side file's units and axes where it gives none: the inferred ones (as import
    infers them), so that the written side file loads without inferring again."""
    from toolbox.demo.axes import CMU_UNITS, length_scale
    from toolbox.demo.bvh import bvh_positions, looks_like_cmu, parse_bvh
    from toolbox.demo.infer import infer_frame

    if all(k in side for k in ("units", "up_axis", "forward_axis")):
        return
    motion = parse_bvh(path)
    units = side.get("units")
    inf = infer_frame(bvh_positions(motion), None if units is None else length_scale(units, str(path), "units"),
                      side.get("up_axis"), side.get("forward_axis"), default_up="y")
    if units is None:
        scale = inf.units or (CMU_UNITS if looks_like_cmu(motion.names) else None)
        if scale is not None:
            side["units"] = round(float(scale), 9)
    for key, value in (("up_axis", inf.up), ("forward_axis", inf.forward)):
        if key not in side and value:
            side[key] = value
    if inf.notes:
        notes.append("inferred " + "; ".join(inf.notes))


def _mapped(demo: Demonstration, side: dict, notes: list[str]) -> Demonstration:
    """The recording with the body parts of the labels' convention when none is mapped."""
    from toolbox.demo.conventions import suggest_mapping
    from toolbox.demo.mapping import apply_mapping

    if side.get("markers") or contact_parts(demo):
        return demo
    mapping, conv = suggest_mapping(demo.markers.names)
    if not mapping:
        raise DemonstrationError(demo.markers.source, "markers", "no body parts: the labels match no known convention; "
                                                                 "map them in the side file (climb demo map FILE)")
    side["markers"] = mapping
    notes.append(f"marker mapping: the {conv} convention ({len(mapping)} body parts)")
    return dataclasses.replace(demo, markers=apply_mapping(demo.markers, mapping, demo.markers.source))


def _subject(demo: Demonstration, side: dict, offsets: dict[str, float], notes: list[str]) -> None:
    """``subject_height`` and ``leg_length`` [m] where neither the side file nor the log gives
    them: the 95th percentiles over frames of the head's top above the lowest marker, and of
    the hips above the lower foot's sole (standing frames)."""
    from toolbox.demo.infer import body_labels, skeleton_height

    pos = demo.markers.positions
    if "subject_height" not in side:
        h = skeleton_height(pos, body_labels(list(pos))["head"], "+z")
        if h > 0:
            side["subject_height"] = round(h, 3)
            notes.append(f"subject height {h:.2f} m (the head's top above the lowest marker)")
    if "leg_length" not in side and {"l_hip", "r_hip"} <= set(pos) and {"l_ankle", "r_ankle"} <= set(pos):
        hips = 0.5 * (pos["l_hip"][:, 2] + pos["r_hip"][:, 2])
        sole = np.fmin(pos["l_ankle"][:, 2] - offsets.get("l_ankle", 0.0),
                       pos["r_ankle"][:, 2] - offsets.get("r_ankle", 0.0))
        d = (hips - sole)[np.isfinite(hips - sole)]
        if d.size:
            side["leg_length"] = round(float(np.percentile(d, 95)), 3)
            notes.append(f"leg length {side['leg_length']:.3f} m (the hips above the lower sole)")


def infer_demonstration(path: Path | str, meta: Path | str | None = None,
                        side_path: Path | None = None) -> InferredDemo:
    """Offsets, obstacles and tags of the recording ``path`` inferred (the module's docstring);
    ``meta`` its side file (default ``<name>.demo.yaml`` beside it, optional); ``side_path``
    where the side file will be written (named in error messages)."""
    from toolbox.demo.io import load_demonstration
    from toolbox.demo.tagging import suggest_events

    path = Path(path)
    fmt = FORMATS.get(path.suffix.lower())
    given, stated, stated_marker = _given_side(path, fmt, Path(meta) if meta else None)
    notes: list[str] = []
    kept = [k for k in KEPT_KEYS if k in given]
    if fmt == "bvh":
        _bvh_frame(path, given, notes)
    base = dict(given, _path=side_path or path.with_name(path.stem + ".scenario.demo.yaml"))
    base.setdefault("floor_z", 0.0)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*does not state.*")  # said in the notes
        bare = load_demonstration(path, side=dict(base, events=[]) if fmt == "mcap" else base)
    bare = _mapped(bare, given, notes)
    if stated_marker is not None:  # boxes stated relative to a marker (the synthetic table's form)
        origin = np.nanmedian(bare.markers.marker(stated_marker), axis=0)
        stated = [DemoBox(b.name, b.offset + origin, b.size) for b in stated]
    tagging = dict(given.get("tagging") or {})
    parts = contact_parts(bare, tagging.get("parts"))
    missing = [p for p in parts if p not in bare.markers.positions]
    if not parts or missing:
        raise DemonstrationError(str(base["_path"]), "tagging.parts", f"no marker for {', '.join(missing)}" if missing
                                 else "no contact body parts (l_ankle ... r_elbow) in the recording")
    rests = {p: find_rests(bare, p, **tagging) for p in dict.fromkeys(parts + contact_parts(bare))}
    offsets = infer_offsets(bare, parts, rests, given.get("marker_offsets"))
    message = offsets.warning(str(path))
    if message:
        warnings.warn(message, stacklevel=2)
    still = {p: find_rests(bare, p, **dict(tagging, bridge_s=0.0)) for p in parts}
    boxes, left_out = infer_boxes(bare, still, offsets.offsets, parts)
    floor = float(bare.obstacle.floor_z)
    written = [b.to_side() for b in boxes]  # as the side file states them (mm), tagged with these
    rounded = [DemoBox(w["name"], np.array(w["center"]), np.array(w["size"])) for w in written]
    obstacle = (Obstacle(None, rounded[0].size, rounded[0].offset, floor, rounded[0].name, tuple(rounded[1:]))
                if rounded else Obstacle(None, floor_z=floor))
    tagged = {p: round(float(v), 4) for p, v in offsets.tagged.items()}
    demo = dataclasses.replace(bare, obstacle=obstacle, marker_offsets=tagged, events=[])
    demo.events = suggest_events(demo, **dict(tagging, parts=parts))
    side = {k: given[k] for k in KEPT_KEYS if k in given and k not in ("marker_offsets", "floor_z")}
    _subject(demo, side, offsets.offsets, notes)
    side.update(floor_z=floor, obstacles=written, marker_offsets=tagged,
                events=[{"time": round(e.time, 6), "part": e.part, "kind": e.kind, "surface": e.surface}
                        for e in demo.events])
    demo.subject_height = float(side.get("subject_height", demo.subject_height))
    demo.leg_length = float(side.get("leg_length", demo.leg_length))
    return InferredDemo(path, demo, side, offsets, boxes, left_out, stated, notes, kept,
                        "log" if fmt == "mcap" else "side file")


@dataclass
class WrittenScenario:
    """What :func:`write_scenario` wrote: the ``scenario`` and ``side`` files, the inference,
    the treads deepened for the robot's sole (``min_depth`` {box: depth [m]}) and the sagittal
    scale."""

    scenario: Path
    side: Path
    inferred: InferredDemo
    min_depth: dict[str, float]
    scale: float


def _rel(target: Path, start: Path) -> str:
    """``target`` relative to the folder ``start`` when they share a folder below the root, else
    absolute."""
    target, start = target.resolve(), start.resolve()
    if Path(os.path.commonpath([target, start])) == Path(target.anchor):
        return target.as_posix()
    return Path(os.path.relpath(target, start)).as_posix()


def _min_depth(inferred: InferredDemo, robot) -> tuple[dict[str, float], float]:
    """Treads (steps) that scale shorter than the robot's sole plus :data:`TREAD_MARGIN` before
    and behind, and the depth they need; the sagittal scale."""
    import pinocchio as pin

    from toolbox.demo.retarget import robot_scale

    scale = robot_scale(inferred.demo, robot).sagittal
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, pin.neutral(robot.model))
    soles = []
    for name, site in robot.contact_sites.items():
        if site.kind == "surface" and robot.group_of_site(name) == "leg" and site.points:
            xs = [data.oMf[robot.frame_id(p)].translation[0] for p in site.points]
            soles.append(max(xs) - min(xs))
    need = round(float(max(soles, default=0.0)) + 2 * TREAD_MARGIN, 3)
    return {b.box.name: need for b in inferred.boxes if b.kind == "step" and b.box.size[0] * scale < need}, float(scale)


def _scenario_text(name: str, recording: str, inferred: InferredDemo, rel: dict, min_depth: dict, scale: float,
                   front_x: float, grips: bool = False, friction: float | None = None) -> str:
    import textwrap

    boxes = ", ".join(f"{b.box.name} {b.box.top_z:.2f} m" for b in inferred.boxes) or "none (a bare floor)"
    text = (f"{name}: written by `climb demo scenario {recording}` (nothing by hand). The demonstration's "
            f"obstacles (tops {boxes}), marker offsets and tags are inferred from the recording's rests "
            f"(side file {rel['meta']}), then scaled to the robot by its leg length (s = {scale:.3f}).")
    if min_depth:
        text += (f" Treads shorter than the robot's sole plus {TREAD_MARGIN:g} m before and behind are deepened "
                 f"to {max(min_depth.values()):g} m.")
    env: dict = {"floor_z": 0.0}
    if friction is None:
        text += (" Friction: the environment's default (a recording cannot tell it; `--friction MU` writes the "
                 "surfaces' own).")
    else:
        env["friction"] = float(friction)
        text += f" Friction {friction:g}, given (--friction), for the floor and every box."
    if inferred.boxes:
        scaled: dict = {"front_x": front_x}
        if min_depth:
            scaled["min_depth"] = dict(min_depth)
        env["boxes"] = {"scaled": scaled}
    holds = [b.box.name for b in inferred.boxes if b.kind == "hold"]
    if holds and grips:  # where only the hands rest: a rail or rung the climber holds on to
        env["grasp"] = holds
        text += f" The hand holds ({', '.join(holds)}) are grasped (environment.grasp: the robot's grip_force)."
    head = ["# " + line for line in textwrap.wrap(text, 96)]
    cfg = {"name": name, "robot": rel["robot"], "demonstration": {"file": rel["file"], "meta": rel["meta"]},
           "environment": env, "planner": {"solver": "ipopt", "transitions": True},
           "outputs": {"directory": rel["out"]}}
    return "\n".join(head) + "\n" + yaml.safe_dump(cfg, sort_keys=False)


def write_scenario(recording: Path | str, out: Path | str, meta: Path | str | None = None,
                   robot: Path | str | None = None, side_out: Path | str | None = None, front_x: float = 0.25,
                   force: bool = False, friction: float | None = None) -> WrittenScenario:
    """``climb demo scenario``: infer the recording's offsets, obstacles and tags
    (:func:`infer_demonstration`), write them to ``side_out`` (default ``<out stem>.demo.yaml``
    beside ``out``) and a scenario ``out`` (robot, demonstration, the boxes scaled with the
    first one's front face at ``front_x`` [m] and treads deepened for the robot's sole,
    planner, outputs). ``friction``: environment.friction (None: left out, the default). Existing
    files are kept unless ``force``."""
    import math

    from toolbox.model.robot import Robot

    recording, out = Path(recording), Path(out)
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise DemonstrationError(str(out), "--out", "expected a scenario file name ending in .yaml")
    if friction is not None and not (math.isfinite(friction) and friction > 0):
        raise DemonstrationError(str(out), "--friction", f"expected a positive friction coefficient, got {friction}")
    side_path = Path(side_out) if side_out else out.with_name(out.stem + ".demo.yaml")
    for p in (out, side_path):
        if p.exists() and not force:
            raise DemonstrationError(str(p), "file", "exists; use --force to overwrite")
    robot_obj = Robot.load(robot) if robot else Robot.load()
    inferred = infer_demonstration(recording, meta, side_path)
    min_depth, scale = _min_depth(inferred, robot_obj)
    rel = {"robot": _rel(robot_obj.config_path.parent, out.parent), "file": _rel(recording, out.parent),
           "meta": _rel(side_path, out.parent), "out": f"out/{out.stem}"}
    grips = any(site.grip_force is not None for site in robot_obj.contact_sites.values())
    text = _scenario_text(out.stem, recording.name, inferred, rel, min_depth, scale, front_x, grips, friction)
    out.parent.mkdir(parents=True, exist_ok=True)
    side_path.parent.mkdir(parents=True, exist_ok=True)
    side_path.write_text(_side_text(recording, inferred))
    out.write_text(text)
    return WrittenScenario(out, side_path, inferred, min_depth, scale)


def _side_text(recording: Path, inferred: InferredDemo) -> str:
    """The side file: a header saying what was inferred and what kept, then its keys."""
    import textwrap

    lines = [f"Written by `climb demo scenario` from {recording.name} (re-run it rather than edit).",
             "Inferred from the recording's rests (docs/demonstrations.md): obstacles, tags, marker offsets ("
             + ", ".join(f"{p} {inferred.offsets.how[p]}" for p in inferred.offsets.parts) + ")."]
    lines += [f"Inferred: {n}." for n in inferred.notes]
    lines.append(f"From the recording's {inferred.given_from}: {', '.join(inferred.kept) or 'nothing'}.")
    header = ["# " + w for line in lines for w in textwrap.wrap(line, 96)]
    return "\n".join(header) + "\n" + yaml.safe_dump(inferred.side, sort_keys=False)
