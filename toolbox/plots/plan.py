"""Figures of a plan (from plan.json, so `climb plot DIR` can redraw them), one function each."""
from __future__ import annotations

import numpy as np

from toolbox.plots import STYLE, save

__all__ = ["plot_snapshots", "plot_com_support", "plot_convergence", "plot_forces_torques", "plot_tracking"]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _finish(plt, fig, title, path_stem, formats):
    """Title, save (every format), close; returns the paths."""
    if title:
        fig.suptitle(title)
    paths = save(fig, path_stem, formats)
    plt.close(fig)
    return paths


def _stances(plan):
    return [p for p in plan["postures"] if p["kind"] == "stance"]


def plot_snapshots(plan, robot, path_stem, formats=("png", "pdf")):
    """Side view of COMAN at every stance with the table and the contact forces (the paper's
    Fig. 1, for the robot)."""
    from toolbox.kinematics.floating_base import posture_q
    from toolbox.check.statics import environment_from_plan
    from toolbox.plots.robot import draw_environment, draw_robot

    plt = _plt()
    env = environment_from_plan(plan)
    stances = _stances(plan)
    (x0, x1), (z0, z1) = _side_window(robot, env, [posture_q(robot.model, p) for p in stances])
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, len(stances), figsize=(1.9 * len(stances), 2.6), sharey=True, squeeze=False)
        for ax, post in zip(axes[0], stances):
            q = posture_q(robot.model, post)
            forces = [(np.array(p["position"]), np.array(p["force"])) for c in post["contacts"] for p in c["points"]]
            draw_environment(ax, env, "side")
            draw_robot(ax, robot, q, "side", forces=forces, force_scale=0.002)
            ax.set_aspect("equal")
            ax.set_xlim(x0, x1)
            ax.set_ylim(z0, z1)
            ax.set_title(f"{post['name']}\nstability {post['stability_cost']:.3f} m", fontsize=7)
            ax.set_xlabel("x [m]")
        axes[0][0].set_ylabel("z [m]")
        return _finish(plt, fig, f"{robot.name.upper()} at every contact stage (forces: red, 2 mm per N)", path_stem, formats)


def _side_window(robot, env, qs, pad: float = 0.1) -> tuple[tuple[float, float], tuple[float, float]]:
    """(x, z) limits [m] of a side view that holds every frame of the robot at the configurations
    ``qs`` and the boxes, ``pad`` around them, from the floor up (at least the default climb's
    window, -0.3..0.9 m by 1.05 m, so its figures keep their scale)."""
    import pinocchio as pin

    data = robot.model.createData()
    pts = []
    for q in qs:
        pin.framesForwardKinematics(robot.model, data, q)
        pts += [f.translation for f in data.oMf]
    for b in env.boxes:
        pts += [b.lower, b.upper]
    pts = np.array(pts)
    x0, x1 = min(-0.3, pts[:, 0].min() - pad), max(0.9, pts[:, 0].max() + pad)
    z1 = max(env.floor_z + 1.0, pts[:, 2].max() + pad)
    return (float(x0), float(x1)), (env.floor_z - 0.05, float(z1))


def plot_com_support(plan, path_stem, formats=("png", "pdf")):
    """Top view per stance: contact points, the convex hull of the support points and the CoM."""
    from toolbox.plots.robot import _hull

    plt = _plt()
    stances = _stances(plan)
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, len(stances), figsize=(1.9 * len(stances), 2.4), sharey=True, squeeze=False)
        for ax, post in zip(axes[0], stances):
            pts = np.array([p["position"][:2] for c in post["contacts"] for p in c["points"]])
            for b in plan["environment"]["boxes"]:
                c, s = np.array(b["center"]), np.array(b["size"])
                ax.add_patch(plt.Rectangle(c[:2] - s[:2] / 2, s[0], s[1], color="burlywood", alpha=0.4))
            if len(pts) >= 3:
                h = _hull(pts)
                ax.fill(h[:, 0], h[:, 1], color="C2", alpha=0.3, label="support hull")
            ax.plot(pts[:, 0], pts[:, 1], "k.", ms=3)
            ax.plot(post["com"][0], post["com"][1], "r*", ms=8, label="CoM")
            ax.set_aspect("equal")
            ax.set_title(post["name"], fontsize=7)
            ax.set_xlabel("x [m]")
        axes[0][0].set_ylabel("y [m]")
        axes[0][0].legend(fontsize=6, loc="lower left")
        return _finish(plt, fig, "CoM (top view) against the contact points", path_stem, formats)


