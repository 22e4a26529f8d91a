"""The motion of a whole plan: the segments between every pair of consecutive stances, solved one
after another (each starts where the one before ended), time-scaled, then sampled.

Time scaling: the interval between knots i and i+1 lasts
dt_i = max(min_knot_dt, max_j |dq_j| / joint_speed, |d base| / base_speed, max_c |d fn_c| / force_rate),
so no joint moves faster than ``joint_speed`` [rad/s]; a segment whose largest dt_i exceeds
``max_knot_dt`` is solved again with more knots (at most ``max_rounds`` times).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from toolbox.scene.contacts import ContactSpec
from toolbox.errors import ToolboxError
from toolbox.motion.problem import SOLVE_MAX_ITER, STALLED, SegmentProblem, SegmentResult, _line, clearance_knot
from toolbox.motion.settings import MotionSettings
from toolbox.nlp.constraints import worst_text
from toolbox.motion.segments import pair_segments

__all__ = ["PlannedMotion", "plan_motion", "knot_times", "stance_states", "motion_builder", "motion_workers"]


def motion_builder(planner, settings: MotionSettings):
    """The StageBuilder of the segment NLPs: the planner's, or one with ``settings.contact_slack``
    when that differs from the planner's (the same robot, kinematics and other constants)."""
    b = planner.builder
    if abs(b.geometry.contact_slack - settings.contact_slack) < 1e-12:
        return b
    from toolbox.nlp.stage import StageBuilder

    return StageBuilder(b.robot, b.kin, b.geometry.beta, b.geometry.clearance, settings.contact_slack)


@dataclass
class PlannedMotion:
    """Solved segments with their knot times [s] (``times[i]`` for ``segments[i]``, starting at the
    segment's t0)."""

    segments: list[SegmentResult] = field(default_factory=list)
    times: list[np.ndarray] = field(default_factory=list)
    settings: MotionSettings = field(default_factory=MotionSettings)
    failure: str = ""
    plan_s: float = 0.0
    pairs: dict = field(default_factory=dict, repr=False)  # pair key -> (segments, failure): see plan_motion's reuse
    reused: int = 0  # stance pairs taken from ``reuse`` instead of being planned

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
                "swing_clearance": r.meta.get("swing_clearance"), "min_load": r.meta.get("min_load"),
                "push_out": r.meta.get("push_out"),
                "contacts": [[c.site, c.surface] for c in r.spec.contacts],
                "knots": {"t": [float(x) for x in times], "q": r.q.tolist(),
                          "forces": [{"site": site, "frame": frame, "force": v.tolist()}
                                     for (site, frame), v in r.forces.items()]}})
        return {"success": self.success, "failure": self.failure, "plan_s": self.plan_s,
                "duration_s": self.duration, "reused_pairs": self.reused, "segments": segments}


def stance_states(robot, env, posture: dict) -> dict:
    """site -> (contact frame position [m], frame x-axis in the surface's tangent axes) of a
    plan.json posture, with Pinocchio numerics."""
    import pinocchio as pin

    from toolbox.kinematics.floating_base import posture_q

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


# segments solved coarse first, and above how many coarse_knots' worth of knots: every long swing;
# a place only when long (measured on the default climb: a 42-knot place from its straight line
# took 107 iterations and 28 s, 3.6 s coarse first; shorter places solved coarse first left their
# swings harder, stage3->stage4's r_knee swing 658 instead of 310 iterations)
_COARSE_KINDS = ("swing", "place")
_COARSE_MIN = {"swing": 1, "place": 2}
_SPACING = 0.8  # knots are planned at this share of max_knot_dt, room for the fine solve to deviate


def _knots_for(q_a, q_b, dforce, kind, settings) -> int:
    span = max(np.abs(q_b[7:] - q_a[7:]).max() / settings.joint_speed,
               np.linalg.norm(q_b[:3] - q_a[:3]) / settings.base_speed, dforce / settings.force_rate)
    n = int(np.ceil(span / (_SPACING * settings.max_knot_dt) * (1.3 if kind == "swing" else 1.0))) + 1 + (2 if kind == "swing" else 0)
    return int(np.clip(n, settings.min_knots + (1 if kind == "swing" else 0), settings.max_knots))


