"""JIT-compiled NLP functions are cached on disk under cache_dir() (never the working directory),
keyed by the graph: a second solver loads the same library, another graph gets another one, and
a damaged library is rebuilt. The compiled solver gives the same iterates as the interpreted one."""
from __future__ import annotations

import gc
import os
import shutil

import casadi as ca
import numpy as np
import pytest

from toolbox.nlp.problem import StageProblem
from toolbox.solve.registry import jit_key, jit_library, make_solver

pytestmark = pytest.mark.skipif(shutil.which(os.environ.get("CC", "gcc")) is None, reason="no C compiler")


def _problem(a: float) -> StageProblem:
    P = StageProblem("tiny")
    x = P.variable("x", 2, -5.0, 5.0)
    c = P.parameter("c", 1)
    P.add_cost("rosen", (1 - x[0]) ** 2 + a * (x[1] - x[0] ** 2) ** 2)
    P.add_constraint("disc", ca.sumsqr(x) - c, -np.inf, 0.0)
    return P


def _solve(S, P, p):
    r = S(x0=[-1.0, 1.5], p=p, lbx=P.lbx, ubx=P.ubx, lbg=P.lbg, ubg=P.ubg)
    return np.array(r["x"]).ravel(), S.stats()["iter_count"]


def test_jit_library_is_cached_by_graph(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.setenv("CLIMB_CACHE", str(cache))
    monkeypatch.chdir(work)
    P = _problem(100.0)
    lib = jit_library(P)
    assert lib.parent == cache / "jit" and lib.name == f"nlp_{jit_key(P, *_plugin())}.so" and lib.is_file()
    assert list(work.iterdir()) == []  # nothing written to the working directory
    assert sorted(p.name for p in (cache / "jit").iterdir()) == [lib.name]  # no temporary left behind
    stamp = lib.stat().st_mtime_ns
    x_jit, it_jit = _solve(make_solver(P, jit=True), P, [2.0])
    assert lib.stat().st_mtime_ns == stamp  # loaded, not rebuilt
    x_sx, it_sx = _solve(make_solver(P), P, [2.0])
    assert it_jit == it_sx and np.max(np.abs(x_jit - x_sx)) < 1e-12
    # another graph, another library
    other = jit_library(_problem(50.0))
    assert other != lib and other.is_file()
    # a damaged library is rebuilt, never used
    lib.write_bytes(b"not a library")
    x_again, _ = _solve(make_solver(P, jit=True), P, [2.0])
    assert np.max(np.abs(x_again - x_sx)) < 1e-12 and lib.stat().st_size > 1000


def _plugin():
    from toolbox.solve.registry import solver_options

    return solver_options("ipopt")


def test_a_compiled_function_is_cached_by_graph(tmp_path, monkeypatch):
    """compiled_function: the same outputs and sparsity as the SX function it compiles, one library
    per graph under cache_dir("jit"), loaded (not rebuilt) by a later call, rebuilt when damaged."""
    from toolbox.solve.registry import compiled_function

    cache, work = tmp_path / "cache", tmp_path / "work"
    work.mkdir()
    monkeypatch.setenv("CLIMB_CACHE", str(cache))
    monkeypatch.chdir(work)
    z, p = ca.SX.sym("z", 3), ca.SX.sym("p", 2)
    g = ca.vertcat(ca.sin(z[0]) * p[0], z[1] * z[2] + p[1], z[2] ** 3)
    fn = ca.Function("knot_jac", [z, p], [g, ca.jacobian(g, z)])
    jit = compiled_function(fn)
    assert jit.class_name() == "External" and list(work.iterdir()) == []
    libs = sorted((cache / "jit").iterdir())
    assert [lib.suffix for lib in libs] == [".so"] and libs[0].name.startswith("fn_")
    zv, pv = [0.3, -1.2, 0.7], [2.0, 0.5]
    for a, b in zip(jit(zv, pv), fn(zv, pv)):
        assert a.sparsity() == b.sparsity()
        np.testing.assert_allclose(np.array(a), np.array(b), rtol=0, atol=1e-14)
    assert jit.sparsity_out(1) == fn.sparsity_out(1)  # the Jacobian keeps its structural zeros
    stamp = libs[0].stat().st_mtime_ns
    compiled_function(fn)
    assert libs[0].stat().st_mtime_ns == stamp and sorted((cache / "jit").iterdir()) == libs
    other = ca.Function("knot_jac", [z, p], [2 * g, ca.jacobian(g, z)])
    compiled_function(other)
    assert len(list((cache / "jit").iterdir())) == 2
    del jit  # unloaded before the file is damaged (a loaded library is never written over)
    gc.collect()
    libs[0].unlink()
    libs[0].write_bytes(b"not a library")
    again = compiled_function(fn)
    np.testing.assert_allclose(np.array(again(zv, pv)[0]), np.array(fn(zv, pv)[0]), atol=1e-14)
    assert libs[0].stat().st_size > 1000  # rebuilt
