"""Kinematics benchmark: symbolic build time, and FK + Jacobians of every contact frame through
the CasADi functions vs Pinocchio's numeric algorithms for the same outputs."""
from __future__ import annotations

import time

import numpy as np

from toolbox.bench import machine_info

__all__ = ["bench_kinematics", "format_kinematics"]


def _median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def bench_kinematics(robot_path=None, backend: str = "transcribed", repeats: int = 2000, seed: int = 0) -> dict:
    import pinocchio as pin

    from toolbox.kinematics import SymbolicKinematics
    from toolbox.model.robot import Robot

    robot = Robot.load(robot_path)
    model = robot.model
    frames = sorted({f for s in robot.contact_sites.values() for f in (s.frame,) + s.points})

    t0 = time.perf_counter()
    kin = SymbolicKinematics(model, backend)
    t_model = time.perf_counter() - t0
    t0 = time.perf_counter()
    fn = kin.frames_function(frames, jacobians=True)
    t_graph = time.perf_counter() - t0

    q = robot.random_configuration(np.random.default_rng(seed))
    fn(q)  # warm-up
    t_casadi = _median_time(lambda: fn(q), repeats)

    data = model.createData()
    ids = [model.getFrameId(f) for f in frames]

    def numeric():
        pin.framesForwardKinematics(model, data, q)
        pin.computeJointJacobians(model, data, q)
        return [(data.oMf[i].translation, pin.getFrameJacobian(model, data, i, pin.LOCAL_WORLD_ALIGNED)) for i in ids]

    numeric()
    t_pin = _median_time(numeric, repeats)
    p, J = fn(q)
    ref = numeric()
    err = max(max(np.abs(np.array(p)[3 * k:3 * k + 3].ravel() - r[0]).max(),
                  np.abs(np.array(J)[6 * k:6 * k + 6] - r[1]).max()) for k, r in enumerate(ref))
    return {
        "machine": machine_info(),
        "backend": backend,
        "frames": len(frames),
        "build_model_s": t_model,
        "build_functions_s": t_graph,
        "casadi_fk_jac_median_us": t_casadi * 1e6,
        "pinocchio_fk_jac_median_us": t_pin * 1e6,
        "max_abs_difference": float(err),
        "repeats": repeats,
    }


def format_kinematics(r: dict) -> str:
    return "\n".join([
        f"kinematics benchmark ({r['backend']} backend, {r['frames']} contact frames, median of {r['repeats']})",
        f"  build symbolic model          {r['build_model_s'] * 1e3:9.1f} ms",
        f"  build FK+Jacobian function    {r['build_functions_s'] * 1e3:9.1f} ms",
        f"  casadi   FK + Jacobians       {r['casadi_fk_jac_median_us']:9.1f} us",
        f"  pinocchio FK + Jacobians      {r['pinocchio_fk_jac_median_us']:9.1f} us",
        f"  max |casadi - pinocchio|      {r['max_abs_difference']:9.2e}",
        f"  machine: {r['machine']}",
    ])
