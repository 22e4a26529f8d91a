"""The joint-space controller used by the posture hold and the motion execution.

    tau = kp (q_ref - q) + kd (qd_ref - qd) + tau_ff,   clipped to [-tau_max, tau_max]

per joint, in PyBullet's torque mode. Gains are per joint: toolbox.io.controller (plan.json's
controller block, its defaults).
"""
from __future__ import annotations

import numpy as np

from toolbox.errors import ToolboxError

__all__ = ["effective_torque_limits", "pd_torque"]


def effective_torque_limits(robot, plan: dict) -> np.ndarray:
    """Torque limits [N m] in ``robot.joint_names`` order: the robot's, overridden by plan.json's
    ``torque_limits`` ({joint: N m}) when the plan carries them."""
    limits = dict(robot.torque_limits)
    extra = plan.get("torque_limits") or {}
    if not isinstance(extra, dict):
        raise ToolboxError(f"{plan.get('_path', 'plan.json')}: torque_limits: expected a {{joint: N m}} mapping")
    for name, value in extra.items():
        if name not in limits:
            raise ToolboxError(f"{plan.get('_path', 'plan.json')}: torque_limits: unknown joint '{name}'")
        if not isinstance(value, (int, float)) or value <= 0:
            raise ToolboxError(f"{plan.get('_path', 'plan.json')}: torque_limits.{name}: expected a positive number")
        limits[name] = float(value)
    return np.array([limits[n] for n in robot.joint_names])


def pd_torque(kp, kd, q_ref, qd_ref, q, qd, tau_ff) -> np.ndarray:
    """Demanded joint torques [N m] before clipping: kp (q_ref - q) + kd (qd_ref - qd) + tau_ff."""
    return kp * (q_ref - q) + kd * (qd_ref - qd) + tau_ff
