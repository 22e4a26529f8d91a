"""The motion of a whole plan: the segments between every pair of consecutive stances, solved one
after another (each starts where the one before ended), time-scaled, then sampled.

Time scaling: the interval between knots i and i+1 lasts
dt_i = max(min_knot_dt, max_j |dq_j| / joint_speed, |d base| / base_speed, max_c |d fn_c| / force_rate),
so no joint moves faster than ``joint_speed`` [rad/s]; a segment whose largest dt_i exceeds
``max_knot_dt`` is solved again with more knots (at most ``max_rounds`` times).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..contacts import ContactSpec
from ..errors import ToolboxError
from .problem import SegmentProblem, SegmentResult, _line
from .settings import MotionSettings
from .segments import pair_segments

__all__ = ["Motion", "plan_motion", "knot_times", "stance_states", "motion_builder"]


def motion_builder(planner, settings: MotionSettings):
    """The StageBuilder of the segment NLPs: the planner's, or one with ``settings.contact_slack``
    when that differs from the planner's (the same robot, kinematics and other constants)."""
    b = planner.builder
    if abs(b.geometry.contact_slack - settings.contact_slack) < 1e-12:
        return b
    from ..nlp.stage import StageBuilder

    return StageBuilder(b.robot, b.kin, b.geometry.beta, b.geometry.clearance, settings.contact_slack)


@dataclass
class Motion:
    """Solved segments with their knot times [s] (``times[i]`` for ``segments[i]``, starting at the
    segment's t0)."""

    segments: list[SegmentResult] = field(default_factory=list)
    times: list[np.ndarray] = field(default_factory=list)
    settings: MotionSettings = field(default_factory=MotionSettings)
    failure: str = ""
    plan_s: float = 0.0

    @property
    def success(self) -> bool:
        return not self.failure and all(s.success for s in self.segments)

    @property
    def duration(self) -> float:
        return float(self.times[-1][-1]) if self.times else 0.0

    def record(self) -> dict:
        """plan.json's ``motion_plan`` block (without the settings): the outcome and every segment's
        solve record with its knots (t, q, forces), docs/plan-format.md."""
        segments = []
        for r, times in zip(self.segments, self.times):
            segments.append({
                "name": r.spec.name, "kind": r.spec.kind, "success": r.success, "status": r.status,
                "n_knots": r.knots, "iterations": r.iterations, "solve_s": r.time_s, "build_s": r.build_s,
                "max_violation": r.max_violation, "worst_constraints": [[k, float(v)] for k, v in r.worst],
                "collision_rows": r.meta.get("collision_rows"), "rounds": r.rounds,
                "contacts": [[c.site, c.surface] for c in r.spec.contacts],
                "knots": {"t": [float(x) for x in times], "q": r.q.tolist(),
                          "forces": [{"site": site, "frame": frame, "force": v.tolist()}
                                     for (site, frame), v in r.forces.items()]}})
        return {"success": self.success, "failure": self.failure, "plan_s": self.plan_s,
                "duration_s": self.duration, "segments": segments}


def stance_states(robot, env, posture: dict) -> dict:
    """site -> (contact frame position [m], frame x-axis in the surface's tangent axes) of a
    plan.json posture, with Pinocchio numerics."""
    import pinocchio as pin

    from ..plan_io import posture_q

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, posture_q(robot.model, posture))
    surfaces = env.surfaces()
    out = {}
    for c in posture["contacts"]:
        frame = robot.contact_site(c["site"]).frame
        M = data.oMf[robot.frame_id(frame)]
        s = surfaces[c["surface"]]
        out[c["site"]] = (robot.contact_position(data, frame), np.array([M.rotation[:, 0] @ s.t1, M.rotation[:, 0] @ s.t2]))
    return out


