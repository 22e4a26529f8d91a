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
"""
from __future__ import annotations

import numpy as np

from toolbox.errors import ToolboxError

__all__ = ["default_gains", "gain_arrays"]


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
