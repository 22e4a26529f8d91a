"""Library entry points behind the CLI: plan a scenario and write its outputs."""
from __future__ import annotations

import json
from pathlib import Path

from toolbox.errors import ToolboxError
from toolbox.options import options_to_dict

__all__ = ["plan_scenario", "plan_scenario_motion", "plan_and_check", "run_scenario", "run_timings", "format_summary",
           "execute_as_scenario_says"]


def plan_scenario(scenario_path, out_dir=None, progress=None, overrides: dict | None = None):
    """Load a scenario (a path, or the name of a packaged scenario), plan every stage, write
    DIR/plan.json (rewritten after every posture, so a late failure keeps what was computed) and
    DIR/plan.mcap. ``overrides``: {scenario key: value}, e.g. ``{"planner.solver": "ipopt-lbfgs"}``.
    Returns (scenario, plan, paths)."""
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import plan_stages
    from toolbox.io.plan_json import plan_to_dict, write_plan_json, write_plan_mcap
    from toolbox.app.scenario import load_scenario

    import time

    scenario = load_scenario(scenario_path, overrides)
    budget = scenario.options.max_plan_s
    deadline = time.perf_counter() + budget if budget > 0 else float("inf")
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

    from toolbox.plan import Planner

    planner = Planner(scenario.robot, kin, scenario.environment, scenario.options)
    plan = plan_stages(scenario.robot, kin, scenario.environment, scenario.stages, scenario.options, on_posture,
                       planner=planner, deadline=deadline)
    paths = {"plan.json": write_plan_json(plan, out)}
    motion = None
    if scenario.motion.enabled and plan.success and scenario.options.mode == "nlp":
        plan, motion = _plan_motion_adapting(scenario, kin, planner, plan, out, on_posture, deadline)
    paths["plan.mcap"] = write_plan_mcap(plan_to_dict(plan, out), scenario.robot, out)
    plan.motion_plan = (motion or {}).get("motion_plan")
    return scenario, plan, paths


def _plan_motion_adapting(scenario, kin, planner, plan, out, on_posture, deadline: float = float("inf")):
    """The motion of a complete plan; when a segment fails and ``planner.adaptation.enabled``, the
    stage the failed segment moves into is adapted (the rules of toolbox.plan.adapt, in order, at
    most ``planner.adaptation.max_attempts`` such attempts), the stances planned again and the motion
    with them (stance pairs that did not change are reused). An adapted sequence whose stances or
    motion get no further than before is not kept: the result is the plan whose motion got
    furthest (every attempt recorded in ``plan.adaptations``, with its outcome). No attempt starts
    after ``deadline`` (planner.max_plan_s, a time.perf_counter() value), and a segment running
    then stops. Returns (plan, motion blocks); DIR/plan.json holds the returned plan."""
    import sys
    import time

    from toolbox.plan import plan_stages
    from toolbox.plan.adapt import adapt_stages, describe_replaced
    from toolbox.io.plan_json import write_plan_json

    options = scenario.options
    path = out / "plan.json"
    motion, record = plan_scenario_motion(scenario, planner, path, motion_progress, keep=True, deadline=deadline)
    write_plan_json(plan, out, motion)
    best = (plan, motion, _progress_of(motion), 0)  # plan, motion blocks, progress, attempts it includes
    stages, tried, history = list(plan.stages), {}, []
    while not motion["motion_plan"]["success"] and options.adaptation:
        failed = motion["motion_plan"]["segments"][-1]
        k = _stage_position(stages, failed["name"].split("/")[0].split("->")[-1])
        if k is None or len(history) >= options.adaptation_attempts:
            break
        if time.perf_counter() >= deadline:
            print(f"  motion failed at {failed['name']}: no adaptation tried, the plan's time budget is spent "
                  f"(planner.max_plan_s = {options.max_plan_s:g} s)", file=sys.stderr, flush=True)
            break
        why = f"motion: {motion['motion_plan']['failure']}"
        alternative = adapt_stages(scenario.robot, stages, k, why, tried.setdefault(k, set()), segment=failed["name"],
                                   phases=options.phases, environment=scenario.environment)
        if alternative is None:
            break
        stages, adaptation = alternative
        entry = {**adaptation.to_dict(), "failed_segment": failed["name"], "failed_status": failed["status"]}
        history.append(entry)
        replaced = adaptation.detail or describe_replaced(adaptation.replaced)
        if adaptation.rule == "via_stance":  # the stance inserted (or made again) at adaptation.stage
            entry["inserted"] = stages[adaptation.stage].name
            replaced = f"{stages[adaptation.stage].name} inserted before it, {replaced}"
        print(f"  motion failed at {failed['name']}: stage {k} adapted by {adaptation.rule} ({replaced})",
              file=sys.stderr, flush=True)
        candidate = plan_stages(scenario.robot, kin, scenario.environment, stages, options, on_posture,
                                planner=planner, deadline=deadline)
        candidate.adaptations = list(history) + candidate.adaptations
        stages = list(candidate.stages)  # with the adaptations its own stances needed, if any
        if not candidate.success:
            entry["outcome"] = f"stances failed: {candidate.failure}"
            break
        write_plan_json(candidate, out)
        motion, record = plan_scenario_motion(scenario, planner, path, motion_progress, reuse=record, keep=True,
                                              deadline=deadline)
        mp = motion["motion_plan"]
        entry["outcome"] = "motion planned" if mp["success"] else f"motion failed: {mp['failure']}"
        if _progress_of(motion) > best[2]:
            best = (candidate, motion, _progress_of(motion), len(history))
    plan, motion, _, n_kept = best
    for i, entry in enumerate(history):
        entry["kept"] = i < n_kept
    plan.adaptations = _merge_records(plan.adaptations, history)
    write_plan_json(plan, out, motion)
    return plan, motion