def _resample(qs, fs, n, times=None):
    """qs (m, nq) and forces resampled to n knots: evenly along the knot index, or (``times``: the
    m knot times [s]) evenly in time, so that each new interval covers the same duration of the
    time-scaled motion."""
    m = len(qs)
    s_old = np.linspace(0, 1, m) if times is None else (np.asarray(times, float) - times[0]) / (times[-1] - times[0])
    s_new = np.linspace(0, 1, n)
    q = np.array([np.interp(s_new, s_old, qs[:, j]) for j in range(qs.shape[1])]).T
    q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    f = {pt: np.array([np.interp(s_new, s_old, v[:, i]) for i in range(3)]).T for pt, v in fs.items()}
    return q, f


@dataclass
class _Context:
    """What every stance pair's segments need (inherited by forked workers)."""

    robot: object
    builder: object
    env: object
    options: object
    settings: MotionSettings
    limits: dict
    rows_fn: object
    stances: list
    transitions: dict
    starts: list  # stance i's q, its quaternion's sign following the stances before it
    deadline: float = float("inf")  # the plan's (planner.max_plan_s), a time.perf_counter() value


@dataclass(frozen=True)
class _SegmentJob:
    """One segment's solve besides its spec: ``n`` knots, the guess (``qs`` (n, nq), ``fs``: (site,
    frame) -> (n, 3) forces [N]), the contact ``targets`` (site -> (position, x-axis), see
    :func:`stance_states`), the first knot's q and forces (``q0``, ``f0``; None: free), the last
    knot's (``q_end``, ``f_end``; None: free) and a lift's ``lift_point``."""

    n: int
    qs: np.ndarray
    fs: dict
    targets: dict
    q0: np.ndarray | None = None
    f0: dict | None = None
    q_end: np.ndarray | None = None
    lift_point: np.ndarray | None = None
    f_end: dict | None = None


_WORKER_CONTEXT: _Context | None = None


def motion_workers(settings: MotionSettings, n_pairs: int) -> int:
    """Processes that plan stance pairs at once: ``settings.workers`` (0: one per CPU core), at
    most ``n_pairs``; 1 inside a daemonic process (a sweep worker), which may not have children."""
    import multiprocessing
    import os

    if multiprocessing.current_process().daemon:
        return 1
    n = settings.workers or (os.cpu_count() or 1)
    return int(max(1, min(n, n_pairs)))


def _pair_key(ctx: "_Context", i: int) -> str:
    """What stance pair i's segments depend on besides the settings: both stances (contacts and
    forces, posture, look-ahead knot), the transition after the first, the start configurations."""
    import json

    def posture(p):
        return None if p is None else {k: p.get(k) for k in ("name", "stage", "base", "joints", "contacts", "unload")}

    a, b = ctx.stances[i], ctx.stances[i + 1]
    return json.dumps([posture(a), posture(b), posture(ctx.transitions.get(a["stage"])), ctx.starts[i].tolist(),
                       ctx.starts[i + 1].tolist()], sort_keys=True, default=str)


