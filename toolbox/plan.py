"""Chaining: stance postures for every contact stage, transition postures between them.

Stage k is solved warm-started from the posture before it. Contacts held from the previous
stance (same site, same surface) keep their position (the transition constraint, as an
equality on parameters set from the previous solution). Between stances k and k+1 a transition
posture is statically stable on the contacts common to both; the contact being made or broken
carries no load there, so the robot can lift that limb.

A failed solve stops the chain; everything solved before it is kept (status "partial").
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .contacts import ContactSpec, StageSpec
from .environment import Environment
from .errors import ToolboxError
from .nlp.stage import StageBuilder, StageStructure
from .solvers import StageSolution, solve_stage

__all__ = ["PlannerOptions", "Posture", "Plan", "plan_stages", "soft_weights", "PlanningError", "validate_stages"]


class PlanningError(ToolboxError):
    """A stage specification the planner cannot use (raised before any graph is built)."""


@dataclass
class PlannerOptions:
    solver: str = "ipopt"
    w_stability: float = 1.0
    w_tracking: float = 10.0
    w_posture: float = 0.01
    w_force: float = 0.01
    margin: float = 0.01           # [m] force points kept this far inside surface bounds
    transitions: bool = True
    self_collision: bool = True
    collision: bool = True
    soft_weight_low: float = 0.1   # weight of the lower-precedence contact of a chain
    workspace: float = 3.0         # [m] references farther than this from the origin are rejected
    torque_limits: dict = field(default_factory=dict)  # joint -> N m overrides
    priorities: str = "soft"       # "soft" (weighted) or "hard" (lexicographic) phase priorities
    phases: dict = field(default_factory=dict)  # stage index -> phase (1 or 2) overrides
    mode: str = "nlp"              # "nlp" (whole-body stage NLPs) or "paper" (the paper's pipeline, a baseline)


@dataclass
class Posture:
    name: str
    kind: str          # "stance" | "transition"
    stage: int
    contacts: tuple[ContactSpec, ...]
    solution: StageSolution
    phase: int | None = None

    @property
    def q(self) -> np.ndarray:
        return self.solution.q


@dataclass
class Plan:
    robot: object
    environment: Environment
    stages: list[StageSpec]
    postures: list[Posture] = field(default_factory=list)
    status: str = "complete"
    failure: str = ""
    options: PlannerOptions = field(default_factory=PlannerOptions)
    planner: "Planner | None" = None  # the planner that made it (its built graphs can be reused)

    @property
    def success(self) -> bool:
        return self.status == "complete"

    def problem_of(self, i: int):
        """(built stage, parameters, start point) of posture ``i`` as the planner solved it: the
        same graph, the plan's parameter values, and the previous posture as the start."""
        post = self.postures[i]
        if post.kind == "transition":
            held = {c.site for c in post.contacts}
        else:
            prev = [p for p in self.postures[:i] if p.kind == "stance"]
            held = {c.site for c in post.contacts if prev and any(c.site == d.site and c.surface == d.surface
                                                                  for d in prev[-1].contacts)}
        built = self.planner.builder.get(self.planner.structure(post.contacts, held))
        start = self.postures[i - 1].q if i > 0 else post.q
        return built, post.solution.parameters, self.planner.initial_guess(built, start)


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


