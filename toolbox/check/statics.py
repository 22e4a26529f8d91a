"""Independent static check of a plan.json posture with Pinocchio numerics.

Nothing here uses the NLP's graphs: positions, Jacobians, CoM and gravity torques come from
Pinocchio's algorithms, forces from the file.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from toolbox.scene.contacts import is_grasp
from toolbox.scene.environment import Box, Environment
from toolbox.errors import ToolboxError
from toolbox.kinematics.floating_base import posture_q

__all__ = ["ACCEL_WINDOW_S", "dynamic_feed_forward", "mean_rates", "cop_margins", "check_posture", "environment_from_plan", "StaticsTolerance", "check_plan_statics",
           "contact_torques", "posture_feedforward", "motion_knot_postures", "check_motion_statics",
           "unload_posture", "contact_moved", "planned_min_load",
           "planned_friction_margin"]


#: the accelerations of the default feed-forward are differences of mean velocities over this much
#: either side of a sample [s] (:func:`dynamic_feed_forward`; plan.json records it as
#: ``motion.feed_forward.accel_window_s``)
ACCEL_WINDOW_S = 0.2


@dataclass(frozen=True)
class StaticsTolerance:
    """The one feasibility rule for a posture's independent statics check (used by ``climb run``,
    the pytest plugin and the tests): each metric of :func:`check_posture` at most its bound."""

    contact_distance_m: float = 1e-3      # contact point off its surface [m]
    outside_bounds_m: float = 1e-6        # contact point beyond the surface's edges [m]
    force_residual: float = 1e-3          # |sum f + m g| / (m g)
    moment_residual: float = 1e-3         # |sum (x - com) x f| / (m g) [m]
    friction_ratio: float = 1.0 + 1e-6    # |f_t| / (mu f_n)
    joint_limit_excess_rad: float = 1e-9
    max_torque_ratio: float = 1.0 + 1e-6  # |tau| / tau_max with the plan's effective limits
    deepest_frame_m: float = 1e-3         # deepest robot frame inside a box or the floor [m]
    min_load_shortfall: float = 1e-3      # (planner.min_load's load - a held contact's normal load) / (m g)
    friction_margin_excess: float = 1e-6  # |f_t| / (mu f_n) - (1 - planner.friction_margin), when the plan has one
    grip_ratio: float = 1.0 + 1e-6        # a grasp's largest |f| per force point / (grip_force / points)

    def failures(self, metrics: dict) -> list[str]:
        """The metrics beyond their bound, as 'name=value > bound'."""
        return [f"{k}={metrics[k]:.3g} > {bound:g}" for k, bound in asdict(self).items() if not metrics[k] <= bound]

    def passed(self, metrics: dict) -> bool:
        return not self.failures(metrics)


def check_plan_statics(plan: dict, robot, tolerance: StaticsTolerance | None = None) -> list[dict]:
    """Every solved posture of a plan.json dict checked with the plan's effective torque limits:
    [{name, passed, failures, metrics}]. A transition that is a stance's look-ahead knot also has
    ``contact_moved_m`` (how far a contact moved from the stance, Pinocchio); a stance's look-ahead
    knot that is no transition (``transitions: false``) is checked as ``<stance>@unload``."""
    tolerance = tolerance or StaticsTolerance()
    env = environment_from_plan(plan)
    out = []
    stances = {p["name"]: p for p in plan["postures"] if p["kind"] == "stance"}
    as_transition = {p["solver"].get("lookahead_of") for p in plan["postures"] if p["kind"] == "transition"}
    load = planned_min_load(plan, robot)
    margin = planned_friction_margin(plan)
    for post in plan["postures"]:
        if not post["solver"]["success"]:
            continue
        of = post["solver"].get("lookahead_of")
        unloaded = set((stances.get(of, {}).get("unload") or {}).get("sites", ()))
        held = (load, {c["site"] for c in post["contacts"]} - unloaded) if load else None
        m = check_posture(robot, env, post, plan.get("torque_limits"), held, margin)
        if of in stances:  # a look-ahead transition: its contacts where the stance has them
            m["contact_moved_m"] = contact_moved(robot, stances[of], post)
        bad = tolerance.failures(m)
        if not m.get("contact_moved_m", 0.0) <= tolerance.contact_distance_m:
            bad.append(f"contact_moved_m={m['contact_moved_m']:.3g} > {tolerance.contact_distance_m:g}")
        out.append({"name": post["name"], "passed": not bad, "failures": bad, "metrics": m})
        if post.get("unload") is not None and post["name"] not in as_transition:  # not checked as a transition
            ahead = unload_posture(post)
            held = (load, {c["site"] for c in post["contacts"]} - set(post["unload"]["sites"])) if load else None
            m = check_posture(robot, env, ahead, plan.get("torque_limits"), held, margin)
            m["contact_moved_m"] = contact_moved(robot, post, ahead)
            bad = tolerance.failures(m)
            if not m["contact_moved_m"] <= tolerance.contact_distance_m:
                bad.append(f"contact_moved_m={m['contact_moved_m']:.3g} > {tolerance.contact_distance_m:g}")
            out.append({"name": ahead["name"], "passed": not bad, "failures": bad, "metrics": m})
    return out


def planned_min_load(plan: dict, robot) -> float:
    """The least normal load [N] the plan promises every held contact (``planner.min_load`` x the
    robot's weight; 0 for a plan without the option or made by the paper's pipeline)."""
    opts = plan.get("planner") or {}
    if opts.get("mode", "nlp") != "nlp":
        return 0.0
    return float(opts.get("min_load", 0.0)) * robot.weight


def planned_friction_margin(plan: dict) -> float:
    """The share of every friction coefficient the plan promises to leave unused
    (``planner.friction_margin``; 0 for a plan without the option or made by the paper's pipeline)."""
    opts = plan.get("planner") or {}
    if opts.get("mode", "nlp") != "nlp":
        return 0.0
    return float(opts.get("friction_margin", 0.0))


def unload_posture(post: dict) -> dict:
    """A stance's look-ahead knot (plan.json ``unload``) as a posture dict for
    :func:`check_posture`: every contact of the stance, the unloaded ones with zero force."""
    u = post["unload"]
    contacts = []
    for c in post["contacts"]:
        planned = {(p["site"], p["frame"]): p["force"] for p in u["points"]}
        pts = [{"frame": p["frame"], "force": planned.get((c["site"], p["frame"]), [0.0, 0.0, 0.0])}
               for p in c["points"]]
        if c["site"] not in u["sites"] and any((c["site"], p["frame"]) not in planned for p in c["points"]):
            raise ToolboxError(f"posture '{post['name']}': unload knot has no force for loaded contact '{c['site']}'")
        contacts.append({"site": c["site"], "surface": c["surface"], "points": pts})
    return {"name": f"{post['name']}@unload", "base": u["base"], "joints": u["joints"], "contacts": contacts}


def contact_moved(robot, a: dict, b: dict) -> float:
    """The largest distance [m] a contact frame of posture ``a`` moves in posture ``b`` (Pinocchio)."""
    import pinocchio as pin

    model = robot.model
    da, db = model.createData(), model.createData()
    pin.framesForwardKinematics(model, da, posture_q(model, a))
    pin.framesForwardKinematics(model, db, posture_q(model, b))
    worst = 0.0
    for c in a["contacts"]:
        frame = robot.contact_site(c["site"]).frame
        worst = max(worst, float(np.linalg.norm(robot.contact_position(da, frame) - robot.contact_position(db, frame))))
    return worst


def environment_from_plan(plan: dict) -> Environment:
    e = plan["environment"]
    fr = float(e.get("friction", 0.5))
    return Environment(float(e.get("floor_z", 0.0)), fr,
                       [Box(b["name"], b["center"], b["size"], float(b.get("friction", fr)), bool(b.get("grasp", False)))
                        for b in e.get("boxes", [])])


def cop_margins(robot, posture: dict, min_load: float = 0.01) -> dict[str, float]:
    """Per loaded surface contact (normal force >= ``min_load`` x body weight): the distance [m]
    from its centre of pressure to the nearest edge of its corners' rectangle, in the contact
    frame, from the posture's planned forces with Pinocchio numerics (negative: outside)."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    q = posture_q(model, posture)
    pin.framesForwardKinematics(model, data, q)
    weight = robot.weight
    out = {}
    for c in posture["contacts"]:
        site = robot.contact_site(c["site"])
        if site.kind != "surface":
            continue
        M = data.oMf[robot.frame_id(site.frame)]
        n = M.rotation[:, 2]
        uv = np.array([M.actInv(data.oMf[robot.frame_id(p["frame"])]).translation[:2] for p in c["points"]])
        fn = np.array([max(float(np.asarray(p["force"]) @ n), 0.0) for p in c["points"]])
        if fn.sum() < min_load * weight:
            continue
        cop = fn @ uv / fn.sum()
        lo, hi = uv.min(axis=0), uv.max(axis=0)
        out[c["site"]] = float(min(cop[0] - lo[0], hi[0] - cop[0], cop[1] - lo[1], hi[1] - cop[1]))
    return out


def contact_torques(robot, q: np.ndarray, points) -> np.ndarray:
    """Generalised forces tau = g(q) - sum_i J_i(q)^T f_i [N m] (length nv, base rows first) with
    Pinocchio numerics: g from ``computeGeneralizedGravity``, J_i the translational frame Jacobian
    (LOCAL_WORLD_ALIGNED) of point frame i (of the body point at its pad sphere's lowest point for a
    frame on a pad, :meth:`toolbox.model.robot.Robot.contact_point`), ``points`` an iterable of (frame name, world force [N]).

    The joint rows ``tau[6:]`` are the feed-forward torques that hold q with those contact forces;
    the base rows ``tau[:6]`` are the unbalanced base wrench (0 when the forces balance gravity)."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    tau = pin.computeGeneralizedGravity(model, data, q).copy()
    for frame, force in points:
        J = robot.contact_point(data, frame)[1]
        tau -= J.T @ np.asarray(force, float)
    return tau


def mean_rates(model, t: np.ndarray, q: np.ndarray, window_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Velocity (central difference of neighbours) and acceleration (difference of the mean
    velocities over ``window_s`` before and after) at every sample of a configuration path."""
    import pinocchio as pin

    n = len(t)
    v, a = np.zeros((n, model.nv)), np.zeros((n, model.nv))
    for k in range(1, n - 1):
        v[k] = pin.difference(model, q[k - 1], q[k + 1]) / (t[k + 1] - t[k - 1])
        lo = int(np.searchsorted(t, t[k] - window_s - 1e-9))
        hi = min(int(np.searchsorted(t, t[k] + window_s + 1e-9, side="right")) - 1, n - 1)
        lo, hi = min(lo, k - 1), max(hi, k + 1)
        before = pin.difference(model, q[lo], q[k]) / (t[k] - t[lo])
        after = pin.difference(model, q[k], q[hi]) / (t[hi] - t[k])
        a[k] = (after - before) / (0.5 * (t[hi] - t[lo]))
    return v, a


def dynamic_feed_forward(robot, t, q, points, vectors, window_s: float = ACCEL_WINDOW_S) -> tuple[np.ndarray, np.ndarray]:
    """Joint feed-forward torques [N m] (n, nj) of a sampled motion from its inverse dynamics, and
    the contact-force corrections it needed [N] (n, n_points, 3).

    At every sample: the generalised forces ``M(q) a + h(q, v)`` of the path (Pinocchio's RNEA; v, a
    from differences, the acceleration over ``window_s`` either side, which smooths the samples'
    corners), the planned point forces ``vectors[k]`` (``points``: (site, frame) per column)
    corrected by the least-norm ``df`` on the points that carry load so that the base rows balance
    (the quasi-static plan's forces do not carry the base's momentum rate), and
    ``tau = (M a + h)_joints - J_joints^T (f + df)``. A motion at rest gives the static torques of
    :func:`contact_torques`."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    t, q = np.asarray(t, float), np.asarray(q, float)
    v, a = mean_rates(model, t, q, window_s)
    vectors = np.asarray(vectors, float).reshape(len(t), len(points), 3)
    tau = np.zeros((len(t), model.nv - 6))
    corrections = np.zeros_like(vectors)
    for k in range(len(t)):
        b = pin.rnea(model, data, q[k], v[k], a[k]).copy()
        pin.computeJointJacobians(model, data, q[k])
        pin.framesForwardKinematics(model, data, q[k])
        J = np.vstack([robot.contact_point(data, frame)[1] for _, frame in points]) if points else np.zeros((0, model.nv))
        f = vectors[k].reshape(-1)
        loaded = np.repeat(np.linalg.norm(vectors[k], axis=1) > 1e-6, 3)
        df = np.zeros_like(f)
        if loaded.any():
            df[loaded] = np.linalg.pinv(J[loaded, :6].T) @ (b[:6] - J[:, :6].T @ f)
        corrections[k] = df.reshape(-1, 3)
        tau[k] = b[6:] - J[:, 6:].T @ (f + df)
    return tau, corrections


def posture_feedforward(robot, posture: dict) -> np.ndarray:
    """Joint feed-forward torques [N m] (``robot.joint_names`` order) of a plan.json posture from its
    planned contact forces: the joint rows of :func:`contact_torques`."""
    q = posture_q(robot.model, posture)
    points = [(p["frame"], p["force"]) for c in posture["contacts"] for p in c["points"]]
    return contact_torques(robot, q, points)[6:]


ZERO_FORCE_N = 1e-4  # [N] a contact force this small is no force (the NLP solves its scaled rows to 1e-8 x M g = 3e-6 N)


def check_posture(robot, env: Environment, posture: dict, torque_limits: dict | None = None,
                  held_load: tuple[float, set] | None = None, friction_margin: float = 0.0) -> dict:
    """Metrics of one posture: contact distance to its surface [m], force and moment balance
    residual / body weight, worst friction-cone ratio |f_t| / (mu f_n) (a point force below
    ``ZERO_FORCE_N`` counts as none), joint limit excess [rad], worst |tau| / tau_max, deepest
    robot frame inside a box [m]; with ``held_load`` (load [N], sites): how far the least normal
    load of those sites falls short of the load, / body weight (0 without); with a
    ``friction_margin``: how far the worst cone ratio exceeds 1 - friction_margin (0 without).
    A grasp (a site with ``grip_force`` on a box marked ``grasp``) is judged by ``grip_ratio``, its
    largest point force over grip_force / points (0 without a grasp), not by the cone or the load."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    q = posture_q(model, posture)
    pin.framesForwardKinematics(model, data, q)
    pin.computeJointJacobians(model, data, q)
    com = pin.centerOfMass(model, data, q)
    weight = robot.weight
    surfaces = env.surfaces()
    tau = pin.computeGeneralizedGravity(model, data, q).copy()
    force_sum = robot.total_mass * model.gravity.linear.copy()
    moment = np.zeros(3)
    on_surface, outside_bounds, cone = 0.0, 0.0, 0.0
    shortfall, least_site = 0.0, ""
    grip = 0.0
    for c in posture["contacts"]:
        s = surfaces[c["surface"]]
        site = robot.contact_site(c["site"])
        grasp = is_grasp(robot, env, c["site"], c["surface"])
        if grasp:  # a hand closed around a rail: any direction, each point within its share of the grip
            share = site.grip_force / len(c["points"])
            grip = max([grip] + [float(np.linalg.norm(p["force"])) / share for p in c["points"]])
        elif held_load is not None and c["site"] in held_load[1]:
            short = held_load[0] - sum(float(np.asarray(p["force"], float) @ s.normal) for p in c["points"])
            if short > shortfall:
                shortfall, least_site = short, c["site"]
        for p in c["points"]:
            x, J = robot.contact_point(data, p["frame"])
            f = np.asarray(p["force"], float)
            u, v, h = s.local(x)
            on_surface = max(on_surface, abs(h))
            outside_bounds = max(outside_bounds, abs(u) - s.half_extent[0], abs(v) - s.half_extent[1])
            fn = f @ s.normal
            ft = np.linalg.norm(f - fn * s.normal)
            if np.linalg.norm(f) > ZERO_FORCE_N and not grasp:
                cone = max(cone, np.inf if fn <= 0 else ft / (s.friction * fn))
            force_sum += f
            moment += np.cross(x - com, f)
            tau -= J.T @ f
    limits = dict(robot.torque_limits)
    limits.update(torque_limits or {})  # the plan's effective limits (plan.json "torque_limits")
    ratios = [abs(tau[model.joints[model.getJointId(j)].idx_v]) / limits[j] for j in robot.joint_names]
    lo, hi = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    limit_excess = float(max(np.max(lo - q[7:]), np.max(q[7:] - hi), 0.0))
    depth = 0.0
    worst_frame = ""
    for i, fr in enumerate(model.frames):
        if i == 0:
            continue
        x = data.oMf[i].translation
        for b in env.boxes:
            d = b.signed_distance(x)
            if -d > depth:
                depth, worst_frame = -d, fr.name
        if env.floor_z - x[2] > depth:
            depth, worst_frame = env.floor_z - x[2], fr.name
    return {
        "contact_distance_m": float(on_surface), "outside_bounds_m": float(max(outside_bounds, 0.0)),
        "force_residual": float(np.linalg.norm(force_sum) / weight),
        "moment_residual": float(np.linalg.norm(moment) / weight),
        "base_wrench_residual": float(np.linalg.norm(tau[:6]) / weight),
        "friction_ratio": float(cone), "joint_limit_excess_rad": limit_excess,
        "max_torque_ratio": float(max(ratios)), "deepest_frame_m": float(depth), "deepest_frame": worst_frame,
        "min_load_shortfall": float(shortfall / weight), "least_loaded_site": least_site,
        "friction_margin_excess": float(max(cone - (1.0 - friction_margin), 0.0)) if friction_margin > 0 else 0.0,
        "grip_ratio": float(grip),
    }


def box_penetration(c1, A1, h1, c2, A2, h2) -> float:
    """How far two boxes (centre, axes as columns, half-sizes) overlap [m]: the least overlap of
    their projections over the 15 separating axes (faces of each, and the cross products of their
    edges); negative when they are apart (then at least that far apart along that axis)."""
    axes = [A1[:, i] for i in range(3)] + [A2[:, i] for i in range(3)]
    axes += [np.cross(A1[:, i], A2[:, j]) for i in range(3) for j in range(3)]
    depth = np.inf
    for a in axes:
        n = np.linalg.norm(a)
        if n < 1e-9:  # parallel edges: their axis is one of the face axes already
            continue
        a = a / n
        overlap = np.abs(A1.T @ a) @ h1 + np.abs(A2.T @ a) @ h2 - abs((c2 - c1) @ a)
        depth = min(depth, float(overlap))
    return depth


def box_overlap(robot, data, env: Environment, contacts) -> tuple[float, str]:
    """(the deepest overlap [m], 'link@box') of the robot's collision boxes (soles, palms) with the
    environment's boxes, for each box whose link does not touch that box in ``contacts`` (the
    posture's (site, surface) contacts; the link and the links it hangs from through fixed joints),
    computed exactly by :func:`box_penetration` with ``data``'s frame placements: a board can pass
    between a box's corners, which the frame check above does not see. At least -1 m (no boxes: -1)."""
    from toolbox.kinematics.collision import box_frame, collision_model

    touching: dict[str, set] = {}
    for c in contacts:
        link = robot.link_of_frame(robot.contact_site(c["site"]).frame)
        touching.setdefault(c["surface"].split(".")[0], set()).update(robot.fixed_ancestors(link))
    worst, pair = -np.inf, ""
    for bx in collision_model(robot)[1]:
        M = data.oMf[robot.frame_id(bx.link)]
        centre, axes, half = box_frame(bx.corners)
        c1, A1 = M.translation + M.rotation @ centre, M.rotation @ axes
        for b in env.boxes:
            if bx.link in touching.get(b.name, ()):
                continue
            d = box_penetration(c1, A1, half, b.center, np.eye(3), b.size / 2)
            if d > worst:
                worst, pair = d, f"{bx.link}@{b.name}"
    return float(max(worst, -1.0)), pair  # -1: apart by 1 m or more (or no boxes)


def motion_knot_postures(plan: dict, robot) -> list[dict]:
    """Every knot of every segment of plan.json's ``motion_plan`` as a posture dict (base,
    joints, contacts with their points' planned forces), for :func:`check_posture`."""
    from toolbox.kinematics.floating_base import joint_dict

    out = []
    for seg in (plan.get("motion_plan") or {}).get("segments", []):
        knots = seg["knots"]
        load = seg.get("min_load") or {}
        for k, q in enumerate(knots["q"]):
            q = np.asarray(q, float)
            contacts = []
            for site, surface in seg["contacts"]:
                pts = [{"frame": f["frame"], "force": f["force"][k]} for f in knots["forces"] if f["site"] == site]
                contacts.append({"site": site, "surface": surface, "points": pts})
            held = {site for site, ks in (load.get("knots") or {}).items() if k in ks}
            out.append({"name": f"{seg['name']}@k{k}", "base": {"position": q[:3].tolist(),
                                                                "quaternion": (q[3:7] / np.linalg.norm(q[3:7])).tolist()},
                        "joints": joint_dict(robot.model, q), "contacts": contacts,
                        "held_load": (float(load["load_N"]), held) if load else None})
    return out


def check_motion_statics(plan: dict, robot, tolerance: StaticsTolerance | None = None) -> list[dict]:
    """The independent statics check at every knot of the motion (same rule as the postures, the
    plan's effective torque limits): [{name, passed, failures, metrics}]."""
    tolerance = tolerance or StaticsTolerance()
    env = environment_from_plan(plan)
    margin = planned_friction_margin(plan)
    out = []
    for post in motion_knot_postures(plan, robot):
        m = check_posture(robot, env, post, plan.get("torque_limits"), post["held_load"], margin)
        bad = tolerance.failures(m)
        out.append({"name": post["name"], "passed": not bad, "failures": bad, "metrics": m})
    return out
