"""One motion segment as a multi-knot NLP built from the stage terms.

At every knot k (variables q@k, f@k): the constraint terms of a stance whose contacts are the
segment's, all held at their places (on the surface, not sliding, flat, inside, friction cones,
the centre-of-pressure margin, static equilibrium, torque limits, collisions with the floor, the
boxes and between limbs), a posture cost towards the straight line between the segment's ends
and the force regularisation. Between knots: velocity and acceleration smoothness of q and the
rate of the forces. A swing adds the arriving contact's terms at its last knot (on its target,
inside its surface, unloaded), a lift-off term at its second knot and an approach term at its second-to-last.

End conditions are variable bounds: the first knot's q and forces are the previous segment's
end; the last knot's q is the next stance's when the segment ends in it; the forces of the
contacts a shift unloads are zero at its last knot, those of the contact a place loads are zero
at its first.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from toolbox.nlp.problem import StageProblem
from toolbox.scene.contacts import grasping
from toolbox.nlp.stage import StageStructure, bind_terms, knot_terms
from toolbox.nlp.term import StageInputs
from toolbox.errors import ToolboxError
from toolbox.motion.segments import SegmentSpec
from toolbox.motion.settings import MotionSettings
from toolbox.motion.terms import Approach, LiftOff, coupling_terms, coupling_weights
from toolbox.nlp.registry import weights_from

__all__ = ["MotionSettings", "SegmentResult", "SegmentProblem", "SegmentProblemSX", "SOLVERS", "links_per_knot",
           "swing_links", "swing_per_knot", "min_load_sites",
           "clearance_knot"]


@dataclass
class SegmentResult:
    """The solved knots of a segment: ``q`` (N, nq), ``forces`` {(site, frame): (N, 3) [N]},
    solver status, iterations, time [s], worst violation and its constraint."""

    spec: SegmentSpec
    q: np.ndarray
    forces: dict
    success: bool
    status: str
    iterations: int
    time_s: float
    build_s: float
    max_violation: float
    worst: list = field(default_factory=list)
    knots: int = 0
    rounds: int = 1
    meta: dict = field(default_factory=dict)


SOLVERS = ("ipopt", "fatrop")
SOLVE_MAX_ITER = 1500  # iteration limit of one segment solve (motion.max_iterations bounds all of a segment's)
STALL_LEVEL = 2e-4  # motion.stall_window stops a solve only while its best constraint violation is above this
# (converging solves in the shipped climbs' traces sat at most at 2.5e-5 for 300 iterations; the scaled climb's
# unsolvable knee swing at 7.3e-4 for 1400, docs/motion.md)
STALL_GAIN = 10.0  # ... and has not fallen this many times over the window
STALLED = "Stalled"  # the first word of a stalled solve's status
FATROP_BOUND_RELAX = 1e-8  # relative widening of the fixed variables' bounds for fatrop


class _Segment:
    """What both formulations share: the segment's structure, the links that may touch a surface at
    each knot, the clearance knot, the parameters' inputs."""

    def __init__(self, builder, env, spec: SegmentSpec, n: int, options, settings: MotionSettings,
                 torque_limits: dict, targets: dict, clearance: tuple[int, int] | None = None):
        self.builder, self.env, self.spec, self.n = builder, env, spec, int(n)
        self._clearance = None
        if clearance is not None:
            lift, approach = (int(k) for k in clearance)
            if not (1 <= lift <= self.n - 2 and 1 <= approach <= self.n - 2):
                raise ToolboxError(f"segment {spec.name}: clearance knots {clearance} outside 1..{self.n - 2}")
            self._clearance = (lift, approach)
        self.robot = robot = builder.robot
        self.options, self.settings = options, settings
        self.torque_limits, self.targets = torque_limits, targets
        self.structure = StageStructure(tuple((c.site, True) for c in spec.contacts), tuple(c.surface for c in spec.contacts),
                                        tuple(b.name for b in env.boxes), options.self_collision, options.collision, True,
                                        options.stability_margin > 0, pads=options.pads, min_load=options.min_load > 0,
                                        push_out=settings.push_out == "always",
                                        grasps=grasping(robot, env, spec.contacts),
                                        edge_boxes=options.edge_row_boxes(env.boxes))
        self.name = spec.name.replace("/", "_").replace(">", "").replace("-", "_").replace(":", "_")
        self.touching = touching_links(robot, spec, self.n)
        self.swing_links = swing_links(robot, spec)

    @property
    def clearance_knot(self) -> int:
        """The knot (from either end) where a leaving contact must be lifted / an arriving one
        still be above its target: 15 % into the segment, at least the second knot, so the lift
        is spread over several intervals when the segment has many."""
        return clearance_knot(self.n)

    @property
    def clearance_knots(self) -> tuple[int, int]:
        """(the lift-off knot, the approach knot): ``clearance`` if given (e.g. where a coarse
        solution of the segment has them, in time), else :attr:`clearance_knot` from either end."""
        if self._clearance is not None:
            return self._clearance
        m = self.clearance_knot
        return m, self.n - 1 - m

    def links_per_knot(self) -> list[dict]:
        """Surface body -> links that may touch it, at every knot (the collision rows' slack)."""
        return links_per_knot(self.robot, self.structure, self.spec, self.n)

    def swing_per_knot(self) -> list[tuple[frozenset, float]]:
        """(links, swing clearance [m]) at every knot (:func:`swing_per_knot`)."""
        return swing_per_knot(self.robot, self.spec, self.n, self.clearance_knots, self.settings.swing_clearance)

    def _inputs(self, q_refs: np.ndarray):
        """k -> the StageInputs of knot k (posture reference q_refs[k])."""
        robot, spec, st = self.robot, self.spec, self.settings
        contacts = spec.contacts + ((_contact(spec.arrive),) if spec.arrive is not None else ())
        held = {c.site: self.targets[c.site] for c in contacts}
        w = weights_from(st, "motion")
        swing = [extra for _, extra in self.swing_per_knot()]
        o = self.options
        min_load = o.min_load * robot.weight
        loaded = min_load_sites(spec, self.n)
        every = frozenset(c.site for c in contacts)
        return lambda k: StageInputs(robot, self.env, contacts, q_refs[k], w, self.torque_limits, held,
                                     margin=o.margin, stability_margin=o.stability_margin,
                                     torque_margin=o.torque_margin, swing_clearance=swing[k],
                                     min_load=min_load, min_load_exempt=every - loaded[k],
                                     friction_margin=o.friction_margin)

    def _coupling_values(self, lift_point) -> dict:
        spec, st = self.spec, self.settings
        surfaces = self.env.surfaces()
        cv = {**{f"w_{name}": getattr(st, f"w_{name}") for name in coupling_weights()},
              "swing_height": st.swing_height, "swing_tol": st.swing_tol,
              "step_joint": st.joint_speed * st.max_knot_dt, "step_base": st.base_speed * st.max_knot_dt / np.sqrt(3.0),
              "step_force": st.force_rate * st.max_knot_dt}
        if spec.lift is not None:
            cv[f"lift.{spec.lift[0]}"] = (surfaces[spec.lift[1]], lift_point)
        if spec.arrive is not None:
            cv[f"approach.{spec.arrive[0]}"] = (surfaces[spec.arrive[1]], self.targets[spec.arrive[0]][0])
        return cv


