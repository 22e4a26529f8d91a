"""Library entry points behind the CLI: plan a scenario and write its outputs."""
from __future__ import annotations

from pathlib import Path

from .plan.options import options_to_dict

__all__ = ["plan_scenario", "plan_scenario_motion", "format_summary"]


def plan_scenario(scenario_path, out_dir=None, progress=None, overrides: dict | None = None):
    """Load a scenario (a path, or the name of a packaged scenario), plan every stage, write
    DIR/plan.json (rewritten after every posture, so a late failure keeps what was computed) and
    DIR/plan.mcap. ``overrides``: {scenario key: value}, e.g. ``{"planner.solver": "ipopt-lbfgs"}``.
    Returns (scenario, plan, paths)."""
    from .kinematics import SymbolicKinematics
    from .plan import plan_stages
    from .plan_io import plan_to_dict, write_plan_json, write_plan_mcap
    from .scenario import load_scenario

    scenario = load_scenario(scenario_path, overrides)
    if progress is not None and getattr(progress, "total", 0) is None:  # a progress bar learns the count
        n = len(scenario.stages)
        progress.total = 2 * n - 1 if scenario.options.transitions and scenario.options.mode == "nlp" else n
    out = Path(out_dir) if out_dir else scenario.output_dir
    out.mkdir(parents=True, exist_ok=True)
    kin = SymbolicKinematics(scenario.robot.model)

    def on_posture(plan, post):
        write_plan_json(plan, out)
        if progress:
            progress(post)

    from .plan import Planner

    planner = Planner(scenario.robot, kin, scenario.environment, scenario.options)
    plan = plan_stages(scenario.robot, kin, scenario.environment, scenario.stages, scenario.options, on_posture,
                       planner=planner)
    paths = {"plan.json": write_plan_json(plan, out)}
    motion = None
    if scenario.motion.enabled and plan.success and scenario.options.mode == "nlp":
        motion = plan_scenario_motion(scenario, planner, paths["plan.json"], motion_progress)
        write_plan_json(plan, out, motion)
    paths["plan.mcap"] = write_plan_mcap(plan_to_dict(plan, out), scenario.robot, out)
    plan.motion_plan = (motion or {}).get("motion_plan")
    return scenario, plan, paths


def plan_scenario_motion(scenario, planner, plan_json, progress=None) -> dict:
    """The motion between the stances of DIR/plan.json: {"motion": block (absent if a segment
    failed), "motion_plan": per-segment solve records, failure, planning time}."""
    from .motion.planner import motion_builder, plan_motion
    from .motion.sampling import sample_motion
    from .motion_io import motion_block
    from .plan_io import read_plan_json

    data = read_plan_json(plan_json)
    settings = scenario.motion
    motion = plan_motion(data, scenario.robot, motion_builder(planner, settings), scenario.environment,
                         scenario.options, settings, progress)
    record = {**motion.record(), "settings": options_to_dict(settings)}
    out = {"motion_plan": record}
    if motion.success:
        s = sample_motion(motion, scenario.robot, settings.rate_hz)
        surfaces = scenario.environment.surfaces()
        normals = {}
        for r in motion.segments:
            for c in r.spec.contacts:
                normals.setdefault(c.site, surfaces[c.surface].normal.tolist())
        out["motion"] = motion_block(scenario.robot, s["t"], s["q"], s["segments"], s["forces"], normals,
                                     rate_hz=settings.rate_hz)
    return out


def motion_progress(result) -> None:
    import sys

    r = result
    print(f"  motion {r.spec.name:40s} {'ok' if r.success else 'FAILED'} ({r.knots} knots, {r.iterations} it, "
          f"{r.time_s + r.build_s:.1f} s)", file=sys.stderr, flush=True)


def format_summary(plan) -> str:
    lines = [f"{'posture':18s} {'kind':10s} {'status':30s} {'ok':3s} {'iter':>5s} {'ms':>8s} {'stability [m]':>13s}"]
    for p in plan.postures:
        s = p.solution
        lines.append(f"{p.name:18s} {p.kind:10s} {s.status[:30]:30s} {'yes' if s.success else 'NO':3s} "
                     f"{s.iterations:5d} {1e3 * s.time_s:8.1f} {s.stability_cost:13.4f}")
    lines.append(f"plan {plan.status}: {len(plan.postures)} postures" + (f"; {plan.failure}" if plan.failure else ""))
    return "\n".join(lines)


def compare_modes(scenario_path) -> dict:
    """The NLP mode and the paper's pipeline on the same stages: per stance the stability cost
    [m], static feasibility by the independent Pinocchio check, and solve time [s]."""
    import warnings

    from .kinematics import SymbolicKinematics
    from .plan import plan_stages
    from .plan_io import plan_to_dict
    from .scenario import load_scenario
    from .statics import check_plan_statics

    out = {}
    for mode in ("nlp", "paper"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sc = load_scenario(scenario_path, {"planner.mode": mode})
        kin = SymbolicKinematics(sc.robot.model)
        plan = plan_stages(sc.robot, kin, sc.environment, sc.stages, sc.options)
        data = plan_to_dict(plan, Path("."))
        statics = {r["name"]: r["passed"] for r in check_plan_statics(data, sc.robot)}
        rows = []
        for post in plan.postures:
            if post.kind != "stance":
                continue
            feasible = bool(post.solution.success and post.solution.meta.get("statically_feasible", True)
                            and statics.get(post.name, False))
            rows.append({"stage": post.name, "stability_cost": post.solution.stability_cost, "feasible": feasible,
                         "time_s": post.solution.time_s})
        out[mode] = {"status": plan.status, "stances": rows,
                     "total_time_s": sum(p.solution.time_s for p in plan.postures)}
    return out
