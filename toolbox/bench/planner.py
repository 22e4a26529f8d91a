"""`climb bench`: where the planner's time goes. See docs/performance.md for the numbers."""
from __future__ import annotations

import resource
import subprocess
import sys
import time
import warnings

import numpy as np

from . import machine_info

__all__ = ["bench_planner", "format_planner"]

SOLVER_KEYS = {"exact": "ipopt", "lbfgs": "ipopt-lbfgs", "sqpmethod": "sqpmethod"}


def _median_solve(built, p, x0, solver, repeats):
    from ..solvers import solve_stage

    sols = [solve_stage(built, p, x0, solver) for _ in range(repeats)]
    return float(np.median([s.time_s for s in sols])) * 1e3, sols[-1]


def bench_planner(scenario_path, quick: bool = False, jit: bool | None = None, repeats: int | None = None) -> dict:
    from ..kinematics import SymbolicKinematics
    from ..plan import Planner, plan_stages
    from ..scenario import load_scenario
    from .scipy_baseline import ScipyStance

    repeats = repeats or (1 if quick else 3)
    jit = (not quick) if jit is None else jit
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = load_scenario(scenario_path)
    robot = sc.robot
    t0 = time.perf_counter()
    kin = SymbolicKinematics(robot.model)
    t_model = time.perf_counter() - t0

    t0 = time.perf_counter()
    planner = Planner(robot, kin, sc.environment, sc.options)
    plan = plan_stages(robot, kin, sc.environment, sc.stages, sc.options, planner=planner)
    t_first = time.perf_counter() - t0
    from ..plan.rebuild import rebuild_stage
    from ..plan_io import plan_to_dict

    plan_dict = plan_to_dict(plan, sc.output_dir)

    def problem_of(i):
        rb = rebuild_stage(plan_dict, plan.postures[i].name, planner.builder)
        return rb.built, rb.p, rb.x0
    t0 = time.perf_counter()
    warm = plan_stages(robot, kin, sc.environment, sc.stages, sc.options, planner=planner)
    t_warm = time.perf_counter() - t0

    # stage NLP build: graphs + Ipopt solver for each structure, timed on a fresh builder
    fresh = Planner(robot, kin, sc.environment, sc.options)
    t0 = time.perf_counter()
    structures = list(planner.builder._cache)
    for st in structures:
        b = fresh.builder.get(st)
        from ..solvers import make_solver

        make_solver(b.problem, "ipopt")
    t_build = (time.perf_counter() - t0) / max(len(structures), 1)

    # per-posture solves from the plan's own start points
    postures = plan.postures if not quick else plan.postures[:3]
    per = {k: [] for k in SOLVER_KEYS}
    rows = []
    for i, post in enumerate(postures):
        built, p_i, x0 = problem_of(i)
        row = {"posture": post.name}
        for key, solver in SOLVER_KEYS.items():
            ms, sol = _median_solve(built, p_i, x0, solver, repeats)
            per[key].append((ms, sol.iterations, sol.success, sol.cost))
            row[key] = {"ms": ms, "iterations": sol.iterations, "success": sol.success, "cost": sol.cost}
        rows.append(row)
        print(f"  bench: {post.name}: " + ", ".join(f"{k} {row[k]['ms']:.0f} ms" for k in SOLVER_KEYS),
              file=sys.stderr, flush=True)
    stage_nlp = {k: {"median_ms": float(np.median([m for m, *_ in v])),
                     "iterations": float(np.median([it for _, it, *_ in v])),
                     "solved": int(sum(ok for _, _, ok, _ in v)), "of": len(v)} for k, v in per.items()}

    if jit:
        import casadi as ca

        from ..solvers import solver_options

        built, p0, x0 = problem_of(0)
        plugin, opts = solver_options("ipopt")
        import tempfile

        from ..cache import cache_dir, in_directory

        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory(dir=cache_dir("jit")) as tmp, in_directory(tmp):
            S = ca.nlpsol("jit_stage", plugin, built.problem.nlp_dict(),
                          {**opts, "jit": True, "compiler": "shell", "jit_options": {"flags": ["-O1"], "verbose": False}})
        compile_s = time.perf_counter() - t0
        P = built.problem
        times = []
        for _ in range(repeats):
            t1 = time.perf_counter()
            S(x0=x0, p=p0, lbx=P.lbx, ubx=P.ubx, lbg=P.lbg, ubg=P.ubg)
            times.append(time.perf_counter() - t1)
        no_jit, _ = _median_solve(built, p0, x0, "ipopt", repeats)
        stage_nlp["exact_jit"] = {"median_ms": float(np.median(times)) * 1e3, "iterations": int(S.stats()["iter_count"]),
                                  "compile_s": compile_s, "stage": plan.postures[0].name, "without_jit_ms": no_jit}
    else:
        stage_nlp["exact_jit"] = {"skipped": "--quick (JIT compilation takes ~30 s)"}

    # cold plan: a fresh process, start to plan.json (no figures, no PyBullet)
    cold = _cold_plan(scenario_path) if not quick else None

    # side-by-side baseline: stance 0 without collision terms, SLSQP on Pinocchio numerics
    from ..nlp.stage import StageStructure
    from ..plan import soft_weights
    from ..plan.chain import _start_posture

    stage = sc.stages[0]
    q0 = _start_posture(robot, stage)
    st = planner.structure(stage.contacts, set())
    nocol = StageStructure(st.contacts, st.surfaces, st.boxes, False, False)
    b = planner.builder.get(nocol)
    p = planner.parameters(b, stage.contacts, {}, q0)
    x0 = planner.initial_guess(b, q0)
    ours_ms, ours = _median_solve(b, p, x0, "ipopt", repeats)
    base = ScipyStance(robot, planner, stage.contacts, q0, soft_weights(robot, [c.site for c in stage.contacts]))
    times, res = [], None
    for _ in range(max(1, repeats if not quick else 1)):
        t1 = time.perf_counter()
        res = base.solve(x0)
        times.append(time.perf_counter() - t1)
    _, viol, _ = b.problem.evaluate(res.x, p)
    scipy_ms = float(np.median(times)) * 1e3
    baseline = {"median_ms": scipy_ms, "max_violation": float(max(viol.values())), "success": bool(res.success),
                "iterations": int(res.nit), "cost": float(res.fun), "message": str(res.message),
                "ours_ms": ours_ms, "ours_max_violation": ours.max_violation, "ours_cost": ours.cost}
    return {
        "machine": machine_info(), "scenario": str(scenario_path), "quick": quick, "repeats": repeats,
        "model_build_s": t_model, "stage_nlp_build_s": t_build, "n_structures": len(structures),
        "stage_nlp": stage_nlp, "per_posture": rows,
        "plan": {"first_s": t_first, "warm_s": t_warm, "cold_s": cold, "complete": warm.success,
                 "postures": len(warm.postures)},
        "paper_pipeline": _paper_vs_nlp(scenario_path) if not quick else {"skipped": "--quick"},
        "baseline_scipy": baseline, "speedup_vs_scipy": scipy_ms / ours_ms if ours_ms > 0 else None,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }


