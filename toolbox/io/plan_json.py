"""plan.json (format "toolbox.plan/1") and plan.mcap. See docs/plan-format.md.

Positions, CoM and contact points are recomputed with Pinocchio's numerics from q, so the file
does not repeat the NLP's own view of itself.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from toolbox.errors import ToolboxError
from toolbox.kinematics.floating_base import joint_dict, posture_q

__all__ = ["FORMAT", "plan_to_dict", "write_plan_json", "read_plan_json", "write_plan_mcap", "posture_q"]

FORMAT = "toolbox.plan/1"


def _f(x) -> list:
    return [float(v) for v in np.asarray(x).ravel()]


def plan_to_dict(plan, out_dir: Path | str) -> dict:
    import pinocchio as pin

    robot, env = plan.robot, plan.environment
    model = robot.model
    data = model.createData()
    surfaces = env.surfaces()
    postures = []
    adapted_of = {int(s.index): s.meta["adapted_from"] for s in plan.stages if "adapted_from" in s.meta}
    for post in plan.postures:
        sol = post.solution
        q = sol.q
        pin.framesForwardKinematics(model, data, q)
        quat = q[3:7] / np.linalg.norm(q[3:7])
        contacts = []
        k = 0
        for c in post.contacts:
            site = robot.contact_site(c.site)
            pts = []
            for frame in site.force_frames:
                force = sol.forces[k] if k < len(sol.forces) else np.zeros(3)  # no forces for a failed baseline
                pts.append({"frame": frame, "position": _f(robot.contact_position(data, frame)),
                            "force": _f(force)})
                k += 1
            entry = {"frame": site.frame, "site": c.site, "surface": c.surface,
                     "position": _f(robot.contact_position(data, site.frame)),
                     "normal": _f(surfaces[c.surface].normal), "points": pts}
            if c.reference is not None:
                entry["reference"] = _f(c.reference)
            contacts.append(entry)
        postures.append({
            "name": post.name, "kind": post.kind, "stage": int(post.stage),
            "phase": None if post.phase is None else int(post.phase),
            "base": {"position": _f(q[:3]), "quaternion": _f(quat)},
            "joints": joint_dict(model, q),
            "contacts": contacts,
            "com": _f(pin.centerOfMass(model, data, q)),
            "stability_cost": sol.stability_cost,
            "solver": {"name": sol.solver, "status": sol.status, "success": bool(sol.success),
                       "iterations": int(sol.iterations), "time_s": float(sol.time_s),
                       "cost": float(sol.cost), "max_violation": float(sol.max_violation),
                       "worst_constraints": [[n, float(v)] for n, v in sol.worst],
                       **{k: v for k, v in sol.meta.items()}},
            "terms": {n: float(v) for n, v in sol.term_costs.items()},
            "attempts": [a.to_dict() for a in post.attempts],
            "problem": post.problem.to_dict() if post.problem is not None else None,
        })
        if sol.unload is not None:
            postures[-1]["unload"] = _unload_dict(model, data, robot, sol.unload)
        adapted = adapted_of.get(int(post.stage)) if post.kind == "stance" else None
        if adapted is not None:
            postures[-1]["adapted_from"] = adapted
    out_dir = Path(out_dir).resolve()
    from toolbox.options import options_to_dict

    urdf = os.path.relpath(robot.source_urdf_path, out_dir)  # the file robot.yaml names
    config = os.path.relpath(robot.config_path, out_dir)
    env_d = env.to_dict()
    limits = plan.torque_limits or dict(robot.torque_limits)
    return {"format": FORMAT, "status": plan.status, "failure": plan.failure,
            "robot": {"name": robot.name, "urdf": urdf, "config": config, "mass": robot.total_mass},
            "planner": options_to_dict(plan.options),
            "torque_limits": {j: float(limits[j]) for j in robot.joint_names},
            "environment": {"floor_z": env_d["floor_z"], "friction": env_d["friction"], "boxes": env_d["boxes"]},
            "stages": [{"index": s.index, "name": s.name, "contacts": [c.to_dict() for c in s.contacts],
                        **({"adapted_from": s.meta["adapted_from"]} if "adapted_from" in s.meta else {})}
                       for s in plan.stages],
            "adaptations": list(getattr(plan, "adaptations", [])),
            "postures": postures}


def _unload_dict(model, data, robot, unload: dict) -> dict:
    """A stance's look-ahead knot: the sites unloaded, the configuration, every loaded force point
    (site, frame, position [m], force [N])."""
    import pinocchio as pin

    q = np.asarray(unload["q"], float)
    pin.framesForwardKinematics(model, data, q)
    quat = q[3:7] / np.linalg.norm(q[3:7])
    return {"sites": list(unload["sites"]), "base": {"position": _f(q[:3]), "quaternion": _f(quat)},
            "joints": joint_dict(model, q),
            "points": [{"site": site, "frame": frame, "position": _f(robot.contact_position(data, frame)),
                        "force": _f(f)} for (site, frame), f in zip(unload["force_points"], unload["forces"])]}


def write_plan_json(plan, out_dir: Path | str, extra: dict | None = None) -> Path:
    """DIR/plan.json (written to a temporary file first, so a reader never sees half a file);
    ``extra``: top-level blocks added (the ``motion`` and ``motion_plan`` blocks)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "plan.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps({**plan_to_dict(plan, out_dir), **(extra or {})}, indent=1))
    tmp.replace(path)
    return path