def plot_convergence(history: dict, path_stem, formats=("png", "pdf")):
    """Stability cost [m] and worst constraint violation per iteration, one line per solver.
    ``history``: {"stage": name, "solvers": {solver: {"stability": [...], "violation": [...]}}}."""
    plt = _plt()
    with plt.rc_context(STYLE):
        fig, (a, b) = plt.subplots(1, 2, figsize=(8, 3))
        for name, h in history["solvers"].items():
            a.plot(h["stability"], label=name)
            b.semilogy(np.maximum(h["violation"], 1e-16), label=name)
        a.set_xlabel("iteration")
        a.set_ylabel("stability cost ||sum P_offset|| [m]")
        b.set_xlabel("iteration")
        b.set_ylabel("worst constraint violation")
        a.legend()
        return _finish(plt, fig, f"Convergence on {history['stage']}: exact Hessian vs L-BFGS", path_stem, formats)


def plot_forces_torques(plan, robot, path_stem, formats=("png", "pdf")):
    """Normal contact force [N] per contact site and the worst torque-limit ratio per stance
    (torques from Pinocchio: tau = g(q) - sum J^T f)."""
    from toolbox.check.statics import check_posture, environment_from_plan

    plt = _plt()
    env = environment_from_plan(plan)
    stances = _stances(plan)
    sites = sorted({c["site"] for p in stances for c in p["contacts"]})
    with plt.rc_context(STYLE):
        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.2))
        width = 0.8 / max(len(sites), 1)
        for j, site in enumerate(sites):
            vals = []
            for post in stances:
                f = 0.0
                for c in post["contacts"]:
                    if c["site"] == site:
                        f = sum(np.dot(p["force"], c["normal"]) for p in c["points"])
                vals.append(f)
            a.bar(np.arange(len(stances)) + j * width, vals, width, label=site)
        a.set_xticks(np.arange(len(stances)) + 0.4, [p["name"] for p in stances], rotation=45, fontsize=7)
        a.set_ylabel("normal force [N]")
        a.legend(fontsize=6, ncol=2)
        ratios = [check_posture(robot, env, p)["max_torque_ratio"] for p in stances]
        b.bar(range(len(stances)), ratios, color="C3")
        b.axhline(1.0, color="k", ls="--", lw=1)
        b.set_xticks(range(len(stances)), [p["name"] for p in stances], rotation=45, fontsize=7)
        b.set_ylabel("max |tau| / tau_max")
        return _finish(plt, fig, "Contact forces and torque-limit use per stance", path_stem, formats)


def plot_tracking(plan, path_stem, formats=("png", "pdf")):
    """Demonstration references vs the robot's contact positions: distance [m] per contact."""
    plt = _plt()
    stances = _stances(plan)
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(8, 3))
        sites = sorted({c["site"] for p in stances for c in p["contacts"]})
        for k, post in enumerate(stances):
            for c in post["contacts"]:
                if "reference" not in c:
                    continue
                err = float(np.linalg.norm(np.array(c["position"]) - np.array(c["reference"])))
                ax.plot(k, err, "o", color=f"C{sites.index(c['site']) % 10}")
                ax.annotate(c["site"], (k, err), fontsize=6, xytext=(3, 0), textcoords="offset points")
        ax.set_xticks(range(len(stances)), [p["name"] for p in stances])
        ax.set_ylabel("|contact - reference| [m]")
        ax.set_title("Retargeted demonstration references vs the planned contacts")
        return _finish(plt, fig, None, path_stem, formats)
