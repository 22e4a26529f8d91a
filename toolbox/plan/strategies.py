"""Initialisation strategies: where a posture's solve starts. The options list them by name
(``attempts``); the planner tries them in that order until one solve succeeds and keeps the best
(a success, or else the smallest constraint violation). Every attempt is recorded.

| name | start point |
| --- | --- |
| ``warm_small_mu`` | the posture before, solved with Ipopt's barrier parameter starting at ``planner.warm_mu_init`` (1e-3) instead of Ipopt's 0.1: a warm start is close to a solution, and the first barrier problems at 0.1 pull it towards the centre of the 900-odd collision rows, where the default climb's stage 3 spends 540 iterations (recorded in the posture's ``problem.solver_options``); skipped for other solvers |
| ``friction_free`` | the posture before, the same stage solved with every friction cone at the surface's whole mu first (``planner.friction_margin`` 0; Ipopt's barrier from ``warm_mu_init``), then with the margin from there (a continuation in the margin); skipped when the margin is off. With the margin at 0.1 the default climb's stage 3, whose kneeling forces lean on friction, fails from the posture before with ``warm_small_mu`` (183 it) and took 938 iterations with ``warm`` to a solution that a second BLAS thread's rounding turned into a failure (363 it) and another local minimum 1.05 rad away; this way it takes 142 iterations to the same solution (within 1e-9 rad) with 1 or 2 threads |
| ``warm`` | the posture before (the chain's warm start) |
| ``demonstrator_base`` | the posture before with the floating base placed as the demonstrator's (scaled pelvis position, trunk pitch); needs a stage hint, skipped otherwise |
| ``collision_free`` | the same stage solved without (self-)collision terms first, then the full problem from there (a homotopy around obstacles the direct path runs into); skipped for a stage without collision terms |
| ``margin_free`` | the same stage solved without the stability-margin terms first, then with them from there; skipped when the margin is off |
| ``adaptive_mu`` | the current start point (the chain's warm start, or after ``demonstrator_base`` the demonstrator's base) solved with Ipopt's adaptive barrier update instead of the monotone one (recorded in the posture's ``problem.solver_options``); skipped for other solvers |
| ``lookahead_free`` | the stance solved without its look-ahead knot first, then with it (both knots starting from that solution); skipped for a stance without one |

A strategy may move the configuration later strategies start from (``AttemptContext.q``): after
``demonstrator_base`` ran and failed, ``collision_free`` starts from the demonstrator's base.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["AttemptContext", "Start", "Skip", "STRATEGIES", "register_strategy", "warm", "warm_small_mu", "demonstrator_base",
           "collision_free", "margin_free", "friction_free", "lookahead_free", "adaptive_mu"]


@dataclass
class AttemptContext:
    """What a strategy may use: the built stage, its parameters, the start configuration ``q``
    (updated by strategies), the stage's ``hint`` (or None), the planner (to pre-solve)."""

    planner: object
    built: object
    p: np.ndarray
    q: np.ndarray
    hint: dict | None
    name: str
    inputs_for: Callable = None  # (structure, **input changes) -> parameters of the same stage, e.g. friction_margin=0


@dataclass
class Start:
    """A start point ``x0`` and the cost of finding it (a pre-solve's time and iterations)."""

    x0: np.ndarray
    time_s: float = 0.0
    iterations: int = 0
    note: str = ""
    solver_options: dict | None = None  # extra options of the solve from x0 (recorded for the rebuild)


@dataclass
class Skip:
    """The strategy does not apply (or its pre-solve failed): ``reason``, and what it cost."""

    reason: str
    time_s: float = 0.0
    iterations: int = 0


STRATEGIES: dict[str, Callable[[AttemptContext], "Start | Skip"]] = {}


def register_strategy(name: str, fn: Callable[[AttemptContext], "Start | Skip"]) -> None:
    STRATEGIES[name] = fn


def warm(ctx: AttemptContext):
    return Start(ctx.planner.initial_guess(ctx.built, ctx.q))


