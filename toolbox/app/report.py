"""The whole job behind `climb run`: plan, PyBullet check, convergence record, figures, report."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from toolbox.plan.adapt import describe_replaced

__all__ = ["convergence_history", "make_figures", "check_plan_file", "execute_plan_file", "plan_and_robot",
           "format_robustness", "robustness_of_run", "execution_key",
           "format_check", "format_execution", "format_run"]


def convergence_history(plan, stance_index: int = 1, builder=None) -> dict:
    """Stability cost and worst violation per iteration of one stance (default: stage 1) for the
    exact-Hessian and L-BFGS solvers, from the start and parameters stored with the posture in
    ``plan`` (a plan.json path or its dict): the problem the planner solved, rebuilt from the file."""
    from toolbox.plan.rebuild import rebuild_stage
    from toolbox.io.plan_json import read_plan_json
    from toolbox.solve.history import solve_with_history

    if not isinstance(plan, dict):
        plan = read_plan_json(plan)
    stances = [p["name"] for p in plan["postures"] if p["kind"] == "stance"]
    name = stances[min(stance_index, len(stances) - 1)]
    rb = rebuild_stage(plan, name, builder)
    built, p, x0 = rb.built, rb.p, rb.x0
    fn = built.problem.term_function()
    out = {"stage": name, "solvers": {}}
    for solver in ("ipopt", "ipopt-lbfgs"):
        xs, stats = solve_with_history(built, p, x0, solver)
        stab, viol = [], []
        for x in xs:
            costs, v, _ = built.problem.evaluate(x, p, fn)
            stab.append(float(np.sqrt(max(costs["stability"], 0.0))))
            viol.append(float(max(v.values())))
        out["solvers"][solver] = {"stability": stab, "violation": viol, "iterations": int(stats.get("iter_count", -1)),
                                  "status": str(stats.get("return_status"))}
    return out


def make_figures(out_dir: Path, robot, formats=("png", "pdf")) -> list[Path]:
    """Every figure that DIR's files allow (plan.json, convergence.json; the contact schedule when
    plan.json has a motion block, with its execution when check.json has one)."""
    from toolbox.io.plan_json import read_plan_json
    from toolbox.plots.plan import plot_com_support, plot_convergence, plot_forces_torques, plot_snapshots, plot_tracking

    out_dir = Path(out_dir)
    fig = out_dir / "figures"
    plan = read_plan_json(out_dir / "plan.json")
    paths = []
    if plan["postures"]:
        paths += plot_snapshots(plan, robot, fig / "snapshots", formats)
        paths += plot_com_support(plan, fig / "com_support", formats)
        paths += plot_forces_torques(plan, robot, fig / "forces_torques", formats)
        paths += plot_tracking(plan, fig / "tracking", formats)
    conv = out_dir / "convergence.json"
    if conv.is_file():
        paths += plot_convergence(json.loads(conv.read_text()), fig / "convergence", formats)
    if plan.get("motion") is not None:
        from toolbox.plots.motion import plot_contact_schedule

        check = out_dir / "check.json"
        try:
            execution = json.loads(check.read_text()).get("execution") if check.is_file() else None
        except json.JSONDecodeError:
            execution = None
        paths += plot_contact_schedule(plan, execution, fig / "contact_schedule", formats)
    return paths


def plan_and_robot(plan_path: Path):
    from toolbox.model.robot import plan_with_robot

    return plan_with_robot(plan_path)


def check_plan_file(plan_path, settings=None, progress=None) -> tuple[dict, Path]:
    """PyBullet check of DIR/plan.json (posture holds; the motion's execution when plan.json has a
    motion block; the naive replay with settings.replay, reported, not judged); writes DIR/check.json."""
    from toolbox.sim.pybullet_check import check_plan

    plan_path = Path(plan_path)
    plan, robot = plan_and_robot(plan_path)
    result = check_plan(plan, robot, settings, progress)
    path = plan_path.parent / "check.json"
    path.write_text(json.dumps(result, indent=1))
    return result, path


def execute_plan_file(plan_path, settings=None, video: bool = False, figures: bool = True,
                      robustness: str | None = None, workers: int = 1, progress=None,
                      simulator: str | None = None) -> tuple[dict, list[Path]]:
    """Execute DIR/plan.json's motion block in PyBullet; writes the ``execution`` block of
    DIR/check.json (other blocks kept), the contact-schedule figure and, with ``video``,
    DIR/figures/climb.mp4. ``robustness``: a case spec (:func:`toolbox.sim.robustness.parse_cases`,
    e.g. ``"all"``): the same motion executed under each perturbation alone (``workers``
    processes), check.json's ``robustness`` block and figures/robustness.png; the nominal case is
    the execution above. Returns (execution block, paths written). Raises ToolboxError on a missing
    or malformed motion block or a bad case spec."""
    from toolbox.io.motion_block import read_motion
    from toolbox.sim.execute import execute_motion

    plan_path = Path(plan_path)
    if simulator is not None:  # validated by ExecuteSettings: an unknown name is a ToolboxError
        import dataclasses

        from toolbox.sim.execute import ExecuteSettings

        settings = dataclasses.replace(settings or ExecuteSettings(), simulator=simulator)
    cases = None
    if robustness is not None:
        from toolbox.sim.robustness import parse_cases

        cases = parse_cases(robustness)  # a bad spec fails before anything runs
    plan, robot = plan_and_robot(plan_path)
    motion = read_motion(plan, robot, plan_path)
    out = plan_path.parent
    paths = []
    if video:
        from toolbox.sim.video import record_execution

        sim = getattr(settings, "simulator", "pybullet")
        name = "climb.mp4" if sim == "pybullet" else f"climb_{sim}.mp4"
        execution, mp4 = record_execution(plan, robot, out / "figures" / name, settings, motion=motion,
                                          still=None if sim == "pybullet" else out / "figures" / f"climb_{sim}.png")
        paths.append(mp4)
    else:
        execution = execute_motion(plan, robot, settings, motion=motion)
    path = out / "check.json"
    try:
        check = json.loads(path.read_text()) if path.is_file() else {}
    except json.JSONDecodeError:
        check = {}
    check[execution_key(execution["settings"]["simulator"])] = execution
    path.write_text(json.dumps(check, indent=1))
    paths.insert(0, path)
    if cases is not None:
        check[robustness_key(execution["settings"]["simulator"])] = _robustness(plan, robot, plan_path, motion, execution, cases, settings, workers, progress)
        path.write_text(json.dumps(check, indent=1))
        if figures:
            from toolbox.plots.motion import plot_robustness

            key = robustness_key(execution["settings"]["simulator"])
            paths += plot_robustness(check[key], out / "figures" / key, ("png",))
    if figures:
        from toolbox.plots.motion import plot_contact_schedule

        paths += plot_contact_schedule(plan, execution, out / "figures" / "contact_schedule", ("png",))
    return execution, paths


def _robustness(plan, robot, plan_path, motion, nominal: dict, cases: dict, settings, workers: int, progress,
                required=None) -> dict:
    """The robustness block, the nominal row from the execution already run."""
    import dataclasses

    from toolbox.sim.execute import ExecuteSettings
    from toolbox.sim.robustness import _row, run_robustness

    base = settings or ExecuteSettings()
    others = {n: c for n, c in cases.items() if n != "nominal"}
    block = run_robustness(plan, robot, others, base, workers, plan_path, motion, progress, required)
    block["cases"].insert(0, _row("nominal", {}, nominal, nominal["wall_s"], True))
    block["required"].insert(0, "nominal")
    block["all_required_executed"] = all(r["executed"] for r in block["cases"] if r["required"])
    block["settings"] = dataclasses.asdict(base)
    return block


def robustness_of_run(plan_path, execution: dict, spec: str, required=None, workers: int = 1,
                      figures: bool = True, simulator: str = "pybullet", settings=None) -> dict:
    """check.json's robustness block for a run whose nominal ``execution`` is done (climb run with
    the scenario's ``execution.robustness``); written into DIR/check.json, figure beside it."""
    from toolbox.io.motion_block import read_motion
    from toolbox.sim.robustness import parse_cases

    plan_path = Path(plan_path)
    plan, robot = plan_and_robot(plan_path)
    import dataclasses

    from toolbox.sim.execute import ExecuteSettings

    base = dataclasses.replace(settings or ExecuteSettings(), simulator=simulator)
    block = _robustness(plan, robot, plan_path, read_motion(plan, robot, plan_path), execution, parse_cases(spec),
                        base, workers, None, required)
    path = plan_path.parent / "check.json"
    check = json.loads(path.read_text()) if path.is_file() else {}
    check[robustness_key(simulator)] = block
    path.write_text(json.dumps(check, indent=1))
    if figures:
        from toolbox.plots.motion import plot_robustness

        plot_robustness(block, plan_path.parent / "figures" / robustness_key(simulator), ("png",))
    return block