def knot_times(qs: np.ndarray, forces: dict, settings: MotionSettings, robot) -> np.ndarray:
    """Interval durations [s] between consecutive knots (see the module docstring)."""
    dq = np.abs(np.diff(qs[:, 7:], axis=0)).max(axis=1)
    db = np.linalg.norm(np.diff(qs[:, :3], axis=0), axis=1)
    dt = np.maximum(dq / settings.joint_speed, db / settings.base_speed)
    if forces:
        by_site: dict = {}
        for (site, _), f in forces.items():
            by_site[site] = by_site.get(site, 0.0) + f[:, 2]  # vertical load per site
        df = np.max([np.abs(np.diff(v)) for v in by_site.values()], axis=0)
        dt = np.maximum(dt, df / settings.force_rate)
    return np.maximum(dt, settings.min_knot_dt)


def _align(q, ref):
    """q with its quaternion's sign matching ref's (the same rotation)."""
    q = np.array(q, float)
    if q[3:7] @ ref[3:7] < 0:
        q[3:7] = -q[3:7]
    return q


def _knots_for(q_a, q_b, dforce, kind, settings) -> int:
    span = max(np.abs(q_b[7:] - q_a[7:]).max() / settings.joint_speed,
               np.linalg.norm(q_b[:3] - q_a[:3]) / settings.base_speed, dforce / settings.force_rate)
    n = int(np.ceil(span / (0.8 * settings.max_knot_dt) * (1.3 if kind == "swing" else 1.0))) + 1 + (2 if kind == "swing" else 0)
    return int(np.clip(n, settings.min_knots + (1 if kind == "swing" else 0), settings.max_knots))


def _resample(qs, fs, n):
    """qs (m, nq) and forces resampled to n knots along the knot index."""
    m = len(qs)
    s_old, s_new = np.linspace(0, 1, m), np.linspace(0, 1, n)
    q = np.array([np.interp(s_new, s_old, qs[:, j]) for j in range(qs.shape[1])]).T
    q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    f = {pt: np.array([np.interp(s_new, s_old, v[:, i]) for i in range(3)]).T for pt, v in fs.items()}
    return q, f


