"""Solver backends, registered by name, and the typed result of a stage solve.

| name | what |
| --- | --- |
| ``ipopt`` | Ipopt (MUMPS) with the exact Hessian of the Lagrangian (default) |
| ``ipopt-lbfgs`` | Ipopt with a limited-memory (L-BFGS) Hessian approximation, as in the paper |
| ``sqpmethod`` | CasADi's SQP method (BFGS Hessian) with OSQP for the QPs |

With ``jit=True`` the NLP's functions (objective, constraints and their derivatives, as the
solver asks for them) are generated as C, compiled once into a shared library under
``cache_dir("jit")`` (``$CLIMB_CACHE`` to move it; never the working directory) and loaded from
there by every later process: the file name is a hash of the serialised NLP graph, the solver's
options, the compiler flags and the CasADi version, so a graph that changed (new code, another
structure) gets a new library and a stale one is never used.
"""
from __future__ import annotations

import hashlib
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import casadi as ca
import numpy as np

from toolbox.errors import BackendNotFoundError, ToolboxError
from toolbox.solve.stall_watch import StallWatch

__all__ = ["StageSolution", "SOLVERS", "register_solver", "solver_options", "make_solver", "solver_derivatives",
           "solve_stage", "JitError", "JIT_FLAGS", "jit_library", "jit_key", "compiled_function", "StallWatch"]

#: Compiler flags of the JIT libraries (-O1: 14 ms vs 17 ms with -O0 on stage 0, compile 14 s vs 2.5 s).
JIT_FLAGS = ("-O1",)

#: ``mumps_mem_percent`` 100 (Ipopt's default 1000): MUMPS's working space is twice its estimate
#: instead of 11 times. The larger allocation is touched page by page at every factorisation: on
#: the default climb's first stance pair 0.6 s of system time in a 4.9 s segment solve, 13 % of
#: that pair's motion; the iterates are the same (Ipopt enlarges the space if MUMPS asks for more).
_IPOPT_COMMON = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-8,
                 "ipopt.constr_viol_tol": 1e-8, "ipopt.max_iter": 1000, "ipopt.linear_solver": "mumps",
                 "ipopt.honor_original_bounds": "yes", "ipopt.mumps_mem_percent": 100}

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


class JitError(ToolboxError):
    """The JIT library could not be built (``path``: the file; ``reason``: the compiler's message)."""

    def __init__(self, path, reason: str):
        self.path, self.reason = Path(path), reason
        super().__init__(f"JIT library {self.path}: {reason}")


def jit_key(problem, plugin: str, opts: dict, flags=JIT_FLAGS) -> str:
    """The cache key of a problem's compiled library: a SHA-256 of the serialised NLP graph
    (x, p -> f, g), the solver plugin and options, the compiler flags and the CasADi version."""
    nlp = ca.Function("nlp", [problem.x, problem.p], [problem.f, problem.g], ["x", "p"], ["f", "g"])
    h = hashlib.sha256(nlp.serialize().encode())
    h.update(repr((plugin, sorted((k, repr(v)) for k, v in opts.items()), tuple(flags), ca.__version__)).encode())
    return h.hexdigest()[:24]


def _compile(lib: Path, generate: Callable[[str], None], what: str, flags=JIT_FLAGS) -> Path:
    """Build the shared library ``lib`` on a cache miss: ``generate(c_file)`` writes the C source in
    a temporary folder beside it, ``$CC`` (or ``gcc``) compiles it with ``flags``, and the library
    is moved into place atomically (two processes building the same key both end with a whole
    file). ``what``: the option that turns this JIT off, for the error message."""
    import subprocess
    import tempfile

    from toolbox.solve.cache import in_directory

    if lib.is_file():
        return lib
    compiler = os.environ.get("CC", "gcc")
    stem = lib.stem
    with tempfile.TemporaryDirectory(dir=lib.parent) as tmp, in_directory(Path(tmp)):
        generate(f"{stem}.c")
        cmd = [compiler, "-shared", "-fPIC", *flags, f"{stem}.c", "-o", f"{stem}.so", "-lm"]
        try:
            run = subprocess.run(cmd, capture_output=True, text=True)
        except OSError as exc:
            raise JitError(lib, f"compiler '{compiler}' not found ({exc}); set CC or turn {what} off") from None
        if run.returncode != 0:
            raise JitError(lib, f"{' '.join(cmd)} failed: {run.stderr.strip()[:400]}")
        os.replace(f"{stem}.so", lib)
    return lib