def plan_motion(plan: dict, robot, builder, env, options, settings: MotionSettings | None = None,
                progress=None, reuse: PlannedMotion | None = None, deadline: float = float("inf")) -> PlannedMotion:
    """Segments between consecutive stances of a plan.json dict (``builder``: a StageBuilder of
    the robot; ``options``: the PlannerOptions). Every stance pair starts in its first stance's
    posture and forces and ends in the next one's, so the pairs are independent: with
    ``settings.workers`` != 1 they are planned in forked processes, several at once. The result
    does not depend on it. Stops at the first segment that fails (the segments before it kept,
    ``failure`` says why); ``progress(result)`` is called per segment, in order. ``reuse``: a
    motion planned before with the same settings (e.g. before the stances after some stage were
    adapted): its stance pairs whose stances, transition and starts are the same are taken as
    they are, not planned again. ``deadline`` (a time.perf_counter() value): the plan's time
    budget; a segment running then stops and fails (planner.max_plan_s)."""
    from toolbox.kinematics.floating_base import posture_q

    settings = settings or MotionSettings()
    t_start = time.perf_counter()
    stances = [p for p in plan["postures"] if p["kind"] == "stance"]
    transitions = {p["stage"]: p for p in plan["postures"] if p["kind"] == "transition"}
    if len(stances) < 2:
        raise ToolboxError(f"{plan.get('_path', 'plan')}: a motion needs at least two stances, got {len(stances)}")
    limits = {j: float(v) for j, v in plan["torque_limits"].items()}
    from toolbox.nlp.rows import CollisionRows

    starts = [posture_q(robot.model, stances[0])]
    for st in stances[1:]:
        starts.append(_align(posture_q(robot.model, st), starts[-1]))
    ctx = _Context(robot, builder, env, options, settings, limits, CollisionRows(builder), stances, transitions,
                   starts, float(deadline))
    motion = PlannedMotion(settings=settings)
    n_pairs = len(stances) - 1
    workers = motion_workers(settings, n_pairs)
    t_now = 0.0

    keys = [_pair_key(ctx, i) for i in range(n_pairs)]
    known = reuse.pairs if reuse is not None else {}

    def collect(i, segments, failure) -> bool:
        nonlocal t_now
        motion.pairs[keys[i]] = (segments, failure)
        for result, dt in segments:
            motion.segments.append(result)
            if progress:
                progress(result)
            if dt is None:
                motion.times.append(np.full(len(result.q), t_now))
            else:
                motion.times.append(t_now + np.concatenate([[0.0], np.cumsum(dt)]))
                t_now = float(motion.times[-1][-1])
        if failure:
            motion.failure = failure
            return False
        return True

    motion.reused = sum(k in known for k in keys)
    if workers == 1 or n_pairs - motion.reused <= 1:
        for i in range(n_pairs):
            if not collect(i, *(known[keys[i]] if keys[i] in known else _plan_pair(ctx, i))):
                break
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        global _WORKER_CONTEXT
        _WORKER_CONTEXT = ctx
        try:
            with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
                futures = [None if keys[i] in known else pool.submit(_plan_pair_in_worker, i) for i in range(n_pairs)]
                for k, fut in enumerate(futures):
                    if not collect(k, *(known[keys[k]] if fut is None else fut.result())):
                        for later in futures[k + 1:]:
                            if later is not None:
                                later.cancel()
                        break
        finally:
            _WORKER_CONTEXT = None
    motion.plan_s = time.perf_counter() - t_start
    return motion


def _plan_pair_in_worker(i: int):
    return _plan_pair(_WORKER_CONTEXT, i)


