"""The stall watch: stop an Ipopt solve that is stuck at an infeasible point."""
from __future__ import annotations

import numpy as np

from toolbox.solve.callback import IterationCallback

__all__ = ["StallWatch"]


class StallWatch(IterationCallback):
    """Ipopt's iteration callback that stops a solve stuck at an infeasible point: an inequality
    row of g violated by more than ``tolerance`` whose value has not changed by more than
    ``still`` over ``window`` iterations (restoration iterations included; the callback runs
    every ``step`` iterations, to keep its cost, about 0.1 ms a call, off the others). A
    collision sphere sunk wholly into a box is such a row: the smoothed distance and its gradient
    vanish there, and Ipopt spends its remaining iterations in restoration phases before it
    reports ``Infeasible_Problem_Detected``. After a stopped solve ``stalled`` holds (row index,
    violation, iterations); :meth:`reset` before each solve. ``lbg``, ``ubg``: the bounds of g."""

    def __init__(self, lbg, ubg, window: int, tolerance: float = 1e-6, still: float = 1e-12, step: int = 5,
                 name: str = "stall_watch"):
        self.step = max(1, min(int(step), int(window)))
        self.calls = -(-int(window) // self.step)  # calls that span the window
        self.tolerance, self.still = float(tolerance), float(still)
        lbg, ubg = np.asarray(lbg, float).ravel(), np.asarray(ubg, float).ravel()
        self.rows = np.flatnonzero(lbg < ubg)  # inequalities only
        self.lower, self.upper = lbg[self.rows], ubg[self.rows]
        self.reset()
        super().__init__(name, {"g": len(lbg)})

    def reset(self) -> None:
        self.ref, self.count, self.stalled = None, None, None

    @property
    def solver_options(self) -> dict:
        """The nlpsol options that install this watch."""
        return {"iteration_callback": self, "iteration_callback_step": self.step}

    def on_iterate(self, values) -> bool:
        g = values["g"][self.rows]
        if self.ref is None:
            self.ref, self.count = g, np.zeros(g.size, int)
            return False
        same = (np.abs(g - self.ref) <= self.still) & ((g < self.lower - self.tolerance) | (g > self.upper + self.tolerance))
        self.count = (self.count + 1) * same
        self.ref = np.where(same, self.ref, g)
        if self.count.size and self.count.max() >= self.calls:
            k = int(np.argmax(self.count))
            self.stalled = (int(self.rows[k]), float(max(self.lower[k] - g[k], g[k] - self.upper[k])),
                            int(self.count[k]) * self.step)
            return True
        return False