def _progress_of(motion: dict) -> tuple:
    """How far a motion got: (planned completely, segments solved)."""
    mp = motion["motion_plan"]
    return (bool(mp["success"]), sum(bool(s["success"]) for s in mp["segments"]))


def _stage_position(stages, stance_name: str):
    for j, st in enumerate(stages):
        if (st.name or f"stage{st.index}") == stance_name:
            return j
    return None


def _merge_records(own: list, history: list) -> list:
    """The plan's adaptation records and every motion-driven attempt (also those not kept), each once."""
    out = list(own)
    for h in history:
        if not any(h is o or h == o for o in out):
            out.append(h)
    return out


def plan_scenario_motion(scenario, planner, plan_json, progress=None, reuse=None, keep: bool = False,
                         deadline: float = float("inf")):
    """The motion between the stances of DIR/plan.json: {"motion": block (absent if a segment
    failed), "motion_plan": per-segment solve records, failure, planning time}. ``reuse``: the
    planner's PlannedMotion of an earlier call (stance pairs that did not change are not planned again);
    ``keep``: return (blocks, that PlannedMotion); ``deadline``: the plan's time budget (a
    time.perf_counter() value, see plan_motion)."""
    from toolbox.motion.planner import motion_builder, plan_motion
    from toolbox.motion.sampling import sample_motion
    from toolbox.io.motion_block import motion_block
    from toolbox.io.plan_json import read_plan_json

    data = read_plan_json(plan_json)
    settings = scenario.motion
    motion = plan_motion(data, scenario.robot, motion_builder(planner, settings), scenario.environment,
                         scenario.options, settings, progress, reuse=reuse, deadline=deadline)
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
    return (out, motion) if keep else out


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

    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import plan_stages
    from toolbox.io.plan_json import plan_to_dict
    from toolbox.app.scenario import load_scenario
    from toolbox.check.statics import check_plan_statics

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


def run_timings(clock: dict, plan) -> dict:
    """Wall times [s] of a climb run's phases: the stances (``plan_s``), the motion between them
    (``motion_s``, as planned), the PyBullet holds and the statics checks
    (``checks_s``, with the execution when there is no video), the filmed execution
    (``execution_video_s``), the other simulators' executions and the robustness cases
    (``robustness_s``, 0 when off), convergence record
    and figures (``figures_s``), ``total_s``; after a fall recovery (plan_and_check) the phases
    sum both attempts, ``motion_s`` being the second plan's."""
    first = clock.get("plan_and_motion_s", 0.0)
    motion_s = float((getattr(plan, "motion_plan", None) or {}).get("plan_s", 0.0))
    out = {"plan_s": first - motion_s, "motion_s": motion_s}
    for k in ("checks_s", "execution_video_s", "robustness_s", "figures_s"):
        out[k] = float(clock.get(k, 0.0))
    out["total_s"] = float(sum(v for k, v in clock.items() if k.endswith("_s")))
    return out


