"""Stage NLPs for other planners: the casadi nlp dict with bounds, x0 and parameters; a saved
nlpsol Function (``casadi.Function.load``); C code of the NLP's functions; a JSON with everything
needed to call it. See docs/embedding.md."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

__all__ = ["StageExport", "stage_for_embedding", "export_stage"]


@dataclass
class StageExport:
    nlp: dict            # {"x", "p", "f", "g"} CasADi SX
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray
    p: np.ndarray
    layout: dict         # variables / parameters / constraints: name -> [offset, size]
    name: str

    def solver(self, name: str = "ipopt"):
        from toolbox.solve.registry import solver_options

        plugin, opts = solver_options(name)
        return ca.nlpsol(f"{self.name}_solver", plugin, self.nlp, opts)


def _layout(problem) -> dict:
    out = {"variables": {}, "parameters": {}, "constraints": {}}
    for n, v in problem.variables.items():
        out["variables"][n] = [v.offset, int(v.sym.numel())]
    for n, par in problem.parameters.items():
        out["parameters"][n] = [par.offset, int(par.sym.numel())]
    k = 0
    for n, c in problem.constraints.items():
        out["constraints"][n] = [k, c.size]
        k += c.size
    out["costs"] = list(problem.costs)
    return out


def stage_for_embedding(scenario_path, stage: int, overrides: dict | None = None) -> StageExport:
    """Plan a scenario up to ``stage`` and return that stance's NLP with the bounds, the start
    point the planner used and the parameter values."""
    import warnings

    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import Planner, plan_stages, rebuild_stage
    from toolbox.io.plan_json import plan_to_dict
    from toolbox.app.scenario import ScenarioError, load_scenario

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = load_scenario(scenario_path, overrides)
    if not 0 <= stage < len(sc.stages):
        raise ScenarioError(sc.path, "--stage", f"expected a stage index 0..{len(sc.stages) - 1}, got {stage}")
    kin = SymbolicKinematics(sc.robot.model)
    planner = Planner(sc.robot, kin, sc.environment, sc.options)
    plan = plan_stages(sc.robot, kin, sc.environment, sc.stages[:stage + 1], sc.options, planner=planner)
    if not plan.success:
        from toolbox.errors import ToolboxError

        raise ToolboxError(f"{sc.path}: cannot export stage {stage}: {plan.failure}")
    post = [p for p in plan.postures if p.kind == "stance"][-1]
    rb = rebuild_stage(plan_to_dict(plan, sc.output_dir), post.name, planner.builder)
    built, p, x0 = rb.built, rb.p, rb.x0
    P = built.problem
    return StageExport(P.nlp_dict(), P.lbx, P.ubx, P.lbg, P.ubg, x0, p, _layout(P), f"stage{stage}")


def export_stage(scenario_path, stage: int, out_dir) -> dict:
    """DIR/stage<N>.casadi (the Ipopt nlpsol), DIR/stage<N>_nlp.c/.h (its functions: f, g,
    grad_f, jac_g, hess_l of (x, p)), DIR/stage<N>.json (bounds, x0, p, layout)."""
    ex = stage_for_embedding(scenario_path, stage)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    solver = ex.solver("ipopt")
    paths = {"casadi": out / f"{ex.name}.casadi"}
    solver.save(str(paths["casadi"]))
    x, p, f, g = ex.nlp["x"], ex.nlp["p"], ex.nlp["f"], ex.nlp["g"]
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.numel())
    funcs = [ca.Function(f"{ex.name}_f", [x, p], [f], ["x", "p"], ["f"]),
             ca.Function(f"{ex.name}_g", [x, p], [g], ["x", "p"], ["g"]),
             ca.Function(f"{ex.name}_grad_f", [x, p], [ca.gradient(f, x)], ["x", "p"], ["grad_f"]),
             ca.Function(f"{ex.name}_jac_g", [x, p], [ca.jacobian(g, x)], ["x", "p"], ["jac_g"]),
             ca.Function(f"{ex.name}_hess_l", [x, p, lam_f, lam_g],
                         [ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, g), x)[0])],
                         ["x", "p", "lam_f", "lam_g"], ["hess_l"])]
    cg = ca.CodeGenerator(f"{ex.name}_nlp.c", {"with_header": True})
    for fn in funcs:
        cg.add(fn)
    cg.generate(str(out) + "/")
    paths["c"] = out / f"{ex.name}_nlp.c"
    paths["h"] = out / f"{ex.name}_nlp.h"
    spec = {"stage": stage, "solver": "ipopt", "x0": ex.x0.tolist(), "p": ex.p.tolist(),
            "lbx": _finite(ex.lbx), "ubx": _finite(ex.ubx), "lbg": _finite(ex.lbg), "ubg": _finite(ex.ubg),
            "layout": ex.layout, "casadi": paths["casadi"].name, "c": paths["c"].name,
            "note": "bounds: null = unbounded (+/- inf)"}
    paths["json"] = out / f"{ex.name}.json"
    paths["json"].write_text(json.dumps(spec))
    return paths


def _finite(a) -> list:
    return [None if not np.isfinite(v) else float(v) for v in np.asarray(a, float)]