class Planner:
    def __init__(self, robot, kin, environment: Environment, options: PlannerOptions | None = None):
        self.robot, self.kin, self.env = robot, kin, environment
        self.options = options or PlannerOptions()
        self.builder = StageBuilder(robot, kin)
        self.surfaces = environment.surfaces()
        self._frame_fn = {}

    # ------------------------------------------------------------------
    def _frame(self, name: str, q):
        if name not in self._frame_fn:
            self._frame_fn[name] = self.kin.frame_placement_function(name)
        p, R = self._frame_fn[name](q)
        return np.array(p).ravel(), np.array(R)

    def structure(self, contacts: tuple[ContactSpec, ...], held: set[str], statics: bool = True) -> StageStructure:
        o = self.options
        return StageStructure(tuple((c.site, c.site in held) for c in contacts), tuple(c.surface for c in contacts),
                              tuple(b.name for b in self.env.boxes), o.self_collision, o.collision, statics)

    def paper(self, name, stage_index, contacts, held_state, q_start, phase: int) -> Posture:
        """The paper's pipeline for one stance, as a baseline. Kinematics only (no forces):
        (1) prioritised IK to the references (lexicographic phase priorities); (2) L-BFGS over
        the contact positions on their surfaces for the stability cost (the posture follows);
        (3) final whole-body IK to the optimised contact positions. Whether the result is
        statically feasible is asked afterwards (:meth:`forces_for`)."""
        from .nlp.priorities import group_of, phase_weights

        built = self.builder.get(self.structure(contacts, set(held_state), statics=False))
        high, _ = phase_weights(phase)
        low = "arms" if high == "legs" else "legs"
        steps = []

        def run(p, q0, solver="ipopt", extra=None):
            sol = solve_stage(built, p, self.initial_guess(built, q0), solver, name=name, extra=extra)
            steps.append(sol)
            return sol

        s1 = run(self.parameters(built, contacts, held_state, q_start, group_weights={high: 1.0, low: 0.0}), q_start)
        groups = {group_of(self.robot, c.site) for c in contacts if c.reference is not None and c.site not in held_state}
        if s1.success and len(groups) > 1:
            bound = s1.term_costs[f"tracking_{high}"] * (1 + 1e-3) + 1e-6
            s1 = run(self.parameters(built, contacts, held_state, q_start, group_weights={high: 1.0, low: 1.0},
                                     priority={"group": high, "bound": bound}), s1.q)
        q1 = s1.q if s1.success else q_start
        s2 = run(self.parameters(built, contacts, held_state, q1, tracking=False), q1, "ipopt-lbfgs",
                 {"ipopt.max_iter": 300})
        q2 = s2.q if s2.max_violation <= 1e-6 else q1
        optimised = tuple(ContactSpec(c.site, c.surface, self._frame(self.robot.contact_site(c.site).frame, q2)[0])
                          for c in contacts)
        s3 = run(self.parameters(built, optimised, held_state, q2), q2)
        s3.time_s = sum(s.time_s for s in steps)
        s3.iterations = sum(s.iterations for s in steps)
        s3.solver = "paper"
        s3.meta["steps"] = [[s.solver, s.status, s.iterations] for s in steps]
        return Posture(name, "stance", stage_index, tuple(contacts), s3)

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
            from .solvers import make_solver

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

    def parameters(self, built, contacts, held_from: dict, q_ref, weights: dict | None = None,
                   tracking: bool = True, group_weights: dict | None = None, priority: dict | None = None) -> np.ndarray:
        o = self.options
        P = built.problem
        gw = group_weights or {"legs": 1.0, "arms": 1.0}
        vals = {"w_stability": o.w_stability, "w_tracking": o.w_tracking if tracking else 0.0,
                "w_tracking_legs": gw["legs"], "w_tracking_arms": gw["arms"],
                "w_posture": o.w_posture, "w_force": o.w_force, "q_ref": q_ref, "floor_z": self.env.floor_z}
        if priority:
            vals[f"priority.select_{priority['group']}"] = 1.0
            vals["priority.bound"] = priority["bound"]
        limits = dict(self.robot.torque_limits)
        limits.update(o.torque_limits)
        vals["tau_max"] = [limits[j] for j in self.robot.joint_names]
        for b in self.env.boxes:
            vals[f"box.{b.name}.center"] = b.center
            vals[f"box.{b.name}.half_size"] = b.size / 2
        weights = weights or soft_weights(self.robot, [c.site for c in contacts], o.soft_weight_low)
        for c in contacts:
            s = self.surfaces[c.surface]
            pre = f"contact.{c.site}"
            vals.update({f"{pre}.surface_point": s.point, f"{pre}.normal": s.normal, f"{pre}.t1": s.t1,
                         f"{pre}.t2": s.t2, f"{pre}.half_extent": np.minimum(s.half_extent, 1e3),
                         f"{pre}.mu": s.friction, f"{pre}.margin": o.margin, f"{pre}.weight": weights[c.site]})
            if c.reference is not None:
                vals[f"{pre}.reference"] = c.reference
            else:
                vals[f"{pre}.weight"] = 0.0
            if c.site in held_from:
                vals[f"{pre}.previous_position"], x_axis = held_from[c.site]
                if f"{pre}.previous_x_axis" in P.parameters:
                    vals[f"{pre}.previous_x_axis"] = x_axis
        return P.pack_parameters(vals)

    def contact_state(self, contacts, q) -> dict:
        """site -> (frame position, frame x-axis in the surface's tangent axes) at q, for holding
        contacts in the next solve."""
        out = {}
        for c in contacts:
            frame = self.robot.contact_site(c.site).frame
            p, R = self._frame(frame, q)
            s = self.surfaces[c.surface]
            out[c.site] = (p, np.array([R[:, 0] @ s.t1, R[:, 0] @ s.t2]))
        return out

    def initial_guess(self, built, q, forces=None) -> np.ndarray:
        P = built.problem
        npts = len(built.force_points)
        if forces is None:
            f = np.zeros((npts, 3))
            f[:, 2] = 1.0 / max(npts, 1)
        else:
            f = forces / built.force_scale
        return P.pack({"q": q, "f": f})

    def solve(self, name, kind, stage_index, contacts, held_state, q_start, q_ref, tracking=True, hint=None,
              phase: int | None = None):
        """One posture. With a ``phase`` the tracking groups are weighted by the phase priorities:
        soft (one solve) or hard (lexicographic: the higher group first, then both with the
        higher group's optimum kept)."""
        from .nlp.priorities import group_of, phase_weights

        if phase is None or not tracking:
            return self._solve(name, kind, stage_index, contacts, held_state, q_start, q_ref, tracking, hint)
        high, soft = phase_weights(phase)
        groups = {group_of(self.robot, c.site) for c in contacts if c.reference is not None and c.site not in held_state}
        if self.options.priorities != "hard" or len(groups) < 2:
            return self._solve(name, kind, stage_index, contacts, held_state, q_start, q_ref, tracking, hint,
                               group_weights=soft if self.options.priorities == "soft" else None)
        low = "arms" if high == "legs" else "legs"
        first = self._solve(name, kind, stage_index, contacts, held_state, q_start, q_ref, tracking, hint,
                            group_weights={high: 1.0, low: 0.0})
        if not first.solution.success:
            return first
        best = first.solution.term_costs[f"tracking_{high}"]
        second = self._solve(name, kind, stage_index, contacts, held_state, first.q, q_ref, tracking, None,
                             group_weights={high: 1.0, low: 1.0},
                             priority={"group": high, "bound": best * (1 + 1e-3) + 1e-6})
        second.solution.time_s += first.solution.time_s
        second.solution.iterations += first.solution.iterations
        second.solution.term_costs[f"first_pass_tracking_{high}"] = best
        return second

    def _solve(self, name, kind, stage_index, contacts, held_state, q_start, q_ref, tracking=True, hint=None,
               group_weights=None, priority=None):
        """Solve from ``q_start``. If that fails: from ``q_start`` with the floating base placed as
        the demonstrator's (``hint``: scaled pelvis position and trunk pitch); then by solving the
        stage without (self-)collision constraints first and starting the full problem from there
        (a homotopy that gets around obstacles the direct path runs into)."""
        held = set(held_state)
        structure = self.structure(contacts, held)
        built = self.builder.get(structure)
        kw = {"tracking": tracking, "group_weights": group_weights, "priority": priority}
        p = self.parameters(built, contacts, held_state, q_ref, **kw)
        sol = solve_stage(built, p, self.initial_guess(built, q_start), self.options.solver, name=name)
        if not sol.success and hint is not None:
            q_hint = q_start.copy()
            q_hint[:3] = hint["position"]
            q_hint[3:7] = [0.0, np.sin(hint["pitch"] / 2), 0.0, np.cos(hint["pitch"] / 2)]
            retry = solve_stage(built, p, self.initial_guess(built, q_hint), self.options.solver, name=name)
            retry.time_s += sol.time_s
            retry.iterations += sol.iterations
            if retry.success or retry.max_violation < sol.max_violation:
                sol = retry
            if not sol.success:
                q_start = q_hint
        if not sol.success and (structure.collision or structure.self_collision):
            relaxed = self.builder.get(StageStructure(structure.contacts, structure.surfaces, structure.boxes,
                                                      False, False))
            pre = solve_stage(relaxed, self.parameters(relaxed, contacts, held_state, q_ref, **kw),
                              self.initial_guess(relaxed, q_start), self.options.solver, name=name)
            if pre.success:
                retry = solve_stage(built, p, self.initial_guess(built, pre.q, pre.forces), self.options.solver,
                                    name=name)
                retry.time_s += sol.time_s + pre.time_s
                retry.iterations += sol.iterations + pre.iterations
                if retry.success or retry.max_violation < sol.max_violation:
                    sol = retry
        return Posture(name, kind, stage_index, tuple(contacts), sol)


