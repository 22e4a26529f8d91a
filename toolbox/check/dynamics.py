"""Independent check that a motion's inertial loads can be carried by its contacts.

The motion planner's knots are quasi-static: their forces balance gravity, not the whole robot's
momentum rate, and nothing in them limits the moment about a contact's normal beyond what the
corner forces' friction cones give. :func:`check_motion_dynamics` bounds what that leaves out from
plan.json's sampled motion alone (Pinocchio numerics and a linear program, nothing from the NLP):

At every sample, the base rows of the inverse dynamics of the sampled path, ``b = (M(q) a +
h(q, v))_base`` (v, a from differences of the samples, smoothed as the feed-forward is), are the
wrench the contacts must supply;
its gravity part is ``g = g(q)_base``. The *inertial factor* is the largest ``s`` (up to
``FACTOR_CAP``) for which ``g + s (b - g)`` is a sum of forces at the held contacts' corner
points, each inside its surface's friction cone (the inscribed octagonal pyramid of the true
friction coefficient, no planning margin): ``s >= 1`` means the path's own accelerations are
carried, with its sole and palm corners bounding the centre of pressure and the corners' tangential
forces bounding the moment about each normal (torsional friction); ``s`` much larger than 1 means
the inertial loads are negligible against the support's margin. A sample whose contacts cannot
carry even gravity has factor 0.
"""
from __future__ import annotations

import numpy as np

from toolbox.errors import ToolboxError
from toolbox.scene.contacts import is_grasp

__all__ = ["FACTOR_CAP", "REQUIRED_FACTOR", "ON_SURFACE_M", "inertial_factor", "check_motion_dynamics"]

#: the inertial factor is searched up to this (an unbounded program has the cap as its answer)
FACTOR_CAP = 10.0
#: a segment passes when its least inertial factor is at least this: the path's own accelerations
REQUIRED_FACTOR = 1.0
#: each balance row (force / weight, moment / weight [m]) may miss by this: the statics check's
#: residual bound (StaticsTolerance.force_residual, .moment_residual), since the samples between
#: knots are interpolated
RESIDUAL = 1e-3
#: a held site's force point pushes on its surface only while within this of the plane [m]
ON_SURFACE_M = 5e-3
#: facets of the friction pyramid inscribed in the cone (the cone's radius x cos(pi / FACETS))
FACETS = 8


def _cone_rows(normal: np.ndarray, t1: np.ndarray, t2: np.ndarray, mu: float) -> np.ndarray:
    """(FACETS + 1, 3) rows A with A f <= 0 inside the inscribed pyramid (the last row: f_n >= 0)."""
    ang = (np.arange(FACETS) + 0.5) * 2.0 * np.pi / FACETS
    d = np.cos(ang)[:, None] * t1 + np.sin(ang)[:, None] * t2
    rows = d - mu * np.cos(np.pi / FACETS) * normal
    return np.vstack([rows, -normal])


def _grip_rows(grip: float) -> tuple[np.ndarray, np.ndarray]:
    """(A, b) with A f <= b inside the cube inscribed in the ball |f| <= ``grip`` [N] (a grasp's
    force point: any direction)."""
    return np.vstack([np.eye(3), -np.eye(3)]), np.full(6, grip / np.sqrt(3.0))


