"""Side-by-side baselines: ``scipy.optimize.minimize(method="SLSQP")`` on a posture's own stage NLP.

The same problem as the toolbox solves (the posture's rebuilt NLP: same variables, costs, every
constraint row including the collision rows, variable bounds and parameters) from the same start
point (rebuild_stage's x0), judged by the same feasibility measure (the largest violation over
every row and bound of the problem, <= 1e-6). Two forms:

- ``exact``: the objective's gradient and the constraint Jacobians from CasADi (the derivatives
  the toolbox's Ipopt gets);
- ``fd``: the same objective and constraint values, derivatives by scipy's finite differences
  (the way one writes it without an AD tool).

Building the CasADi functions and importing scipy happen in the constructor (module import),
outside the timed :meth:`SlsqpStage.solve`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.optimize import minimize  # imported here, never inside a timed call

__all__ = ["SlsqpStage", "SlsqpResult", "FEASIBILITY_TOL"]

#: A solve counts as solved when the solver reports success and no row or bound is violated by more.
FEASIBILITY_TOL = 1e-6


@dataclass
class SlsqpResult:
    """One SLSQP solve: wall time [s] of the ``minimize`` call, its iterations, objective, the
    largest violation over every row and bound, and ``success`` (scipy's flag and feasible)."""

    time_s: float
    iterations: int
    cost: float
    max_violation: float
    success: bool
    message: str
    x: np.ndarray


class SlsqpStage:
    """SLSQP on a built stage NLP with parameters ``p``; ``gradients``: "exact" or "fd"."""

    def __init__(self, built, p: np.ndarray, gradients: str = "exact"):
        if gradients not in ("exact", "fd"):
            from toolbox.errors import ToolboxError

            raise ToolboxError(f"SLSQP baseline: gradients must be 'exact' or 'fd', got {gradients!r}")
        self.built, self.p, self.gradients = built, np.asarray(p, float), gradients
        P = built.problem
        x, par, f, g = P.x, P.p, P.f, P.g
        self.f_fn = ca.Function("f", [x, par], [f])
        self.g_fn = ca.Function("g", [x, par], [g])
        self.df_fn = ca.Function("df", [x, par], [ca.gradient(f, x)])
        self.dg_fn = ca.Function("dg", [x, par], [ca.jacobian(g, x)])
        lbg, ubg = P.lbg, P.ubg
        self.eq = np.nonzero(lbg == ubg)[0]
        self.lo = np.nonzero((lbg != ubg) & np.isfinite(lbg))[0]
        self.hi = np.nonzero((lbg != ubg) & np.isfinite(ubg))[0]
        self.lbg, self.ubg = lbg, ubg
        self.bounds = [(None if not np.isfinite(a) else a, None if not np.isfinite(b) else b)
                       for a, b in zip(P.lbx, P.ubx)]
        self._terms = P.term_function()

    # values and derivatives (numpy)
    def _f(self, x):
        return float(self.f_fn(x, self.p))

    def _df(self, x):
        return np.array(self.df_fn(x, self.p)).ravel()

    def _g(self, x):
        return np.array(self.g_fn(x, self.p)).ravel()

    def _dg(self, x):
        return np.array(ca.densify(self.dg_fn(x, self.p)))

    def constraints(self) -> list[dict]:
        eq, lo, hi = self.eq, self.lo, self.hi
        cons = [{"type": "eq", "fun": lambda x: self._g(x)[eq] - self.lbg[eq]},
                {"type": "ineq", "fun": lambda x: np.concatenate([self._g(x)[lo] - self.lbg[lo],
                                                                   self.ubg[hi] - self._g(x)[hi]])}]
        if self.gradients == "exact":
            cons[0]["jac"] = lambda x: self._dg(x)[eq]
            cons[1]["jac"] = lambda x: np.vstack([self._dg(x)[lo], -self._dg(x)[hi]])
        return cons

    def solve(self, x0: np.ndarray, ftol: float = 1e-10, maxiter: int = 1000) -> SlsqpResult:
        """SLSQP from ``x0``; only the ``minimize`` call is timed."""
        cons = self.constraints()
        jac = self._df if self.gradients == "exact" else None
        t0 = time.perf_counter()
        res = minimize(self._f, np.asarray(x0, float), jac=jac, method="SLSQP", bounds=self.bounds, constraints=cons,
                       options={"ftol": ftol, "maxiter": maxiter})
        elapsed = time.perf_counter() - t0
        _, viol, _ = self.built.problem.evaluate(res.x, self.p, self._terms)
        max_v = float(max(viol.values(), default=0.0))
        return SlsqpResult(elapsed, int(res.nit), float(res.fun), max_v, bool(res.success) and max_v <= FEASIBILITY_TOL,
                           str(res.message), np.asarray(res.x))
