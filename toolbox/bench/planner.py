"""`climb bench`: where the planner's time goes, the speed levers one by one and together, and the
baselines side by side on every posture of the default plan. The numbers go to
docs/bench-results.json and docs/performance.md (``--markdown``), never into timed tests.

Configurations (``levers``; each plans the scenario in this process, then solves every posture
again from the plan's own start point, median of ``repeats``):

| key | options |
| --- | --- |
| ``default`` | the scenario's options (every collision row, no JIT): the behaviour the tests pin |
| ``rows`` | ``collision_rows: near`` (rows within ``collision_rows_near`` of the start point, every row checked after the solve) |
| ``rows_jit`` | ``collision_rows: near`` and ``jit: true`` (the NLP functions compiled once into the cache directory) |
| ``stall_off`` | ``stall_iterations: 0`` (Ipopt runs every attempt to its own verdict: the default before the stall watch) |

JIT alone is measured on the first posture only (``stage_nlp.exact_jit``): compiling every
all-rows NLP of the plan takes minutes (10 MB of C each).

Threads are a process setting: ``threads`` measures the cold plan (a new process) with one
BLAS/OpenMP thread and with the libraries' default (one per core).
"""
from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
import warnings

import numpy as np

from toolbox.plan.options import PlannerOptions
from toolbox.bench import machine_info

__all__ = ["bench_planner", "format_planner", "LEVERS", "SOLVER_KEYS"]

QUICK_POSTURES = 2  # --quick solves and compares the first postures only (stage0, transition0_1)
SOLVER_KEYS = {"exact": "ipopt", "lbfgs": "ipopt-lbfgs", "sqpmethod": "sqpmethod"}
# "mu_0.1": the default attempts without warm_small_mu (Ipopt's barrier from its default 0.1: the default before it)
LEVERS = {"default": {}, "mu_0.1": {"planner.attempts": [a for a in PlannerOptions().attempts if a != "warm_small_mu"]},
          "rows": {"planner.collision_rows": "near"},
          "rows_jit": {"planner.collision_rows": "near", "planner.jit": True},
          "stall_off": {"planner.stall_iterations": 0}}


_TIMERS = {"f_ms": ("t_wall_nlp_f", "t_wall_nlp_grad_f"), "g_ms": ("t_wall_nlp_g",), "jac_g_ms": ("t_wall_nlp_jac_g",),
           "hess_ms": ("t_wall_nlp_hess_l",)}


def _median_solve(built, p, x0, solver, repeats, jit=False, profile: dict | None = None, extra: dict | None = None):
    """Median wall time [ms] of ``repeats`` solves (after one that builds the solver if
    repeats > 1) and the last solution; ``profile``: Ipopt's timers of the last solve added in [ms];
    ``extra``: the posture's recorded Ipopt options (e.g. the warm_small_mu attempt's mu_init), used
    by the Ipopt backends only."""
    from toolbox.solve.registry import solve_stage

    extra = (extra or None) if solver.startswith("ipopt") else None
    solve_stage(built, p, x0, solver, jit=jit, extra=extra) if repeats > 1 else None  # first call builds the solver
    sols, cpu = [], []
    for _ in range(repeats):
        c0 = time.process_time()
        sols.append(solve_stage(built, p, x0, solver, jit=jit, extra=extra))
        cpu.append(time.process_time() - c0)
    ms = float(np.median([s.time_s for s in sols])) * 1e3
    sols[-1].meta["cpu_ms"] = float(np.median(cpu)) * 1e3  # CPU time of this process (less sensitive to other load)
    if profile is not None:
        stats = built.functions[f"solver:{solver}" + (f":{sorted(extra.items())}" if extra else "")
                                + (":jit" if jit else "")].stats()
        evals = 0.0
        for k, names in _TIMERS.items():
            v = 1e3 * sum(float(stats.get(n, 0.0)) for n in names)
            profile[k] = profile.get(k, 0.0) + v
            evals += v
        profile["total_ms"] = profile.get("total_ms", 0.0) + 1e3 * sols[-1].time_s
        profile["ipopt_ms"] = profile.get("ipopt_ms", 0.0) + 1e3 * sols[-1].time_s - evals
    return ms, sols[-1]


