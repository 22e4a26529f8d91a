"""Parameter sweeps on Dask (``dask.distributed``): ``climb sweep``.

Each grid point is one task: load the scenario with the overrides, validate, plan, check in
PyBullet, and return a small result record; the point's plan.json and check.json are kept
under DIR/points/<id>/. A point that raises is recorded with its error; a killed worker's tasks
are run again by the scheduler (``retries``); re-running the same command skips points whose
result.json exists. Results: DIR/results.csv (and results.parquet with pyarrow), figures.
"""
from __future__ import annotations

import csv
import hashlib
import itertools
import json
import time
import traceback
from pathlib import Path

import numpy as np

from toolbox.errors import ToolboxError

__all__ = ["parse_grid", "grid_points", "point_id", "run_point", "run_sweep", "collect_results", "plot_sweep"]


def _number(text: str):
    """A grid value: true/false (any case) as a bool, a number as int or float, else the text."""
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    try:
        v = float(text)
    except ValueError:
        return text
    return int(v) if v.is_integer() and "." not in text else v


def parse_grid(spec: str) -> tuple[str, list]:
    """``key=start:stop:step`` (inclusive, rounded to the step's decimals) or ``key=a,b,c``."""
    if "=" not in spec:
        raise ToolboxError(f"--grid {spec!r}: expected KEY=START:STOP:STEP or KEY=V1,V2,...")
    key, values = spec.split("=", 1)
    key = key.strip()
    if not key:
        raise ToolboxError(f"--grid {spec!r}: the key is empty")
    if ":" in values:
        parts = values.split(":")
        if len(parts) != 3:
            raise ToolboxError(f"--grid {spec!r}: a range is START:STOP:STEP")
        try:
            a, b, step = (float(x) for x in parts)
        except ValueError:
            raise ToolboxError(f"--grid {spec!r}: START, STOP and STEP must be numbers") from None
        if step <= 0 or b < a:
            raise ToolboxError(f"--grid {spec!r}: expected STEP > 0 and STOP >= START")
        decimals = max(len(p.split(".")[1]) if "." in p else 0 for p in parts)
        n = int(np.floor((b - a) / step + 1e-9)) + 1
        return key, [round(a + i * step, decimals) for i in range(n)]
    vals = [_number(v.strip()) for v in values.split(",") if v.strip()]
    if not vals:
        raise ToolboxError(f"--grid {spec!r}: no values")
    return key, vals


def grid_points(grids: list[tuple[str, list]]) -> list[dict]:
    keys = [k for k, _ in grids]
    if len(set(keys)) != len(keys):
        raise ToolboxError(f"--grid: a key is given twice: {keys}")
    return [dict(zip(keys, combo)) for combo in itertools.product(*[v for _, v in grids])]


def point_id(params: dict) -> str:
    text = json.dumps(params, sort_keys=True)
    slug = "_".join(f"{k.split('.')[-1]}={v}" for k, v in sorted(params.items()))
    return f"{slug}_{hashlib.sha1(text.encode()).hexdigest()[:8]}"


