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


def test_the_segment_watch_stops_a_solve_whose_violation_does_not_fall():
    """DeadlineWatch's progress rule (motion.stall_window): the stuck toy's violation stays at 1.0,
    so the solve stops after ``window`` iterations and says so; the converging toy's solve is left
    exactly as it was; a violation that keeps falling 10x per window, or stays below the level, is
    never stopped."""
    from toolbox.solve.callback import DeadlineWatch

    P = _toy(stuck=True)
    watch = DeadlineWatch("toy_watch", ng=len(P.lbg), window=4)
    watch.arm(float("inf"), P.lbg, P.ubg)
    _, stats = _solve(P, watch)
    _, stats_free = _solve(P)
    assert watch.stalled is not None and not stats["success"]
    k, best, before = watch.stalled
    assert k == 4 and best == pytest.approx(1.0) and before == pytest.approx(1.0)
    assert stats["iter_count"] < stats_free["iter_count"]

    P = _toy(stuck=False)
    watch = DeadlineWatch("toy_watch2", ng=len(P.lbg), window=3)
    watch.arm(float("inf"), P.lbg, P.ubg)
    x, stats = _solve(P, watch)
    x_free, stats_free = _solve(P)
    assert stats["success"] and watch.stalled is None and np.array_equal(x, x_free)

    # the rule itself, on given values of g (one row, 0 <= g): over 10x lower every 3 iterations runs on;
    # falling 4x in 3 iterations above 1e-3 stops; flat below 1e-3 runs on
    def run(values, window=3):
        w = DeadlineWatch("toy_watch3", ng=1, window=window)
        w.arm(float("inf"), [0.0], [np.inf])
        return next((i for i, v in enumerate(values) if w.on_iterate({"g": np.array([-v])})), None), w

    assert run([10.0 ** (-i / 2.5) for i in range(30)])[0] is None
    stop, w = run([1.0, 0.5, 0.2, 0.1] + [0.05] * 10)
    assert stop == 5 and w.stalled == (5, 0.05, 0.2)  # 0.2 three iterations before: 4x, not 10x
    assert run([1.0, 0.1, 0.01] + [5e-4] * 20)[0] is None
    assert DeadlineWatch("toy_watch4").reads == {}  # without ng and window: the deadline only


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
