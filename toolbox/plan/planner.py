"""The planner: builds a stage's NLP (cached by structure), binds its parameters from the stage's
inputs, and solves it through the initialisation strategies of the options, recording each
attempt. Phase priorities are soft (one solve) or hard (:func:`lexicographic`)."""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from toolbox.scene.contacts import ContactSpec, grasping
from toolbox.scene.environment import Environment
from toolbox.errors import ToolboxError, UnknownNameError
from toolbox.nlp.stage import StageBuilder, StageStructure
from toolbox.nlp.term import StageInputs
from toolbox.solve.registry import StageSolution, solve_stage
from toolbox.nlp.registry import weights_from
from toolbox.plan.options import OptionError, PlannerOptions
from toolbox.plan.result import Attempt, Posture, ProblemRecord
from toolbox.plan.strategies import STRATEGIES, AttemptContext, Skip

__all__ = ["Planner", "SolveRequest", "soft_weights", "lexicographic", "effective_torque_limits"]


@dataclass(frozen=True)
class SolveRequest:
    """How :meth:`Planner.solve` solves a posture besides which one it is: the held contacts'
    state (site -> (position, x-axis), :meth:`Planner.contact_state`), the start and reference
    configurations, whether the references are tracked, a strategy ``hint``, the ``phase`` whose
    priorities weight the tracking groups (None: none), the contacts the look-ahead knot unloads
    and the (site, surface) of contacts lifted since the stance before."""

    held_state: dict
    q_start: np.ndarray
    q_ref: np.ndarray
    tracking: bool = True
    hint: object = None
    phase: int | None = None
    unload: tuple[str, ...] = ()
    lifted: tuple = ()


def soft_weights(robot, sites, low: float = 0.1) -> dict[str, float]:
    """1 for the highest-precedence active contact of each chain, ``low`` for the others."""
    out = {}
    by_chain: dict[str, list] = {}
    for s in sites:
        site = robot.contact_site(s)
        by_chain.setdefault(site.chain, []).append(site)
    for members in by_chain.values():
        top = max(m.precedence for m in members)
        for m in members:
            out[m.name] = 1.0 if m.precedence == top else low
    return out


def effective_torque_limits(robot, options: PlannerOptions) -> dict[str, float]:
    """robot.yaml's limits [N m] with the options' overrides; an unknown joint raises."""
    limits = dict(robot.torque_limits)
    for j, v in options.torque_limits.items():
        if j not in limits:
            err = UnknownNameError(j, robot.joint_names, "the robot's joints")
            raise OptionError(f"planner.torque_limits.{j}", v, str(err))
        limits[j] = float(v)
    return limits


def lexicographic(solve, high: str, rel_tol: float = 1e-3, abs_tol: float = 1e-6, solution_of=lambda r: r):
    """Hard priorities by two solves: the ``high`` group's tracking alone, then both groups with
    tracking_high <= T* (1 + rel_tol) + abs_tol kept as a constraint. ``solve(group_weights,
    priority, start_q)`` (start_q None: the caller's own start) returns a result;
    ``solution_of(result)`` its StageSolution. Returns (first, second); second is None if the
    first pass failed."""
    low = "arms" if high == "legs" else "legs"
    first = solve({high: 1.0, low: 0.0}, None, None)
    sol = solution_of(first)
    if not sol.success:
        return first, None
    best = sol.term_costs[f"tracking_{high}"]
    second = solve({high: 1.0, low: 1.0}, {"group": high, "bound": best * (1 + rel_tol) + abs_tol}, sol.q)
    return first, second


def _worst_row(values: dict) -> float:
    """The largest violation (max(0, -value)) over every collision row of
    :meth:`CollisionRows.values` (NaN rows, left out by the terms, ignored)."""
    worst = 0.0
    for body, v in values.items():
        if body == "gap":
            continue
        for arr in (v if isinstance(v, tuple) else (v,)):
            arr = np.asarray(arr, float)
            arr = arr[np.isfinite(arr)]
            if arr.size:
                worst = max(worst, float(np.max(-arr, initial=0.0)))
    return worst