def plan_motion(plan: dict, robot, builder, env, options, settings: MotionSettings | None = None,
                progress=None) -> Motion:
    """Segments between consecutive stances of a plan.json dict (``builder``: a StageBuilder of
    the robot; ``options``: the PlannerOptions). Stops at the first segment that fails (the
    segments before it kept, ``failure`` says why)."""
    from ..plan_io import posture_q

    settings = settings or MotionSettings()
    t_start = time.perf_counter()
    stances = [p for p in plan["postures"] if p["kind"] == "stance"]
    transitions = {p["stage"]: p for p in plan["postures"] if p["kind"] == "transition"}
    if len(stances) < 2:
        raise ToolboxError(f"{plan.get('_path', 'plan')}: a motion needs at least two stances, got {len(stances)}")
    limits = {j: float(v) for j, v in plan["torque_limits"].items()}
    motion = Motion(settings=settings)
    from .rows import CollisionRows

    rows_fn = CollisionRows(builder)
    q_prev = posture_q(robot.model, stances[0])
    f_prev = {(c["site"], p["frame"]): np.asarray(p["force"], float) for c in stances[0]["contacts"] for p in c["points"]}
    t_now = 0.0
    for a, b in zip(stances, stances[1:]):
        A = tuple(ContactSpec(c["site"], c["surface"]) for c in a["contacts"])
        B = tuple(ContactSpec(c["site"], c["surface"]) for c in b["contacts"])
        state_a, state_b = stance_states(robot, env, a), stance_states(robot, env, b)
        targets = {**{s: v for s, v in state_b.items()}, **{s: v for s, v in state_a.items()}}
        for s in state_b:  # contacts made in b are held where b has them
            if not any(c.site == s for c in A):
                targets[s] = state_b[s]
        q_b = _align(posture_q(robot.model, b), q_prev)
        f_b = {(c["site"], p["frame"]): np.asarray(p["force"], float) for c in b["contacts"] for p in c["points"]}
        t_k = transitions.get(a["stage"])
        specs = pair_segments(robot, a["name"], A, b["name"], B)
        solved_ahead: dict = {}  # index -> (result, dt) of a place segment solved before its swing
        for i, spec in enumerate(specs):
            q_end = q_b if spec.end is not None else None
            f_end = f_b if spec.end is not None else None  # a segment ending in stance b: its q and forces
            if i in solved_ahead:
                result, dt = solved_ahead.pop(i)
                if progress:
                    progress(result)
                motion.segments.append(result)
                motion.times.append(t_now + np.concatenate([[0.0], np.cumsum(dt)]))
                t_now = float(motion.times[-1][-1])
                q_prev = result.q[-1].copy()
                f_prev = {pt: v[-1].copy() for pt, v in result.forces.items()}
                continue
            nxt = specs[i + 1] if i + 1 < len(specs) else None
            if spec.kind == "swing" and nxt is not None and nxt.kind == "place":
                # the place first, from a free first knot (the new contact touching, unloaded) to
                # stance b; the swing then ends in that knot
                place, pdt = _place_first(builder, env, nxt, b, q_b, _limb_from(robot, q_prev, q_b, spec.moving),
                                          options, settings, limits, targets, rows_fn)
                if place.success and pdt.max() <= settings.max_knot_dt + 1e-9:
                    solved_ahead[i + 1] = (place, pdt)
                    q_end = place.q[0].copy()
                    f_end = {pt: v[0].copy() for pt, v in place.forces.items() if pt[0] in spec.sites}
            ahead = a.get("unload") if spec.kind == "shift" else None  # the stance's look-ahead knot
            guess_end = q_b if (spec.kind != "shift" or t_k is None) else _align(posture_q(robot.model, t_k), q_prev)
            if spec.end is None and spec.kind == "shift" and t_k is None:
                guess_end = q_prev
            if spec.kind == "swing" and spec.end is None and spec.moving is not None:
                # a swing before a place: the body stays where the shift left it (the weight moves in
                # the place segment, once the new contact can take it); the moving limb as in stance b
                guess_end = _limb_from(robot, q_prev, q_b, spec.moving)
            if ahead is not None and set(ahead["sites"]) == set(spec.unload):
                guess_end = _align(posture_q(robot.model, ahead), q_prev)
            else:
                ahead = None
            load_b = sum(p["force"][2] for c in b["contacts"] if c["site"] in spec.load for p in c["points"])
            load_a = sum(f[2] for (site, _), f in f_prev.items() if site in spec.unload)
            n = _knots_for(q_prev, guess_end, max(load_a, load_b), spec.kind, settings)
            lift_point = None
            if spec.lift is not None:
                lift_point = targets[spec.lift[0]][0]
            qs = _line(q_prev, guess_end, n)
            fs = _force_guess(f_prev, spec, b, n, ahead)
            if q_end is not None and spec.end is None:  # ends in the place solved first
                qs = _line(q_prev, q_end, n)
            result, dt = _solve_segment(builder, env, spec, n, options, settings, limits, targets, rows_fn,
                                        qs, fs, q_prev, f_prev, q_end, lift_point, f_end)
            motion.segments.append(result)
            if progress:
                progress(result)
            if not result.success:
                motion.failure = (f"segment '{spec.name}' failed: solver status {result.status}; worst-violated "
                                  f"constraints: {', '.join(f'{k} ({v:.2e})' for k, v in result.worst) or 'none'}")
                motion.times.append(np.full(len(result.q), t_now))
                break
            if dt.max() > settings.max_knot_dt + 1e-9:
                motion.failure = (f"segment '{spec.name}': knot spacing {dt.max():.3f} s > {settings.max_knot_dt} s "
                                  f"with {result.knots} knots after {result.rounds} round(s)")
            motion.times.append(t_now + np.concatenate([[0.0], np.cumsum(dt)]))
            t_now = float(motion.times[-1][-1])
            q_prev = result.q[-1].copy()
            f_prev = {pt: v[-1].copy() for pt, v in result.forces.items()}
        if motion.failure:
            break
    motion.plan_s = time.perf_counter() - t_start
    return motion