def _summary(values: list[tuple]) -> dict:
    """(ms, iterations, success, cost[, cpu ms]) per posture -> median wall ms (and CPU ms), max,
    median iterations, solved / of."""
    out = {"median_ms": float(np.median([v[0] for v in values])), "max_ms": float(np.max([v[0] for v in values])),
           "iterations": float(np.median([v[1] for v in values])), "solved": int(sum(v[2] for v in values)),
           "of": len(values)}
    if all(len(v) > 4 for v in values):
        out["median_cpu_ms"] = float(np.median([v[4] for v in values]))
    return out


def _load(scenario_path, overrides: dict):
    from toolbox.app.scenario import load_scenario

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_scenario(scenario_path, overrides or None)


def _plan_config(sc, kin, quick: bool, repeats: int, reference=None, stages: int | None = None):
    """Plan twice (first: builds included; warm: graphs and solvers built), then each posture
    again from its stored start (``quick``: the first QUICK_POSTURES); ``reference``: the default plan, to
    compare postures with; ``stages``: plan only the first ones. Returns (record, plan,
    planner, plan dict, {posture: RebuiltStage})."""
    from toolbox.plan import Planner, plan_stages
    from toolbox.plan.rebuild import rebuild_stage
    from toolbox.io.plan_json import plan_to_dict

    robot = sc.robot
    t0 = time.perf_counter()
    planner = Planner(robot, kin, sc.environment, sc.options)
    stage_list = sc.stages[:stages] if stages else sc.stages
    plan = plan_stages(robot, kin, sc.environment, stage_list, sc.options, planner=planner)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    warm = plan_stages(robot, kin, sc.environment, stage_list, sc.options, planner=planner)
    warm_s = time.perf_counter() - t0
    data = plan_to_dict(plan, sc.output_dir)
    postures = plan.postures[:QUICK_POSTURES] if quick else plan.postures
    rows, per, profile, problems = [], [], {}, {}
    for post in postures:
        rb = problems[post.name] = rebuild_stage(data, post.name, planner.builder)
        ms, sol = _median_solve(rb.built, rb.p, rb.x0, "ipopt", repeats, jit=sc.options.jit, profile=profile,
                                extra=rb.extra)
        per.append((ms, sol.iterations, sol.success, sol.cost, sol.meta["cpu_ms"]))
        row = {"posture": post.name, "ms": ms, "cpu_ms": sol.meta["cpu_ms"], "iterations": sol.iterations, "success": sol.success,
               "cost": sol.cost, "collision_rows": post.solution.meta.get("collision_rows")}
        if reference is not None:
            ref = next((r for r in reference.postures if r.name == post.name), None)
            if ref is not None:
                row["max_dq_vs_default"] = float(np.max(np.abs(ref.q - post.q)))
                row["cost_default"] = float(ref.solution.cost)
        rows.append(row)
    out = {"first_s": first, "warm_s": warm_s, "complete": warm.success, "postures": len(warm.postures),
           "structures": planner.builder.cache_size, "stage_nlp": _summary(per), "per_posture": rows, "profile": profile,
           "solve_s": float(sum(p.solution.time_s for p in warm.postures))}
    if reference is not None:
        moved = [r for r in rows if r.get("max_dq_vs_default", 0.0) > 1e-5]
        out["postures_moved"] = [r["posture"] for r in moved]
    return out, plan, planner, data, problems