def inertial_factor(J_base: np.ndarray, cones: list, gravity: np.ndarray, total: np.ndarray,
                    residual: float = 0.0) -> float:
    """The largest s in [0, FACTOR_CAP] with ``J_base^T f = gravity + s (total - gravity)`` for
    point forces f (3 per point; ``J_base``: (3 n_points, 6), the points' Jacobians' base columns)
    each with ``cones[i] @ f_i <= 0`` (a friction pyramid's rows) or, for a pair (A, b),
    ``A @ f_i <= b`` (a grasp's bound); 0 when no s in the range is feasible (not even gravity).
    ``gravity``, ``total``: the base rows of g(q) and of M a + h."""
    from scipy.optimize import linprog

    n = J_base.shape[0]
    if n == 0:
        return 0.0
    nx = n + 1
    a_eq = np.hstack([J_base.T, -(total - gravity)[:, None]])
    blocks, rhs = [np.zeros((0, nx))], [np.zeros(0)]
    w = max(float(np.linalg.norm(gravity[:3])), 1.0)
    for i, rows in enumerate(cones):
        # a grasp's bound (A, b) in N, scaled by the weight; a cone's rows (rhs 0) as they are
        rows, b = (rows[0] / w, np.asarray(rows[1], float) / w) if isinstance(rows, tuple) else (rows, np.zeros(len(rows)))
        blk = np.zeros((rows.shape[0], nx))
        blk[:, 3 * i:3 * i + 3] = rows
        blocks.append(blk)
        rhs.append(b)
    a_ub = np.vstack(blocks)
    c = np.zeros(nx)
    c[-1] = -1.0
    bounds = [(None, None)] * n + [(0.0, FACTOR_CAP)]
    # rows in N and N m; scaled by the weight so that HiGHS' tolerances mean the same for any robot
    tol = np.full(6, residual)
    a_ub = np.vstack([a_ub, a_eq / w, -a_eq / w])
    b_ub = np.concatenate(rhs + [gravity / w + tol, -gravity / w + tol])
    res = linprog(c, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
    if res.status == 2:  # infeasible
        return 0.0
    if res.status != 0:
        raise ToolboxError(f"inertial factor: the linear program ended with status {res.status} ({res.message})")
    return float(res.x[-1])


def _site_surfaces(robot, env, data, site: str, where: str):
    """The surface a held site rests on: the one nearest to all of its force points (within its
    edges, 2 cm of slack), from Pinocchio positions in ``data``."""
    frames = robot.contact_site(site).force_frames
    x = np.array([robot.contact_position(data, f) for f in frames])
    best, dist = None, np.inf
    for s in env.surfaces().values():
        loc = np.array([s.local(p) for p in x])
        if np.any(np.abs(loc[:, :2]) > s.half_extent + 0.02):
            continue
        d = float(np.max(np.abs(loc[:, 2])))
        if d < dist:
            best, dist = s, d
    if best is None or dist > 0.02:
        raise ToolboxError(f"{where}: held contact '{site}' is on no surface of the environment "
                           f"(nearest {dist * 1000:.0f} mm away)")
    return best


def check_motion_dynamics(plan: dict, robot, motion, required: float = REQUIRED_FACTOR,
                          window_s: float | None = None) -> dict:
    """check.json's ``dynamics`` block for plan.json's motion block (``motion``: that block read,
    :func:`toolbox.io.motion_block.read_motion`; ``plan`` for its environment and the feed-forward's
    window): per segment that moves (not the
    holds), the least inertial factor over its samples (module docstring) and when it occurs, the
    largest centroidal momentum rate over the weight (linear: a share of the weight; angular about
    the centre of mass: [m], the centre-of-pressure shift it asks for), and ``passed`` (least factor
    >= ``required``). The accelerations are differences of mean velocities over ``window_s``
    either side of a sample (default :data:`toolbox.check.statics.ACCEL_WINDOW_S`, the default
    feed-forward's: the samples are linear between knots, so the path's own second difference is
    a train of impulses at the knots; the window plan.json's feed-forward used is reported beside
    it, not taken from the file being checked). The samples judged are those from the segment's
    start to its end, both included. A held force point off its surface's plane by more than
    ``ON_SURFACE_M`` or beyond its edges is left out of the program and listed in the segment's
    ``off_surface`` (with the first time); a held contact on no surface, or a segment with no
    sample, fails the segment with its ``error``."""
    import pinocchio as pin

    from toolbox.check.statics import ACCEL_WINDOW_S, environment_from_plan, mean_rates

    planned_window = (plan["motion"].get("feed_forward") or {}).get("accel_window_s")
    if window_s is None:  # the check's own smoothing, not the one of the file it checks
        window_s = ACCEL_WINDOW_S
    env = environment_from_plan(plan)
    model = robot.model
    data = model.createData()
    t, q = motion.t, motion.q
    v, a = mean_rates(model, t, q, window_s)
    weight = robot.weight
    out = []
    for seg in motion.segments:
        if seg["kind"] == "hold":
            continue
        where = f"motion segment '{seg['name']}'"
        ks = [k for k in range(len(t)) if seg["t0"] - 1e-9 <= t[k] <= seg["t1"] + 1e-9]
        if not ks:  # no sample inside the segment: nothing to judge it on, so it does not pass
            out.append({"name": seg["name"], "kind": seg["kind"], "min_inertial_factor": 0.0, "t_worst_s": None,
                        "max_momentum_rate_ratio": 0.0, "max_angular_momentum_rate_m": 0.0, "off_surface": [],
                        "error": "no sample inside the segment", "passed": False})
            continue
        mid = ks[len(ks) // 2]
        pin.framesForwardKinematics(model, data, q[mid])
        try:
            surfaces = {s: _site_surfaces(robot, env, data, s, where) for s in seg["contacts"]}
        except ToolboxError as exc:  # recorded as a failed segment: the rest of check.json is kept
            out.append({"name": seg["name"], "kind": seg["kind"], "min_inertial_factor": 0.0, "t_worst_s": None,
                        "max_momentum_rate_ratio": 0.0, "max_angular_momentum_rate_m": 0.0, "off_surface": [],
                        "error": str(exc), "passed": False})
            continue
        worst, t_worst, lin, ang = FACTOR_CAP, None, 0.0, 0.0
        off = {}  # held force points left out of the program (off their surface or beyond its edges): first time
        for k in ks:
            total = pin.rnea(model, data, q[k], v[k], a[k])[:6].copy()
            gravity = pin.computeGeneralizedGravity(model, data, q[k])[:6].copy()
            dh = pin.computeCentroidalMomentumTimeVariation(model, data, q[k], v[k], a[k])
            lin = max(lin, float(np.linalg.norm(dh.linear)) / weight)
            ang = max(ang, float(np.linalg.norm(dh.angular)) / weight)
            pin.computeJointJacobians(model, data, q[k])
            pin.framesForwardKinematics(model, data, q[k])
            jac, cones = [], []
            for site, s in surfaces.items():
                rows = (_grip_rows(robot.contact_site(site).grip_force / len(robot.contact_site(site).force_frames))
                        if is_grasp(robot, env, site, s.name) else _cone_rows(s.normal, s.t1, s.t2, s.friction))
                for f in robot.contact_site(site).force_frames:
                    x, J = robot.contact_point(data, f)
                    if s.contains(x, tol=ON_SURFACE_M):  # on the plane and inside the surface's edges
                        jac.append(J[:, :6])
                        cones.append(rows)
                    else:
                        off.setdefault(f"{site}:{f}", float(t[k]))
            J_base = np.vstack(jac) if jac else np.zeros((0, 6))
            try:
                factor = inertial_factor(J_base, cones, gravity, total, RESIDUAL)
            except ToolboxError as exc:  # the LP did not end: this segment fails, the others are still judged
                error = f"{where} at t = {t[k]:.3f} s: {exc}"
                worst, t_worst = 0.0, float(t[k])
                break
            if factor < worst:
                worst, t_worst = factor, float(t[k])
        else:
            error = None
        out.append({"name": seg["name"], "kind": seg["kind"], "min_inertial_factor": worst, "t_worst_s": t_worst,
                    "max_momentum_rate_ratio": lin, "max_angular_momentum_rate_m": ang,
                    "off_surface": [{"point": p, "first_s": ts} for p, ts in off.items()],
                    **({"error": error} if error else {}), "passed": bool(worst >= required) and not error})
    return {"judged": True, "required_factor": required, "factor_cap": FACTOR_CAP, "accel_window_s": window_s,
            "feed_forward_accel_window_s": planned_window,
            "passed": all(s["passed"] for s in out), "segments": out}