def _limb_from(robot, q_body: np.ndarray, q_limb: np.ndarray, site: str) -> np.ndarray:
    """``q_body`` with the joints of ``site``'s chain taken from ``q_limb``."""
    q = np.array(q_body, float)
    for j in robot.chains[robot.contact_site(site).chain].joints:
        i = robot.joint_index_q(j)
        q[i] = q_limb[i]
    return q


def _place_first(builder, env, spec, b: dict, q_b, q_start, options, settings, limits, targets, rows_fn):
    """A place segment solved before the swing that leads into it: its first knot free (the new
    contact touching with no load), its last stance b's posture; the guess goes from ``q_start``
    (the body where the swing starts, the moving limb as in stance b) to stance b, the new
    contact's load rising from zero."""
    f_b = {(c["site"], p["frame"]): np.asarray(p["force"], float) for c in b["contacts"] for p in c["points"]
           if c["site"] not in spec.load}
    load_b = sum(p["force"][2] for c in b["contacts"] if c["site"] in spec.load for p in c["points"])
    q_start = _align(q_start, q_b)
    n = _knots_for(q_start, q_b, load_b, spec.kind, settings)
    f_end = None
    if spec.end is not None:  # ends in stance b: its posture and its forces
        f_end = {(c["site"], p["frame"]): np.asarray(p["force"], float) for c in b["contacts"] for p in c["points"]}
    return _solve_segment(builder, env, spec, n, options, settings, limits, targets, rows_fn, _line(q_start, q_b, n),
                          _force_guess(f_b, spec, b, n), None, None, q_b if spec.end is not None else None, None,
                          f_end)


def _solve_segment(builder, env, spec, n, options, settings, limits, targets, rows_fn, qs, fs, q0, f0, q_end,
                   lift_point, f_end=None):
    """Solve a segment with the collision rows near contact along the guess; add every row found
    violated at the solution and solve again; re-solve with more knots while the time scaling
    needs a spacing above max_knot_dt. A swing of more than ``settings.coarse_knots`` knots is
    first solved with that many knots and no step limits; its solution, resampled, is the guess
    (a path around the obstacles that the straight line in joint space runs through). Returns
    (result, interval durations or None)."""
    result, dt = None, None
    total_it, total_t, total_build = 0, 0.0, 0.0
    coarse_note = None
    if spec.kind == "swing" and settings.coarse_knots and n > settings.coarse_knots:
        from dataclasses import replace

        free = replace(settings, joint_speed=1e3, base_speed=1e3, force_rate=1e6)  # step limits off
        qc, fc = _resample(qs, fs, settings.coarse_knots)
        coarse = _solve_with_rows(builder, env, spec, settings.coarse_knots, options, free, limits, targets, rows_fn,
                                  qc, fc, q0, f0, q_end, lift_point, f_end)
        total_it, total_t, total_build = coarse.iterations, coarse.time_s, coarse.build_s
        coarse_note = {"knots": coarse.knots, "success": coarse.success, "iterations": coarse.iterations}
        if coarse.success:
            qs, fs = _resample(coarse.q, coarse.forces, n)
    for rnd in range(settings.max_rounds):
        result = _solve_with_rows(builder, env, spec, n, options, settings, limits, targets, rows_fn, qs, fs, q0, f0,
                                  q_end, lift_point, f_end)
        total_it += result.iterations
        total_t += result.time_s
        total_build += result.build_s
        result.rounds = rnd + 1
        result.iterations, result.time_s, result.build_s = total_it, total_t, total_build
        if coarse_note is not None:
            result.meta["coarse"] = coarse_note
        if not result.success:
            if n >= settings.max_knots or rnd == settings.max_rounds - 1:
                break
            n = int(min(settings.max_knots, np.ceil(n * 1.5)))  # the step limits may need more knots
            qs, fs = _resample(qs, fs, n)
            continue
        dt = knot_times(result.q, result.forces, settings, builder.robot)
        if dt.max() <= settings.max_knot_dt + 1e-9 or n >= settings.max_knots:
            break
        n = int(min(settings.max_knots, np.ceil((n - 1) * dt.max() / settings.max_knot_dt * 1.15) + 1))
        qs, fs = _resample(result.q, result.forces, n)
    return result, dt