def _start_posture(robot, kin, stage: StageSpec) -> np.ndarray:
    """Home posture moved under the first stage's foot references (if any)."""
    q = robot.q_home.copy()
    refs = [c.reference for c in stage.contacts if c.reference is not None]
    if refs:
        q[:2] = np.mean(np.asarray(refs)[:, :2], axis=0)
    return q


def plan_stages(robot, kin, environment: Environment, stages: list[StageSpec],
                options: PlannerOptions | None = None, progress=None, planner: "Planner | None" = None) -> Plan:
    """Stances for every stage, transitions between them; stops at the first failure. An
    exception inside a solve also ends the chain as a partial plan (the postures before it kept).
    ``progress(plan, posture)`` is called after every posture. Pass the ``planner`` of an
    earlier plan to reuse its built graphs and solvers."""
    options = options or PlannerOptions()
    validate_stages(robot, environment, stages, options.workspace)
    planner = planner or Planner(robot, kin, environment, options)
    plan = Plan(robot, environment, stages, options=options, planner=planner)
    try:
        return _chain(plan, planner, robot, kin, stages, options, progress)
    except Exception as exc:  # keep what was computed; report the failure
        plan.status = "partial"
        plan.failure = f"planning stopped after {len(plan.postures)} posture(s): {type(exc).__name__}: {exc}"
        return plan


