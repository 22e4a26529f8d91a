"""Check a plan in PyBullet (DIRECT mode, headless, deterministic).

Posture hold, for each posture: the plan's floor and boxes (:class:`toolbox.sim.world.World`),
the robot set at the posture at rest; the joint-space controller of the execution
(:mod:`toolbox.sim.controller`: tau = kp (q_ref - q) - kd qd + tau_ff, clipped to the torque
limits, PyBullet torque mode, ``time_step`` 1 ms) holds it for ``duration_s`` with the posture's
feed-forward tau_ff = g(q) - sum J^T f computed with Pinocchio numerics from the posture's planned
forces in plan.json (:func:`toolbox.check.statics.posture_feedforward`; independent of the NLP).

A posture fails when
- the base drifts >= ``max_base_drift_m`` or a planned contact point slips >= ``max_slip_m``;
- a joint saturates: the demanded torque, before clipping, exceeds its limit at any step
  (``max_torque_ratio`` = max |tau_demanded| / tau_max over the hold);
- a planned contact carrying >= ``loaded_share`` of the body weight carries, in PyBullet, less
  than ``min_force_share`` of its planned normal force (means over the last ``window_s``;
  realised force: ``getContactPoints`` normal forces between the contact's link and its body).

Then, when the plan has a ``motion`` block, its inertial loads are checked against its contacts
(:func:`toolbox.check.dynamics.check_motion_dynamics`, Pinocchio and a linear program; judged: part
of ``passed``) and the motion is executed (:mod:`toolbox.sim.execute`); and the naive replay (postures joined by linear interpolation, :mod:`toolbox.sim.replay`) is
executed the same way and *reported, not judged*.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from toolbox.kinematics.floating_base import posture_q
from toolbox.check.statics import environment_from_plan, posture_feedforward
from toolbox.scene.contacts import is_grasp
from toolbox.io.controller import default_gains, gain_arrays
from toolbox.sim.controller import effective_torque_limits, pd_torque
from toolbox.sim.world import World, collision_link, surface_body

__all__ = ["CheckSettings", "check_plan", "hold_posture", "hold_postures"]


@dataclass
class CheckSettings:
    """Settings of the posture hold (times [s], lengths [m], shares of weight / force [-])."""

    duration_s: float = 3.0
    time_step: float = 1e-3
    window_s: float = 0.5                # realised forces: mean over the last window_s
    max_slip_m: float = 0.01
    max_base_drift_m: float = 0.02
    loaded_share: float = 0.10           # a planned contact with >= this share of the weight is judged ...
    min_force_share: float = 0.10        # ... and fails when it carries < this share of its planned normal force
    replay: bool = False                 # the naive replay (reported, not judged; opt-in: climb check --replay)
    replay_seconds_per_transition: float = 2.0
    execute: bool = True                 # execute the plan's motion block when it has one
    solver_iterations: int = 100


def _controller(robot, plan: dict) -> tuple[np.ndarray, np.ndarray, str]:
    """(kp, kd, source): the motion block's gains when the plan has them, else the defaults."""
    m = plan.get("motion")
    if isinstance(m, dict) and isinstance(m.get("controller"), dict):
        try:
            return (*gain_arrays(m["controller"], robot.joint_names), "motion.controller")
        except Exception:  # a malformed block is reported by the execution, not here
            pass
    return (*gain_arrays(default_gains(robot), robot.joint_names), "default_gains")