def bench_planner(scenario_path, quick: bool = False, jit: bool | None = None, repeats: int | None = None) -> dict:
    """The benchmark record (see the module docstring); ``quick``: 2 postures, 1 repeat, no JIT,
    no cold runs, no paper pipeline (for the test suite)."""
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan.rebuild import rebuild_stage

    repeats = repeats or (1 if quick else 3)
    jit = (not quick) if jit is None else jit
    load_start = os.getloadavg()
    sc = _load(scenario_path, {})
    robot = sc.robot
    t0 = time.perf_counter()
    kin = SymbolicKinematics(robot.model)
    t_model = time.perf_counter() - t0

    default, plan, planner, plan_dict, _ = _plan_config(sc, kin, quick, repeats)

    # stage NLP build: graphs + Ipopt solver for each structure, timed on a fresh builder
    from toolbox.plan import Planner
    from toolbox.solve.registry import make_solver

    fresh = Planner(robot, kin, sc.environment, sc.options)
    structures = list(planner.builder._cache)[:3 if quick else None]
    t0 = time.perf_counter()
    for st in structures:
        make_solver(fresh.builder.get(st).problem, "ipopt")
    t_build = (time.perf_counter() - t0) / max(len(structures), 1)

    # every solver on every posture of the default plan, from the plan's own start points
    postures = plan.postures if not quick else plan.postures[:QUICK_POSTURES]
    per = {k: [] for k in SOLVER_KEYS}
    rows = []
    problems = {}
    for post in postures:
        rb = rebuild_stage(plan_dict, post.name, planner.builder)
        problems[post.name] = rb
        row = {"posture": post.name}
        for key, solver in SOLVER_KEYS.items():
            ms, sol = _median_solve(rb.built, rb.p, rb.x0, solver, 1 if key == "sqpmethod" else repeats, extra=rb.extra)
            per[key].append((ms, sol.iterations, sol.success, sol.cost, sol.meta["cpu_ms"]))
            row[key] = {"ms": ms, "cpu_ms": sol.meta["cpu_ms"], "iterations": sol.iterations, "success": sol.success,
                        "cost": sol.cost}
        rows.append(row)
        print(f"  bench: {post.name}: " + ", ".join(f"{k} {row[k]['ms']:.0f} ms" for k in SOLVER_KEYS),
              file=sys.stderr, flush=True)
    stage_nlp = {k: _summary(v) for k, v in per.items()}

    # the levers, alone and together
    levers = {"default": default}
    lever_problems = {}
    for name, over in LEVERS.items():
        if name == "default" or (quick and "planner.jit" in over) or (not jit and "planner.jit" in over):
            continue
        print(f"  bench: lever {name} ...", file=sys.stderr, flush=True)
        r, *_, lever_problems[name] = _plan_config(_load(scenario_path, over), kin, quick, repeats, reference=plan,
                                                   stages=2 if quick else None)
        levers[name] = r
    for name, r in levers.items():
        stage_nlp[f"exact_{name}"] = r["stage_nlp"]
    if not jit:
        skipped = "--quick (JIT compiles each NLP once, ~14 s)" if quick else "--no-jit"
        levers["rows_jit"] = {"skipped": skipped}
        stage_nlp["exact_jit"] = {"skipped": skipped}
    else:  # JIT alone, on the first posture (every row): compile once (cached), then solve
        from toolbox.solve.registry import jit_library

        first = problems[postures[0].name]
        t0 = time.perf_counter()
        jit_library(first.built.problem, "ipopt", first.extra or None)
        compile_s = time.perf_counter() - t0
        ms, sol = _median_solve(first.built, first.p, first.x0, "ipopt", repeats, jit=True, extra=first.extra)
        stage_nlp["exact_jit"] = {"median_ms": ms, "iterations": sol.iterations, "success": sol.success,
                                  "compile_s": compile_s, "stage": postures[0].name,
                                  "without_jit_ms": rows[0]["exact"]["ms"],
                                  "max_dq_vs_without": float(np.max(np.abs(sol.q - postures[0].q)))}

    # cold plans: a new process to plan.json (no figures, no PyBullet), median of 3
    cold = {}
    if not quick:
        for name, over in LEVERS.items():
            if "planner.jit" in over and not jit:
                continue
            cold[name] = _cold_plan(scenario_path, over, runs=3)
        cold["default_blas_threads"] = _cold_plan(scenario_path, {}, runs=3, threads=None)

    baselines = _baselines(problems, default["per_posture"], rows, quick)
    ratios = [b["slsqp_exact"]["ms"] / b["ours_ms"] for b in baselines["per_posture"]]
    # the same comparison on the fewer-rows NLPs (SLSQP on exactly the problems the lever solves)
    best = "rows_jit" if "rows_jit" in lever_problems else "rows"
    if best in lever_problems:
        lb = _baselines(lever_problems[best], levers[best]["per_posture"], None, quick)
        lb["configuration"] = best
        baselines["levers"] = lb
    return {
        "machine": machine_info(), "threads": {k: os.environ.get(k) for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")},
        "scenario": str(scenario_path), "quick": quick, "repeats": repeats,
        "model_build_s": t_model, "stage_nlp_build_s": t_build, "n_structures": len(structures),
        "stage_nlp": stage_nlp, "per_posture": rows, "levers": levers,
        "plan": {"first_s": default["first_s"], "warm_s": default["warm_s"],
                 "cold_s": cold["default"]["wall_s"] if cold else None, "complete": default["complete"],
                 "postures": default["postures"],
                 "levers_warm_s": {k: v["warm_s"] for k, v in levers.items() if "warm_s" in v},
                 "levers_cold": cold or None},
        "paper_pipeline": _paper_vs_nlp(scenario_path) if not quick else {"skipped": "--quick"},
        "baseline_scipy": baselines,
        "speedup_vs_scipy": float(np.median(ratios)),
        "speedup_vs_scipy_levers": baselines["levers"]["ratio_slsqp_exact"]["median"] if "levers" in baselines else None,
        "motion": {"skipped": "motion segments (fatrop vs Ipopt) are benchmarked by the executed-climb work"},
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        # the machine's load average (1, 5, 15 min) when the run started and ended: other work on
        # the same cores shows here (this run itself keeps about one core busy)
        "load": {"start": list(load_start), "end": list(os.getloadavg())},
    }


def _baselines(problems: dict, ours_rows: list[dict], solver_rows: list[dict], quick: bool) -> dict:
    """SLSQP (exact CasADi derivatives; finite differences) on each posture's own NLP from its
    stored start, beside Ipopt exact (ours) and Ipopt L-BFGS; the same feasibility measure."""
    from toolbox.bench.scipy_baseline import FEASIBILITY_TOL, SlsqpStage

    ours = {r["posture"]: r for r in ours_rows}
    lbfgs = {r["posture"]: r["lbfgs"] for r in solver_rows} if solver_rows else {}
    out = []
    for name, rb in problems.items():
        row = {"posture": name, "ours_ms": ours[name]["ms"], "ours_success": ours[name]["success"],
               "ours_cost": ours[name]["cost"]}
        if name in lbfgs:
            row.update(lbfgs_ms=lbfgs[name]["ms"], lbfgs_success=lbfgs[name]["success"])
        for form in ("exact", "fd"):
            stage = SlsqpStage(rb.built, rb.p, form)  # graph building outside the timing
            res = stage.solve(rb.x0)
            row[f"slsqp_{form}"] = {"ms": 1e3 * res.time_s, "iterations": res.iterations, "success": res.success,
                                    "max_violation": res.max_violation, "cost": res.cost, "message": res.message}
        out.append(row)
        print(f"  bench: SLSQP {name}: exact {row['slsqp_exact']['ms']:.0f} ms "
              f"({'ok' if row['slsqp_exact']['success'] else 'failed'}), fd {row['slsqp_fd']['ms']:.0f} ms "
              f"({'ok' if row['slsqp_fd']['success'] else 'failed'}); ours {row['ours_ms']:.0f} ms",
              file=sys.stderr, flush=True)

    def ratio(key):
        r = [(row[key]["ms"] if isinstance(row[key], dict) else row[key]) / row["ours_ms"] for row in out]
        return {"median": float(np.median(r)), "worst": float(np.min(r)), "best": float(np.max(r))}

    solved = {k: int(sum(row[k]["success"] for row in out)) for k in ("slsqp_exact", "slsqp_fd")}
    rec = {"feasibility_tol": FEASIBILITY_TOL, "postures": len(out), "per_posture": out,
           "ratio_slsqp_exact": ratio("slsqp_exact"), "ratio_slsqp_fd": ratio("slsqp_fd"),
           "solved": {**solved, "ours": int(sum(row["ours_success"] for row in out))}, "quick": quick}
    if solver_rows:
        rec["ratio_lbfgs"] = ratio("lbfgs_ms")
        rec["solved"]["lbfgs"] = int(sum(row["lbfgs_success"] for row in out))
    return rec


def _paper_vs_nlp(scenario_path) -> dict:
    from toolbox.app.pipeline import compare_modes

    r = compare_modes(scenario_path)
    return {mode: {"status": v["status"], "time_s": v["total_time_s"],
                   "median_stability_cost": float(np.median([s["stability_cost"] for s in v["stances"]])),
                   "feasible": int(sum(s["feasible"] for s in v["stances"])), "stances": len(v["stances"]),
                   "per_stance": v["stances"]}
            for mode, v in r.items()}


def _cold_plan(scenario_path, overrides: dict, runs: int = 3, threads: int | None = 1) -> dict:
    """Wall, CPU and system time [s] and peak RSS [MB] (the child's VmHWM: ru_maxrss would count
    the pages of this process it was forked from) of a new process that plans the postures (motion
    off) to plan.json
    (+ plan.mcap), median of ``runs``; ``threads`` BLAS/OpenMP threads (None: the libraries'
    default, one per core)."""
    import tempfile

    from toolbox.solve.threads import THREAD_VARIABLES, thread_environment

    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES}
    if threads is not None:
        env.update(thread_environment(threads))
    # the postures' plan only: the default scenario plans its motion too (motion.plan_s is its own key)
    overrides = {**overrides, "motion.enabled": False}
    walls, cpus, syss, rss = [], [], [], []
    for _ in range(runs):
        with tempfile.TemporaryDirectory() as tmp:
            code = ("import warnings, resource, sys; warnings.simplefilter('ignore'); "
                    "from toolbox.app.pipeline import plan_scenario; "
                    f"plan_scenario({str(scenario_path)!r}, {tmp!r}, overrides={overrides!r}); "
                    "sys.stdout.write([l.split()[1] for l in open('/proc/self/status') if l.startswith('VmHWM')][0])")
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            run = subprocess.run([sys.executable, "-c", code], check=True, env=env, capture_output=True, text=True)
            walls.append(time.perf_counter() - t0)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
            syss.append(after.ru_stime - before.ru_stime)
            rss.append(int(run.stdout.strip().splitlines()[-1]) / 1024.0)  # VmHWM [kB]: this process only
    return {"wall_s": float(np.median(walls)), "cpu_s": float(np.median(cpus)), "system_s": float(np.median(syss)),
            "peak_rss_mb": float(np.median(rss)), "runs": runs, "walls_s": walls,
            "threads": threads if threads is not None else "library default"}


