"""Per-iteration history of a stage solve (for convergence figures): the iterate x after every
Ipopt iteration, through CasADi's iteration callback."""
from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["IterationRecorder", "solve_with_history"]


class IterationRecorder(ca.Callback):
    def __init__(self, name: str, nx: int, ng: int, np_: int):
        ca.Callback.__init__(self)
        self.nx, self.ng, self.np_ = nx, ng, np_
        self.xs: list[np.ndarray] = []
        self.construct(name, {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = ca.nlpsol_out(i)
        if n in ("f",):
            return ca.Sparsity.scalar()
        if n in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if n in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        if n == "lam_p":
            return ca.Sparsity.dense(self.np_)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        self.xs.append(np.array(arg[0]).ravel())
        return [0]


def solve_with_history(built, p, x0, solver: str = "ipopt") -> tuple[list[np.ndarray], dict]:
    """Solve a built stage once more with an iteration callback; returns (iterates, stats)."""
    from .solvers import solver_options

    plugin, opts = solver_options(solver)
    P = built.problem
    rec = IterationRecorder(f"rec_{solver.replace('-', '_')}", P.nx, P.g.numel(), P.np)
    S = ca.nlpsol("history", plugin, P.nlp_dict(), {**opts, "iteration_callback": rec})
    S(x0=x0, p=p, lbx=P.lbx, ubx=P.ubx, lbg=P.lbg, ubg=P.ubg)
    return rec.xs, S.stats()