def plan_and_check(scenario_path, out_dir=None, progress=None, overrides: dict | None = None, film: bool = False,
                   check_progress=None, lap=None):
    """plan_scenario, then the PyBullet check of DIR/plan.json and the execution of its motion
    (filmed into DIR/figures/climb.mp4 when ``film``). When that execution falls and the
    scenario's ``execution.fall_min_load`` is above its ``planner.min_load``, the first attempt
    (plan.json, plan.mcap, check.json, the film) is moved to DIR/fell/ and the scenario is planned,
    checked and executed again with ``planner.min_load`` at that share; the result's
    ``fall_recovery`` (also in check.json) says what fell, where, and whether the second plan
    executed. The second plan gets what the first attempt left of ``planner.max_plan_s``, so that
    a run that cannot climb still ends within about that budget; with less than
    RECOVERY_MIN_S left there is no second plan (``fall_recovery.skipped`` says so).
    ``lap(name)``: called after the plan (``plan_and_motion_s``), the check (``checks_s``) and
    the film (``execution_video_s``) of each attempt. Returns (scenario, plan, paths, check result,
    check.json's path)."""
    import time

    overrides = dict(overrides or {})
    lap = lap or (lambda name: None)
    started = time.perf_counter()
    scenario, plan, paths, result, check_path = _plan_check_once(scenario_path, out_dir, progress, overrides, film,
                                                                 check_progress, lap)
    share = float(scenario.config["execution"]["fall_min_load"])
    fell = (result.get("execution") or {}).get("fallen")
    if not fell or share <= scenario.options.min_load:
        return scenario, plan, paths, result, check_path
    first = _fall_record(result["execution"])
    budget = scenario.options.max_plan_s
    left = budget - (time.perf_counter() - started)
    if budget > 0 and left < RECOVERY_MIN_S:
        result["fall_recovery"] = {"first": first, "executed": False,
                                   "skipped": f"{max(left, 0.0):.0f} s of planner.max_plan_s ({budget:g} s) left after "
                                              f"the first attempt, less than {RECOVERY_MIN_S:g} s"}
        _add_to_check(check_path, result["fall_recovery"])
        return scenario, plan, paths, result, check_path
    if budget > 0:
        overrides["planner.max_plan_s"] = left
    out = paths["plan.json"].parent
    _set_aside(paths, out / "fell")
    print(f"execution fell at t = {first['fell_at_s']:.2f} s in {first['segment']}: planning again with "
          f"planner.min_load {share:g} (execution.fall_min_load; the first attempt is in {out / 'fell'})", flush=True)
    scenario, plan, paths, result, check_path = _plan_check_once(
        scenario_path, out, progress, {**overrides, "planner.min_load": share}, film, check_progress, lap)
    ex = result.get("execution") or {}
    result["fall_recovery"] = {"first": first, "replanned_with": {"planner.min_load": share},
                               "executed": bool(ex.get("executed")), "kept_in": "fell/"}
    if budget > 0:
        result["fall_recovery"]["max_plan_s"] = left
    _add_to_check(check_path, result["fall_recovery"])
    return scenario, plan, paths, result, check_path


def _set_aside(paths: dict, folder: Path) -> None:
    """Move the first attempt's plan.json, plan.mcap, check.json and film into ``folder``; the moved
    plan.json's robot paths (relative to its folder) are rewritten so that it still loads
    (``climb check``, ``climb execute``, ``climb plot`` on DIR/fell/)."""
    import os

    folder.mkdir(exist_ok=True)
    for name in ("plan.json", "plan.mcap", "check.json", "climb.mp4"):
        if name not in paths or not Path(paths[name]).exists():
            continue
        src = Path(paths[name])
        if name == "plan.json":
            plan = _read_json(src)
            for key in ("urdf", "config"):
                if plan.get("robot", {}).get(key):
                    target = (src.parent / plan["robot"][key]).resolve()
                    plan["robot"][key] = os.path.relpath(target, folder.resolve())
            (folder / src.name).write_text(json.dumps(plan, indent=1))
            src.unlink()
        else:
            src.replace(folder / src.name)


#: the least of planner.max_plan_s a fall recovery's second plan needs [s]
RECOVERY_MIN_S = 60.0


def _add_to_check(check_path, record: dict) -> None:
    check = json.loads(Path(check_path).read_text())
    check["fall_recovery"] = record
    Path(check_path).write_text(json.dumps(check, indent=1))


def _plan_check_once(scenario_path, out_dir, progress, overrides: dict, film: bool, check_progress, lap):
    from toolbox.app.report import check_plan_file, execute_plan_file
    from toolbox.sim.pybullet_check import CheckSettings

    scenario, plan, paths = plan_scenario(scenario_path, out_dir, progress, overrides)
    lap("plan_and_motion_s")
    film = film and _read_json(paths["plan.json"]).get("motion") is not None
    # with a motion and a film, the execution runs once, filmed (DIR/figures/climb.mp4)
    result, check_path = check_plan_file(paths["plan.json"], CheckSettings(execute=not film), progress=check_progress)
    lap("checks_s")
    if film:
        result["execution"], written = execute_plan_file(paths["plan.json"], settings=execution_settings(scenario),
                                                         video=True, figures=False)
        paths["climb.mp4"] = written[-1]
        lap("execution_video_s")
    paths["check.json"] = check_path
    return scenario, plan, paths, result, check_path