def _plan_pair(ctx: _Context, i: int) -> tuple[list, str]:
    """The segments from stance i to stance i+1: ([(result, interval durations or None)], failure
    ("" if every segment was solved))."""
    from toolbox.kinematics.floating_base import posture_q

    robot, env, settings = ctx.robot, ctx.env, ctx.settings
    a, b = ctx.stances[i], ctx.stances[i + 1]
    q_prev = ctx.starts[i].copy()
    f_prev = _stance_forces(a)
    out: list = []
    A = tuple(ContactSpec(c["site"], c["surface"]) for c in a["contacts"])
    B = tuple(ContactSpec(c["site"], c["surface"]) for c in b["contacts"])
    state_a, state_b = stance_states(robot, env, a), stance_states(robot, env, b)
    in_a = {(c.site, c.surface) for c in A}

    def targets_of(spec) -> dict:
        """Where the segment holds its contacts (stance a's place, or b's for a contact made in b)
        and where its arriving contact goes (b's): by contact, so a site moving from one surface
        to another (a foot stepping up) is held on the old one before and on the new one after."""
        out = {c.site: state_a[c.site] if (c.site, c.surface) in in_a else state_b[c.site] for c in spec.contacts}
        if spec.arrive is not None:
            out[spec.arrive[0]] = state_b[spec.arrive[0]]
        if spec.lift is not None:
            out.setdefault(spec.lift[0], state_a[spec.lift[0]])
        return out
    q_b = ctx.starts[i + 1]
    f_b = _stance_forces(b)
    t_k = ctx.transitions.get(a["stage"])
    specs = pair_segments(robot, a["name"], A, b["name"], B)
    solved_ahead: dict = {}  # index -> (result, dt) of a place segment solved before its swing
    for i_seg, spec in enumerate(specs):
        q_end = q_b if spec.end is not None else None
        f_end = f_b if spec.end is not None else None  # a segment ending in stance b: its q and forces
        if i_seg in solved_ahead:
            result, dt = solved_ahead.pop(i_seg)
            out.append((result, dt))
            q_prev = result.q[-1].copy()
            f_prev = {pt: v[-1].copy() for pt, v in result.forces.items()}
            continue
        nxt = specs[i_seg + 1] if i_seg + 1 < len(specs) else None
        if spec.kind == "swing" and nxt is not None and nxt.kind == "place":
            # the place first, from a free first knot (the new contact touching, unloaded) to
            # stance b; the swing then ends in that knot
            start = _limb_from(robot, q_prev, q_b, spec.moving)
            arrival = b.get("unload")
            if arrival is not None and nxt.moving in arrival["sites"]:
                # stance b's look-ahead knot with this contact unloaded (adapt.arrive_unloaded): a
                # posture where it touches with no load, the place's first knot
                start = _align(posture_q(robot.model, arrival), q_prev)
            place, pdt = _place_first(ctx, nxt, b, q_b, start, targets_of(nxt))
            if place.success and pdt.max() <= settings.max_knot_dt + 1e-9:
                solved_ahead[i_seg + 1] = (place, pdt)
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
        targets = targets_of(spec)
        lift_point = None
        if spec.lift is not None:
            lift_point = state_a[spec.lift[0]][0]
        qs = _line(q_prev, guess_end, n)
        fs = _force_guess(f_prev, spec, b, n, ahead)
        if q_end is not None and spec.end is None:  # ends in the place solved first
            qs = _line(q_prev, q_end, n)
        job = _SegmentJob(n, qs, fs, targets, q0=q_prev, f0=f_prev, q_end=q_end, lift_point=lift_point, f_end=f_end)
        result, dt = _solve_segment(ctx, job, spec)
        if not result.success:
            out.append((result, None))
            return out, (f"segment '{spec.name}' failed: solver status {result.status}; worst-violated "
                         f"constraints: {worst_text(result.worst) or 'none'}")
        out.append((result, dt))
        if dt.max() > settings.max_knot_dt + 1e-9:
            return out, (f"segment '{spec.name}': knot spacing {dt.max():.3f} s > {settings.max_knot_dt} s "
                         f"with {result.knots} knots after {result.rounds} round(s)")
        q_prev = result.q[-1].copy()
        f_prev = {pt: v[-1].copy() for pt, v in result.forces.items()}
    return out, ""


def _stance_forces(posture: dict, skip=()) -> dict:
    """(site, frame) -> planned force [N] of every force point of a plan.json posture (the sites in
    ``skip`` left out)."""
    return {(c["site"], p["frame"]): np.asarray(p["force"], float) for c in posture["contacts"] if c["site"] not in skip
            for p in c["points"]}


def _limb_from(robot, q_body: np.ndarray, q_limb: np.ndarray, site: str) -> np.ndarray:
    """``q_body`` with the joints of ``site``'s chain taken from ``q_limb``."""
    q = np.array(q_body, float)
    for j in robot.chains[robot.contact_site(site).chain].joints:
        i = robot.joint_index_q(j)
        q[i] = q_limb[i]
    return q


def _place_first(ctx: _Context, spec, b: dict, q_b, q_start, targets: dict):
    """A place segment solved before the swing that leads into it: its first knot free (the new
    contact touching with no load), its last stance b's posture; the guess goes from ``q_start``
    (the body where the swing starts, the moving limb as in stance b) to stance b, the new
    contact's load rising from zero."""
    settings = ctx.settings
    f_b = _stance_forces(b, skip=spec.load)
    load_b = sum(p["force"][2] for c in b["contacts"] if c["site"] in spec.load for p in c["points"])
    q_start = _align(q_start, q_b)
    n = _knots_for(q_start, q_b, load_b, spec.kind, settings)
    f_end = None
    if spec.end is not None:  # ends in stance b: its posture and its forces
        f_end = _stance_forces(b)
    job = _SegmentJob(n, _line(q_start, q_b, n), _force_guess(f_b, spec, b, n), targets, q0=None, f0=None,
                      q_end=q_b if spec.end is not None else None, lift_point=None, f_end=f_end)
    return _solve_segment(ctx, job, spec, optional=True)