def _paper_vs_nlp(scenario_path) -> dict:
    from ..run import compare_modes

    r = compare_modes(scenario_path)
    return {mode: {"status": v["status"], "time_s": v["total_time_s"],
                   "median_stability_cost": float(np.median([s["stability_cost"] for s in v["stances"]])),
                   "feasible": int(sum(s["feasible"] for s in v["stances"])), "stances": len(v["stances"])}
            for mode, v in r.items()}


def _cold_plan(scenario_path) -> float:
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        code = ("import warnings; warnings.simplefilter('ignore'); from toolbox.run import plan_scenario; "
                f"plan_scenario({str(scenario_path)!r}, {tmp!r})")
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        return time.perf_counter() - t0


def format_planner(r: dict) -> str:
    s = r["stage_nlp"]
    lines = [f"planner benchmark ({r['scenario']}, {'quick' if r['quick'] else 'full'}, median of {r['repeats']})",
             f"  symbolic model build          {1e3 * r['model_build_s']:8.1f} ms",
             f"  stage NLP build (per graph)   {1e3 * r['stage_nlp_build_s']:8.1f} ms  ({r['n_structures']} graphs)"]
    for k in ("exact", "lbfgs", "sqpmethod"):
        lines.append(f"  stage solve {k:10s}        {s[k]['median_ms']:8.1f} ms  median iterations {s[k]['iterations']:.0f}"
                     f"  solved {s[k]['solved']}/{s[k]['of']}")
    j = s["exact_jit"]
    if "median_ms" in j:
        lines.append(f"  stage solve exact + JIT       {j['median_ms']:8.1f} ms  (without {j['without_jit_ms']:.1f} ms; "
                     f"compile {j['compile_s']:.1f} s, {j['stage']})")
    else:
        lines.append(f"  stage solve exact + JIT       skipped: {j['skipped']}")
    pl = r["plan"]
    cold = f"{pl['cold_s']:.2f} s" if pl["cold_s"] else "skipped (--quick)"
    lines += [f"  whole plan: first {pl['first_s']:.2f} s, warm {pl['warm_s']:.2f} s, cold {cold}",
              f"  SLSQP baseline (stance 0, no collisions): {r['baseline_scipy']['median_ms']:.0f} ms, "
              f"max violation {r['baseline_scipy']['max_violation']:.1e}; ours {r['baseline_scipy']['ours_ms']:.0f} ms, "
              f"max violation {r['baseline_scipy']['ours_max_violation']:.1e}; speed-up {r['speedup_vs_scipy']:.1f}x",
              f"  peak RSS {r['peak_rss_mb']:.0f} MB", f"  machine: {r['machine']}"]
    pp = r["paper_pipeline"]
    if "nlp" in pp:
        for mode in ("nlp", "paper"):
            v = pp[mode]
            lines.insert(-2, f"  mode {mode:5s}: {v['time_s']:.2f} s, median stability cost {v['median_stability_cost']:.4f} m, "
                             f"statically feasible {v['feasible']}/{v['stances']} stances")
    return "\n".join(lines)