def _fall_record(execution: dict) -> dict:
    """What fell: the time, the segment it fell in, the worst base deviation, the reasons."""
    t = float(execution.get("fell_at_s") or 0.0)
    segment = next((sg["name"] for sg in execution.get("segments", []) if sg["t0"] <= t <= sg["t1"]), "the motion")
    return {"fell_at_s": t, "segment": segment, "max_base_deviation_m": execution.get("max_base_deviation_m"),
            "reasons": list(execution.get("reasons", []))}


def _read_json(path) -> dict:
    return json.loads(Path(path).read_text())


def run_scenario(scenario_path, out_dir=None, progress=None, figures=True, overrides: dict | None = None,
                 check_progress=None):
    """plan + PyBullet check + convergence record + figures. Returns a dict of results and paths."""
    import time

    from toolbox.app.report import convergence_history, make_figures
    from toolbox.check.statics import check_plan_statics
    from toolbox.io.plan_json import read_plan_json

    clock = {"start": time.perf_counter()}

    def lap(name):  # summed over a fall recovery's two attempts
        now = time.perf_counter()
        clock[name] = clock.get(name, 0.0) + now - clock.pop("last", clock["start"])
        clock["last"] = now

    scenario, plan, paths, result, check_path = plan_and_check(scenario_path, out_dir, progress, overrides,
                                                               film=figures, check_progress=check_progress, lap=lap)
    out = paths["plan.json"].parent
    data = read_plan_json(paths["plan.json"])
    statics = check_plan_statics(data, scenario.robot)
    lap("checks_s")
    if execute_as_scenario_says(scenario, result, paths["plan.json"], figures):
        lap("robustness_s")
    if plan.postures and plan.success and scenario.options.mode == "nlp":
        conv = convergence_history(paths["plan.json"])
        (out / "convergence.json").write_text(json.dumps(conv))
        paths["convergence.json"] = out / "convergence.json"
    if figures:
        paths["figures"] = make_figures(out, scenario.robot, tuple(scenario.config["outputs"]["figure_formats"]))
    lap("figures_s")
    timings = run_timings(clock, plan)
    check = json.loads(check_path.read_text())
    check["run_timings"] = timings  # the wall times of this climb run [s]
    check_path.write_text(json.dumps(check, indent=1))
    result["run_timings"] = timings
    motion_ok = plan.motion_plan is None or plan.motion_plan["success"]
    wanted = scenario.motion.enabled and scenario.options.mode == "nlp"
    executed = result.get("execution", {}).get("executed", not wanted)
    robust = all(b["all_required_executed"] for k, b in result.items() if k.startswith("robustness"))
    robust = robust and all(b["executed"] for k, b in result.items() if k.startswith("execution_"))
    return {"scenario": scenario, "plan": plan, "check": result, "statics": statics, "paths": paths,
            "passed": bool(plan.success and result["passed"] and all(r["passed"] for r in statics)
                           and motion_ok and executed and robust)}


def execution_settings(scenario):
    """The execution settings a scenario asks for (its ``execution`` section: the stabiliser's)."""
    from toolbox.app.scenario import STABILISER_KEYS
    from toolbox.sim.execute import ExecuteSettings

    ex = scenario.config["execution"]
    return ExecuteSettings(stabiliser=bool(ex["stabiliser"]), **{k: float(ex[k]) for k in STABILISER_KEYS})


def execute_as_scenario_says(scenario, result: dict, plan_json, figures: bool) -> bool:
    """The scenario's ``execution`` section: the motion executed in its other simulators
    (``execution_<sim>``) and the robustness cases in each (``robustness[_<sim>]``), into ``result``
    and check.json (run_scenario judges them all). True when it ran anything."""
    from toolbox.app.report import execute_plan_file, execution_key, robustness_key, robustness_of_run

    ex = scenario.config["execution"]
    if "execution" not in result:  # no motion was executed
        return False
    settings = execution_settings(scenario)
    ran = False
    for sim in ex["simulators"]:
        if sim != "pybullet":
            try:
                result[execution_key(sim)], _ = execute_plan_file(plan_json, settings=settings, video=figures,
                                                                  figures=False, simulator=sim)
            except ToolboxError as exc:  # the film failed (no renderer): the execution without it
                if not figures:
                    raise
                import warnings

                warnings.warn(f"{sim} execution not filmed: {exc}", stacklevel=2)
                result[execution_key(sim)], _ = execute_plan_file(plan_json, settings=settings, figures=False,
                                                                  simulator=sim)
        if ex["robustness"] is not None and sim in ex["simulators"]:
            result[robustness_key(sim)] = robustness_of_run(plan_json, result[execution_key(sim)], ex["robustness"],
                                                            ex["required"], ex["workers"], figures, sim, settings)
        ran = ran or sim != "pybullet" or ex["robustness"] is not None
    return ran
