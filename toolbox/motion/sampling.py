"""A planned motion sampled at a fixed rate: configurations interpolated between knots (base and
joints linearly, the quaternion normalised), planned contact forces likewise, per sample.

The samples go to plan.json's ``motion`` block (:func:`toolbox.io.motion_block.motion_block`, which
adds the feed-forward torques g(q) - sum J^T f with Pinocchio numerics)."""
from __future__ import annotations

import numpy as np

from toolbox.motion.planner import PlannedMotion

__all__ = ["sample_motion", "knot_list"]


def knot_list(motion: PlannedMotion) -> list[dict]:
    """Every knot of every segment: {segment, k, t, q, forces {(site, frame): f}}."""
    out = []
    for seg, times in zip(motion.segments, motion.times):
        for k in range(len(seg.q)):
            out.append({"segment": seg.spec.name, "k": k, "t": float(times[k]), "q": seg.q[k],
                        "forces": {pt: v[k] for pt, v in seg.forces.items()}})
    return out


def sample_motion(motion: PlannedMotion, robot, rate_hz: float = 50.0) -> dict:
    """{"t": (N,), "q": (N, nq), "forces": {site: (N, n_points, 3)}, "segments": [...]} at
    ``rate_hz`` from t = 0 to the end of the last segment (the last knot included)."""
    T = motion.duration
    t = np.arange(0.0, T, 1.0 / rate_hz)
    if T - t[-1] > 1e-9:
        t = np.append(t, T)
    nq = robot.model.nq
    q = np.zeros((len(t), nq))
    sites = [s for s in robot.contact_sites if any(s in seg.spec.sites for seg in motion.segments)]
    forces = {s: np.zeros((len(t), len(robot.contact_site(s).force_frames), 3)) for s in sites}
    segments = []
    for i, (seg, times) in enumerate(zip(motion.segments, motion.times)):
        last = i == len(motion.segments) - 1
        mask = (t >= times[0]) & ((t <= times[-1]) if last else (t < times[-1]))
        ts = t[mask]
        j = np.clip(np.searchsorted(times, ts, side="right") - 1, 0, len(times) - 2)
        span = np.maximum(times[j + 1] - times[j], 1e-12)
        s = np.clip((ts - times[j]) / span, 0.0, 1.0)[:, None]
        qa, qb = seg.q[j], seg.q[j + 1]
        qb = qb.copy()
        flip = np.sum(qa[:, 3:7] * qb[:, 3:7], axis=1) < 0
        qb[flip, 3:7] *= -1
        qi = (1 - s) * qa + s * qb
        qi[:, 3:7] /= np.linalg.norm(qi[:, 3:7], axis=1, keepdims=True)
        q[mask] = qi
        for (site, frame), v in seg.forces.items():
            m = robot.contact_site(site).force_frames.index(frame)
            forces[site][mask, m] = (1 - s) * v[j] + s * v[j + 1]
        spec = seg.spec
        segments.append({"name": spec.name, "kind": spec.kind, "from": spec.from_stance, "to": spec.to_stance,
                         "t0": float(times[0]), "t1": float(times[-1]), "contacts": list(spec.sites),
                         "moving": spec.moving})
    return {"t": t, "q": q, "forces": forces, "segments": segments}