def jit_library(problem, name: str = "ipopt", extra: dict | None = None, flags=JIT_FLAGS) -> Path:
    """The compiled library of the solver's NLP functions, built on a cache miss (generated C,
    compiled by ``$CC`` or ``gcc``, moved into place atomically)."""
    from toolbox.solve.cache import cache_dir

    plugin, opts = solver_options(name)
    opts = {**opts, **(extra or {})}
    lib = cache_dir("jit") / f"nlp_{jit_key(problem, plugin, opts, flags)}.so"

    def generate(c_file):
        ca.nlpsol(f"{problem.name}_{name.replace('-', '_')}", plugin, problem.nlp_dict(), opts).generate_dependencies(c_file)
    return _compile(lib, generate, "planner.jit", flags)


def compiled_function(fn: ca.Function, what: str = "motion.jit") -> ca.Function:
    """``fn`` (an SX Function) as generated C, compiled once into ``cache_dir("jit")/fn_<hash>.so``
    (hash of the serialised function, the compiler flags and the CasADi version) and loaded from
    there: the same inputs, outputs and sparsity, evaluated by compiled code instead of CasADi's
    virtual machine. ``what``: the option named when the compiler fails."""
    from toolbox.solve.cache import cache_dir

    h = hashlib.sha256(fn.serialize().encode())
    h.update(repr((fn.name(), tuple(JIT_FLAGS), ca.__version__)).encode())
    lib = cache_dir("jit") / f"fn_{h.hexdigest()[:24]}.so"

    def generate(c_file):
        cg = ca.CodeGenerator(c_file, {"with_header": False})
        cg.add(fn)
        cg.generate()
    return _load_or_rebuild(lambda: _compile(lib, generate, what), lambda path: ca.external(fn.name(), path))


def _load_or_rebuild(build: Callable[[], Path], load: Callable[[str], ca.Function]) -> ca.Function:
    """``load`` the library ``build()`` returns (built on a cache miss); a library that fails to
    load (a damaged file) is deleted, built again and loaded."""
    lib = build()
    try:
        return load(str(lib))
    except RuntimeError:
        lib.unlink(missing_ok=True)
        return load(str(build()))


#: Options of every nlpsol that change no iterate and are not part of the JIT key: nothing reads the
#: multipliers of the parameters, so the Lagrangian's gradient in (x, p) (``nlp_grad``, about 0.27 s
#: to generate and 4 MB for a stance of the default climb) is not generated.
_RUN_COMMON = {"calc_lam_p": False, "no_nlp_grad": True}

#: The derivative functions an nlpsol generates (its ``get_function`` names) and the nlpsol
#: options that take them.
_DERIVATIVES = {"nlp_grad_f": "grad_f", "nlp_jac_g": "jac_g", "nlp_hess_l": "hess_lag"}


def solver_derivatives(solver: ca.Function) -> dict:
    """The derivative functions ``solver`` (an nlpsol) generated for its NLP, as nlpsol options
    (``grad_f``, ``jac_g`` and, with an exact Hessian, ``hess_lag``): another nlpsol of the same NLP
    given them generates none (:func:`make_solver`'s ``derivatives``) and takes the same iterates."""
    have = set(solver.get_function())
    return {opt: solver.get_function(fn) for fn, opt in _DERIVATIVES.items() if fn in have}


def _shared_derivatives(name: str, extra: dict | None) -> tuple[str, ...]:
    """The derivative functions (nlpsol options) the solvers of one problem share for backend
    ``name``: Ipopt's, the Hessian only with the exact Hessian (other plugins generate their own)."""
    plugin, opts = solver_options(name)
    if plugin != "ipopt":
        return ()
    exact = {**opts, **(extra or {})}.get("ipopt.hessian_approximation", "exact") == "exact"
    return ("grad_f", "jac_g", "hess_lag") if exact else ("grad_f", "jac_g")


def make_solver(problem, name: str = "ipopt", extra: dict | None = None, jit: bool = False,
                run_options: dict | None = None, derivatives: dict | None = None) -> ca.Function:
    """The casadi nlpsol of a problem for backend ``name`` (extra options merged); with ``jit``
    its functions come from the compiled library of :func:`jit_library` (built if missing; a
    library that fails to load is rebuilt); ``run_options``: options that live in this process
    only and are not part of the JIT key (a :class:`StallWatch`'s ``solver_options``);
    ``derivatives``: the derivative functions of another nlpsol of the same problem
    (:func:`solver_derivatives`; not with ``jit``), used instead of generating them again: the
    solvers of one stance's attempts (other Ipopt options) then share one Hessian, which takes 1 s
    and 60 MB to generate for a stance of the default climb."""
    plugin, opts = solver_options(name)
    opts = {**opts, **(extra or {})}
    run_opts = {**opts, **_RUN_COMMON, **(run_options or {})}
    label = f"{problem.name}_{name.replace('-', '_')}"
    if not jit:
        return ca.nlpsol(label, plugin, problem.nlp_dict(), {**run_opts, **(derivatives or {})})
    if derivatives:
        raise ValueError("make_solver: derivatives cannot be given with jit (the compiled library has its own)")
    return _load_or_rebuild(lambda: jit_library(problem, name, extra),
                            lambda path: ca.nlpsol(label, plugin, path, run_opts))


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
    # the look-ahead knot of a stance with ``structure.unload``: {"sites": unloaded sites, "q",
    # "forces" (n, 3) [N], "force_points"}; None without one
    unload: dict | None = None

    @property
    def stability_cost(self) -> float:
        """The paper's stability cost ||sum P_offset|| [m]."""
        return float(np.sqrt(max(self.term_costs.get("stability", 0.0), 0.0)))


