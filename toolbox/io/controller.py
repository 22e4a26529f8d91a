"""plan.json's controller block: the per-joint gains of the joint-space controller that the posture
hold and the motion execution run (toolbox.sim.controller), their defaults and reading them back.

    tau = kp (q_ref - q) + kd (qd_ref - qd) + tau_ff,   clipped to [-tau_max, tau_max]

per joint, in PyBullet's torque mode. Gains are per joint.

Default gains (:func:`default_gains`), designed for an explicit time step ``dt`` (default 1 ms):

- stiffness ``kp_j = 6 tau_max_j`` [N m/rad] (300 for the 50 N m joints, 30 for the 5 N m forearm
  and wrist joints): a joint reaches its limit at 0.17 rad of error;
- damping ``kd_j = min(kp_j / 100, 0.5 I_j / dt)`` [N m s/rad], with ``I_j = 1 / (M^-1)_jj`` the
  inertia joint j sees when every other joint and the base move freely (Pinocchio's CRBA at the
  robot's home posture). An explicit damping term is unstable when ``kd dt / I`` approaches 2: at
  1 ms with kd = 3 the arm-yaw joints (ShYaw, I = 0.0013 kg m^2; ForearmPlate, I = 0.0008) chatter
  at ~23 rad/s rms (measured, docs/verification.md); the cap gives ShYaw kd = 0.63 and the ankles
  kd ~ 1.0 (a swinging foot), the rest keep kd = kp / 100.

These are the posture holds' gains and the motion's fallback. The motion executes with gains
scheduled per segment (:func:`scheduled_gains`, plan.json ``motion.controller.schedule``), designed
for a joint loop that sees the state ``DESIGN_LATENCY_S`` (2 ms) late at 1 kHz. For a segment with the
planned contacts C, at the segment's middle sample q:

- ``G_c`` is the joint block of the contact-constrained inverse inertia
  ``M^-1 - M^-1 J^T (J M^-1 J^T)^+ J M^-1`` (Pinocchio's CRBA and frame Jacobians; J stacks the
  contacts held: a sole as a rigid 6-D contact, a palm, knee or elbow as a 3-D point, because a palm
  on an edge rolls), ``G_f`` the same without contacts (every limb free);
- stiffness ``kp_j = min(6 tau_max_j, omega^2 / (G_c)_jj)``: joint j alone reaches at most the
  bandwidth ``omega = PHASE_BUDGET / (latency + 1.5 dt)`` (80 rad/s for 2 ms at 1 kHz: the phase the
  latency, the zero-order hold and the explicit step cost at omega stays below 0.28 rad);
- damping ``kd_j = min(2 zeta sqrt(kp_j / (G_c)_jj), D_BOUND / (dt sum_i |(G_f)_ji|))``: the
  row-sum bound makes every eigenvalue of ``dt G Kd`` at most ``D_BOUND`` (0.25) for *any* contact
  state (the constrained G is below the free one), below the 0.62 at which a damping loop two steps
  late turns unstable, so a foot that leaves the ground early cannot chatter.

A sole is held rigid in the design only while the plan loads it: a sole whose planned normal force
falls below ``LIGHT_SOLE_SHARE`` (25 %) of the robot's weight anywhere in the segment (a foot being
unloaded, placed, or leaning on its edge while a hand takes the weight) is designed as a 3-D point, as
if it rolls, so its ankle gets the gains of a foot free to turn. A lightly loaded sole cannot hold a
stiff ankle's moment errors flat: on the scaled climb's `stage0->stage1/swing:r_hand` the left sole,
planned at 50-77 N, tips onto its toe's inner corner in PyBullet even with no latency, and with 2 ms
its ankle designed for a rigid sole (kp 300 N m/rad on a foot balanced on a corner) chatters and the
robot falls (docs/verification.md). The schedule records these soles per segment (``rolling``).

The swinging limb's joints thus get the free limb's gains (ShYaw 10 N m/rad instead of 300) and
the stance legs keep their stiffness. ``tests/test_controller.py`` checks the design against the
eigenvalues of the discrete closed loop with the latency (not against its own bound).
"""
from __future__ import annotations

import numpy as np

from toolbox.errors import ToolboxError

__all__ = ["default_gains", "gain_arrays", "scheduled_gains", "constrained_mobility", "held_contact_jacobian",
           "light_soles", "rigid_site", "DESIGN_LATENCY_S", "LIGHT_SOLE_SHARE"]

#: the joint loop's latency the scheduled gains are designed for [s]
DESIGN_LATENCY_S = 0.002
#: phase [rad] the latency, hold and step may cost at the bandwidth omega
PHASE_BUDGET = 0.28
#: damping ratio of a joint alone
DAMPING_RATIO = 0.8
#: bound on the eigenvalues of dt G Kd (discrete damping loop)
D_BOUND = 0.25
#: a sole planned below this share of the robot's weight in a segment is designed as a rolling point
LIGHT_SOLE_SHARE = 0.25