def execution_key(simulator: str) -> str:
    """check.json's key of an execution in ``simulator``: ``execution`` (PyBullet, the plain verdict) or
    ``execution_<simulator>``."""
    return "execution" if simulator == "pybullet" else f"execution_{simulator}"


def robustness_key(simulator: str) -> str:
    return "robustness" if simulator == "pybullet" else f"robustness_{simulator}"


def format_robustness(block: dict) -> str:
    """The robustness table as text, one line per case."""
    lines = [f"robustness: {sum(r['executed'] for r in block['cases'])} of {len(block['cases'])} cases executed"
             f" ({block['wall_s']:.0f} s, {block['workers']} worker(s))"]
    for r in block["cases"]:
        verdict = "executed" if r["executed"] else "NOT executed" + ("" if r["required"] else " (reported)")
        where = f"; {r['failed_in']}" if r["failed_in"] else ""
        fell = f", fell at {r['fell_at_s']:.2f} s" if r["fell_at_s"] is not None else ""
        lines.append(f"  {r['case']:<16} {verdict:<26} worst {1e3 * r['max_base_deviation_m']:7.1f} mm, final "
                     f"{1e3 * r['final_base_error_m']:6.1f} mm{fell}{where}")
    return "\n".join(lines)


def format_run(plan, result: dict, statics: list | None = None) -> str:
    """One table per posture: planning status, iterations, ms, stability cost, the winning
    initialisation strategy, the independent statics verdict, PyBullet verdict."""
    verdict = {r["name"]: r for r in result["postures"]}
    stat = {r["name"]: r for r in statics or []}
    lines = [f"{'posture':18s} {'kind':10s} {'planned':8s} {'iter':>5s} {'ms':>8s} {'stability [m]':>13s} "
             f"{'start':17s} {'statics':7s} {'PyBullet':8s} {'drift/slip [mm]':>15s}"]
    for p in plan.postures:
        s, v, st = p.solution, verdict.get(p.name), stat.get(p.name)
        pb = ("pass" if v["passed"] else "FAIL") if v else "-"
        ds = f"{1e3 * v['base_drift_m']:.1f}/{1e3 * v['max_contact_slip_m']:.1f}" if v else "-"
        used = next((a.strategy for a in p.attempts if a.used), "-")
        sv = ("pass" if st["passed"] else "FAIL") if st else "-"
        lines.append(f"{p.name:18s} {p.kind:10s} {'yes' if s.success else 'NO':8s} {s.iterations:5d} "
                     f"{1e3 * s.time_s:8.1f} {s.stability_cost:13.4f} {used[:17]:17s} {sv:7s} {pb:8s} {ds:>15s}")
    for a in getattr(plan, "adaptations", []):
        swaps = a.get("detail") or describe_replaced(a["replaced"])
        outcome = f"; {a['outcome']}" if "outcome" in a else ""
        kept = "" if a.get("kept", True) else " (not kept)"
        lines.append(f"adapted{kept}: stage {a['stage']} {a['rule']} ({swaps}) after {a['why']}{outcome}")
    bad_statics = [r["name"] for r in statics or [] if not r["passed"]]
    lines.append(f"plan {plan.status}" + (f": {plan.failure}" if plan.failure else "") +
                 (f"; statics FAILED at {', '.join(bad_statics)}" if bad_statics else "; statics passed") +
                 f"; PyBullet {'passed' if all(r['passed'] for r in result['postures']) else 'FAILED'}")
    mp = plan.motion_plan
    if mp is not None:
        segs = mp["segments"]
        lines.append(f"motion {'planned' if mp['success'] else 'FAILED'}: {sum(s['success'] for s in segs)}/{len(segs)} "
                     f"segments, {sum(s['n_knots'] for s in segs)} knots, {mp['duration_s']:.1f} s of motion, planned in "
                     f"{mp['plan_s']:.1f} s" + (f"; {mp['failure']}" if mp["failure"] else ""))
    if result.get("dynamics"):
        lines.append(format_dynamics(result["dynamics"]))
    fall = result.get("fall_recovery")
    if fall and fall.get("skipped"):
        first = fall["first"]
        lines.append(f"recovery: none; the plan fell at t = {first['fell_at_s']:.2f} s in {first['segment']}, and "
                     f"{fall['skipped']}")
    elif fall:
        first = fall["first"]
        lines.append(f"recovery: the first plan fell at t = {first['fell_at_s']:.2f} s in {first['segment']} "
                     f"(kept in {fall['kept_in']}); planned again with planner.min_load "
                     f"{fall['replanned_with']['planner.min_load']:g} (execution.fall_min_load): "
                     f"{'executed' if fall['executed'] else 'NOT executed either'}")
    if result.get("execution"):
        lines.append(format_execution(result["execution"]).splitlines()[-1])
    lines += _replay_line(result)
    return "\n".join(lines)


