"""Chaining: stance postures for every contact stage, transition postures between them.

Stage k is solved warm-started from the posture before it. With ``lookahead`` (the default) its
NLP has a second knot with the same contacts in the same places in which the contacts that stage
k+1 breaks carry no load: a stance from which that limb can be unloaded in place. Contacts held from the previous
stance (same site, same surface) keep their position (the transition constraint, as an
inequality on parameters set from the previous solution). Between stances k and k+1 a transition
posture is statically stable on the contacts common to both; the contact being made or broken
carries no load there, so the robot can lift that limb.

Two pipelines produce the postures of a stage: ``nlp`` (transition + stance from the whole-body
stage NLP) and ``paper`` (the paper's IK / L-BFGS / IK pipeline, forces asked afterwards). A
failed solve stops the chain; everything solved before it is kept (status "partial"). Only a
:class:`~toolbox.errors.ToolboxError` (bad input, an infeasible stage) makes a plan partial; any
other exception is a bug and propagates.
"""
from __future__ import annotations

import time

import numpy as np

from toolbox.scene.contacts import ContactSpec, StageSpec
from toolbox.scene.environment import Environment
from toolbox.errors import ToolboxError
from toolbox.nlp.constraints import worst_text
from toolbox.plan.options import PlannerOptions
from toolbox.plan.paper import paper_stance
from toolbox.plan.planner import Planner, SolveRequest
from toolbox.plan.result import Plan, Posture
from toolbox.solve.registry import StageSolution

__all__ = ["plan_stages", "validate_stages", "PlanningError", "PIPELINES"]


class PlanningError(ToolboxError):
    """A stage specification the planner cannot use (raised before any graph is built)."""


def validate_stages(robot, environment: Environment, stages: list[StageSpec], workspace: float = 3.0) -> None:
    """Reject NaN or out-of-workspace references, unknown sites/surfaces, empty stages."""
    if not stages:
        raise PlanningError("no stages to plan")
    surfaces = environment.surfaces()
    for st in stages:
        if not st.contacts:
            raise PlanningError(f"stage {st.index} ({st.name}): has no contacts")
        seen = set()
        for c in st.contacts:
            where = f"stage {st.index} ({st.name}) contact '{c.site}'"
            if c.site in seen:
                raise PlanningError(f"{where}: listed twice")
            seen.add(c.site)
            if c.site not in robot.contact_sites:
                raise PlanningError(f"{where}: unknown contact site; sites: {', '.join(robot.contact_sites)}")
            if c.surface not in surfaces:
                raise PlanningError(f"{where}: unknown surface '{c.surface}'; surfaces: {', '.join(surfaces)}")
            if c.reference is not None:
                ref = np.asarray(c.reference, float)
                if ref.shape != (3,) or not np.all(np.isfinite(ref)):
                    raise PlanningError(f"{where}: reference {ref.tolist()} is not 3 finite numbers")
                if np.linalg.norm(ref) > workspace:
                    raise PlanningError(f"{where}: reference {np.round(ref, 3).tolist()} is {np.linalg.norm(ref):.2f} m "
                                        f"from the origin, outside the {workspace} m workspace")


def _same(c, others) -> bool:
    return any(c.site == d.site and c.surface == d.surface for d in others)


class _State:
    """The chain's state between stages: the last posture's q, the previous stance's contacts and
    where they are."""

    def __init__(self, q):
        self.q = q
        self.contacts: tuple[ContactSpec, ...] = ()
        self.where: dict = {}
        self.next: tuple[ContactSpec, ...] | None = None  # the contacts of the stage after (None: last)
        self.stance = None  # the last stance Posture

    def held(self, contacts) -> dict:
        return {c.site: self.where[c.site] for c in contacts if _same(c, self.contacts)}