def read_plan_json(path: Path | str) -> dict:
    path = Path(path)
    if not path.is_file():
        raise ToolboxError(f"{path}: plan file not found")
    try:
        plan = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ToolboxError(f"{path}: not valid JSON: {exc}") from None
    if plan.get("format") != FORMAT:
        raise ToolboxError(f"{path}: key 'format': expected '{FORMAT}', got {plan.get('format')!r}")
    for key in ("status", "robot", "environment", "postures"):
        if key not in plan:
            raise ToolboxError(f"{path}: key '{key}' missing")
    plan["_path"] = str(path)
    return plan


def write_plan_mcap(plan_dict: dict, robot, out_dir: Path | str, seconds_per_posture: float = 1.0) -> Path:
    """plan.mcap: per posture, ``/tf`` foxglove.FrameTransform (world -> every link), ``/scene``
    foxglove.SceneUpdate (collision primitives, obstacles, contact forces as arrows) and
    ``/plan/posture`` (the plan.json posture)."""
    import pinocchio as pin

    from toolbox.kinematics.collision import collision_model
    from toolbox.io.mcap_json import JsonMcapWriter, time_dict

    spheres, boxes = collision_model(robot)
    model = robot.model
    data = model.createData()
    links = [link.name for link in robot.urdf.robot.links]
    path = Path(out_dir) / "plan.mcap"
    with JsonMcapWriter(path) as w:
        w.metadata("plan", {"format": plan_dict["format"], "status": plan_dict["status"],
                            "robot": plan_dict["robot"], "environment": plan_dict["environment"]})
        for i, post in enumerate(plan_dict["postures"]):
            t = i * seconds_per_posture
            q = posture_q(model, post)
            pin.framesForwardKinematics(model, data, q)
            _write_tf(w, robot, data, links, t)
            ident = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
            sph = []
            for s in spheres:
                M = data.oMf[robot.frame_id(s.link)]
                c = M.rotation @ s.center + M.translation
                sph.append({"pose": {"position": dict(zip("xyz", _f(c))), "orientation": ident},
                            "size": dict(zip("xyz", [2 * s.radius] * 3)), "color": {"r": 0.3, "g": 0.5, "b": 0.9, "a": 0.8}})
            cubes = [{"pose": {"position": dict(zip("xyz", b["center"])), "orientation": ident},
                      "size": dict(zip("xyz", b["size"])), "color": {"r": 0.8, "g": 0.6, "b": 0.4, "a": 0.6}}
                     for b in plan_dict["environment"]["boxes"]]
            arrows = _arrows([(p["position"], p["force"]) for c in post["contacts"] for p in c["points"]])
            w.write("/scene", "foxglove.SceneUpdate", t, {"deletions": [], "entities": [{
                "timestamp": time_dict(t), "frame_id": "world", "id": "robot", "lifetime": {"sec": 0, "nsec": 0},
                "frame_locked": False, "metadata": [{"key": "posture", "value": post["name"]}],
                "spheres": sph, "cubes": cubes, "arrows": arrows}]})
            w.write("/plan/posture", "toolbox.Posture", t, post, {"title": "toolbox.Posture", "type": "object"})
        if plan_dict.get("motion") is not None:
            _write_motion(w, plan_dict, robot, links, len(plan_dict["postures"]) * seconds_per_posture)
    return path