def run_point(scenario_path: str, params: dict, out_dir: str, pybullet: bool = True) -> dict:
    """One grid point (runs on a worker). Never raises: errors are part of the record."""
    import warnings

    from toolbox.io.plan_json import read_plan_json
    from toolbox.app.pipeline import plan_and_check, plan_scenario

    pdir = Path(out_dir) / "points" / point_id(params)
    pdir.mkdir(parents=True, exist_ok=True)
    rec = {"id": point_id(params), "params": params, "status": "error", "error": "", "stages_ok": [],
           "stability_costs": [], "plan_time_s": 0.0, "check_passed": None, "postures_passed": 0, "postures": 0}
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            # the sweep's workers are the parallelism: each point plans its motion in one process
            overrides = {"motion.workers": 1, **params}
            if pybullet:  # planned, checked and executed, and planned again if that execution falls
                scenario, plan, paths, check, _ = plan_and_check(scenario_path, pdir, overrides=overrides)
            else:
                scenario, plan, paths = plan_scenario(scenario_path, pdir, overrides=overrides)
        rec["status"] = plan.status
        rec["failure"] = plan.failure
        rec["stages_ok"] = [bool(p.solution.success) for p in plan.postures if p.kind == "stance"]
        rec["stability_costs"] = [float(p.solution.stability_cost) for p in plan.postures if p.kind == "stance"]
        rec["solve_time_s"] = float(sum(p.solution.time_s for p in plan.postures))
        rec["postures"] = len(plan.postures)
        rec["adaptations"] = [f"stage {a['stage']} {a['rule']}" + (" (motion)" if "failed_segment" in a else "")
                              + ("" if a.get("kept", True) else " not kept") for a in getattr(plan, "adaptations", [])]
        rec["stages"] = len(scenario.stages)
        if pybullet and plan.postures:
            rec["check_passed"] = bool(check["passed"])
            rec["postures_passed"] = int(sum(r["passed"] for r in check["postures"]))
            rec["holds_passed"] = all(r["passed"] for r in check["postures"])
            if "dynamics" in check:  # the motion's inertial loads carried (toolbox.check.dynamics)
                rec["dynamics_passed"] = bool(check["dynamics"]["passed"])
            if "execution" in check:  # a planned motion: climbed means executed in PyBullet
                ex = check["execution"]
                rec["executed"] = bool(ex["executed"])
                rec["max_base_deviation_mm"] = 1e3 * float(ex["max_base_deviation_m"])
                rec["final_base_error_mm"] = 1e3 * float(ex["final_base_error_m"])
            if "fall_recovery" in check:  # the first plan fell; this is the second (planner.min_load)
                first = check["fall_recovery"]["first"]
                rec["adaptations"].append(f"fall_min_load after a fall at {first['fell_at_s']:.2f} s in "
                                          f"{first['segment']}")
        mp = getattr(plan, "motion_plan", None)
        if mp is not None:
            rec["motion_segments_planned"] = int(sum(bool(s["success"]) for s in mp["segments"]))
            rec["motion_plan_s"] = float(mp["plan_s"])
            rec["motion_failure"] = mp["failure"]
        read_plan_json(paths["plan.json"])
    except Exception as exc:  # recorded, never fatal to the sweep
        rec["error"] = f"{type(exc).__name__}: {exc}"
        rec["traceback"] = traceback.format_exc(limit=3)
    rec["plan_time_s"] = time.perf_counter() - t0
    # postures_hold: the stances and transitions plan and hold in PyBullet; climbed: besides, the
    # motion between them was planned, its inertial loads carried, and executed in PyBullet (no
    # motion: not climbed)
    rec["postures_hold"] = bool(rec["status"] == "complete" and rec.get("holds_passed") is True)
    rec["climbed"] = bool(rec["postures_hold"] and rec.get("executed") is True and rec.get("dynamics_passed", True))
    (pdir / "result.json").write_text(json.dumps(rec))
    return rec


def collect_results(out_dir) -> list[dict]:
    """Every point's record under DIR/points/, once each, sorted by id."""
    out = []
    for f in sorted(Path(out_dir).glob("points/*/result.json")):
        try:
            out.append(json.loads(f.read_text()))
        except json.JSONDecodeError:
            continue  # a point interrupted while writing: it will be recomputed
    return out


def run_sweep(scenario_path, grids: list[str], out_dir, scheduler: str | None = None, workers: int | None = None,
              pybullet: bool = True, progress=None, client=None, threads: int | None = None) -> list[dict]:
    """Run every grid point not already in DIR on a Dask cluster: the given ``client``, the
    scheduler at ``scheduler`` (tcp://HOST:PORT), or a LocalCluster of ``workers`` processes, each
    with ``threads`` BLAS/OpenMP threads (default ``$CLIMB_THREADS``, else 1; see
    :mod:`toolbox.solve.threads`). Workers of an external scheduler keep the environment they were
    started with (start them with ``OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1``)."""
    import os

    from toolbox.solve.threads import thread_count, thread_environment

    from toolbox.app.scenario import load_scenario

    scenario_path = str(Path(scenario_path).resolve())
    out = Path(out_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    points = grid_points([parse_grid(g) for g in grids])
    for params in points[:1]:  # the keys must exist in the schema: fail before any work
        load_scenario(scenario_path, params)
    done = {r["id"] for r in collect_results(out)}
    todo = [p for p in points if point_id(p) not in done]
    own = None
    if client is None:
        from distributed import Client, LocalCluster

        if scheduler:
            client = own = Client(scheduler)
        else:
            n = workers or max(1, min(len(todo), os.cpu_count() or 1))
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                   env=thread_environment(thread_count(threads)))
            client = own = Client(cluster)
    try:
        if todo:
            from distributed import as_completed

            futures = [client.submit(run_point, scenario_path, p, str(out), pybullet, key=f"point-{point_id(p)}",
                                     retries=3, pure=False) for p in todo]
            for k, fut in enumerate(as_completed(futures), start=1):
                try:
                    rec = fut.result()
                except Exception as exc:  # the task itself failed on every retry
                    rec = {"error": f"{type(exc).__name__}: {exc}"}
                if progress:
                    progress(k, len(todo), rec)
    finally:
        if own is not None:
            cluster = getattr(own, "cluster", None)
            own.close()
            if cluster is not None:
                cluster.close()
    order = {point_id(p): i for i, p in enumerate(points)}
    results = sorted((r for r in collect_results(out) if r["id"] in order), key=lambda r: order[r["id"]])
    write_results(results, out)
    return results


