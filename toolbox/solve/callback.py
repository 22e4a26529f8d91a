"""The base of CasADi iteration callbacks (nlpsol's ``iteration_callback``): the boilerplate of a
``casadi.Callback`` whose inputs are the solver's outputs at the current iterate, of which a
subclass reads the ones it names and leaves the others empty (casadi then passes nothing for
them)."""
from __future__ import annotations

import time

import casadi as ca
import numpy as np

__all__ = ["IterationCallback", "DeadlineWatch"]


class IterationCallback(ca.Callback):
    """Subclasses give ``reads`` ({nlpsol output name: size}, e.g. {"g": ng}) and implement
    :meth:`on_iterate`, which receives those values as flat arrays and returns True to stop the
    solve (casadi's Ipopt interface stops on a non-zero return)."""

    def __init__(self, name: str, reads: dict[str, int]):
        ca.Callback.__init__(self)
        self.reads = dict(reads)
        self._index = {n: ca.nlpsol_out().index(n) for n in self.reads}
        self.construct(name, {})

    def on_iterate(self, values: dict[str, np.ndarray]) -> bool:
        raise NotImplementedError

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        name = ca.nlpsol_out(i)
        return ca.Sparsity.dense(self.reads[name]) if name in self.reads else ca.Sparsity(0, 0)

    def eval(self, arg):
        return [1 if self.on_iterate({n: arg[i].full().ravel() for n, i in self._index.items()}) else 0]


class DeadlineWatch(IterationCallback):
    """Stops a solve once ``time.perf_counter()`` passes ``deadline`` (set before each solve; inf:
    never). One solver serves every solve of a cached problem, each with its own deadline: Ipopt's
    ``max_wall_time`` is fixed when the solver is made, so a solve started late in a time budget
    would run the whole budget again.

    With ``ng`` (the size of g) and ``window`` > 0 it also stops a solve that makes no progress:
    the largest violation of g's bounds, at its best so far, not ``gain`` times lower than it was
    ``window`` iterations before while still above ``level``. After such a stop ``stalled`` holds
    (iterations, best violation, best violation ``window`` iterations before); :meth:`arm` before
    each solve, with g's bounds."""

    def __init__(self, name: str = "deadline_watch", ng: int = 0, window: int = 0, level: float = 1e-3,
                 gain: float = 10.0):
        self.deadline = float("inf")
        self.stopped = False
        self.window, self.level, self.gain = int(window), float(level), float(gain)
        self.lower = self.upper = None
        self.best: list[float] = []
        self.stalled = None
        super().__init__(name, {"g": int(ng)} if ng and window > 0 else {})

    @property
    def solver_options(self) -> dict:
        return {"iteration_callback": self, "iteration_callback_step": 1}

    def arm(self, deadline: float, lbg=None, ubg=None) -> None:
        self.deadline, self.stopped = float(deadline), False
        self.best, self.stalled = [], None
        if lbg is not None:
            self.lower, self.upper = np.asarray(lbg, float).ravel(), np.asarray(ubg, float).ravel()

    def on_iterate(self, values) -> bool:
        if time.perf_counter() >= self.deadline:
            self.stopped = True
        elif "g" in values and self.lower is not None:
            g = values["g"]
            v = float(max(np.max(self.lower - g, initial=0.0), np.max(g - self.upper, initial=0.0)))
            self.best.append(min(v, self.best[-1]) if self.best else v)
            k = len(self.best) - 1
            if k >= self.window and self.best[k] > self.level and self.best[k - self.window] < self.gain * self.best[k]:
                self.stalled = (k, self.best[k], self.best[k - self.window])
                self.stopped = True
        return self.stopped