def hold_posture(world: World, robot, post: dict, kp, kd, limits, settings: CheckSettings) -> dict:
    """Hold one posture in ``world``; its check.json entry (see the module docstring).

    Reported, not judged: ``max_torque_ratio_last_window`` (over the last ``window_s``),
    ``planned_max_torque_ratio`` (|tau_ff| / tau_max, the Pinocchio statics), the largest joint
    speed rms over the last window [rad/s] (chattering shows here), missing / unexpected contacts."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    q = posture_q(model, post)
    ff = posture_feedforward(robot, post)
    world.reset()
    world.set_state(q)
    world.torque_control()
    env = environment_from_plan({"environment": world.environment})
    grasps = {c["site"]: world.grip(collision_link(robot, c["frame"]), c["surface"], robot.contact_site(c["site"]).grip_force)
              for c in post["contacts"] if is_grasp(robot, env, c["site"], c["surface"])}
    grip_force = {site: 0.0 for site in grasps}
    steps = int(round(settings.duration_s / settings.time_step))
    window = int(round(settings.window_s / settings.time_step))
    frames = [p["frame"] for c in post["contacts"] for p in c["points"]]
    pin.framesForwardKinematics(model, data, q)
    start = {f: robot.contact_position(data, f) for f in frames}
    p0 = world.base()[0]
    ratio, ratio_window, saturated_steps = np.zeros(len(limits)), 0.0, 0
    forces: dict[tuple[str, str], float] = {}
    speed2 = np.zeros(len(limits))
    for k in range(steps):
        qj, vj = world.joint_state()
        tau = pd_torque(kp, kd, q[7:], 0.0, qj, vj, ff)
        r = np.abs(tau) / limits
        ratio = np.maximum(ratio, r)
        saturated_steps += bool(np.any(r > 1.0))
        if k >= steps - window:
            ratio_window = max(ratio_window, float(r.max()))
            speed2 += vj ** 2 / window
            for key, f in world.contacts().items():
                forces[key] = forces.get(key, 0.0) + f / window
        world.apply_torques(np.clip(tau, -limits, limits))
        world.step()
        for site, c in grasps.items():
            grip_force[site] = max(grip_force[site], world.grip_force(c))
    q_end = world.q()
    pin.framesForwardKinematics(model, data, q_end)
    drift = float(np.linalg.norm(world.base()[0] - p0))
    slip = max((float(np.linalg.norm(robot.contact_position(data, f) - start[f])) for f in frames), default=0.0)
    weight = robot.weight
    contacts, weak = [], []
    for c in post["contacts"]:
        link, body = collision_link(robot, c["frame"]), surface_body(c["surface"])
        planned = float(sum(np.dot(p["force"], c["normal"]) for p in c["points"]))
        realised = float(forces.get((link, body), 0.0))
        # a grasp's load goes through its grip constraint as well as the touch: not judged by the touch
        judged = planned >= settings.loaded_share * weight and c["site"] not in grasps
        ok = (not judged) or realised >= settings.min_force_share * planned
        contacts.append({"site": c["site"], "contact": f"{link}@{body}", "planned_normal_N": planned,
                         "realised_normal_N": realised, "judged": judged, "ok": ok,
                         **({"grip_max_force_N": grip_force[c["site"]]} if c["site"] in grasps else {})})
        if not ok:
            weak.append(c["site"])
    planned_pairs = {(collision_link(robot, c["frame"]), surface_body(c["surface"])) for c in post["contacts"]}
    touching = world.touching()
    saturated = [n for n, r in zip(robot.joint_names, ratio) if r > 1.0]
    reasons = []
    if drift >= settings.max_base_drift_m:
        reasons.append(f"base drift {1e3 * drift:.1f} mm")
    if slip >= settings.max_slip_m:
        reasons.append(f"contact slip {1e3 * slip:.1f} mm")
    if saturated:
        reasons.append("saturated: " + ", ".join(saturated))
    if weak:
        reasons.append("unloaded: " + ", ".join(weak))
    return {"name": post["name"], "kind": post["kind"], "stage": post["stage"], "passed": not reasons,
            "reasons": reasons, "base_drift_m": drift, "max_contact_slip_m": slip,
            "max_torque_ratio": float(ratio.max()), "worst_torque_joint": robot.joint_names[int(np.argmax(ratio))],
            "saturated_joints": saturated, "saturated_fraction": saturated_steps / steps,
            "max_torque_ratio_last_window": ratio_window,
            "planned_max_torque_ratio": float(np.max(np.abs(ff) / limits)),
            "max_joint_speed_rms": float(np.sqrt(speed2.max())),
            "max_joint_speed_rms_joint": robot.joint_names[int(np.argmax(speed2))],
            "contacts": contacts,
            "missing_contacts": sorted(f"{a}@{b}" for a, b in planned_pairs - touching),
            "unexpected_contacts": sorted(f"{a}@{b}" for a, b in touching - planned_pairs)}


def hold_postures(plan: dict, robot, kp, kd, limits, settings: CheckSettings, progress=None,
                  parallel: bool | None = None) -> list[dict]:
    """:func:`hold_posture` for every posture of the plan, in order. ``parallel`` (None: when this
    process may fork, :func:`toolbox.sim.forked.may_fork`): the second half of the postures is held
    in a forked child's own world while this process holds the first half. Each hold starts from a
    rebuilt world (``World.reset``), so a hold's result does not depend on where it runs
    (``parallel=False`` gives the same entries). ``progress(entry)`` is called in posture order."""
    from toolbox.sim.forked import Forked, may_fork

    posts = plan["postures"]
    parallel = may_fork() if parallel is None else parallel

    def hold(part, report=None):
        out = []
        with World(robot, plan["environment"], settings.time_step, settings.solver_iterations) as world:
            for post in part:
                out.append(hold_posture(world, robot, post, kp, kd, limits, settings))
                if report:
                    report(out[-1])
        return out

    if not parallel or len(posts) < 2:
        return hold(posts, progress)
    half = (len(posts) + 1) // 2
    child = Forked("holding the postures in a second process", hold, posts[half:])
    results = hold(posts[:half], progress)
    rest = child.result()
    for r in rest:
        if progress:
            progress(r)
    return results + rest


def check_plan(plan: dict, robot, settings: CheckSettings | None = None, progress=None) -> dict:
    """The check.json content: ``postures`` (one entry per posture, judged), ``dynamics`` (when the
    plan has a motion block: :func:`toolbox.check.dynamics.check_motion_dynamics`, judged),
    ``passed`` (every posture held and the motion's inertial loads carried), ``execution`` (when
    the plan has a motion block; see :func:`toolbox.sim.execute.execute_motion`) and ``replay``
    (reported, not judged)."""
    from toolbox.sim.execute import ExecuteSettings, execute_motion

    settings = settings or CheckSettings()
    limits = effective_torque_limits(robot, plan)
    kp, kd, source = _controller(robot, plan)
    results = hold_postures(plan, robot, kp, kd, limits, settings, progress)
    out = {"settings": {**asdict(settings), "controller": source}, "passed": all(r["passed"] for r in results),
           "postures": results}
    if plan.get("motion") is not None:
        from toolbox.check.dynamics import check_motion_dynamics
        from toolbox.io.motion_block import read_motion

        out["dynamics"] = check_motion_dynamics(plan, robot, read_motion(plan, robot, plan.get("_path")))
        out["passed"] = out["passed"] and out["dynamics"]["passed"]
    if settings.execute and plan.get("motion") is not None:
        out["execution"] = execute_motion(plan, robot, ExecuteSettings(time_step=settings.time_step))
    if settings.replay and len(plan["postures"]) > 1:
        from toolbox.sim.replay import interpolated_motion

        naive = dict(plan, motion=interpolated_motion(plan, robot, settings.replay_seconds_per_transition))
        ex = execute_motion(naive, robot, ExecuteSettings(time_step=settings.time_step))
        reached = [s for s in ex["segments"] if s["kind"] != "hold" and s["reached"]]
        out["replay"] = {"judged": False, "note": "reported, not judged: the postures joined by linear "
                                                  "interpolation, not a planned motion",
                         "stayed_up": not ex["fallen"], "fell_during": None if not ex["fallen"] else
                         (reached[-1]["name"] if reached else None),
                         "last_posture_reached": _last_reached(plan, ex),
                         "final_base_position": ex["final_base_position"],
                         "max_base_deviation_m": ex["max_base_deviation_m"], "executed": ex["executed"],
                         "reasons": ex["reasons"]}
    return out


def _last_reached(plan: dict, ex: dict) -> str:
    """The last posture whose interpolation segment was completed."""
    done = [s for s in ex["segments"] if s["kind"] != "hold" and s["reached"]]
    if not ex["fallen"]:
        return plan["postures"][-1]["name"]
    if len(done) <= 1:
        return plan["postures"][0]["name"]
    return done[-2]["name"].split("->")[1]