#: Ipopt's status of a problem it found locally infeasible (a stationary point of the constraint violation)
_LOCALLY_INFEASIBLE = "Infeasible_Problem_Detected"


def _solve_segment(ctx: _Context, job: _SegmentJob, spec, optional: bool = False):
    """Solve a segment with the collision rows near contact along the guess; add every row found
    violated at the solution and solve again; re-solve with more knots while the time scaling
    needs a spacing above max_knot_dt. A swing of more than ``settings.coarse_knots`` knots (a
    place of more than twice that) is first solved with that many knots and no step limits (a path around the obstacles
    that the straight line in joint space runs through); that path's duration under the speed
    limits sets the knot count, its knots resampled evenly in time are the guess, and a swing's
    lift-off and approach knots go where the coarse path has them in time (so the guess takes
    equal steps and lifts off when it can). ``optional``: a solve the caller can do without (a
    place solved before its swing): one round, no retry with the adaptive barrier. Returns
    (result, interval durations or None). ``spec`` comes third: tests wrap this function and read it."""
    builder, settings = ctx.builder, ctx.settings
    n, qs, fs = job.n, job.qs, job.fs
    result, dt = None, None
    total_it, total_t, total_build = 0, 0.0, 0.0
    started = time.perf_counter()
    deadline = started + settings.max_segment_s if settings.max_segment_s > 0 else float("inf")
    deadline = min(deadline, ctx.deadline)
    coarse_note, clearance, push_note = None, None, None
    if spec.kind in _COARSE_KINDS and settings.coarse_knots and n > _COARSE_MIN[spec.kind] * settings.coarse_knots:
        ctx, coarse, push_note = _coarse_solve(ctx, job, spec, optional, deadline)
        settings = ctx.settings
        total_it, total_t, total_build = coarse.iterations, coarse.time_s, coarse.build_s
        coarse_note = {"knots": coarse.knots, "success": coarse.success, "iterations": total_it}
        if not coarse.success and settings.coarse_fail_fast and coarse.status.startswith(_LOCALLY_INFEASIBLE):
            # the coarse problem is (nearly) a relaxation of the fine one: its knots' rows are a
            # subset and it has no step limits; Ipopt found it locally infeasible from the guess
            # and again with the adaptive barrier, so the fine solves are not tried
            coarse.status = (f"{coarse.status} in the coarse problem ({coarse.knots} knots, {coarse.iterations} it); "
                             "the fine solves skipped (motion.coarse_fail_fast)")
            coarse.success = False
            coarse.meta["coarse"] = {**coarse_note, "fail_fast": True}
            if push_note is not None:
                coarse.meta["push_out"] = push_note
            return coarse, None
        if coarse.success:
            # the coarse path's duration under the real speed limits sets the knot count; its
            # knots resampled evenly in time then take equal steps, within the step limits
            dt_c = knot_times(coarse.q, coarse.forces, settings, builder.robot)
            n_time = int(np.ceil(dt_c.sum() / (_SPACING * settings.max_knot_dt))) + 1
            n = int(np.clip(n_time, settings.min_knots + 1, settings.max_knots))
            t_c = np.concatenate([[0.0], np.cumsum(dt_c)])
            coarse_note["duration_s"] = float(t_c[-1])
            coarse_note["knots_needed"] = n_time  # before the clip to [min_knots + 1, max_knots]
            qs, fs = _resample(coarse.q, coarse.forces, n, t_c)
            if spec.lift is not None or spec.arrive is not None:
                # the lift-off and approach knots where the coarse path has them in time
                m_c = clearance_knot(settings.coarse_knots)
                lift = int(np.clip(round(t_c[m_c] / t_c[-1] * (n - 1)), 1, n - 2))
                approach = int(np.clip(round(t_c[-1 - m_c] / t_c[-1] * (n - 1)), 1, n - 2))
                clearance = (lift, max(approach, lift))
    rounds = 1 if optional else settings.max_rounds
    rnd = -1
    while rnd + 1 < rounds:
        rnd += 1
        left = settings.max_iterations - total_it
        if coarse_note is not None and (left <= 0 or time.perf_counter() >= deadline):
            break  # the coarse solve spent the segment's budget (without one, a solve always runs: a
            # deadline passed before it stops it at its first iteration, and it fails saying so)
        result = _solve_with_rows(ctx, replace(job, n=n, qs=qs, fs=fs), spec, clearance, retry=not optional,
                                  budget=left, deadline=deadline, retry_infeasible=False)
        total_it += result.iterations
        total_t += result.time_s
        total_build += result.build_s
        result.rounds = rnd + 1
        result.iterations, result.time_s, result.build_s = total_it, total_t, total_build
        if coarse_note is not None:
            result.meta["coarse"] = {**coarse_note, "clearance_knots": list(clearance) if clearance else None}
        if push_note is not None:
            result.meta["push_out"] = push_note
        if not result.success:
            if (push_note is None and _push_out_helps(ctx, result, optional) and total_it < settings.max_iterations
                    and time.perf_counter() < deadline):
                # the same round again, with the push-out rows (it does not count as a round)
                push_note = {"coarse": False, "after": _failure_text(result), "round": rnd + 1}
                ctx, settings = _pushed(ctx)
                rnd -= 1
                continue
            if (n >= settings.max_knots or rnd == rounds - 1 or total_it >= settings.max_iterations
                    or time.perf_counter() >= deadline):
                break
            n_new = int(min(settings.max_knots, np.ceil(n * 1.5)))  # the step limits may need more knots
            clearance = _rescale_clearance(clearance, n, n_new)
            n = n_new
            qs, fs = _resample(qs, fs, n)
            continue
        dt = knot_times(result.q, result.forces, settings, builder.robot)
        if dt.max() <= settings.max_knot_dt + 1e-9 or n >= settings.max_knots:
            break
        n_new = int(min(settings.max_knots, np.ceil((n - 1) * dt.max() / settings.max_knot_dt * 1.15) + 1))
        t = np.concatenate([[0.0], np.cumsum(dt)])
        if clearance is not None:  # the lift-off and approach knots stay at their times
            clearance = tuple(int(np.clip(round(t[k] / t[-1] * (n_new - 1)), 1, n_new - 2)) for k in clearance)
        n = n_new
        qs, fs = _resample(result.q, result.forces, n, t)
    if result is None:  # no solve after the coarse one: it spent the budget
        result = coarse
        result.success = False
    elif (not result.success and n >= settings.max_knots and coarse_note is not None
          and coarse_note.get("knots_needed", 0) > settings.max_knots):
        result.status = (f"{result.status}; the coarse path needs {coarse_note['knots_needed']} knots under the "
                         f"speed limits, motion.max_knots = {settings.max_knots}")
    if not result.success and total_it >= settings.max_iterations:
        result.status = (f"{result.status}; iteration budget spent (motion.max_iterations = "
                         f"{settings.max_iterations}, used {total_it})")
    spent = time.perf_counter() - started
    if not result.success and time.perf_counter() >= ctx.deadline:
        result.status = (f"{result.status}; the plan's time budget spent (planner.max_plan_s = "
                         f"{ctx.options.max_plan_s:g} s; this segment used {spent:.0f} s)")
    elif not result.success and spent >= settings.max_segment_s > 0:
        result.status = (f"{result.status}; time budget spent (motion.max_segment_s = {settings.max_segment_s:g} s, "
                         f"used {spent:.0f} s)")
    return result, dt