def warm_small_mu(ctx: AttemptContext):
    if not ctx.planner.options.solver.startswith("ipopt"):
        return Skip("the solver is not Ipopt")
    mu = float(ctx.planner.options.warm_mu_init)
    return Start(ctx.planner.initial_guess(ctx.built, ctx.q), note=f"Ipopt with mu_init {mu:g}",
                 solver_options={"ipopt.mu_init": mu})


def demonstrator_base(ctx: AttemptContext):
    if ctx.hint is None:
        return Skip("no demonstrator base hint for this stage")
    q = ctx.q.copy()
    q[:3] = ctx.hint["position"]
    pitch = ctx.hint["pitch"]
    q[3:7] = [0.0, np.sin(pitch / 2), 0.0, np.cos(pitch / 2)]
    ctx.q = q
    return Start(ctx.planner.initial_guess(ctx.built, q), note="base from the demonstration")


def _pre_solved(ctx: AttemptContext, relaxed, p, without: str, noted: str | None = None, extra: dict | None = None,
                unload: bool = True):
    """The Start of a continuation: the ``relaxed`` stage (parameters ``p``) solved from the chain's
    start, and the full stage started from that solution (its look-ahead knot too, when
    ``unload``); a Skip saying what failed when the pre-solve does. ``without`` names what the
    pre-solve leaves out (``noted``: as the Start's note says it), ``extra`` its solver options
    (kept for the full solve)."""
    from toolbox.solve.registry import solve_stage

    pre = solve_stage(relaxed, p, ctx.planner.initial_guess(relaxed, ctx.q), ctx.planner.options.solver, name=ctx.name,
                      jit=ctx.planner.options.jit, extra=extra)
    if not pre.success:
        return Skip(f"the pre-solve without {without} failed ({pre.status}, {pre.iterations} it)", pre.time_s,
                    pre.iterations)
    return Start(ctx.planner.initial_guess(ctx.built, pre.q, pre.forces, pre.unload if unload else None), pre.time_s,
                 pre.iterations, f"pre-solve without {noted or without}: {pre.iterations} it", solver_options=extra)


def collision_free(ctx: AttemptContext):
    st = ctx.built.structure
    if not (st.collision or st.self_collision):
        return Skip("the stage has no collision terms")
    relaxed = ctx.planner.builder.get(st.relaxed())
    return _pre_solved(ctx, relaxed, ctx.inputs_for(relaxed), "collision terms", noted="collisions")


def margin_free(ctx: AttemptContext):
    st = ctx.built.structure
    if not st.cop_margin:
        return Skip("the stage has no stability-margin terms")
    from dataclasses import replace

    relaxed = ctx.planner.builder.get(replace(st, cop_margin=False))
    return _pre_solved(ctx, relaxed, ctx.inputs_for(relaxed), "the stability margin")


def friction_free(ctx: AttemptContext):
    if float(ctx.planner.options.friction_margin) <= 0.0:
        return Skip("the friction margin is off")
    ipopt = ctx.planner.options.solver.startswith("ipopt")
    extra = {"ipopt.mu_init": float(ctx.planner.options.warm_mu_init)} if ipopt else None
    return _pre_solved(ctx, ctx.built, ctx.inputs_for(ctx.built, friction_margin=0.0), "the friction margin", extra=extra)


def adaptive_mu(ctx: AttemptContext):
    if not ctx.planner.options.solver.startswith("ipopt"):
        return Skip("the solver is not Ipopt")
    return Start(ctx.planner.initial_guess(ctx.built, ctx.q), note="Ipopt with mu_strategy adaptive",
                 solver_options={"ipopt.mu_strategy": "adaptive"})


def lookahead_free(ctx: AttemptContext):
    st = ctx.built.structure
    if not st.unload:
        return Skip("the stance has no look-ahead knot")
    from dataclasses import replace

    alone = ctx.planner.builder.get(replace(st, unload=()))
    return _pre_solved(ctx, alone, ctx.inputs_for(alone), "the look-ahead knot", unload=False)


register_strategy("warm", warm)
register_strategy("warm_small_mu", warm_small_mu)
register_strategy("demonstrator_base", demonstrator_base)
register_strategy("collision_free", collision_free)
register_strategy("margin_free", margin_free)
register_strategy("lookahead_free", lookahead_free)
register_strategy("adaptive_mu", adaptive_mu)
register_strategy("friction_free", friction_free)
