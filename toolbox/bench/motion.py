"""`climb bench`'s motion keys: planning the motion between a scenario's stances (every segment)
and executing it in PyBullet, timed (``motion.plan_s``, ``motion.execute_s``), and the full robustness
table of that motion (``motion.robustness.wall_s``)."""
from __future__ import annotations

import os
import tempfile
import time
import warnings

__all__ = ["bench_motion", "bench_robustness", "format_motion"]


def bench_motion(scenario: str = "table_climb", compare: bool = False, jit: bool = True) -> dict:
    """Plan the scenario's stances, then time the motion planning (all segments) and its execution
    in PyBullet. Returns {scenario, segments, knots, success, failure, plan_s, execute_s, executed,
    duration_s, per_segment}; ``jit``: also "jit", the same motion with ``motion.jit``
    (:func:`bench_motion_jit`)."""
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import Planner, plan_stages
    from toolbox.io.plan_json import read_plan_json, write_plan_json
    from toolbox.app.pipeline import plan_scenario_motion
    from toolbox.app.scenario import load_scenario
    from toolbox.sim.execute import execute_motion

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = load_scenario(scenario)
    kin = SymbolicKinematics(sc.robot.model)
    planner = Planner(sc.robot, kin, sc.environment, sc.options)
    plan = plan_stages(sc.robot, kin, sc.environment, sc.stages, sc.options, planner=planner)
    out = {"scenario": str(scenario), "stances_complete": plan.success}
    if not plan.success:
        out["failure"] = plan.failure
        return out
    with tempfile.TemporaryDirectory() as tmp:
        path = write_plan_json(plan, tmp)
        t0 = time.perf_counter()
        blocks = plan_scenario_motion(sc, planner, path)
        plan_s = time.perf_counter() - t0
        mp = blocks["motion_plan"]
        out.update({"success": mp["success"], "failure": mp["failure"], "plan_s": plan_s,
                    "segments": len(mp["segments"]), "knots": sum(s["n_knots"] for s in mp["segments"]),
                    "duration_s": mp["duration_s"],
                    "per_segment": _segment_records(mp)})
        if compare:  # Ipopt and fatrop on the first pair (about 70 s)
            out["solvers"] = compare_solvers(sc, planner, path)
        if jit:
            out["jit"] = bench_motion_jit(sc, path, out["per_segment"])
        if mp["success"]:
            write_plan_json(plan, tmp, blocks)
            data = read_plan_json(path)
            t0 = time.perf_counter()
            ex = execute_motion(data, sc.robot)
            out["execute_s"] = time.perf_counter() - t0
            out["executed"] = bool(ex["executed"])
            out["max_base_deviation_m"] = float(ex["max_base_deviation_m"])
            out["final_base_error_m"] = float(ex["final_base_error_m"])
            out["robustness"] = bench_robustness(data, sc.robot, path)
    return out


def bench_robustness(plan: dict, robot, plan_path, workers: int = 2) -> dict:
    """The full robustness table (toolbox.sim.robustness, every case) of the plan, timed: ``wall_s``
    with ``workers`` processes, the cases and how many executed."""
    from toolbox.sim.robustness import parse_cases, run_robustness

    t0 = time.perf_counter()
    block = run_robustness(plan, robot, parse_cases("all"), workers=workers, plan_path=plan_path)
    return {"wall_s": time.perf_counter() - t0, "workers": workers, "cases": len(block["cases"]),
            "executed": sum(bool(r["executed"]) for r in block["cases"]),
            "all_required_executed": bool(block["all_required_executed"]),
            "failed": [r["case"] for r in block["cases"] if not r["executed"]]}


def _segment_records(mp: dict) -> list[dict]:
    """The per-segment record of a motion_plan block: name, knots, iterations, times, success."""
    return [{k: seg[k] for k in ("name", "n_knots", "iterations", "solve_s", "build_s", "success")}
            for seg in mp["segments"]]


def bench_motion_jit(sc, plan_json, reference: list[dict]) -> dict:
    """The same motion with ``motion.jit`` (compiled knot functions), planned twice, each time by a
    new Planner (nothing kept in memory): the first run compiles the functions the cache lacks, the
    second loads every library from the cache (``plan_s``, the number comparable to the default's
    motion.plan_s). ``same_iterations``: every segment took the iterations of ``reference`` (the
    interpreted run). Returns {first_s, compiled, plan_s, success, failure, same_iterations,
    per_segment, cache}."""
    import dataclasses
    import shutil

    from toolbox.solve.cache import cache_dir
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import Planner
    from toolbox.app.pipeline import plan_scenario_motion

    if shutil.which(os.environ.get("CC", "gcc")) is None:
        return {"skipped": "no C compiler ($CC or gcc)"}
    jit_sc = dataclasses.replace(sc, motion=dataclasses.replace(sc.motion, jit=True))
    folder = cache_dir("jit")
    before = {p.name for p in folder.glob("fn_*.so")}
    out = {"cache": str(folder)}
    for run in ("first", "again"):
        planner = Planner(sc.robot, SymbolicKinematics(sc.robot.model), sc.environment, sc.options)
        t0 = time.perf_counter()
        mp = plan_scenario_motion(jit_sc, planner, plan_json)["motion_plan"]
        wall = time.perf_counter() - t0
        if run == "first":
            out["first_s"] = wall
            out["compiled"] = len({p.name for p in folder.glob("fn_*.so")} - before)
        else:
            out["plan_s"] = wall
    out.update({"success": mp["success"], "failure": mp["failure"],
                "per_segment": _segment_records(mp)})
    out["same_iterations"] = ([(s["name"], s["iterations"]) for s in out["per_segment"]]
                              == [(s["name"], s["iterations"]) for s in reference])
    return out