def _coarse_solve(ctx: _Context, job: _SegmentJob, spec, optional: bool, deadline: float):
    """A segment's coarse problem (``settings.coarse_knots`` knots, no step limits); solved again
    with the push-out rows when it failed with a link stuck inside a box (motion.push_out), and
    then the rest of the segment keeps them (the fine guess, resampled between coarse knots, may
    cut into the box again). Returns (the context for the rest of the segment, the coarse result
    with the iterations and times of both solves, the push-out note or None).

    The coarse problem has the boxes' corner rows only (no planner.edge_rows): it finds the way
    round the boxes, and the fine solves, from its path, keep the edges clear. Edge rows chosen
    along the straight guess through a box pulled the scenarios/step_up.yaml swing into a kick
    (the sole 0.97 m up, 13.5 s, and a fall at execution; with corner rows in the coarse problem
    0.18 m and executed, docs/motion.md)."""
    settings = ctx.settings
    free = replace(settings, joint_speed=1e3, base_speed=1e3, force_rate=1e6)  # step limits off
    qc, fc = _resample(job.qs, job.fs, settings.coarse_knots)
    coarse_job = replace(job, n=settings.coarse_knots, qs=qc, fs=fc)
    corners = replace(ctx, settings=free, options=replace(ctx.options, edge_rows=False, edge_rows_thin=0.0))
    coarse = _solve_with_rows(corners, coarse_job, spec, budget=settings.max_iterations, deadline=deadline,
                              acceptable_viol=settings.coarse_tolerance)
    if not (_push_out_helps(ctx, coarse, optional) and coarse.iterations < settings.max_iterations
            and time.perf_counter() < deadline):
        return ctx, coarse, None
    pushed = _solve_with_rows(replace(corners, settings=replace(free, push_out="always")), coarse_job, spec,
                              budget=settings.max_iterations - coarse.iterations, deadline=deadline,
                              acceptable_viol=settings.coarse_tolerance)
    note = {"coarse": True, "after": _failure_text(coarse), "solved": pushed.success}
    pushed.iterations += coarse.iterations
    pushed.time_s += coarse.time_s
    pushed.build_s += coarse.build_s
    return _pushed(ctx)[0], pushed, note