def _write_tf(w, robot, data, links, t: float) -> None:
    """``/tf``: world -> every link at log time t [s] (data: Pinocchio frames placed)."""
    import pinocchio as pin

    from toolbox.io.mcap_json import time_dict

    for link in links:
        M = data.oMf[robot.frame_id(link)]
        qx = pin.Quaternion(M.rotation)
        w.write("/tf", "foxglove.FrameTransform", t, {
            "timestamp": time_dict(t), "parent_frame_id": "world", "child_frame_id": link,
            "translation": dict(zip("xyz", _f(M.translation))),
            "rotation": {"x": float(qx.x), "y": float(qx.y), "z": float(qx.z), "w": float(qx.w)}})


def _arrows(points_forces, scale: float = 0.002) -> list:
    """Foxglove arrows (scale [m/N]) for (position, force) pairs; forces under 1e-6 N are skipped."""
    import pinocchio as pin

    arrows = []
    for position, force in points_forces:
        f = np.asarray(force, float)
        n = np.linalg.norm(f)
        if n < 1e-6:
            continue
        # foxglove arrows point along +x of their pose: rotate +x onto f
        qa = pin.Quaternion.FromTwoVectors(np.array([1.0, 0.0, 0.0]), f / n)
        arrows.append({"pose": {"position": dict(zip("xyz", _f(position))),
                                "orientation": {"x": qa.x, "y": qa.y, "z": qa.z, "w": qa.w}},
                       "shaft_length": float(scale * n), "shaft_diameter": 0.005,
                       "head_length": 0.01, "head_diameter": 0.01, "color": {"r": 1, "g": 0, "b": 0, "a": 1}})
    return arrows


def _write_motion(w, plan_dict: dict, robot, links, t0: float) -> None:
    """The motion block at real time from log time t0 [s]: ``/tf`` per sample, ``/motion/forces``
    (foxglove.SceneUpdate, planned contact forces as arrows, 2 mm per N; needs ``forces.vectors``)
    and ``/motion/segment`` (the segment of each sample)."""
    import pinocchio as pin

    from toolbox.io.mcap_json import time_dict
    from toolbox.io.motion_block import read_motion

    m = read_motion(plan_dict, robot)
    model = robot.model
    data = model.createData()
    segs = m.segments
    for k, tk in enumerate(m.t):
        t = t0 + float(tk)
        pin.framesForwardKinematics(model, data, m.q[k])
        _write_tf(w, robot, data, links, t)
        if m.vectors is not None:
            pf = [(robot.contact_position(data, frame), m.vectors[k, i])
                  for i, (_, frame) in enumerate(m.points)]
            w.write("/motion/forces", "foxglove.SceneUpdate", t, {"deletions": [], "entities": [{
                "timestamp": time_dict(t), "frame_id": "world", "id": "forces", "lifetime": {"sec": 0, "nsec": 0},
                "frame_locked": False, "metadata": [], "arrows": _arrows(pf)}]})
        seg = next((s for s in segs if s["t0"] <= tk < s["t1"]), segs[-1])
        w.write("/motion/segment", "toolbox.MotionSegment", t, {"t": float(tk), **seg},
                {"title": "toolbox.MotionSegment", "type": "object"})


def robot_for_plan(robot, plan: dict):
    """``robot`` as a plan.json's postures were planned with it: without pads if its planner had
    ``pads: false`` or predates the option (the knee contact at its frame)."""
    return robot if (plan.get("planner") or {}).get("pads", False) else robot.without_pads()
