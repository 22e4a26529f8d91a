"""Drawing the robot's collision primitives (matplotlib), side (x-z) or front (y-z) view."""
from __future__ import annotations

import numpy as np

__all__ = ["draw_robot", "draw_environment", "primitive_world_geometry"]

_LIMB_COLORS = {"left_leg": "C0", "left_arm": "C0", "right_leg": "C1", "right_arm": "C1", "torso": "0.45", "body": "0.45"}


def primitive_world_geometry(robot, q):
    """World spheres [(centre, radius, limb)] and boxes [(8 corners, limb)] at q (Pinocchio numerics)."""
    import pinocchio as pin

    from toolbox.kinematics.collision import collision_model

    spheres, boxes = collision_model(robot)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    out_s, out_b = [], []
    for s in spheres:
        M = data.oMf[robot.frame_id(s.link)]
        out_s.append((M.rotation @ s.center + M.translation, s.radius, s.limb))
    for b in boxes:
        M = data.oMf[robot.frame_id(b.link)]
        out_b.append(((M.rotation @ b.corners.T).T + M.translation, b.limb))
    return out_s, out_b


def draw_environment(ax, environment, view: str = "side"):
    from matplotlib.patches import Rectangle

    i = 0 if view == "side" else 1
    for b in environment.boxes:
        ax.add_patch(Rectangle((b.lower[i], b.lower[2]), b.size[i], b.size[2], color="burlywood", alpha=0.6, zorder=0))
    ax.axhline(environment.floor_z, color="k", lw=1, zorder=0)


def draw_robot(ax, robot, q, view: str = "side", alpha: float = 0.8, forces=None, force_scale: float = 0.002):
    """Circles for spheres and the outline of boxes; ``forces``: [(point, force [N])] as arrows
    (``force_scale`` metres per newton)."""
    from matplotlib.patches import Circle, Polygon

    i = 0 if view == "side" else 1
    spheres, boxes = primitive_world_geometry(robot, q)
    order = sorted(range(len(spheres)), key=lambda k: -spheres[k][0][1 - i] if view == "side" else spheres[k][0][0])
    for k in order:
        c, r, limb = spheres[k]
        ax.add_patch(Circle((c[i], c[2]), r, facecolor=_LIMB_COLORS.get(limb, "0.5"), edgecolor="k", lw=0.4,
                            alpha=alpha, zorder=2))
    for corners, limb in boxes:
        hull = _hull(corners[:, [i, 2]])
        ax.add_patch(Polygon(hull, closed=True, facecolor=_LIMB_COLORS.get(limb, "0.5"), edgecolor="k", lw=0.4,
                             alpha=alpha, zorder=2))
    for point, f in forces or []:
        ax.annotate("", xy=(point[i] + force_scale * f[i], point[2] + force_scale * f[2]), xytext=(point[i], point[2]),
                    arrowprops={"arrowstyle": "->", "color": "red", "lw": 1.0}, zorder=3)


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull of 2-D points (Andrew's monotone chain)."""
    pts = sorted(map(tuple, np.round(points, 12)))
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])