class SegmentProblemSX(_Segment):
    """The reference formulation: one SX StageProblem with all ``n`` knots (see the module
    docstring); its exact Hessian is generated for the whole graph, so building it takes seconds.
    :class:`SegmentProblem` builds the same NLP per knot type; tests compare the two."""

    def __init__(self, builder, env, spec: SegmentSpec, n: int, options, settings: MotionSettings,
                 torque_limits: dict, targets: dict, rows: dict | None = None,
                 clearance: tuple[int, int] | None = None):
        super().__init__(builder, env, spec, n, options, settings, torque_limits, targets, clearance)
        robot, touching = self.robot, self.touching
        P = self.problem = StageProblem(self.name)
        self.knots, self.knot_terms = [], []
        for k in range(self.n):
            extra = [pair[0] for pair in (spec.lift, spec.arrive) if pair is not None]
            knot = builder.knot(P, self.structure, f"@k{k}", extra)
            arrive = spec.arrive is not None and k == self.n - 1
            terms = knot_terms(robot, self.structure, builder.geometry, touching.get(k), rows,
                               spec.arrive[0] if arrive else None, self.swing_links)
            for t in terms:
                t.build(knot)
            self.knots.append(knot)
            self.knot_terms.append(terms)
        self.coupling = coupling_terms(self.knots[0].points, builder.weight)
        m_lift, m_approach = self.clearance_knots
        if spec.lift is not None and self.n >= 3:
            self.coupling.append(LiftOff(robot.contact_site(spec.lift[0]), spec.lift[1], m_lift))
        if spec.arrive is not None and self.n >= 3:
            self.coupling.append(Approach(robot.contact_site(spec.arrive[0]), spec.arrive[1], m_approach))
        for t in self.coupling:
            t.build(self.knots)
        self.points = self.knots[0].points
        self._solver = None

    # ------------------------------------------------------------------
    def parameters(self, q_refs: np.ndarray, lift_point=None) -> np.ndarray:
        inputs = self._inputs(q_refs)
        values = {}
        for k, terms in enumerate(self.knot_terms):
            values.update(bind_terms(terms, inputs(k), f"@k{k}"))
        cv = self._coupling_values(lift_point)
        for t in self.coupling:
            values.update(t.bind(cv))
        return self.problem.pack_parameters(values)

    def bounds(self, q0, f0: dict | None, q_end) -> tuple[np.ndarray, np.ndarray]:
        P, spec = self.problem, self.spec
        lbx, ubx = P.lbx.copy(), P.ubx.copy()
        w = self.builder.weight

        def fix(name, value):
            v = P.variables[name]
            lbx[v.offset:v.offset + v.sym.numel()] = value
            ubx[v.offset:v.offset + v.sym.numel()] = value

        fix("q@k0", q0)
        if q_end is not None:
            fix(f"q@k{self.n - 1}", q_end)
        for k, zero in ((0, spec.load), (self.n - 1, spec.unload)):
            v = P.variables[f"f@k{k}"]
            for i, (site, _) in enumerate(self.points):
                if site in zero:
                    lbx[v.offset + 3 * i:v.offset + 3 * i + 3] = 0.0
                    ubx[v.offset + 3 * i:v.offset + 3 * i + 3] = 0.0
        if f0 is not None:
            v = P.variables["f@k0"]
            for i, pt in enumerate(self.points):
                if pt in f0:
                    lbx[v.offset + 3 * i:v.offset + 3 * i + 3] = f0[pt] / w
                    ubx[v.offset + 3 * i:v.offset + 3 * i + 3] = f0[pt] / w
        return lbx, ubx

    def guess(self, qs: np.ndarray, fs: dict | None) -> np.ndarray:
        P = self.problem
        values = {}
        for k in range(self.n):
            values[f"q@k{k}"] = qs[k]
            f = np.zeros((len(self.points), 3))
            f[:, 2] = 1.0 / max(len(self.points), 1)
            if fs is not None:
                for i, pt in enumerate(self.points):
                    if pt in fs:
                        f[i] = fs[pt][k] / self.builder.weight
            values[f"f@k{k}"] = f
        return P.pack(values)

    def solve(self, qs_guess, fs_guess, q0, f0, q_end, lift_point) -> SegmentResult:
        from toolbox.solve.registry import make_solver

        P = self.problem
        t0 = time.perf_counter()
        if self._solver is None:
            self._solver = make_solver(P, "ipopt", {"ipopt.max_iter": SOLVE_MAX_ITER, "ipopt.tol": 1e-6})
            self._terms = P.term_function()
        build_s = time.perf_counter() - t0
        p = self.parameters(_line(qs_guess[0], qs_guess[-1], self.n), lift_point)
        lbx, ubx = self.bounds(q0, f0, q_end)
        x0 = np.clip(self.guess(qs_guess, fs_guess), lbx, ubx)
        t1 = time.perf_counter()
        res = self._solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=P.lbg, ubg=P.ubg)
        solve_s = time.perf_counter() - t1
        stats = self._solver.stats()
        x = np.array(res["x"]).ravel()
        _, viol, rows = P.evaluate(x, p, self._terms)
        bx = np.maximum(np.maximum(lbx - x, x - ubx), 0.0)
        viol["bounds"] = float(bx.max(initial=0.0))
        worst = sorted(((rows.get(k, k), v) for k, v in viol.items() if v > 1e-6), key=lambda kv: -kv[1])[:5]
        parts = P.unpack(x)
        qs = np.array([parts[f"q@k{k}"] for k in range(self.n)])
        forces = {pt: np.array([parts[f"f@k{k}"].reshape(-1, 3)[i] for k in range(self.n)]) * self.builder.weight
                  for i, pt in enumerate(self.points)}
        max_v = max(viol.values())
        return SegmentResult(self.spec, qs, forces, bool(stats.get("success")) and max_v <= 1e-6,
                             str(stats.get("return_status")), int(stats.get("iter_count", -1)), solve_s, build_s,
                             max_v, worst, self.n)