def default_gains(robot, time_step: float = 1e-3) -> dict:
    """``{"kp": {joint: [N m/rad]}, "kd": {joint: [N m s/rad]}}`` (see the module docstring)."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    M = pin.crba(model, data, robot.q_home)
    M = np.triu(M) + np.triu(M, 1).T
    inertia = 1.0 / np.diag(np.linalg.inv(M))[6:]
    kp, kd = {}, {}
    for j, name in enumerate(robot.joint_names):
        kp[name] = float(round(6.0 * robot.torque_limits[name], 6))
        kd[name] = float(np.round(min(kp[name] / 100.0, 0.5 * inertia[j] / time_step), 3))
    return {"kp": kp, "kd": kd}


def gain_arrays(controller: dict, joint_names, where: str = "motion.controller") -> tuple[np.ndarray, np.ndarray]:
    """(kp, kd) arrays in ``joint_names`` order from ``{"kp": number | {joint: number}, "kd": ...}``.

    A mapping must give every joint; raises ToolboxError naming the field otherwise."""
    out = []
    for key in ("kp", "kd"):
        if key not in controller:
            raise ToolboxError(f"{where}.{key}: missing")
        v = controller[key]
        if isinstance(v, dict):
            unknown = sorted(set(v) - set(joint_names))
            if unknown:
                raise ToolboxError(f"{where}.{key}: unknown joint '{unknown[0]}'")
            missing = [n for n in joint_names if n not in v]
            if missing:
                raise ToolboxError(f"{where}.{key}: no gain for joint '{missing[0]}' ({len(missing)} missing)")
            arr = np.array([v[n] for n in joint_names], dtype=float)
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            arr = np.full(len(joint_names), float(v))
        else:
            raise ToolboxError(f"{where}.{key}: expected a number or a {{joint: number}} mapping, "
                               f"got {type(v).__name__}")
        if not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise ToolboxError(f"{where}.{key}: gains must be finite and >= 0")
        out.append(arr)
    return out[0], out[1]


def rigid_site(robot, name: str) -> bool:
    """A sole: a surface site on a leg chain, held as a rigid 6-D contact (a palm on an edge rolls:
    palms, knees and elbows are 3-D points)."""
    site = robot.contact_site(name)
    return site.kind == "surface" and robot.chains[site.chain].group == "leg"


def held_contact_jacobian(robot, data, q: np.ndarray, sites, rolling=()) -> np.ndarray:
    """The stacked world-aligned Jacobians (rows x nv) of the held ``sites`` at ``q``: 6 rows for a
    :func:`rigid_site` not in ``rolling``, 3 (translation) for any other; (0, nv) without sites."""
    import pinocchio as pin

    model = robot.model
    if not sites:
        return np.zeros((0, model.nv))
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    rows = []
    for name in sites:
        J = pin.getFrameJacobian(model, data, robot.frame_id(robot.contact_site(name).frame), pin.LOCAL_WORLD_ALIGNED)
        rows.append(J if rigid_site(robot, name) and name not in rolling else J[:3])
    return np.vstack(rows)


def constrained_mobility(robot, q: np.ndarray, sites=(), rolling=()) -> np.ndarray:
    """The joint block (nj x nj) of the inverse inertia at ``q`` with the contact ``sites`` held: a
    surface site on a leg chain as a rigid 6-D contact of its frame unless it is in ``rolling``, any
    other site as a 3-D point (module docstring); no sites: every limb free."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    Minv = np.linalg.inv(M)
    if sites:
        J = held_contact_jacobian(robot, data, q, sites, rolling)
        MJ = Minv @ J.T
        Minv = Minv - MJ @ np.linalg.pinv(J @ MJ, rcond=1e-9) @ MJ.T
    return Minv[6:, 6:]


def _designed(robot, q, sites, latency_s: float, dt: float, rolling=()) -> tuple[np.ndarray, np.ndarray]:
    Gc, Gf = constrained_mobility(robot, q, sites, rolling), constrained_mobility(robot, q)
    omega = PHASE_BUDGET / (latency_s + 1.5 * dt)
    inertia = 1.0 / np.clip(np.diag(Gc), 1e-12, None)
    tau = np.array([robot.torque_limits[n] for n in robot.joint_names])
    kp = np.minimum(6.0 * tau, omega ** 2 * inertia)
    kd = np.minimum(2.0 * DAMPING_RATIO * np.sqrt(kp * inertia), D_BOUND / (dt * np.abs(Gf).sum(axis=1)))
    return kp, kd


def light_soles(robot, t, seg: dict, normal: tuple | None) -> list[str]:
    """The soles (:func:`rigid_site`) among ``seg``'s contacts whose planned normal force drops below
    ``LIGHT_SOLE_SHARE`` of the robot's weight at a sample of the segment; ``normal``: (sites,
    (N, n_sites) planned normal forces [N]) or None (no forces planned: none is light)."""
    if normal is None:
        return []
    sites, forces = list(normal[0]), np.asarray(normal[1], float)
    t = np.asarray(t, float)
    inside = (t >= float(seg["t0"]) - 1e-9) & (t <= float(seg["t1"]) + 1e-9)
    return [s for s in seg.get("contacts", []) if s in sites and rigid_site(robot, s) and inside.any()
            and forces[inside, sites.index(s)].min() < LIGHT_SOLE_SHARE * robot.weight]


def scheduled_gains(robot, t, q, segments, latency_s: float = DESIGN_LATENCY_S, time_step: float = 1e-3,
                    normal: tuple | None = None) -> list[dict]:
    """Per motion segment ``{"segment": name, "kp": {joint: N m/rad}, "kd": {joint: N m s/rad},
    "rolling": [sole]}``, designed at the segment's middle sample for its ``contacts``, the soles of
    :func:`light_soles` (``normal``: the planned normal forces, (sites, (N, n_sites) [N])) as rolling
    points (module docstring)."""
    t = np.asarray(t, float)
    out = []
    for seg in segments:
        k = min(int(np.searchsorted(t, 0.5 * (float(seg["t0"]) + float(seg["t1"])))), len(t) - 1)
        rolling = light_soles(robot, t, seg, normal)
        kp, kd = _designed(robot, np.asarray(q[k], float), list(seg.get("contacts", [])), latency_s, time_step,
                           rolling)
        out.append({"segment": seg["name"], "rolling": rolling,
                    "kp": {n: float(round(v, 3)) for n, v in zip(robot.joint_names, kp)},
                    "kd": {n: float(round(v, 4)) for n, v in zip(robot.joint_names, kd)}})
    return out