def solve_stage(built, p: np.ndarray, x0: np.ndarray, solver: str = "ipopt", name: str = "stage",
                tolerance: float = 1e-6, extra: dict | None = None, jit: bool = False,
                stall: int = 0) -> StageSolution:
    """Solve a built stage (cached solver per backend, options, ``jit`` and ``stall``) from ``x0``
    with parameters ``p``. ``stall`` > 0 (Ipopt only): stop the solve once an inequality row has
    stayed violated and unchanged for that many iterations (:class:`StallWatch`); the status then
    names the row."""
    stall = stall if solver.startswith("ipopt") else 0
    key = (f"solver:{solver}" + (f":{sorted(extra.items())}" if extra else "") + (":jit" if jit else "")
           + (f":stall{stall}" if stall else ""))
    if key not in built.functions:
        P = built.problem
        watch = StallWatch(P.lbg, P.ubg, stall, tolerance, name=f"{P.name}_stall_watch") if stall else None
        # the stance's derivative functions, generated by its first solver and shared by the others
        # (not with JIT: each compiled library carries its own)
        needs = _shared_derivatives(solver, extra) if not jit else ()
        shared = built.functions.setdefault("derivatives", {})
        S = make_solver(built.problem, solver, extra, jit,
                        run_options=watch.solver_options if watch is not None else None,
                        derivatives={k: shared[k] for k in needs if k in shared} or None)
        if needs:
            for k, v in solver_derivatives(S).items():
                shared.setdefault(k, v)
        built.functions[key] = S
        built.functions[key + ":watch"] = watch  # the callback must outlive the solver
    if "terms" not in built.functions:
        built.functions["terms"] = built.problem.term_function()
    S = built.functions[key]
    watch = built.functions[key + ":watch"]
    if watch is not None:
        watch.reset()
    P = built.problem
    t0 = time.perf_counter()
    res = S(x0=x0, p=p, lbx=P.lbx, ubx=P.ubx, lbg=P.lbg, ubg=P.ubg)
    elapsed = time.perf_counter() - t0
    stats = S.stats()
    x = np.array(res["x"]).ravel()
    costs, viol, rows = P.evaluate(x, p, built.functions["terms"])
    max_v = max(viol.values(), default=0.0)
    ok = bool(stats.get("success", False)) and max_v <= tolerance
    status = str(stats.get("return_status", "unknown"))
    if watch is not None and watch.stalled is not None:
        row, v, n = watch.stalled
        status = f"stalled: {P.row_label(row)} violated by {v:.2g} and unchanged for {n} iterations"
        ok = False
    # the violated constraints; for a failed solve the most violated ones even below tolerance
    worst = sorted(((rows.get(k, k), v) for k, v in viol.items() if v > (tolerance if ok else 0.0)),
                   key=lambda kv: -kv[1])
    parts = P.unpack(x)
    return StageSolution(
        name=name, solver=solver, status=status, success=ok, x=x,
        q=parts["q"], forces=parts["f"].reshape(-1, 3) * built.force_scale, force_points=list(built.force_points),
        iterations=int(stats.get("iter_count", -1)), time_s=elapsed, cost=float(res["f"]),
        term_costs=costs, violations=viol, max_violation=max_v, worst=worst[:5], parameters=np.asarray(p),
        unload=unload_knot(built, parts))


def unload_knot(built, parts: dict) -> dict | None:
    """The look-ahead knot of a solved stance (None if its structure has none)."""
    from toolbox.nlp.stage import UNLOAD

    if not built.structure.unload:
        return None
    return {"sites": list(built.structure.unload), "q": parts["q" + UNLOAD],
            "forces": parts["f" + UNLOAD].reshape(-1, 3) * built.force_scale,
            "force_points": list(built.unload_points)}
