"""plan.json's ``motion`` block: write it (:func:`motion_block`), check it (:func:`validate_motion`),
read it as arrays (:func:`read_motion`). See docs/plan-format.md.

The block is the hand-off from the motion planner to the execution in PyBullet: base pose and
joint angles sampled at ``rate_hz``, the feed-forward torques of every sample, the contact
segments, the controller gains and the planned contact forces.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from toolbox.check.statics import ACCEL_WINDOW_S
from toolbox.errors import ToolboxError

__all__ = ["MIN_RATE_HZ", "SEGMENT_KEYS", "Motion", "motion_block", "validate_motion", "read_motion",
           "site_normal_forces"]

MIN_RATE_HZ = 50.0
SEGMENT_KEYS = ("name", "kind", "from", "to", "t0", "t1", "contacts", "moving")
_KEYS = ("rate_hz", "joint_names", "t", "base_position", "base_quaternion", "joints", "tau_ff", "segments",
         "controller", "forces")


def _f(x) -> list:
    return np.asarray(x, dtype=float).tolist()


def site_normal_forces(robot, sites: Sequence[str], vectors: np.ndarray, normals: Mapping[str, Sequence[float]] | None
                       = None) -> np.ndarray:
    """(N, n_sites) normal force per site [N]: the sum over the site's points of f . n.

    ``vectors``: (N, n_points, 3) world forces at the sites' force frames (sites in order, each
    site's ``force_frames`` in order); ``normals``: {site: surface normal}, +z when absent."""
    out = np.zeros((vectors.shape[0], len(sites)))
    k = 0
    for i, site in enumerate(sites):
        n = np.asarray((normals or {}).get(site, (0.0, 0.0, 1.0)), float)
        n = n / np.linalg.norm(n)
        m = len(robot.contact_site(site).force_frames)
        out[:, i] = (vectors[:, k:k + m, :] @ n).sum(axis=1)
        k += m
    return out


def motion_block(robot, t: Sequence[float], q: np.ndarray, segments: Sequence[Mapping],
                 forces: Mapping[str, np.ndarray], normals: Mapping[str, Sequence[float]] | None = None,
                 controller: Mapping | None = None, tau_ff: np.ndarray | None = None,
                 rate_hz: float | None = None) -> dict:
    """The plan.json ``motion`` block of a sampled motion.

    t: (N,) sample times [s], t[0] = 0, strictly increasing, spacing <= 1 / rate_hz.
    q: (N, nq) Pinocchio configurations (root link pose xyz + quaternion xyzw, joints in
       ``robot.joint_names`` order).
    segments: dicts with keys ``name, kind, from, to, t0, t1, contacts, moving`` (see
       docs/plan-format.md); ``contacts`` lists the sites in contact, ``moving`` the site that
       moves (or None).
    forces: {site: (N, n_points, 3)} planned world forces [N] at the site's ``force_frames`` (0
       when the site is not in contact); sites absent carry no force.
    normals: {site: surface normal} for the planned normal force per site (+z when absent).
    controller: {"kp": number | {joint: number}, "kd": ..., optional "schedule": [{"segment", "kp", "kd", "rolling"}]}
       (per-segment gains, one entry per segment in order); default :func:`toolbox.io.controller.default_gains`
       plus the latency-designed :func:`toolbox.io.controller.scheduled_gains`.
    tau_ff: (N, nj) feed-forward torques [N m]; default the inverse dynamics of the sampled path with
       the ``forces`` corrected to balance the base (:func:`toolbox.check.statics.dynamic_feed_forward`,
       Pinocchio numerics; at rest g(q) - sum J^T f); the block then records ``feed_forward``.
    rate_hz: the sampling rate [Hz]; default 1 / the largest spacing of t.
    """
    from toolbox.check.statics import dynamic_feed_forward

    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    n = len(t)
    if q.shape != (n, robot.model.nq):
        raise ToolboxError(f"motion_block: q: expected shape ({n}, {robot.model.nq}), got {q.shape}")
    sites = [s for s in robot.contact_sites if s in forces]
    unknown = sorted(set(forces) - set(robot.contact_sites))
    if unknown:
        raise ToolboxError(f"motion_block: forces: unknown contact site '{unknown[0]}'")
    points = [[s, f] for s in sites for f in robot.contact_site(s).force_frames]
    blocks = []
    for s in sites:
        arr = np.asarray(forces[s], dtype=float)
        m = len(robot.contact_site(s).force_frames)
        if arr.shape != (n, m, 3):
            raise ToolboxError(f"motion_block: forces.{s}: expected shape ({n}, {m}, 3), got {arr.shape}")
        blocks.append(arr)
    vectors = np.concatenate(blocks, axis=1) if blocks else np.zeros((n, 0, 3))
    feed_forward = None
    if tau_ff is None:
        tau_ff, df = dynamic_feed_forward(robot, t, q, points, vectors, ACCEL_WINDOW_S)
        feed_forward = {"model": "inverse_dynamics", "accel_window_s": ACCEL_WINDOW_S,
                        "max_force_correction_N": float(np.abs(df).max()) if df.size else 0.0}
    if controller is None:
        from toolbox.io.controller import DESIGN_LATENCY_S, default_gains, scheduled_gains

        normal = (sites, site_normal_forces(robot, sites, vectors, normals))
        controller = {**default_gains(robot), "schedule": scheduled_gains(robot, t, q, segments, normal=normal),
                      "design_latency_s": DESIGN_LATENCY_S}
    if rate_hz is None:
        rate_hz = float(1.0 / np.max(np.diff(t))) if n > 1 else MIN_RATE_HZ
    quat = q[:, 3:7] / np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    block = {
        "rate_hz": float(rate_hz), "joint_names": list(robot.joint_names), "t": _f(t),
        "base_position": _f(q[:, :3]), "base_quaternion": _f(quat), "joints": _f(q[:, 7:]),
        "tau_ff": _f(tau_ff),
        "segments": [{k: (seg.get(k) if k != "contacts" else list(seg.get(k, []))) for k in SEGMENT_KEYS}
                     for seg in segments],
        "controller": {k: controller[k] for k in ("kp", "kd", "schedule", "design_latency_s") if k in controller},
        "forces": {"sites": sites, "normal": _f(site_normal_forces(robot, sites, vectors, normals)),
                   "points": points, "vectors": _f(vectors)},
    }
    if feed_forward is not None:
        block["feed_forward"] = feed_forward
    return block