def _push_out_helps(ctx: _Context, result, optional: bool) -> bool:
    """Whether a failed solve gets the push-out rows (motion.push_out 'recover'): it is not an
    optional one, they are not on yet, and a box's collision row is among its worst-violated."""
    if optional or result.success or ctx.settings.push_out != "recover":
        return False
    boxes = tuple(f"collision.{b.name}@" for b in ctx.env.boxes)
    return any(label.startswith(boxes) for label, _ in result.worst)


def _pushed(ctx: _Context):
    """(the context with the push-out rows on, its settings)."""
    pushed = replace(ctx, settings=replace(ctx.settings, push_out="always"))
    return pushed, pushed.settings


def _failure_text(result) -> str:
    return f"{result.status}; worst: {worst_text(result.worst, 3) or 'none'}"


def _rescale_clearance(clearance, n_old: int, n_new: int):
    """Lift-off and approach knots at the same share of a segment resampled from n_old to n_new knots."""
    if clearance is None:
        return None
    return tuple(int(np.clip(round(k / (n_old - 1) * (n_new - 1)), 1, n_new - 2)) for k in clearance)


def _solve_with_rows(ctx: _Context, job: _SegmentJob, spec, clearance=None, retry: bool = True,
                     budget: int = SOLVE_MAX_ITER, deadline: float = float("inf"), retry_infeasible: bool = True,
                     acceptable_viol: float = 0.0):
    """One segment with ``job.n`` knots: the collision rows near contact along the guess, then every
    row found violated at the solution added and the segment solved again (at most
    ``settings.max_row_rounds`` solves, ``budget`` Ipopt iterations over all of them, each at
    most SOLVE_MAX_ITER; no further solve starts after ``deadline``, a time.perf_counter() value).
    ``retry``: a failed solve is tried once more with Ipopt's adaptive barrier, unless it stalled
    (motion.stall_window) or Ipopt found it locally infeasible and ``retry_infeasible`` is false
    (the fine solves: more knots serve them better). Iterations and times are summed over the solves."""
    from toolbox.nlp.stage import StageStructure
    from toolbox.motion.problem import links_per_knot, min_load_sites, moving_chain_links, swing_per_knot
    from toolbox.nlp.rows import CollisionRows
    from toolbox.scene.contacts import grasping

    builder, env, options, settings, limits, rows_fn = (ctx.builder, ctx.env, ctx.options, ctx.settings, ctx.limits,
                                                        ctx.rows_fn)
    n, targets, qs, fs = job.n, job.targets, job.qs, job.fs
    q0, f0, q_end, lift_point, f_end = job.q0, job.f0, job.q_end, job.lift_point, job.f_end
    st = StageStructure(tuple((c.site, True) for c in spec.contacts), tuple(c.surface for c in spec.contacts),
                        tuple(b.name for b in env.boxes))
    structure_links = links_per_knot(builder.robot, st, spec, n)
    swing = swing_per_knot(builder.robot, spec, n, clearance or (clearance_knot(n), n - 1 - clearance_knot(n)),
                           settings.swing_clearance)
    edges = dict(options.edge_row_boxes(env.boxes))
    limb = moving_chain_links(builder.robot, spec)
    rows = rows_fn.select(qs, env, structure_links, settings.near_rows, swing, edges, limb, options.edge_rows_near)
    it, t, build = 0, 0.0, 0.0
    adaptive = False
    small_mu = {"tries": 0, "solved": 0}
    for check in range(settings.max_row_rounds):
        problem = SegmentProblem(builder, env, spec, n, options, settings, limits, targets, rows, clearance)
        problem.adaptive_mu = adaptive
        problem.acceptable_viol = acceptable_viol
        result = None
        if settings.mu_init > 0 and not adaptive and getattr(problem, "solver_name", "ipopt") == "ipopt":
            # a first try with a small initial barrier (the guess is near a solution: the coarse path,
            # the previous round's), capped; a failed try is solved again at Ipopt's 0.1 below
            problem.mu_init = settings.mu_init
            result = problem.solve(qs, fs, q0, f0, q_end, lift_point, f_end,
                                   max_iter=min(settings.mu_init_iterations, SOLVE_MAX_ITER, budget - it),
                                   deadline=deadline)
            it, t, build = it + result.iterations, t + result.time_s, build + result.build_s
            small_mu["tries"] += 1
            small_mu["solved"] += int(result.success)
            problem.mu_init = None
            if not result.success and budget - it > 0 and time.perf_counter() < deadline:
                result = None
        if result is None:
            result = problem.solve(qs, fs, q0, f0, q_end, lift_point, f_end, max_iter=min(SOLVE_MAX_ITER, budget - it),
                                   deadline=deadline)
            it, t, build = it + result.iterations, t + result.time_s, build + result.build_s
        if (retry and not result.success and not adaptive and budget - it > 0 and time.perf_counter() < deadline
                and getattr(problem, "solver_name", "ipopt") == "ipopt"
                and (retry_infeasible or not result.status.startswith(_LOCALLY_INFEASIBLE))
                and not result.status.startswith(STALLED)):
            # once: the same guess with Ipopt's adaptive barrier update (not after a stall: in the
            # shipped climbs' traces no retry after one solved, 0 of 5, docs/motion.md)
            adaptive = True
            problem = SegmentProblem(builder, env, spec, n, options, settings, limits, targets, rows, clearance)
            problem.adaptive_mu = True
            result = problem.solve(qs, fs, q0, f0, q_end, lift_point, f_end, max_iter=min(SOLVE_MAX_ITER, budget - it),
                                   deadline=deadline)
            it, t, build = it + result.iterations, t + result.time_s, build + result.build_s
        if not result.success:
            break
        bad = rows_fn.violated(result.q, env, structure_links, swing_per_knot=swing, edge_boxes=edges, edge_links=limb)
        if CollisionRows.count(bad) == 0:
            break
        rows = CollisionRows.merge(rows, bad)
        qs, fs = result.q, result.forces
        result.success = False
        result.status = f"collision rows violated after {check + 1} round(s)"
        if budget - it <= 0 or time.perf_counter() >= deadline:
            break
    result.iterations, result.time_s, result.build_s = it, t, build
    result.meta = {"collision_rows": CollisionRows.count(rows), "adaptive_mu": adaptive}
    if any(extra > 0 for _, extra in swing):
        result.meta["swing_clearance"] = {"links": sorted(swing[0][0]), "clearance_m": settings.swing_clearance,
                                          "knots": [k for k, (_, extra) in enumerate(swing) if extra > 0]}
    if options.min_load > 0:
        loaded = min_load_sites(spec, len(result.q))
        grasps = grasping(builder.robot, env, spec.contacts)  # a grasp has no least load (Grip instead)
        result.meta["min_load"] = {"load_N": options.min_load * builder.robot.weight,
                                   "knots": {c.site: [k for k, sites in enumerate(loaded) if c.site in sites]
                                             for c in spec.contacts if c.site not in grasps}}
    if small_mu["tries"]:
        result.meta["small_mu"] = small_mu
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