def _replay_line(result: dict) -> list[str]:
    rp = result.get("replay")
    if not rp:
        return []
    state = "stayed up" if rp["stayed_up"] else f"fell during {rp['fell_during']}"
    return [f"naive replay (reported, not judged): {state}; "
            f"last posture reached {rp['last_posture_reached']}, base {np.round(rp['final_base_position'], 3).tolist()}"]


def _worst_contact(r: dict) -> str:
    judged = [c for c in r.get("contacts", []) if c["judged"]]
    if not judged:
        return "-"
    c = min(judged, key=lambda c: c["realised_normal_N"] / c["planned_normal_N"])
    return f"{c['site']} {c['realised_normal_N']:.0f}/{c['planned_normal_N']:.0f}"


def format_check(result: dict) -> str:
    lines = [f"{'posture':18s} {'PyBullet':8s} {'drift [mm]':>10s} {'slip [mm]':>9s} {'tau/max':>7s} "
             f"{'worst contact [N]':>20s}  why / missing / unexpected"]
    for r in result["postures"]:
        lines.append(f"{r['name']:18s} {'pass' if r['passed'] else 'FAIL':8s} {1e3 * r['base_drift_m']:10.1f} "
                     f"{1e3 * r['max_contact_slip_m']:9.1f} {r['max_torque_ratio']:7.3f} {_worst_contact(r):>20s}  "
                     f"{'; '.join(r.get('reasons', [])) or '-'} / "
                     f"{','.join(r['missing_contacts']) or '-'} / {','.join(r['unexpected_contacts']) or '-'}")
    if result.get("dynamics"):
        lines.append(format_dynamics(result["dynamics"]))
    if result.get("execution"):
        lines.append(format_execution(result["execution"]))
    return "\n".join(lines + _replay_line(result))


