"""toolbox.solve.registry: the stall watch stops a solve stuck on a row with no gradient, names the row,
and leaves a solve that converges exactly as it was; solvers of one problem share its derivative
functions and take the same iterates as solvers that generate their own."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from toolbox.nlp.problem import StageProblem
from toolbox.solve.registry import StallWatch, make_solver, solver_derivatives


def _toy(stuck: bool) -> StageProblem:
    """min |x - (3, 1)|^2 with a row that is flat (value 0, gradient 0) around the start x = 0
    when ``stuck``: max(x0 - 5, 0) >= 1 cannot be reached from there by any gradient."""
    P = StageProblem("toy")
    x = P.variable("x", 2, -10.0, 10.0)
    P.add_cost("target", ca.sumsqr(x - ca.DM([3.0, 1.0])))
    P.add_constraint("ring", ca.sumsqr(x), 0.5, np.inf, labels=["r"])
    row = ca.fmax(x[0] - 5.0, 0.0) if stuck else x[0] + x[1]
    P.add_constraint("flat", row, 1.0, np.inf, labels=["x0 beyond 5"])
    return P


def _solve(P, watch=None, S=None):
    S = S or make_solver(P, "ipopt", run_options=watch.solver_options if watch is not None else None)
    res = S(x0=np.zeros(2), p=np.zeros(0), lbx=P.lbx, ubx=P.ubx, lbg=P.lbg, ubg=P.ubg)
    return np.array(res["x"]).ravel(), S.stats()


def test_a_row_without_gradient_is_stopped_and_named():
    P = _toy(stuck=True)
    x_free, stats_free = _solve(P)
    assert not stats_free["success"]  # Ipopt alone also fails, only later (17 iterations)
    watch = StallWatch(P.lbg, P.ubg, window=6, step=2)
    _, stats = _solve(P, watch)
    assert not stats["success"]
    assert watch.stalled is not None
    row, violation, iterations = watch.stalled
    assert P.row_label(row) == "flat[x0 beyond 5]"
    assert violation == pytest.approx(1.0)
    assert iterations == 6
    assert stats["iter_count"] < stats_free["iter_count"]


def test_a_converging_solve_is_left_as_it_was():
    P = _toy(stuck=False)
    x_free, stats_free = _solve(P)
    watch = StallWatch(P.lbg, P.ubg, window=20, step=1)
    x, stats = _solve(P, watch)
    assert stats_free["success"] and stats["success"] and watch.stalled is None
    assert stats["iter_count"] == stats_free["iter_count"]
    assert np.array_equal(x, x_free)
    # a second solve starts its count afresh
    watch.reset()
    assert watch.stalled is None and watch.ref is None


def test_row_label_of_the_assembled_problem():
    P = _toy(stuck=True)
    assert [P.row_label(i) for i in range(2)] == ["ring[r]", "flat[x0 beyond 5]"]
    with pytest.raises(IndexError, match="toy: g has no row 2"):
        P.row_label(2)


def test_solvers_of_one_problem_share_its_derivatives():
    P = _toy(stuck=False)
    first = make_solver(P, "ipopt", {"ipopt.mu_init": 1e-3})
    shared = solver_derivatives(first)
    assert set(shared) == {"grad_f", "jac_g", "hess_lag"}
    given = make_solver(P, "ipopt", derivatives=shared)
    own = make_solver(P, "ipopt")
    # the functions are the ones given (the same objects), not generated again
    for fn, opt in (("nlp_grad_f", "grad_f"), ("nlp_jac_g", "jac_g"), ("nlp_hess_l", "hess_lag")):
        assert hash(given.get_function(fn)) == hash(shared[opt])
        assert hash(own.get_function(fn)) != hash(shared[opt])
    x_given, st_given = _solve(P, S=given)
    x_own, st_own = _solve(P, S=own)
    assert st_given["success"] and st_given["iter_count"] == st_own["iter_count"]
    assert np.array_equal(x_given, x_own)
    # no Hessian with L-BFGS; the parameters' multipliers are not computed, so no nlp_grad either
    assert set(solver_derivatives(make_solver(P, "ipopt-lbfgs"))) == {"grad_f", "jac_g"}
    assert "nlp_grad" not in own.get_function()
    with pytest.raises(ValueError, match="derivatives cannot be given with jit"):
        make_solver(P, "ipopt", jit=True, derivatives=shared)