def _chain(plan, planner, robot, kin, stages, options, progress) -> Plan:
    q = _start_posture(robot, kin, stages[0])
    prev_contacts: tuple[ContactSpec, ...] = ()
    prev_state: dict = {}

    def record(post: Posture) -> bool:
        plan.postures.append(post)
        if progress:
            progress(plan, post)
        return post.solution.success

    def same(c, others) -> bool:
        return any(c.site == d.site and c.surface == d.surface for d in others)

    from .nlp.priorities import stage_phases

    phases = stage_phases(robot, stages, options.phases)

    for k, stage in enumerate(stages):
        if options.mode == "paper":
            held = {c.site: prev_state[c.site] for c in stage.contacts if same(c, prev_contacts)}
            post = planner.paper(stage.name or f"stage{stage.index}", stage.index, stage.contacts, held, q, phases[k])
            post.phase = phases[k]
            forces = planner.forces_for(post, held)  # the pipeline has no forces: do any exist?
            post.solution.forces, post.solution.force_points = forces.forces, forces.force_points
            post.solution.meta.update({"statically_feasible": forces.success, "force_solve_status": forces.status,
                                       "statics_worst": [[n, float(v)] for n, v in forces.worst]})
            if not record(post):
                return _fail(plan, post)
            q = post.q
            prev_contacts = stage.contacts
            prev_state = planner.contact_state(stage.contacts, q)
            continue
        # transition from the previous stance: common contacts only
        common = tuple(c for c in prev_contacts if same(c, stage.contacts))
        if k > 0 and options.transitions and common:
            post = planner.solve(f"transition{k - 1}_{k}", "transition", k - 1, common,
                                 {c.site: prev_state[c.site] for c in common}, q, q, tracking=False)
            if not record(post):
                return _fail(plan, post)
            q = post.q
        held = {c.site: prev_state[c.site] for c in stage.contacts if same(c, prev_contacts)}
        post = planner.solve(stage.name or f"stage{stage.index}", "stance", stage.index, stage.contacts, held, q, q,
                             hint=stage.meta.get("base_hint"), phase=phases[k])
        post.phase = phases[k]
        if not record(post):
            return _fail(plan, post)
        q = post.q
        prev_contacts = stage.contacts
        prev_state = planner.contact_state(stage.contacts, q)
    return plan


def _fail(plan: Plan, post: Posture) -> Plan:
    plan.status = "partial"
    worst = ", ".join(f"{n} ({v:.2e})" for n, v in post.solution.worst) or "none above tolerance"
    plan.failure = (f"{post.kind} '{post.name}' (stage {post.stage}) failed: solver status {post.solution.status}; "
                    f"worst-violated constraints: {worst}")
    return plan
