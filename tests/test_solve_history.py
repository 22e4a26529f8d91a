"""toolbox.solve.history: the iterates of a solve, recorded through the iteration callback."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from test_solvers import _toy
from toolbox.solve.history import solve_with_history
from toolbox.solve.registry import make_solver


def test_the_history_ends_at_the_solution_and_has_one_iterate_per_iteration():
    P = _toy(stuck=False)
    xs, stats = solve_with_history(SimpleNamespace(problem=P), np.zeros(0), np.zeros(2))
    assert stats["success"] and len(xs) == stats["iter_count"] + 1  # the start point, then each iteration
    assert np.allclose(xs[0], 0.0)
    S = make_solver(P, "ipopt")
    x = np.array(S(x0=np.zeros(2), p=np.zeros(0), lbx=P.lbx, ubx=P.ubx, lbg=P.lbg, ubg=P.ubg)["x"]).ravel()
    assert np.array_equal(xs[-1], x)