class SegmentProblem(_Segment):
    """Builds and solves one segment's NLP with ``n`` knots (see the module docstring), per knot
    type (:mod:`toolbox.motion.mapped`): one SX Function for the regular knots applied with
    ``Function.map`` inside an MX NLP, so the derivatives are generated once per knot type.
    ``settings.solver`` picks Ipopt or fatrop."""

    drop_fixed_first = False  # True: leave out knot 0's rows when it is fixed (constants; another Ipopt path)
    adaptive_mu = False  # True: Ipopt's adaptive barrier update (the planner's retry after a failed solve)
    mu_init = None  # Ipopt's initial barrier parameter (None: Ipopt's 0.1); motion.mu_init's first try
    acceptable_viol = 0.0  # > 0: stop once the violation stayed below it for 15 iterations (motion.coarse_tolerance)

    def __init__(self, builder, env, spec: SegmentSpec, n: int, options, settings: MotionSettings,
                 torque_limits: dict, targets: dict, rows: dict | None = None,
                 clearance: tuple[int, int] | None = None):
        """``targets``: site -> (position [m], x-axis in its surface's tangent axes) where every
        contact of the segment (and an arriving one) is held; ``rows``: the collision rows kept
        (toolbox.nlp.rows; None: all); ``clearance``: the lift-off and approach knots (None:
        15 % from either end, :attr:`clearance_knots`)."""
        from toolbox.motion.mapped import MappedSegment

        solver = getattr(settings, "solver", "ipopt")
        if solver not in SOLVERS:
            raise ToolboxError(f"motion.solver: unknown value {solver!r}; allowed: {', '.join(SOLVERS)}")
        super().__init__(builder, env, spec, n, options, settings, torque_limits, targets, clearance)
        self.solver_name = solver
        self.mapped = MappedSegment(self, rows)
        self.points = self.mapped.points
        self._solvers: dict = {}

    def parameters(self, q_refs: np.ndarray, lift_point=None) -> tuple[dict, list, dict]:
        """(every knot type's parameter matrix, the clearance rows' parameters, the coupling terms'
        parameters by name: w_velocity, w_force_rate, w_acceleration, step_joint [rad], step_base [m],
        step_force [N])."""
        knot_p = self.mapped.knot_parameters(self._inputs(q_refs))
        cv = self._coupling_values(lift_point)
        clear_p = self.mapped.clearance_parameters(cv)
        coupling = {spec.name: cv[spec.name] for spec in self.mapped.coupling_parameters()}
        return knot_p, clear_p, coupling

    def bounds(self, q0, f0: dict | None, q_end, f_end: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of the knot matrix Z (nq + 3 n_points, n): joint limits; the first knot's
        q and forces (if given: None leaves the first knot free), the last knot's q (if the segment
        ends in a stance or in the next segment's first knot) and forces (``f_end``), zero forces
        of the loaded / unloaded sites."""
        m, spec, n = self.mapped, self.spec, self.n
        P = m.types[0].problem
        lo = np.repeat(P.lbx[:, None], n, axis=1)
        up = np.repeat(P.ubx[:, None], n, axis=1)
        nq, w = m.nq, self.builder.weight
        if q0 is not None:
            lo[:nq, 0] = up[:nq, 0] = q0
        if q_end is not None:
            lo[:nq, n - 1] = up[:nq, n - 1] = q_end
        for k, zero in ((0, spec.load), (n - 1, spec.unload)):
            for i, (site, _) in enumerate(self.points):
                if site in zero:
                    lo[nq + 3 * i:nq + 3 * i + 3, k] = up[nq + 3 * i:nq + 3 * i + 3, k] = 0.0
        for k, given in ((0, f0), (n - 1, f_end)):
            for i, pt in enumerate(self.points):
                if given is not None and pt in given:
                    lo[nq + 3 * i:nq + 3 * i + 3, k] = up[nq + 3 * i:nq + 3 * i + 3, k] = given[pt] / w
        return lo, up

    def guess(self, qs: np.ndarray, fs: dict | None) -> np.ndarray:
        """The knot matrix Z of the initial guess (forces scaled by the robot's weight)."""
        m = self.mapped
        Z = np.zeros((m.nz, self.n))
        Z[:m.nq] = np.asarray(qs, float).T
        F = np.zeros((len(self.points), 3, self.n))
        F[:, 2, :] = 1.0 / max(len(self.points), 1)
        if fs is not None:
            for i, pt in enumerate(self.points):
                if pt in fs:
                    F[i] = np.asarray(fs[pt], float).T / self.builder.weight
        Z[m.nq:] = F.reshape(-1, self.n)
        return Z

    def _solver(self, include_first: bool, max_iter: int = SOLVE_MAX_ITER):
        from toolbox.solve.registry import solver_options

        key = (self.solver_name, include_first, self.adaptive_mu, self.mu_init, max_iter, self.acceptable_viol)
        if key not in self._solvers:
            from toolbox.solve.callback import DeadlineWatch

            watch = None
            nlp = self.mapped.nlp(self.solver_name, include_first)
            if self.solver_name == "ipopt":
                plugin, opts = solver_options("ipopt")
                opts = {**opts, "ipopt.max_iter": max_iter, "ipopt.tol": 1e-6}
                # a solve stops at the segment's deadline, and when it makes no progress
                watch = DeadlineWatch(f"{self.name}_deadline", ng=len(nlp.lbg), window=self.settings.stall_window,
                                      level=STALL_LEVEL, gain=STALL_GAIN)
                opts = {**opts, **watch.solver_options}
                if self.adaptive_mu:
                    opts["ipopt.mu_strategy"] = "adaptive"
                if self.mu_init is not None:
                    opts["ipopt.mu_init"] = float(self.mu_init)
                if self.acceptable_viol > 0:
                    # Ipopt's "acceptable" exit on the violation alone (the scaled optimality error and
                    # the dual infeasibility not judged): a path that keeps every row, not an optimum
                    opts.update({"ipopt.acceptable_tol": 1e20, "ipopt.acceptable_dual_inf_tol": 1e20,
                                 "ipopt.acceptable_constr_viol_tol": float(self.acceptable_viol),
                                 "ipopt.acceptable_compl_inf_tol": 1e20, "ipopt.acceptable_iter": 15,
                                 # the restoration phase keeps Ipopt's defaults: with these it would
                                 # stop at once and report the problem infeasible
                                 "ipopt.resto.acceptable_tol": 1e-6, "ipopt.resto.acceptable_dual_inf_tol": 1e10,
                                 "ipopt.resto.acceptable_constr_viol_tol": 1e-2, "ipopt.resto.acceptable_iter": 15})
            else:
                nx, nu, ng = nlp.stages
                # expand: the MX graph (Function.map inside) becomes one SX graph: a few seconds more to
                # set up, half the time per iteration
                plugin, opts = "fatrop", {"structure_detection": "manual", "N": self.n - 1, "nx": nx, "nu": nu,
                                          "ng": ng, "equality": list(nlp.lbg == nlp.ubg), "print_time": False,
                                          "expand": True,
                                          "fatrop": {"print_level": 0, "max_iter": max_iter, "tol": 1e-6,
                                                     # the guess closer to its bounds (default 1e-2): the
                                                     # coarse place-first solve converges (47 it, else 1500)
                                                     "bound_push": 1e-4, "bound_frac": 1e-4}}
            if plugin == "ipopt":  # fatrop's interface takes no derivative functions: it generates its own
                # no multipliers of the parameters (nlp_grad): they need the Lagrangian's gradient in
                # p, which nothing uses and compiled knot functions (motion.jit) cannot differentiate
                opts = {**opts, **nlp.derivatives, "calc_lam_p": False, "no_nlp_grad": True}
            S = ca.nlpsol(f"{self.name}_{self.solver_name}", plugin, nlp.nlp, opts)
            self._solvers[key] = (S, nlp, watch)  # the watch must outlive the solver
        return self._solvers[key]

    def solve(self, qs_guess, fs_guess, q0, f0, q_end, lift_point, f_end: dict | None = None,
              max_iter: int = SOLVE_MAX_ITER, deadline: float = float("inf")) -> SegmentResult:
        """Solve from the guess (``max_iter``: the solver's iteration limit; Ipopt stops at
        ``deadline``, a time.perf_counter() value, with status User_Requested_Stop)."""
        m, n = self.mapped, self.n
        lo, up = self.bounds(q0, f0, q_end, f_end)
        # knot 0 fixed by bounds: its rows and costs are constants and may be left out (evaluated after
        # the solve); fatrop keeps fixed variables as equality rows, so constant rows there are
        # linearly dependent ones: always left out
        drop = self.drop_fixed_first or self.solver_name == "fatrop"
        include_first = not (drop and np.array_equal(lo[:, 0], up[:, 0]))
        t0 = time.perf_counter()
        S, nlp, watch = self._solver(include_first, int(max_iter))
        build_s = time.perf_counter() - t0
        knot_p, clear_p, coupling = self.parameters(_line(qs_guess[0], qs_guess[-1], n), lift_point)
        p = m.pack_p(knot_p, clear_p, coupling)
        Z0 = np.clip(self.guess(qs_guess, fs_guess), lo, up)
        lo_x, up_x = lo, up
        if self.solver_name == "fatrop" and FATROP_BOUND_RELAX > 0:
            # fatrop keeps a fixed variable (lbx == ubx) as a bound of zero width: with a whole knot
            # fixed (a segment's first / last knot) the steps stall under a growing Hessian
            # regularisation until max_iter. That knot's bounds relaxed as Ipopt's bound_relax_factor
            # does (1e-8 relative); a knot's zero forces alone stay fixed (relaxed, they fail more)
            whole = np.all(lo == up, axis=0)
            tol = FATROP_BOUND_RELAX * np.maximum(1.0, np.abs(lo))
            lo_x, up_x = np.where(whole, lo - tol, lo), np.where(whole, up + tol, up)
        lbx, ubx = nlp.bounds_of(lo_x.ravel(order="F"), up_x.ravel(order="F"))
        x0 = nlp.x_of(Z0.ravel(order="F"))
        if watch is not None:
            watch.arm(deadline, nlp.lbg, nlp.ubg)
        t1 = time.perf_counter()
        res = S(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=nlp.lbg, ubg=nlp.ubg)
        solve_s = time.perf_counter() - t1
        stats = S.stats()
        _trace_solve(self.name, n, stats, solve_s, adaptive=self.adaptive_mu)
        Z = nlp.z_of(np.array(res["x"]).ravel(), m.nz * n).reshape((m.nz, n), order="F")
        if self.solver_name == "fatrop":
            Z = np.clip(Z, lo, up)  # the fixed variables back on their values (within the relaxation)
        viol, rows = m.evaluate(Z, knot_p, clear_p, coupling)
        bx = np.maximum(np.maximum(lo - Z, Z - up), 0.0)
        viol["bounds"] = float(bx.max(initial=0.0))
        worst = sorted(((rows.get(k, k), v) for k, v in viol.items() if v > 1e-6), key=lambda kv: -kv[1])[:5]
        qs = Z[:m.nq].T.copy()
        F = Z[m.nq:].reshape(len(self.points), 3, n)
        forces = {pt: F[i].T * self.builder.weight for i, pt in enumerate(self.points)}
        max_v = max(viol.values())
        status = str(stats.get("return_status"))
        if self.solver_name == "fatrop":
            status = "Solve_Succeeded" if stats.get("success") else f"fatrop return flag {status}"
        elif watch is not None and watch.stalled is not None:
            k, best, before = watch.stalled
            status = (f"{STALLED}: constraint violation {best:.1e} at its best after {k} iterations, {before:.1e} "
                      f"{watch.window} iterations before (less than {STALL_GAIN:g}x lower; motion.stall_window)")
        return SegmentResult(self.spec, qs, forces, bool(stats.get("success")) and max_v <= max(1e-6, self.acceptable_viol),
                             status, int(stats.get("iter_count", -1)), solve_s, build_s, max_v, worst, self.n,
                             meta={"solver": self.solver_name})


def _trace_solve(name: str, n: int, stats: dict, solve_s: float, adaptive: bool = False) -> None:
    """With $CLIMB_SEGMENT_TRACE naming a file, append one JSON line per segment solve: its name,
    knots, status, iterations, time, whether Ipopt's adaptive barrier ran and its primal and dual
    infeasibility after every iteration (the data a stall or progress rule is chosen from;
    docs/motion.md)."""
    import os

    path = os.environ.get("CLIMB_SEGMENT_TRACE")
    if not path:
        return
    import json

    its = stats.get("iterations") or {}
    line = {"segment": name, "knots": int(n), "status": str(stats.get("return_status")),
            "iterations": int(stats.get("iter_count", -1)), "solve_s": round(float(solve_s), 3), "adaptive": adaptive,
            "inf_pr": [float(v) for v in its.get("inf_pr", [])],
            "inf_du": [float(v) for v in its.get("inf_du", [])]}
    with open(path, "a") as fh:
        fh.write(json.dumps(line) + "\n")


def min_load_sites(spec: SegmentSpec, n: int) -> list[frozenset]:
    """The contacts that carry ``planner.min_load`` at each of a segment's n knots: every held one
    but those a shift unloads (all along its ramp to zero) and the one a swing brings in (unloaded
    on arrival); a contact a place loads carries it at the last knot, the next segment's first."""
    held = frozenset(spec.sites) - frozenset(spec.unload)
    out = []
    for k in range(n):
        out.append(held - frozenset(spec.load) if k < n - 1 else held)
    return out


def clearance_knot(n: int) -> int:
    """The default lift-off knot of an ``n``-knot swing (the approach knot: as far from the end)."""
    return int(max(1, min(round(0.15 * (n - 1)), (n - 1) // 2 - 1 if n > 4 else 1)))


def touching_links(robot, spec: SegmentSpec, n: int) -> dict:
    """knot -> surface body -> links that may touch it besides the held contacts: the leaving limb
    at the first knot, the arriving one at the last."""
    out: dict = {}
    for role, k in (("lift", 0), ("arrive", n - 1)):
        pair = getattr(spec, role)
        if pair is not None:
            link = robot.link_of_frame(robot.contact_site(pair[0]).frame)
            out.setdefault(k, {}).setdefault(pair[1].split(".")[0], set()).update(robot.fixed_ancestors(link))
    return out


def swing_links(robot, spec: SegmentSpec) -> frozenset:
    """The links of a swing's moving limb: for the site lifting off and the one arriving, if it is a
    surface site (a sole, a palm), the links of its chain from the site's link to the chain's tip,
    with the links fixed to them; empty for a shift or a place, and for a knee or elbow (a point
    site): a kneeling shin passes the table's edge closely (2 cm on the moving shin and foot made the
    scaled climb's right-knee swing fall in PyBullet, 3 cm made the default climb's infeasible)."""
    if spec.kind != "swing":
        return frozenset()
    out: set = set()
    for pair in (spec.lift, spec.arrive):
        if pair is None:
            continue
        site = robot.contact_site(pair[0])
        if site.kind != "surface":
            continue
        link = robot.link_of_frame(site.frame)
        chain = robot.chains[site.chain].links
        for lk in (chain[chain.index(link):] if link in chain else (link,)):
            out |= robot.rigid_group(lk)
    return frozenset(out)


def moving_chain_links(robot, spec: SegmentSpec) -> frozenset:
    """Every link of a swing's moving limb (the chain of its moving site, with the links fixed to
    them), whose boxes get the edge rows (planner.edge_rows); empty for a shift or a place."""
    if spec.kind != "swing" or spec.moving is None:
        return frozenset()
    out: set = set()
    for lk in robot.chains[robot.contact_site(spec.moving).chain].links:
        out |= robot.rigid_group(lk)
    return frozenset(out)


def swing_per_knot(robot, spec: SegmentSpec, n: int, clearance_knots: tuple[int, int], value: float) -> list:
    """(moving links, clearance [m]) per knot: ``value`` strictly after the lift-off knot (when a
    contact lifts) and strictly before the approach knot (when one arrives), never at the first and
    last knots (the stances'), 0 elsewhere (the lift-off and approach rows and the contact's own
    slack govern the ends)."""
    links = swing_links(robot, spec)
    m_lift, m_approach = clearance_knots
    out = []
    for k in range(n):
        inside = (0 < k < n - 1 and (spec.lift is None or k > m_lift)
                  and (spec.arrive is None or k < m_approach))
        out.append((links, float(value) if links and inside else 0.0))
    return out


def links_per_knot(robot, structure, spec: SegmentSpec, n: int) -> list[dict]:
    """Surface body -> links that may touch it, at every knot (the collision rows' slack)."""
    from toolbox.nlp.stage import contact_links

    base = contact_links(robot, structure)
    touching = touching_links(robot, spec, n)
    out = []
    for k in range(n):
        links = {b: set(v) for b, v in base.items()}
        for body, extra in touching.get(k, {}).items():
            links.setdefault(body, set()).update(extra)
        out.append(links)
    return out


def _contact(pair):
    from toolbox.scene.contacts import ContactSpec

    return ContactSpec(pair[0], pair[1])


def _line(a, b, n) -> np.ndarray:
    """n configurations on the straight line from a to b (quaternion normalised)."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    qs = (1 - s) * a + s * b
    qs[:, 3:7] /= np.linalg.norm(qs[:, 3:7], axis=1, keepdims=True)
    return qs