def _nlp_postures(planner: Planner, k: int, stage: StageSpec, phase: int, state: _State):
    """The transition from the previous stance (common contacts only), then the stance."""
    common = tuple(c for c in state.contacts if _same(c, stage.contacts))
    if k > 0 and planner.options.transitions and common:
        name = f"transition{k - 1}_{k}"
        breaking = {c.site for c in state.contacts if not _same(c, stage.contacts)}
        unload = state.stance.solution.unload if state.stance is not None else None
        if unload is not None and set(unload["sites"]) == breaking:
            post = lookahead_transition(planner, state.stance, name)  # solved with the stance
        else:
            post = planner.solve(name, "transition", k - 1, common,
                                 SolveRequest(state.held(common), state.q, state.q, tracking=False))
        yield post  # the caller moves state.q on
    unload = ()
    arriving = tuple(s for s in stage.meta.get("arrive_unloaded", ()) if s in stage.sites)
    if planner.options.lookahead and arriving:
        unload = arriving  # adapt.arrive_unloaded: the look-ahead knot unloads the arriving contact
    elif planner.options.lookahead and state.next is not None:  # the contacts the next stage breaks
        unload = tuple(c.site for c in stage.contacts if not _same(c, state.next))
    lifted = tuple((c.site, c.surface) for c in state.contacts if not _same(c, stage.contacts)
                   and not any(d.site == c.site for d in stage.contacts))  # broken since the stance before
    post = planner.solve(stage.name or f"stage{stage.index}", "stance", stage.index, stage.contacts,
                         SolveRequest(state.held(stage.contacts), state.q, state.q, hint=stage.meta.get("base_hint"),
                                      phase=phase, unload=unload, lifted=lifted))
    post.phase = phase
    yield post


def _paper_postures(planner: Planner, k: int, stage: StageSpec, phase: int, state: _State):
    held = state.held(stage.contacts)
    post = paper_stance(planner, stage.name or f"stage{stage.index}", stage.index, stage.contacts, held, state.q, phase)
    post.phase = phase
    forces = planner.forces_for(post, held)  # the pipeline has no forces: do any exist?
    post.solution.forces, post.solution.force_points = forces.forces, forces.force_points
    post.solution.meta.update({"statically_feasible": forces.success, "force_solve_status": forces.status,
                               "statics_worst": [[n, float(v)] for n, v in forces.worst]})
    yield post


PIPELINES = {"nlp": _nlp_postures, "paper": _paper_postures}


def lookahead_solution(robot, sol, name: str, sites) -> StageSolution:
    """The look-ahead knot of a solved stance as a StageSolution of its own: q, the forces of every
    force point of ``sites`` (zero for the unloaded ones), the stance's solver record."""
    from toolbox.solve.registry import StageSolution

    u = sol.unload
    by_point = {tuple(pt): f for pt, f in zip(u["force_points"], u["forces"])}
    points = [(s, f) for s in sites for f in robot.contact_site(s).force_frames]
    forces = np.array([by_point.get(pt, np.zeros(3)) for pt in points]).reshape(-1, 3)
    return StageSolution(name, sol.solver, sol.status, sol.success, sol.x, np.asarray(u["q"], float).copy(), forces,
                         points, sol.iterations, sol.time_s, sol.cost, {}, dict(sol.violations), sol.max_violation,
                         list(sol.worst), sol.parameters, {"lookahead_of": sol.name, "unloaded": list(u["sites"])})


def lookahead_transition(planner: Planner, stance: Posture, name: str) -> Posture:
    """The transition after ``stance``: its look-ahead knot (every contact where the stance has it,
    the ones the next stage breaks unloaded), solved with the stance; its iterations and time are
    the stance's (0 here, so the plan's totals do not count them twice)."""
    from dataclasses import replace

    from toolbox.plan.result import Attempt

    sol = lookahead_solution(planner.robot, stance.solution, name, [c.site for c in stance.contacts])
    sol.iterations, sol.time_s = 0, 0.0
    robot = planner.robot
    off = sum((planner._frame(robot.contact_site(c.site).support_mass, sol.q)[0]
               - planner.contact_position(robot.contact_site(c.site).frame, sol.q))[:2] for c in stance.contacts)
    sol.term_costs = {"stability": float(off @ off)}
    attempt = Attempt("lookahead", True, sol.status, sol.success, 0, 0.0, sol.max_violation, True,
                      f"the look-ahead knot of {stance.name}, solved with it")
    problem = replace(stance.problem, knot="unload") if stance.problem is not None else None
    return Posture(name, "transition", stance.stage, tuple(stance.contacts), sol, attempts=[attempt], problem=problem)


def _start_posture(robot, stage: StageSpec) -> np.ndarray:
    """Home posture moved under the first stage's foot references (if any)."""
    q = robot.q_home.copy()
    refs = [c.reference for c in stage.contacts if c.reference is not None]
    if refs:
        q[:2] = np.mean(np.asarray(refs)[:, :2], axis=0)
    return q