def _bodies_on(st: StageStructure) -> set:
    """The collision bodies whose rows the structure's terms hold: the floor and boxes with
    ``collision``, "self" with ``self_collision``."""
    return ({"floor", *st.boxes} if st.collision else set()) | ({"self"} if st.self_collision else set())


class Planner:
    def __init__(self, robot, kin, environment: Environment, options: PlannerOptions | None = None):
        self.options = options or PlannerOptions()
        robot = robot if self.options.pads else robot.without_pads()  # every knee contact at its frame
        self.robot, self.kin, self.env = robot, kin, environment
        self.torque_limits = effective_torque_limits(robot, self.options)
        self.builder = StageBuilder(robot, kin, contact_slack=self.options.contact_slack)
        self.surfaces = environment.surfaces()
        self._frame_fn = {}

    # ------------------------------------------------------------------
    def _frame(self, name: str, q):
        if name not in self._frame_fn:
            self._frame_fn[name] = self.kin.frame_placement_function(name)
        p, R = self._frame_fn[name](q)
        return np.array(p).ravel(), np.array(R)

    def contact_position(self, frame: str, q) -> np.ndarray:
        """World position [m] of a contact frame's force point at q (a pad frame: its sphere's
        lowest point, as in the NLP and :meth:`toolbox.model.robot.Robot.contact_position`)."""
        pad = self.robot.pads.get(frame)
        if pad is None:
            return self._frame(frame, q)[0]
        return pad.lowest_point(*self._frame(pad.link, q))

    def structure(self, contacts: tuple[ContactSpec, ...], held: set[str], statics: bool = True,
                  unload: tuple[str, ...] = (), lifted: tuple = ()) -> StageStructure:
        """The structure of a posture's NLP; ``unload``: the contacts the look-ahead knot unloads
        in place (none: no look-ahead knot); ``lifted``: (site, surface) of contacts broken since
        the stance before, kept ``lift_clearance`` above that surface (if the option is on)."""
        o = self.options
        return StageStructure(tuple((c.site, c.site in held) for c in contacts), tuple(c.surface for c in contacts),
                              tuple(b.name for b in self.env.boxes), o.self_collision, o.collision, statics,
                              statics and o.stability_margin > 0, unload=tuple(unload) if statics else (),
                              lifted=tuple(lifted) if o.lift_clearance > 0 else (), pads=o.pads,
                              min_load=statics and o.min_load > 0,
                              grasps=grasping(self.robot, self.env, contacts) if statics else (),
                              edge_boxes=o.edge_row_boxes(self.env.boxes))

    def inputs(self, contacts, held_from: dict, q_ref, weights: dict | None = None, tracking: bool = True,
               group_weights: dict | None = None, priority: dict | None = None,
               friction_margin: float | None = None) -> StageInputs:
        """The stage's inputs from the options and the chain's state (``friction_margin``: instead
        of the options', for a pre-solve)."""
        o = self.options
        friction_margin = o.friction_margin if friction_margin is None else friction_margin
        for c in contacts:
            frame = self.robot.contact_site(c.site).frame
            n = self.surfaces[c.surface].normal
            if frame in self.robot.pads and abs(n[2] - 1.0) > 1e-9:
                raise ToolboxError(f"contact '{c.site}' on surface '{c.surface}': the site touches with its pad sphere "
                                   f"({self.robot.pads[frame].link}), modelled on horizontal surfaces only (normal +z); "
                                   f"this surface's normal is {np.round(n, 3).tolist()}")
        w = weights_from(o, "planner", **({} if tracking else {"tracking": 0.0}))
        return StageInputs(self.robot, self.env, tuple(contacts), np.asarray(q_ref, float), w, self.torque_limits,
                           dict(held_from), group_weights or {"legs": 1.0, "arms": 1.0},
                           weights or soft_weights(self.robot, [c.site for c in contacts], o.soft_weight_low),
                           o.margin, priority, o.stability_margin, o.torque_margin, o.lift_clearance,
                           min_load=o.min_load * self.robot.weight, friction_margin=friction_margin)

    def parameters(self, built, contacts, held_from: dict, q_ref, **kw) -> np.ndarray:
        return built.bind(self.inputs(contacts, held_from, q_ref, **kw))

    def contact_state(self, contacts, q) -> dict:
        """site -> (frame position, frame x-axis in the surface's tangent axes) at q, for holding
        contacts in the next solve."""
        out = {}
        for c in contacts:
            frame = self.robot.contact_site(c.site).frame
            R = self._frame(frame, q)[1]
            s = self.surfaces[c.surface]
            out[c.site] = (self.contact_position(frame, q), np.array([R[:, 0] @ s.t1, R[:, 0] @ s.t2]))
        return out

    def initial_guess(self, built, q, forces=None, unload: dict | None = None) -> np.ndarray:
        """x0 of a built stage at ``q`` (forces [N], or spread evenly); the look-ahead knot (if
        the structure has one) from ``unload`` (a solution's look-ahead knot), else at ``q`` too."""
        from toolbox.nlp.stage import UNLOAD

        def spread(points, given, given_points):
            f = np.zeros((len(points), 3))
            f[:, 2] = 1.0 / max(len(points), 1)
            if given is not None:
                by_point = dict(zip(map(tuple, given_points), np.asarray(given, float) / built.force_scale))
                f = np.array([by_point.get(tuple(pt), f[i]) for i, pt in enumerate(points)]).reshape(-1, 3)
            return f

        values = {"q": q, "f": spread(built.force_points, forces, built.force_points)}
        if built.structure.unload:
            if unload is not None:
                values["q" + UNLOAD] = unload["q"]
                values["f" + UNLOAD] = spread(built.unload_points, unload["forces"], unload["force_points"])
            else:
                values["q" + UNLOAD] = q
                values["f" + UNLOAD] = spread(built.unload_points, None, ())
        return built.problem.pack(values)

    def record(self, built, p, x0, solver: str, extra: dict | None = None) -> ProblemRecord:
        return ProblemRecord(built.structure, self.builder.settings, solver, built.problem.parameter_values(p),
                             np.asarray(x0, float).copy(), dict(extra or {}))

    # ------------------------------------------------------------------
    def solve(self, name, kind, stage_index, contacts, request: SolveRequest) -> Posture:
        """One posture. With a ``request.phase`` the tracking groups are weighted by the phase
        priorities: soft (one solve) or hard (lexicographic: the higher group first, then both
        with the higher group's optimum kept)."""
        from toolbox.nlp.priorities import group_of, phase_weights

        if request.phase is None or not request.tracking:
            return self._solve(name, kind, stage_index, contacts, request)
        high, soft = phase_weights(request.phase)
        groups = {group_of(self.robot, c.site) for c in contacts
                  if c.reference is not None and c.site not in request.held_state}
        if self.options.priorities != "hard" or len(groups) < 2:
            return self._solve(name, kind, stage_index, contacts, request,
                               group_weights=soft if self.options.priorities == "soft" else None)

        def one(gw, priority, start):
            restart = request if start is None else replace(request, q_start=start, hint=None)
            return self._solve(name, kind, stage_index, contacts, restart, group_weights=gw, priority=priority)

        first, second = lexicographic(one, high, solution_of=lambda r: r.solution)
        if second is None:
            return first
        second.solution.time_s += first.solution.time_s
        second.solution.iterations += first.solution.iterations
        second.solution.term_costs[f"first_pass_tracking_{high}"] = first.solution.term_costs[f"tracking_{high}"]
        second.attempts = [Attempt(**{**a.__dict__, "strategy": f"first_pass:{a.strategy}", "used": False})
                           for a in first.attempts] + second.attempts
        return second

    def _rows_fn(self):
        """The numeric collision rows (toolbox.nlp.rows.CollisionRows), built on first use."""
        if getattr(self, "_collision_rows", None) is None:
            from toolbox.nlp.rows import CollisionRows

            self._collision_rows = CollisionRows(self.builder)
        return self._collision_rows

    def _selects_rows(self, st: StageStructure) -> bool:
        near = self.options.collision_rows == "near" and (st.collision or st.self_collision)
        return near or bool(st.collision and st.edge_boxes)

    def near_rows(self, st: StageStructure, q) -> StageStructure:
        """``st`` keeping the collision rows nearer than ``collision_rows_near`` [m] at ``q`` (every
        plain row with ``collision_rows: all``) and the edge rows nearer than ``edge_rows_near``
        (``st`` itself, all rows, without either: a stage without collision terms)."""
        if not self._selects_rows(st):
            return st
        from toolbox.nlp.stage import contact_links

        o = self.options
        near = o.collision_rows_near if o.collision_rows == "near" else np.inf
        rows = self._rows_fn().select([np.asarray(q, float)], self.env, [contact_links(self.robot, st)], near,
                                      edge_boxes=dict(st.edge_boxes), edge_near=o.edge_rows_near)
        return st.with_rows(rows)

    def _solve_rows(self, st: StageStructure, x0, name, parameters_of, tolerance: float = 1e-6,
                    max_rounds: int = 6, extra: dict | None = None):
        """Solve the stage keeping the collision rows near contact at x0; check every row at the
        solution, add the violated ones and solve again from x0, until none is violated. Returns
        (solution, built, p, rounds); the solution's ``meta`` holds the rows kept and the worst
        violation over every collision row [same units as the rows]."""
        built = self.builder.get(self.near_rows(st, x0[:self.robot.model.nq]))
        rounds, t, it = 0, 0.0, 0
        while True:
            p = parameters_of(built)
            sol = solve_stage(built, p, x0, self.options.solver, name=name, tolerance=tolerance, jit=self.options.jit,
                              extra=extra or None, stall=self.options.stall_iterations)
            rounds += 1
            t, it = t + sol.time_s, it + sol.iterations
            if built.structure.rows is None:
                break
            from toolbox.nlp.rows import CollisionRows
            from toolbox.nlp.stage import contact_links, rows_count

            rf = self._rows_fn()
            links = contact_links(self.robot, built.structure)
            kept = built.structure.row_selection()
            on = _bodies_on(built.structure)  # rows of terms the structure has (collision / self-collision)
            knots = [sol.q] + ([sol.unload["q"]] if sol.unload is not None else [])
            edges = dict(built.structure.edge_boxes)
            bad = {body: sel for body, sel in rf.violated(knots, self.env, [links] * len(knots), tolerance,
                                                          edge_boxes=edges).items() if body in on}
            bad = {**{body: (set() if body == "self" else type(sel)(set(), set())) for body, sel in kept.items()}, **bad}
            new = CollisionRows.count(CollisionRows.merge(kept, bad)) - CollisionRows.count(kept)
            worst = max(_worst_row({body: v for body, v in rf.values(qk, self.env, links, edge_boxes=edges).items()
                                    if body in on}) for qk in knots)
            sol.meta.update({"collision_rows": rows_count(built.structure.rows), "row_rounds": rounds,
                             "collision_rows_worst": worst})
            if new == 0 or not sol.success or rounds >= max_rounds:
                if new and sol.success:  # rows still violated after max_rounds: not a solution
                    sol.success = False
                    sol.status = f"collision rows violated after {rounds} rounds"
                break
            built = self.builder.get(built.structure.with_rows(CollisionRows.merge(kept, bad)))
        sol.time_s, sol.iterations = t, it
        return sol, built, p, rounds

    def _solve(self, name, kind, stage_index, contacts, request: SolveRequest, group_weights=None,
               priority=None) -> Posture:
        """Solve through the options' initialisation strategies (in order, until one succeeds);
        keep the best solution (a success, or the smallest violation); record every attempt.
        Each solve keeps the collision rows near its start point (:meth:`_solve_rows`). The
        request's ``phase`` is not used here (:meth:`solve` turns it into ``group_weights`` and
        ``priority``)."""
        held_state, q_start, q_ref = request.held_state, request.q_start, request.q_ref
        held = set(held_state)
        base = self.structure(contacts, held, unload=request.unload, lifted=request.lifted)
        built = self.builder.get(self.near_rows(base, q_start))
        kw = {"tracking": request.tracking, "group_weights": group_weights, "priority": priority}

        def parameters_of(other, **changed):
            return self.parameters(other, contacts, held_state, q_ref, **kw, **changed)

        p = parameters_of(built)
        ctx = AttemptContext(self, built, p, np.asarray(q_start, float).copy(), request.hint, name, parameters_of)
        attempts: list[Attempt] = []
        best: StageSolution | None = None
        best_x0, best_i, best_built, best_p, best_extra = None, -1, built, p, {}
        total_t, total_it = 0.0, 0
        for strategy in self.options.attempts:
            if best is not None and best.success:
                break
            start = STRATEGIES[strategy](ctx)
            if isinstance(start, Skip):
                attempts.append(Attempt(strategy, False, note=start.reason, time_s=start.time_s,
                                        iterations=start.iterations))
                total_t += start.time_s
                total_it += start.iterations
                continue
            sol, used, p_used, rounds = self._solve_rows(base, start.x0, name, parameters_of, extra=start.solver_options)
            note = start.note
            if rounds > 1:
                note = (note + "; " if note else "") + f"{rounds} collision-row rounds"
            attempts.append(Attempt(strategy, True, sol.status, sol.success, sol.iterations + start.iterations,
                                    sol.time_s + start.time_s, sol.max_violation, note=note))
            total_t += sol.time_s + start.time_s
            total_it += sol.iterations + start.iterations
            if best is None or sol.success or sol.max_violation < best.max_violation:
                best, best_x0, best_i, best_built, best_p = sol, start.x0, len(attempts) - 1, used, p_used
                best_extra = dict(start.solver_options or {})
        if best is None:
            raise ToolboxError(f"{kind} '{name}': no initialisation strategy applies "
                               f"({'; '.join(f'{a.strategy}: {a.note}' for a in attempts)})")
        attempts[best_i].used = True
        best.time_s, best.iterations = total_t, total_it
        post = Posture(name, kind, stage_index, tuple(contacts), best, attempts=attempts,
                       problem=self.record(best_built, best_p, best_x0, self.options.solver, best_extra))
        return post

    def forces_for(self, post: Posture, held_state) -> StageSolution:
        """Contact forces for a posture held fixed (q bounded to itself) in the full stage NLP:
        the posture is statically feasible iff this solves."""
        built = self.builder.get(self.structure(post.contacts, set(held_state)))
        p = self.parameters(built, post.contacts, held_state, post.q, tracking=False)
        P = built.problem
        lbx, ubx = P.lbx.copy(), P.ubx.copy()
        nq = len(post.q)
        lbx[:nq] = ubx[:nq] = post.q
        S = built.functions.get("solver:fixed-q")
        if S is None:
            from toolbox.solve.registry import make_solver

            S = built.functions["solver:fixed-q"] = make_solver(P, "ipopt")
        res = S(x0=self.initial_guess(built, post.q), p=p, lbx=lbx, ubx=ubx, lbg=P.lbg, ubg=P.ubg)
        x = np.array(res["x"]).ravel()
        costs, viol, rows = P.evaluate(x, p)
        worst = sorted(((rows.get(k, k), v) for k, v in viol.items() if v > 1e-6), key=lambda kv: -kv[1])[:5]
        ok = bool(S.stats().get("success")) and not worst
        return StageSolution(post.name, "fixed-q", str(S.stats().get("return_status")), ok, x, post.q,
                             P.unpack(x)["f"].reshape(-1, 3) * built.force_scale, list(built.force_points),
                             int(S.stats().get("iter_count", -1)), 0.0, float(res["f"]), costs, viol,
                             max(viol.values()), worst, p)
