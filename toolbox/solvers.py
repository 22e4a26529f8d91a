"""Solver backends, registered by name, and the typed result of a stage solve.

| name | what |
| --- | --- |
| ``ipopt`` | Ipopt (MUMPS) with the exact Hessian of the Lagrangian (default) |
| ``ipopt-lbfgs`` | Ipopt with a limited-memory (L-BFGS) Hessian approximation, as in the paper |
| ``sqpmethod`` | CasADi's SQP method (BFGS Hessian) with OSQP for the QPs |
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import casadi as ca
import numpy as np

from .errors import BackendNotFoundError

__all__ = ["StageSolution", "SOLVERS", "register_solver", "solver_options", "make_solver", "solve_stage"]

_IPOPT_COMMON = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-8,
                 "ipopt.constr_viol_tol": 1e-8, "ipopt.max_iter": 1000, "ipopt.linear_solver": "mumps",
                 "ipopt.honor_original_bounds": "yes"}

SOLVERS: dict[str, Callable[[], tuple[str, dict]]] = {}


def register_solver(name: str, factory: Callable[[], tuple[str, dict]]) -> None:
    """``factory()`` -> (casadi nlpsol plugin, options)."""
    SOLVERS[name] = factory


register_solver("ipopt", lambda: ("ipopt", {**_IPOPT_COMMON, "ipopt.hessian_approximation": "exact"}))
register_solver("ipopt-lbfgs", lambda: ("ipopt", {**_IPOPT_COMMON, "ipopt.hessian_approximation": "limited-memory",
                                                  "ipopt.limited_memory_max_history": 50, "ipopt.tol": 1e-6,
                                                  "ipopt.constr_viol_tol": 1e-8, "ipopt.max_iter": 3000}))
register_solver("sqpmethod", lambda: ("sqpmethod", {
    "qpsol": "osqp", "hessian_approximation": "limited-memory", "max_iter": 300, "print_time": False,
    "print_header": False, "print_iteration": False, "print_status": False, "error_on_fail": False,
    "qpsol_options": {"osqp": {"verbose": False, "eps_abs": 1e-10, "eps_rel": 1e-10, "max_iter": 10000,
                               "polish": True}, "error_on_fail": False}}))


def solver_options(name: str) -> tuple[str, dict]:
    if name not in SOLVERS:
        raise BackendNotFoundError(name, list(SOLVERS), "the solver backends")
    return SOLVERS[name]()


def make_solver(problem, name: str = "ipopt", extra: dict | None = None) -> ca.Function:
    plugin, opts = solver_options(name)
    opts = {**opts, **(extra or {})}
    return ca.nlpsol(f"{problem.name}_{name.replace('-', '_')}", plugin, problem.nlp_dict(), opts)


@dataclass
class StageSolution:
    """The result of one stage solve. ``success`` only if the solver says so and the worst
    constraint violation is below ``tolerance``."""

    name: str
    solver: str
    status: str
    success: bool
    x: np.ndarray
    q: np.ndarray
    forces: np.ndarray                 # (n_points, 3) [N], world frame
    force_points: list                 # [(site, frame)]
    iterations: int
    time_s: float
    cost: float
    term_costs: dict = field(default_factory=dict)
    violations: dict = field(default_factory=dict)
    max_violation: float = 0.0
    worst: list = field(default_factory=list)  # [(constraint, violation)] worst first
    parameters: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    @property
    def stability_cost(self) -> float:
        """The paper's stability cost ||sum P_offset|| [m]."""
        return float(np.sqrt(max(self.term_costs.get("stability", 0.0), 0.0)))


def solve_stage(built, p: np.ndarray, x0: np.ndarray, solver: str = "ipopt", name: str = "stage",
                tolerance: float = 1e-6, extra: dict | None = None) -> StageSolution:
    """Solve a built stage (cached solver per backend and options) from ``x0`` with parameters ``p``."""
    key = f"solver:{solver}" + (f":{sorted(extra.items())}" if extra else "")
    if key not in built.functions:
        built.functions[key] = make_solver(built.problem, solver, extra)
    if "terms" not in built.functions:
        built.functions["terms"] = built.problem.term_function()
    S = built.functions[key]
    P = built.problem
    t0 = time.perf_counter()
    res = S(x0=x0, p=p, lbx=P.lbx, ubx=P.ubx, lbg=P.lbg, ubg=P.ubg)
    elapsed = time.perf_counter() - t0
    stats = S.stats()
    x = np.array(res["x"]).ravel()
    costs, viol, rows = P.evaluate(x, p, built.functions["terms"])
    max_v = max(viol.values(), default=0.0)
    ok = bool(stats.get("success", False)) and max_v <= tolerance
    # the violated constraints; for a failed solve the most violated ones even below tolerance
    worst = sorted(((rows.get(k, k), v) for k, v in viol.items() if v > (tolerance if ok else 0.0)),
                   key=lambda kv: -kv[1])
    parts = P.unpack(x)
    return StageSolution(
        name=name, solver=solver, status=str(stats.get("return_status", "unknown")), success=ok, x=x,
        q=parts["q"], forces=parts["f"].reshape(-1, 3) * built.force_scale, force_points=list(built.force_points),
        iterations=int(stats.get("iter_count", -1)), time_s=elapsed, cost=float(res["f"]),
        term_costs=costs, violations=viol, max_violation=max_v, worst=worst[:5], parameters=np.asarray(p))
