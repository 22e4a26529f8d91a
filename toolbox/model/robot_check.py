"""``climb robot check ROBOT``: a robot description (robot.yaml + its URDF) checked for what the
planner assumes, beyond the names :meth:`toolbox.model.robot.Robot.load` already validates (every
frame, chain, joint and link that robot.yaml names exists in the URDF).

Each check is one line with a verdict, measured with Pinocchio numerics on the loaded model:

- ``masses``: every link's mass >= 0, the total > 0, and every massive link's rotational inertia
  positive definite (its eigenvalues > 0) and physical (each principal moment at most the sum of
  the other two);
- ``joint_limits``: every joint's lower limit below its upper one, both finite;
- ``torque_limits``: every joint's limit (URDF effort or robot.yaml override) > 0;
- ``home_limits``: the home posture inside the joint limits;
- ``home_soles``: at home, every sole (a surface site on a leg chain) flat on the floor: its
  force points at z = 0 within ``floor_tol_m`` and its frame's normal within ``flat_tol_rad`` of
  the vertical;
- ``home_balance``: at home, the centre of mass above the soles' support polygon (the convex hull
  of their force points), with the distance to its nearest edge.
"""
from __future__ import annotations

import numpy as np

__all__ = ["check_robot", "format_robot_check"]


def _soles(robot) -> list[str]:
    from toolbox.io.controller import rigid_site  # the one definition of a sole

    return [n for n in robot.contact_sites if rigid_site(robot, n)]


def _hull_margin(points: np.ndarray, p: np.ndarray) -> float:
    """Signed distance [m] from p to the nearest edge of the convex hull of 2-D points (positive
    inside; -inf with fewer than three non-collinear points)."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(points)
    except (QhullError, ValueError):
        return -np.inf
    # hull.equations: n . x + d <= 0 inside, n unit
    return float(np.min(-(hull.equations[:, :2] @ p + hull.equations[:, 2])))


def check_robot(robot, floor_tol_m: float = 1e-3, flat_tol_rad: float = 0.01) -> list[dict]:
    """[{name, passed, detail}] for a loaded :class:`toolbox.model.robot.Robot` (module docstring)."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    out = []

    def add(name, passed, detail):
        out.append({"name": name, "passed": bool(passed), "detail": detail})

    bad = []
    for i in range(1, model.njoints):
        inertia = model.inertias[i]
        m = float(inertia.mass)
        if m < 0:
            bad.append(f"{model.names[i]}: mass {m:g} kg")
        elif m > 0:
            ev = np.linalg.eigvalsh(np.asarray(inertia.inertia))
            if ev.min() <= 0:
                bad.append(f"{model.names[i]}: inertia not positive definite (eigenvalues {ev.round(6).tolist()})")
            elif ev.max() > (ev.sum() - ev.max()) * (1.0 + 1e-9):  # relative: thin rods and discs sit at equality
                bad.append(f"{model.names[i]}: principal moments {ev.round(6).tolist()} break the triangle inequality")
    add("masses", not bad and robot.total_mass > 0,
        "; ".join(bad) if bad else f"total {robot.total_mass:.3f} kg over {model.njoints - 1} bodies")

    lo, hi = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    bad = [f"{n} [{a:g}, {b:g}]" for n, a, b in zip(robot.joint_names, lo, hi)
           if not (np.isfinite(a) and np.isfinite(b) and a < b)]
    add("joint_limits", not bad, ", ".join(bad) if bad else f"{len(robot.joint_names)} joints, lower < upper")

    bad = [f"{n} {robot.torque_limits[n]:g} N m" for n in robot.joint_names if not robot.torque_limits[n] > 0]
    lims = [robot.torque_limits[n] for n in robot.joint_names]
    add("torque_limits", not bad, ", ".join(bad) if bad else f"{min(lims):g}-{max(lims):g} N m")

    q = robot.q_home
    bad = [f"{n} {v:+.4f} outside [{a:+.4f}, {b:+.4f}] rad" for n, v, a, b in zip(robot.joint_names, q[7:], lo, hi)
           if not a - 1e-9 <= v <= b + 1e-9]
    add("home_limits", not bad, ", ".join(bad) if bad else "every joint inside its limits")

    pin.framesForwardKinematics(model, data, q)
    soles = _soles(robot)
    bad, points = [], []
    for name in soles:
        site = robot.contact_site(name)
        x = np.array([robot.contact_position(data, f) for f in site.force_frames])
        points.append(x)
        z = x[:, 2]
        if np.max(np.abs(z)) > floor_tol_m:
            bad.append(f"{name}: points at z {1e3 * z.min():+.1f} to {1e3 * z.max():+.1f} mm, not on the floor")
        normal = data.oMf[robot.frame_id(site.frame)].rotation[:, 2]
        tilt = float(np.arccos(np.clip(normal[2], -1.0, 1.0)))
        if tilt > flat_tol_rad:
            bad.append(f"{name}: frame {site.frame} tilted {np.degrees(tilt):.1f} deg from the vertical")
    if not soles:
        bad.append("no sole: no surface contact site on a chain of group 'leg'")
    add("home_soles", not bad, "; ".join(bad) if bad else
        f"{', '.join(soles)} flat on the floor (within {1e3 * floor_tol_m:g} mm, {np.degrees(flat_tol_rad):.1f} deg)")

    com = pin.centerOfMass(model, data, q)
    margin = _hull_margin(np.vstack(points)[:, :2], com[:2]) if points else -np.inf
    add("home_balance", margin > 0, f"centre of mass ({com[0]:+.3f}, {com[1]:+.3f}) m, "
        + (f"{1e3 * margin:.1f} mm inside the soles' polygon" if margin > 0 else
           "outside the soles' polygon" + (f" by {-1e3 * margin:.1f} mm" if np.isfinite(margin) else "")))
    return out


def format_robot_check(robot, results: list[dict]) -> str:
    lines = [f"robot {robot.name}: {robot.config_path}"]
    lines += [f"  {r['name']:14s} {'pass' if r['passed'] else 'FAIL':4s}  {r['detail']}" for r in results]
    n = sum(not r["passed"] for r in results)
    lines.append("robot check passed" if not n else f"robot check FAILED: {n} of {len(results)} checks")
    return "\n".join(lines)