def plan_stages(robot, kin, environment: Environment, stages: list[StageSpec],
                options: PlannerOptions | None = None, progress=None, planner: Planner | None = None,
                deadline: float = float("inf")) -> Plan:
    """Stances for every stage, transitions between them; stops at the first failure (a
    ToolboxError raised inside a solve also ends the chain as a partial plan, the postures before
    it kept). ``progress(plan, posture)`` is called after every posture. Pass a ``planner`` to
    reuse its built graphs and solvers. No adaptation starts after ``deadline`` (planner.max_plan_s,
    a time.perf_counter() value): the failure then ends the plan and says so."""
    options = options or PlannerOptions()
    validate_stages(robot, environment, stages, options.workspace)
    planner = planner or Planner(robot, kin, environment, options)
    plan = Plan(robot, environment, stages, options=options, torque_limits=dict(planner.torque_limits))
    from toolbox.nlp.priorities import stage_phases

    from toolbox.plan.adapt import adapt_stages

    stages = list(stages)
    phases = stage_phases(robot, stages, options.phases)
    state = _State(_start_posture(robot, stages[0]))
    pipeline = PIPELINES[options.mode]
    tried: dict = {}  # stage -> the adaptation rules tried there (applied or not applicable)
    applied: dict = {}  # stage -> how many alternatives were planned there (bounded by adaptation_attempts)
    pending: dict = {}  # stage -> the record of the adaptation being planned there (its outcome unknown yet)
    checkpoints: dict = {}  # stage -> the chain's state before it (postures kept, q, last stance, contacts)
    k = 0
    try:
        while k < len(stages):
            stage = stages[k]
            state.next = stages[k + 1].contacts if k + 1 < len(stages) else None
            checkpoints[k] = (len(plan.postures), state.q, state.stance, state.contacts, state.where)
            failed = None
            for post in pipeline(planner, k, stage, phases[k], state):
                plan.postures.append(post)
                if progress:
                    progress(plan, post)
                if not post.solution.success:
                    failed = post
                    break
                state.q = post.q
                if post.kind == "stance":
                    state.stance = post
            if failed is not None:
                if k in pending:  # the alternative applied here failed too
                    pending.pop(k)["outcome"] = f"failed: {_failure_text(failed)}"
                alternative = None
                may_adapt = options.adaptation and options.mode == "nlp" and applied.get(k, 0) < options.adaptation_attempts
                if may_adapt and time.perf_counter() >= deadline:
                    plan = _fail(plan, failed)
                    plan.failure += (f"; no adaptation tried, the plan's time budget is spent (planner.max_plan_s = "
                                     f"{options.max_plan_s:g} s)")
                    return plan
                if may_adapt:
                    alternative = adapt_stages(robot, stages, k, _failure_text(failed), tried.setdefault(k, set()))
                if alternative is None:
                    return _fail(plan, failed)
                applied[k] = applied.get(k, 0) + 1
                old = stages
                stages, adaptation = alternative
                plan.stages = stages
                pending[k] = {**adaptation.to_dict(), "failed_posture": failed.name,
                              "failed_status": failed.solution.status}
                plan.adaptations.append(pending[k])
                validate_stages(robot, environment, stages, options.workspace)
                phases = stage_phases(robot, stages, options.phases)
                # planned again from the state before it; from the stage before when the contacts
                # that stage breaks changed (its stance's look-ahead knot unloads them)
                if k > 0 and options.lookahead and _breaks(old[k - 1], old[k]) != _breaks(stages[k - 1], stages[k]):
                    k -= 1
                n_kept, state.q, state.stance, state.contacts, state.where = checkpoints[k]
                del plan.postures[n_kept:]
                continue
            if k in pending:
                pending.pop(k)["outcome"] = "planned"
            state.contacts = stage.contacts
            state.where = planner.contact_state(stage.contacts, state.q)
            k += 1
    except ToolboxError as exc:  # keep what was computed; report the failure
        plan.status = "partial"
        plan.failure = f"planning stopped after {len(plan.postures)} posture(s): {type(exc).__name__}: {exc}"
    return plan


def _breaks(a: StageSpec, b: StageSpec) -> set:
    """The contacts of stage a that stage b does not have, as (site, surface)."""
    return {(c.site, c.surface) for c in a.contacts if not _same(c, b.contacts)}


def _worst_text(post: Posture) -> str:
    return worst_text(post.solution.worst) or "none above tolerance"


def _failure_text(post: Posture) -> str:
    return f"{post.kind} '{post.name}': {post.solution.status}; worst-violated constraints: {_worst_text(post)}"


def _fail(plan: Plan, post: Posture) -> Plan:
    plan.status = "partial"
    plan.failure = (f"{post.kind} '{post.name}' (stage {post.stage}) failed: solver status {post.solution.status}; "
                    f"worst-violated constraints: {_worst_text(post)}")
    return plan