def write_results(results: list[dict], out: Path) -> list[Path]:
    keys = sorted({k for r in results for k in r["params"]})
    cols = keys + ["status", "climbed", "postures_hold", "check_passed", "postures_passed", "postures", "stages_completed",
                   "max_stability_cost", "solve_time_s", "plan_time_s", "motion_segments_planned", "motion_plan_s",
                   "max_base_deviation_mm", "final_base_error_mm", "adaptations", "failure", "error"]
    path = out / "results.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in results:
            costs = r.get("stability_costs") or [np.nan]
            row = [r["params"].get(k) for k in keys] + [
                r["status"], r["climbed"], r.get("postures_hold"), r["check_passed"], r["postures_passed"], r["postures"],
                int(sum(r.get("stages_ok", []))), float(np.nanmax(costs)), r.get("solve_time_s", np.nan),
                r["plan_time_s"], r.get("motion_segments_planned"), r.get("motion_plan_s"),
                r.get("max_base_deviation_mm"), r.get("final_base_error_mm"), "; ".join(r.get("adaptations", [])),
                r.get("failure") or r.get("motion_failure") or "", r.get("error", "")]
            w.writerow(row)
    paths = [path]
    try:
        import pyarrow.csv as pacsv
        import pyarrow.parquet as pq

        pq.write_table(pacsv.read_csv(path), out / "results.parquet")
        paths.append(out / "results.parquet")
    except ImportError:
        pass
    return paths


def plot_sweep(results: list[dict], out_dir, formats=("png", "pdf")) -> list[Path]:
    """Success map (two swept parameters) or success per value (one), and stability cost and
    solve time against the first swept parameter."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from toolbox.plots import STYLE, save

    out = Path(out_dir) / "figures"
    keys = sorted({k for r in results for k in r["params"]})
    paths = []
    if not results:
        return paths
    with plt.rc_context(STYLE):
        x = keys[0]
        xs = sorted({r["params"][x] for r in results})
        fig, ax = plt.subplots(figsize=(5, 3.2))
        if len(keys) >= 2:
            y = keys[1]
            ys = sorted({r["params"][y] for r in results})
            grid = np.full((len(ys), len(xs)), np.nan)
            for r in results:
                grid[ys.index(r["params"][y]), xs.index(r["params"][x])] = 1.0 if r["climbed"] else 0.0
            ax.imshow(grid, origin="lower", cmap="RdYlGn", vmin=0, vmax=1, aspect="auto",
                      extent=[-0.5, len(xs) - 0.5, -0.5, len(ys) - 0.5])
            ax.set_xticks(range(len(xs)), [str(v) for v in xs], rotation=45)
            ax.set_yticks(range(len(ys)), [str(v) for v in ys])
            ax.set_ylabel(y)
        else:
            ok = [next(r["climbed"] for r in results if r["params"][x] == v) for v in xs]
            ax.bar(range(len(xs)), [1] * len(xs), color=["C2" if o else "C3" for o in ok])
            ax.set_xticks(range(len(xs)), [str(v) for v in xs], rotation=45)
            ax.set_yticks([])
        ax.set_xlabel(x)
        ax.set_title("climbed (green: every posture held and the motion executed in PyBullet)")
        paths += save(fig, out / "success_map", formats)
        plt.close(fig)
        fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.2))
        for r in sorted(results, key=lambda r: r["params"][x]):
            label = ", ".join(f"{k}={r['params'][k]}" for k in keys[1:])
            costs = r.get("stability_costs") or [np.nan]
            a.plot(r["params"][x], np.nanmax(costs), "o" if r["climbed"] else "x", color="C2" if r["climbed"] else "C3")
            b.plot(r["params"][x], r.get("solve_time_s", np.nan), "o" if r["climbed"] else "x",
                   color="C2" if r["climbed"] else "C3", label=label if label else None)
        a.set_xlabel(x)
        a.set_ylabel("max stability cost over stances [m]")
        b.set_xlabel(x)
        b.set_ylabel("total solve time [s]")
        fig.suptitle("Sweep: o climbed, x failed")
        paths += save(fig, out / "cost_time", formats)
        plt.close(fig)
    return paths