def compare_solvers(sc, planner, plan_json, pair: tuple[int, int] = (0, 1)) -> dict:
    """Ipopt and fatrop on the same segments: the motion of one stance pair (default the first)
    planned once with each (``motion.solver``) in this process. Returns {solver: {plan_s, success,
    failure, per_segment: [{name, n_knots, iterations, solve_s, success}]}}."""
    import dataclasses

    from toolbox.motion.planner import motion_builder, plan_motion
    from toolbox.io.plan_json import read_plan_json

    data = read_plan_json(plan_json)
    stances = [p for p in data["postures"] if p["kind"] == "stance"][pair[0]:pair[1] + 1]
    names = {p["name"] for p in stances}
    keep = [p for p in data["postures"] if p["name"] in names
            or (p["kind"] == "transition" and pair[0] <= p["stage"] < pair[1])]
    sub = {**data, "postures": keep}
    out = {}
    for solver in ("ipopt", "fatrop"):
        settings = dataclasses.replace(sc.motion, solver=solver, workers=1)
        t0 = time.perf_counter()
        m = plan_motion(sub, sc.robot, motion_builder(planner, settings), sc.environment, sc.options, settings)
        out[solver] = {"plan_s": time.perf_counter() - t0, "success": m.success, "failure": m.failure,
                       "pair": [stances[0]["name"], stances[-1]["name"]],
                       "per_segment": [{"name": r.spec.name, "n_knots": r.knots, "iterations": r.iterations,
                                        "solve_s": r.time_s, "success": r.success} for r in m.segments]}
    return out


def format_motion(r: dict) -> str:
    """Lines for the terminal: segments, knots, planning and execution time."""
    if not r.get("stances_complete", False):
        return f"motion ({r['scenario']}): the stances do not plan: {r.get('failure', '')}"
    lines = [f"motion ({r['scenario']}): {'planned' if r['success'] else 'FAILED'}, {r['segments']} segments, "
             f"{r['knots']} knots, {r['duration_s']:.1f} s of motion; motion.plan_s {r['plan_s']:.1f} s"
             + (f"; {r['failure']}" if r["failure"] else "")]
    if "execute_s" in r:
        lines.append(f"  execution {'EXECUTED' if r['executed'] else 'NOT executed'}: motion.execute_s "
                     f"{r['execute_s']:.1f} s, worst base deviation {1e3 * r['max_base_deviation_m']:.1f} mm, final "
                     f"base error {1e3 * r['final_base_error_m']:.1f} mm")
    rb = r.get("robustness")
    if rb:
        lines.append(f"  robustness: {rb['executed']} of {rb['cases']} cases executed in {rb['wall_s']:.1f} s "
                     f"({rb['workers']} workers; motion.robustness_s)" + (f"; failed: {', '.join(rb['failed'])}" if rb["failed"] else ""))
    for solver, v in r.get("solvers", {}).items():
        lines.append(f"  {solver} on {' -> '.join(v['pair'])}: {'planned' if v['success'] else 'FAILED'} in "
                     f"{v['plan_s']:.1f} s ({sum(s['iterations'] for s in v['per_segment'])} it)"
                     + (f"; {v['failure'][:120]}" if v["failure"] else ""))
    j = r.get("jit") or {}
    if "plan_s" in j:
        lines.append(f"  motion.jit: {'planned' if j['success'] else 'FAILED'} in {j['plan_s']:.1f} s with the libraries "
                     f"cached (first run {j['first_s']:.1f} s, {j['compiled']} functions compiled); same iterations as "
                     f"without: {'yes' if j['same_iterations'] else 'NO'}")
    elif j:
        lines.append(f"  motion.jit: skipped ({j['skipped']})")
    for s in r["per_segment"]:
        lines.append(f"  {s['name']:44s} {'ok' if s['success'] else 'FAILED':6s} {s['n_knots']:3d} knots "
                     f"{s['iterations']:5d} it  build {s['build_s']:6.1f} s  solve {s['solve_s']:6.1f} s")
    return "\n".join(lines)