def format_planner(r: dict) -> str:
    s = r["stage_nlp"]
    lines = [f"planner benchmark ({r['scenario']}, {'quick' if r['quick'] else 'full'}, median of {r['repeats']})",
             f"  symbolic model build          {1e3 * r['model_build_s']:8.1f} ms",
             f"  stage NLP build (per graph)   {1e3 * r['stage_nlp_build_s']:8.1f} ms  ({r['n_structures']} graphs)"]
    for k in ("exact", "lbfgs", "sqpmethod"):
        lines.append(f"  stage solve {k:10s}        {s[k]['median_ms']:8.1f} ms  median iterations {s[k]['iterations']:.0f}"
                     f"  solved {s[k]['solved']}/{s[k]['of']}")
    for name, v in r["levers"].items():
        if "skipped" in v:
            lines.append(f"  lever {name:9s} skipped: {v['skipped']}")
            continue
        moved = v.get("postures_moved")
        lines.append(f"  lever {name:9s} stage solve {v['stage_nlp']['median_ms']:7.1f} ms (solved "
                     f"{v['stage_nlp']['solved']}/{v['stage_nlp']['of']}), plan warm {v['warm_s']:.2f} s, first "
                     f"{v['first_s']:.2f} s" + (f"; postures moved vs default: {len(moved)}" if moved is not None else ""))
    pl = r["plan"]
    cold = f"{pl['cold_s']:.2f} s" if pl["cold_s"] else "skipped (--quick)"
    lines.append(f"  whole plan: first {pl['first_s']:.2f} s, warm {pl['warm_s']:.2f} s, cold {cold}")
    for name, c in (pl.get("levers_cold") or {}).items():
        lines.append(f"  cold plan {name:21s} wall {c['wall_s']:.2f} s, CPU {c['cpu_s']:.2f} s, system "
                     f"{c['system_s']:.2f} s, peak RSS {c['peak_rss_mb']:.0f} MB")
    b = r["baseline_scipy"]
    lines.append(f"  SLSQP exact derivatives: {b['ratio_slsqp_exact']['median']:.1f}x slower than ours (median; worst "
                 f"{b['ratio_slsqp_exact']['worst']:.1f}x), solved {b['solved']['slsqp_exact']}/{b['postures']}; "
                 f"finite differences {b['ratio_slsqp_fd']['median']:.1f}x, solved {b['solved']['slsqp_fd']}/{b['postures']}; "
                 f"Ipopt L-BFGS {b['ratio_lbfgs']['median']:.1f}x")
    if "levers" in b:
        lb = b["levers"]
        lines.append(f"  SLSQP exact on the {lb['configuration']} NLPs: {lb['ratio_slsqp_exact']['median']:.1f}x (median; "
                     f"worst {lb['ratio_slsqp_exact']['worst']:.1f}x), solved {lb['solved']['slsqp_exact']}/{lb['postures']}")
    pp = r["paper_pipeline"]
    if "nlp" in pp:
        for mode in ("nlp", "paper"):
            v = pp[mode]
            lines.append(f"  mode {mode:5s}: {v['time_s']:.2f} s, median stability cost {v['median_stability_cost']:.4f} m, "
                         f"statically feasible {v['feasible']}/{v['stances']} stances")
    lines += [f"  peak RSS {r['peak_rss_mb']:.0f} MB (this process)", f"  machine: {r['machine']}"]
    return "\n".join(lines)