def format_dynamics(dyn: dict) -> str:
    """The motion's inertial check (check.json ``dynamics``): the segment with the least inertial
    factor, and the verdict."""
    segs = dyn["segments"]
    if not segs:
        return "inertial loads: no moving segment"
    worst = min(segs, key=lambda s: s["min_inertial_factor"])
    failed = [s["name"] for s in segs if not s["passed"]]
    at = f" at {worst['t_worst_s']:.2f} s" if worst["t_worst_s"] is not None else ""
    verdict = "carried" if dyn["passed"] else "NOT carried in " + ", ".join(failed)
    return (f"inertial loads: {verdict}; least factor {worst['min_inertial_factor']:.2f} "
            f"(required {dyn['required_factor']:g}) in {worst['name']}{at}")


def format_execution(ex: dict) -> str:
    """Per segment: worst base deviation, torque ratio, lost / unplanned contacts; then the verdict."""
    lines = [f"{'segment':28s} {'kind':8s} {'dev [mm]':>8s} {'tau/max':>7s} {'sat %':>6s}  lost / unplanned"]
    for s in ex["segments"]:
        if not s["reached"]:
            lines.append(f"{s['name'][:28]:28s} {s['kind'][:8]:8s} {'not reached':>8s}")
            continue
        lines.append(f"{s['name'][:28]:28s} {s['kind'][:8]:8s} {1e3 * s['max_base_deviation_m']:8.1f} "
                     f"{s['max_torque_ratio']:7.2f} {100 * s['saturated_fraction']:6.1f}  "
                     f"{','.join(s['lost_contacts']) or '-'} / {','.join(s['unplanned_contacts']) or '-'}")
    verdict = "EXECUTED" if ex["executed"] else "NOT executed (" + "; ".join(ex["reasons"]) + ")"
    lines.append(f"execution: {verdict}; worst base deviation {1e3 * ex['max_base_deviation_m']:.1f} mm, "
                 f"final base error {1e3 * ex['final_base_error_m']:.1f} mm")
    if not ex["executed"] and "executed_through" in ex:
        lines[-1] += f"; tracked the plan through {ex['executed_through'] or 'none of its stances'}"
    return "\n".join(lines)