def _solve_with_rows(builder, env, spec, n, options, settings, limits, targets, rows_fn, qs, fs, q0, f0, q_end,
                     lift_point, f_end=None):
    """One segment with ``n`` knots: the collision rows near contact along the guess, then every
    row found violated at the solution added and the segment solved again (at most
    ``settings.max_row_rounds`` solves). Iterations and times are summed over the solves."""
    from ..nlp.stage import StageStructure
    from .problem import links_per_knot
    from .rows import CollisionRows

    st = StageStructure(tuple((c.site, True) for c in spec.contacts), tuple(c.surface for c in spec.contacts),
                        tuple(b.name for b in env.boxes))
    structure_links = links_per_knot(builder.robot, st, spec, n)
    rows = rows_fn.select(qs, env, structure_links, settings.near_rows)
    it, t, build = 0, 0.0, 0.0
    adaptive = False
    for check in range(settings.max_row_rounds):
        problem = SegmentProblem(builder, env, spec, n, options, settings, limits, targets, rows)
        problem.adaptive_mu = adaptive
        result = problem.solve(qs, fs, q0, f0, q_end, lift_point, f_end)
        it, t, build = it + result.iterations, t + result.time_s, build + result.build_s
        if not result.success and not adaptive and getattr(problem, "solver_name", "ipopt") == "ipopt":
            adaptive = True  # once: the same guess with Ipopt's adaptive barrier update
            problem = SegmentProblem(builder, env, spec, n, options, settings, limits, targets, rows)
            problem.adaptive_mu = True
            result = problem.solve(qs, fs, q0, f0, q_end, lift_point, f_end)
            it, t, build = it + result.iterations, t + result.time_s, build + result.build_s
        if not result.success:
            break
        bad = rows_fn.violated(result.q, env, structure_links)
        if CollisionRows.count(bad) == 0:
            break
        rows = CollisionRows.merge(rows, bad)
        qs, fs = result.q, result.forces
        result.success = False
        result.status = f"collision rows violated after {check + 1} round(s)"
    result.iterations, result.time_s, result.build_s = it, t, build
    result.meta = {"collision_rows": CollisionRows.count(rows), "adaptive_mu": adaptive}
    return result


def _force_guess(f_prev: dict, spec, b: dict, n: int, ahead: dict | None = None) -> dict:
    """Forces at n knots: the previous end's, the unloading sites going to zero (the others to
    their forces in the stance's look-ahead knot ``ahead``, if given), the loading site rising to
    its force in the next stance."""
    s = np.linspace(0, 1, n)[:, None]
    out = {pt: np.repeat(f[None], n, axis=0) * ((1 - s) if pt[0] in spec.unload else 1.0) for pt, f in f_prev.items()}
    if ahead is not None:
        for p in ahead["points"]:
            pt = (p["site"], p["frame"])
            if pt in f_prev:
                out[pt] = (1 - s) * f_prev[pt][None] + s * np.asarray(p["force"], float)[None]
    for c in b["contacts"]:
        if c["site"] in spec.load:
            for p in c["points"]:
                out[(c["site"], p["frame"])] = s * np.asarray(p["force"], float)[None]
    return out
