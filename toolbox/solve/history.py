"""Per-iteration history of a stage solve (for convergence figures): the iterate x after every
Ipopt iteration, through CasADi's iteration callback."""
from __future__ import annotations

import casadi as ca
import numpy as np

from toolbox.solve.callback import IterationCallback

__all__ = ["IterationRecorder", "solve_with_history"]


class IterationRecorder(IterationCallback):
    """Keeps the iterate x of every iteration (``xs``)."""

    def __init__(self, name: str, nx: int):
        self.xs: list[np.ndarray] = []
        super().__init__(name, {"x": nx})

    def on_iterate(self, values) -> bool:
        self.xs.append(values["x"].copy())
        return False


def solve_with_history(built, p, x0, solver: str = "ipopt") -> tuple[list[np.ndarray], dict]:
    """Solve a built stage once more with an iteration callback; returns (iterates, stats)."""
    from toolbox.solve.registry import solver_options

    plugin, opts = solver_options(solver)
    P = built.problem
    rec = IterationRecorder(f"rec_{solver.replace('-', '_')}", P.nx)
    S = ca.nlpsol("history", plugin, P.nlp_dict(), {**opts, "iteration_callback": rec})
    S(x0=x0, p=p, lbx=P.lbx, ubx=P.ubx, lbg=P.lbg, ubg=P.ubg)
    return rec.xs, S.stats()