def _shape(value, where: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ToolboxError(f"{where}: expected a rectangular array of numbers") from None
    if not np.all(np.isfinite(arr)):
        raise ToolboxError(f"{where}: contains a non-finite value")
    return arr


def validate_motion(plan: dict, path=None, robot=None) -> None:
    """Raise ToolboxError (one line, naming the file and the field) unless ``plan["motion"]`` is a
    valid motion block. With ``robot``: joint and site names must be the robot's."""
    where = f"{path or plan.get('_path', 'plan.json')}: motion"
    if "motion" not in plan or plan["motion"] is None:
        raise ToolboxError(f"{where}: missing (this plan.json has no motion block; plan a motion first)")
    m = plan["motion"]
    if not isinstance(m, dict):
        raise ToolboxError(f"{where}: expected a mapping, got {type(m).__name__}")
    for key in _KEYS:
        if key not in m:
            raise ToolboxError(f"{where}.{key}: missing")
    rate = m["rate_hz"]
    if not isinstance(rate, (int, float)) or isinstance(rate, bool) or not rate >= MIN_RATE_HZ:
        raise ToolboxError(f"{where}.rate_hz: expected >= {MIN_RATE_HZ:g} Hz, got {rate!r}")
    names = m["joint_names"]
    if not isinstance(names, list) or not all(isinstance(x, str) for x in names):
        raise ToolboxError(f"{where}.joint_names: expected a list of joint names")
    if len(set(names)) != len(names):
        raise ToolboxError(f"{where}.joint_names: a joint is listed twice")
    if robot is not None:
        unknown = [x for x in names if x not in robot.joint_names]
        if unknown:
            raise ToolboxError(f"{where}.joint_names: unknown joint '{unknown[0]}' (robot {robot.name})")
        missing = [x for x in robot.joint_names if x not in names]
        if missing:
            raise ToolboxError(f"{where}.joint_names: joint '{missing[0]}' missing ({len(missing)} missing)")
    t = _shape(m["t"], f"{where}.t")
    if t.ndim != 1 or len(t) < 2:
        raise ToolboxError(f"{where}.t: expected a list of at least 2 times, got shape {t.shape}")
    n, nj = len(t), len(names)
    if t[0] != 0.0:
        raise ToolboxError(f"{where}.t: t[0] must be 0, got {t[0]:g}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        k = int(np.argmax(dt <= 0)) + 1
        raise ToolboxError(f"{where}.t: not strictly increasing at sample {k} ({t[k - 1]:g} -> {t[k]:g} s)")
    if np.max(dt) > (1.0 + 1e-6) / rate:
        k = int(np.argmax(dt)) + 1
        raise ToolboxError(f"{where}.t: spacing {np.max(dt):g} s at sample {k} exceeds 1/rate_hz = {1.0 / rate:g} s")
    for key, width in (("base_position", 3), ("base_quaternion", 4), ("joints", nj), ("tau_ff", nj)):
        if not isinstance(m[key], list) or len(m[key]) != n:
            got = len(m[key]) if isinstance(m[key], list) else type(m[key]).__name__
            raise ToolboxError(f"{where}.{key}: {got} samples, but t has {n}")
        arr = _shape(m[key], f"{where}.{key}")
        if arr.ndim != 2 or arr.shape[1] != width:
            raise ToolboxError(f"{where}.{key}: expected {width} columns per sample, got shape {arr.shape}")
    qn = np.linalg.norm(_shape(m["base_quaternion"], ""), axis=1)
    if np.any(np.abs(qn - 1.0) > 1e-3):
        raise ToolboxError(f"{where}.base_quaternion: sample {int(np.argmax(np.abs(qn - 1)))} is not a unit quaternion")
    sites = set(robot.contact_sites) if robot is not None else None
    segs = m["segments"]
    if not isinstance(segs, list) or not segs:
        raise ToolboxError(f"{where}.segments: expected a non-empty list")
    for i, seg in enumerate(segs):
        w = f"{where}.segments[{i}]"
        if not isinstance(seg, dict):
            raise ToolboxError(f"{w}: expected a mapping")
        for key in SEGMENT_KEYS:
            if key not in seg:
                raise ToolboxError(f"{w}.{key}: missing")
        t0, t1 = seg["t0"], seg["t1"]
        if not all(isinstance(x, (int, float)) for x in (t0, t1)) or not (0 <= t0 < t1 <= t[-1] + 1e-9):
            raise ToolboxError(f"{w}: expected 0 <= t0 < t1 <= t[-1] = {t[-1]:g} s, got t0={t0!r}, t1={t1!r}")
        if not isinstance(seg["contacts"], list):
            raise ToolboxError(f"{w}.contacts: expected a list of contact sites")
        for s in seg["contacts"] + ([seg["moving"]] if seg["moving"] is not None else []):
            if sites is not None and s not in sites:
                raise ToolboxError(f"{w}: unknown contact site '{s}'")
    from toolbox.io.controller import gain_arrays

    if not isinstance(m["controller"], dict):
        raise ToolboxError(f"{where}.controller: expected a mapping with kp and kd")
    gain_arrays(m["controller"], names, f"{where}.controller")
    _validate_schedule(m["controller"], m["segments"], names, f"{where}.controller.schedule")
    fo = m["forces"]
    if not isinstance(fo, dict):
        raise ToolboxError(f"{where}.forces: expected a mapping")
    for key in ("sites", "normal"):
        if key not in fo:
            raise ToolboxError(f"{where}.forces.{key}: missing")
    if sites is not None:
        bad = [s for s in fo["sites"] if s not in sites]
        if bad:
            raise ToolboxError(f"{where}.forces.sites: unknown contact site '{bad[0]}'")
    if not isinstance(fo["normal"], list) or len(fo["normal"]) != n:
        raise ToolboxError(f"{where}.forces.normal: {len(fo['normal']) if isinstance(fo['normal'], list) else '?'} "
                           f"samples, but t has {n}")
    normal = _shape(fo["normal"], f"{where}.forces.normal")
    if normal.ndim != 2 or normal.shape[1] != len(fo["sites"]):
        if not (len(fo["sites"]) == 0 and normal.size == 0):
            raise ToolboxError(f"{where}.forces.normal: expected {len(fo['sites'])} columns (one per site), "
                               f"got shape {normal.shape}")
    if "vectors" in fo or "points" in fo:
        pts = fo.get("points")
        if not isinstance(pts, list):
            raise ToolboxError(f"{where}.forces.points: expected a list of [site, frame]")
        vec = fo.get("vectors")
        if not isinstance(vec, list) or len(vec) != n:
            raise ToolboxError(f"{where}.forces.vectors: {len(vec) if isinstance(vec, list) else '?'} samples, "
                               f"but t has {n}")
        arr = _shape(vec, f"{where}.forces.vectors")
        if len(pts) and arr.shape != (n, len(pts), 3):
            raise ToolboxError(f"{where}.forces.vectors: expected shape ({n}, {len(pts)}, 3), got {arr.shape}")


@dataclass
class Motion:
    """A validated motion block as arrays; joints in ``robot.joint_names`` order."""

    rate_hz: float
    t: np.ndarray               # (N,) [s]
    q: np.ndarray               # (N, nq) Pinocchio configurations
    tau_ff: np.ndarray          # (N, nj) [N m]
    segments: list[dict]
    kp: np.ndarray              # (nj,) [N m/rad]
    kd: np.ndarray              # (nj,) [N m s/rad]
    sites: list[str]            # columns of normal
    normal: np.ndarray          # (N, n_sites) planned normal force per site [N]
    points: list[list[str]]     # [site, frame] per force point (may be empty)
    vectors: np.ndarray | None  # (N, n_points, 3) planned world forces [N], or None
    schedule: list | None = None  # per segment (kp, kd) arrays, or None: kp, kd throughout
    rolling: list | None = None   # per segment the soles the schedule designed as rolling points, or None

    def rolling_at(self, s: float) -> list[str]:
        """The soles designed as rolling points in the segment running at time s [s] (none without a schedule)."""
        return list(self.rolling[self.segment_at(s)]) if self.rolling else []

    def segment_at(self, s: float) -> int:
        """The index of the segment running at time s [s] (the last one after the motion)."""
        for i, seg in enumerate(self.segments):
            if s < seg["t1"]:
                return i
        return len(self.segments) - 1

    def gains(self, s: float, blend_s: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(kp, kd) at time s [s]: the scheduled segment's (the last one's after the motion), else kp,
        kd. ``blend_s`` > 0: over the first ``min(blend_s, the segment's duration)`` of a segment, the
        linear blend from the previous segment's gains to its own (continuous: each segment ends on
        its own gains)."""
        if not self.schedule:
            return self.kp, self.kd
        i = self.segment_at(s)
        if i == 0 or blend_s <= 0.0:
            return self.schedule[i]
        seg = self.segments[i]
        a = (s - float(seg["t0"])) / max(min(blend_s, float(seg["t1"]) - float(seg["t0"])), 1e-9)
        if a >= 1.0:
            return self.schedule[i]
        (kp0, kd0), (kp1, kd1) = self.schedule[i - 1], self.schedule[i]
        a = max(a, 0.0)
        return kp0 + a * (kp1 - kp0), kd0 + a * (kd1 - kd0)

    @property
    def duration(self) -> float:
        return float(self.t[-1])


def _validate_schedule(controller: dict, segments: list, names, where: str) -> None:
    """The optional per-segment gains: one ``{"segment", "kp", "kd"}`` per segment, in order."""
    from toolbox.io.controller import gain_arrays

    if "schedule" not in controller:
        return
    sched = controller["schedule"]
    if not isinstance(sched, list) or len(sched) != len(segments):
        raise ToolboxError(f"{where}: expected a list with one entry per segment ({len(segments)}), "
                           f"got {len(sched) if isinstance(sched, list) else type(sched).__name__}")
    for i, (entry, seg) in enumerate(zip(sched, segments)):
        if not isinstance(entry, dict) or entry.get("segment") != seg["name"]:
            raise ToolboxError(f"{where}[{i}]: expected the gains of segment '{seg['name']}' "
                               f"({{segment, kp, kd}}), got segment {entry.get('segment') if isinstance(entry, dict) else entry!r}")
        gain_arrays(entry, names, f"{where}[{i}]")
        rolling = entry.get("rolling", [])
        if not isinstance(rolling, list) or any(r not in seg["contacts"] for r in rolling):
            raise ToolboxError(f"{where}[{i}].rolling: expected a list of segment '{seg['name']}''s contacts "
                               f"({', '.join(seg['contacts']) or 'none'}), got {rolling!r}")


def read_motion(plan: dict, robot, path=None) -> Motion:
    """The plan's motion block validated (:func:`validate_motion`) and as arrays."""
    validate_motion(plan, path, robot)
    m = plan["motion"]
    order = [m["joint_names"].index(n) for n in robot.joint_names]
    t = np.asarray(m["t"], float)
    joints = np.asarray(m["joints"], float)[:, order]
    q = np.concatenate([np.asarray(m["base_position"], float), np.asarray(m["base_quaternion"], float), joints], axis=1)
    from toolbox.io.controller import gain_arrays

    kp, kd = gain_arrays(m["controller"], robot.joint_names)
    schedule = [gain_arrays(e, robot.joint_names) for e in m["controller"].get("schedule", [])] or None
    rolling = [list(e.get("rolling", [])) for e in m["controller"].get("schedule", [])] or None
    fo = m["forces"]
    normal = np.asarray(fo["normal"], float).reshape(len(t), len(fo["sites"]))
    vectors = np.asarray(fo["vectors"], float) if fo.get("points") else None
    return Motion(float(m["rate_hz"]), t, q, np.asarray(m["tau_ff"], float)[:, order], list(m["segments"]), kp, kd,
                  list(fo["sites"]), normal, [list(p) for p in fo.get("points", [])], vectors, schedule, rolling)
