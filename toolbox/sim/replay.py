"""The naive replay: the plan's postures joined by linear interpolation, as a motion block.

Joint angles, base pose (normalised linear interpolation of the quaternion) and contact forces
are interpolated linearly from each posture to the next over ``seconds_per_transition``; a
contact of one posture only is ramped from / to zero force. The feed-forward torques are
g(q) - sum J^T f of the interpolated q and forces (Pinocchio). Nothing makes the interpolated
postures statically balanced or keeps the held contacts in place, so its execution is
*reported, not judged*: it shows how far a motion that is not planned gets.
"""
from __future__ import annotations

import numpy as np

__all__ = ["interpolated_motion"]


def _site_forces(robot, posture: dict) -> dict[str, np.ndarray]:
    out = {}
    for c in posture["contacts"]:
        frames = robot.contact_site(c["site"]).force_frames
        by_frame = {p["frame"]: p["force"] for p in c["points"]}
        out[c["site"]] = np.array([by_frame.get(f, [0.0, 0.0, 0.0]) for f in frames], float)
    return out


def interpolated_motion(plan: dict, robot, seconds_per_transition: float = 2.0, rate_hz: float = 100.0) -> dict:
    """A ``motion`` block (:func:`toolbox.io.motion_block.motion_block`) through every posture of the plan."""
    from toolbox.io.motion_block import motion_block
    from toolbox.kinematics.floating_base import posture_q

    posts = plan["postures"]
    qs = [posture_q(robot.model, p) for p in posts]
    forces = [_site_forces(robot, p) for p in posts]
    normals = {c["site"]: c["normal"] for p in posts for c in p["contacts"]}
    sites = [s for s in robot.contact_sites if any(s in f for f in forces)]
    per = max(1, int(round(seconds_per_transition * rate_hz)))
    n = per * (len(posts) - 1) + 1
    t = np.arange(n) / rate_hz
    q = np.zeros((n, robot.model.nq))
    site_f = {s: np.zeros((n, len(robot.contact_site(s).force_frames), 3)) for s in sites}
    segments = []
    for i in range(len(posts) - 1):
        a, b = qs[i], qs[i + 1]
        for j in range(per + 1 if i == len(posts) - 2 else per):
            w = j / per
            k = i * per + j
            q[k] = (1 - w) * a + w * b
            q[k, 3:7] /= np.linalg.norm(q[k, 3:7])
            for s in sites:
                fa = forces[i].get(s, np.zeros_like(site_f[s][0]))
                fb = forces[i + 1].get(s, np.zeros_like(site_f[s][0]))
                site_f[s][k] = (1 - w) * fa + w * fb
        common = [s for s in robot.contact_sites if s in forces[i] and s in forces[i + 1]]
        changed = sorted(set(forces[i]) ^ set(forces[i + 1]))
        segments.append({"name": f"{posts[i]['name']}->{posts[i + 1]['name']}", "kind": "interpolated",
                         "from": posts[i]["name"], "to": posts[i + 1]["name"], "t0": float(t[i * per]),
                         "t1": float(t[(i + 1) * per]), "contacts": common,
                         "moving": changed[0] if len(changed) == 1 else None})
    return motion_block(robot, t, q, segments, site_f, normals=normals, rate_hz=rate_hz)
