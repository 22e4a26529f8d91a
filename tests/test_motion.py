"""Motion between stances: the segments of a stance pair, and a short motion (stand -> weight on
the left foot, right foot lifted) planned, checked at every knot with Pinocchio numerics and
executed in PyBullet."""
from __future__ import annotations

import json

import numpy as np
import pytest

from toolbox.scene.contacts import ContactSpec
from toolbox.motion.segments import pair_segments
from toolbox.io.plan_json import read_plan_json



def _c(*pairs):
    return tuple(ContactSpec(s, f) for s, f in pairs)


def test_segments_of_the_default_pairs(robot):
    feet = _c(("l_foot", "floor"), ("r_foot", "floor"))
    hands = _c(("l_hand", "table"), ("r_hand", "table"))
    segs = pair_segments(robot, "s0", feet, "s1", feet + hands)
    assert [s.name for s in segs] == ["s0->s1/swing:l_hand", "s0->s1/place:l_hand", "s0->s1/swing:r_hand",
                                      "s0->s1/place:r_hand"]
    assert segs[0].sites == ("l_foot", "r_foot") and segs[0].arrive == ("l_hand", "table") and segs[0].end is None
    assert segs[1].load == ("l_hand",) and segs[-1].end == "s1"
    # a foot leaving the floor while its knee goes onto the table: one limb move, after a shift
    before = _c(("l_elbow", "table"), ("l_hand", "table"), ("l_foot", "floor"), ("r_foot", "floor"))
    after = _c(("l_elbow", "table"), ("l_hand", "table"), ("l_knee", "table"), ("r_foot", "floor"))
    segs = pair_segments(robot, "a", before, "b", after)
    assert [s.kind for s in segs] == ["shift", "swing", "place"]
    assert segs[0].unload == ("l_foot",) and segs[1].lift == ("l_foot", "floor") and segs[1].arrive == ("l_knee", "table")
    assert "l_foot" not in segs[1].sites and segs[2].sites[-1] == "l_knee" and segs[2].end == "b"
    # a contact that only breaks: shift, then a swing ending in the next stance
    segs = pair_segments(robot, "a", after, "b", after[1:])
    assert [s.kind for s in segs] == ["shift", "swing"] and segs[1].end == "b" and segs[1].arrive is None
    assert segs[1].unload == ()
    # several contacts break (an intermediate stance lifting a foot, an elbow and a hand): the shift
    # unloads them all; each swing before a contact's own ends with that contact unloaded again
    # (measured on the 0.20 m table: without it the elbow's swing started out of equilibrium)
    via = _c(("l_hand", "table"), ("r_foot", "floor"))
    segs = pair_segments(robot, "a", before + _c(("r_elbow", "table")), "v", via)
    assert [s.name.split("/")[1] for s in segs] == ["shift", "swing:l_elbow", "swing:l_foot", "swing:r_elbow"]
    assert segs[0].unload == ("l_elbow", "l_foot", "r_elbow")
    assert [s.unload for s in segs[1:]] == [("l_foot", "r_elbow"), ("r_elbow",), ()]
    # a move that makes a contact with another break after it: its place ends with that one unloaded
    segs = pair_segments(robot, "a", before, "b", _c(("l_hand", "table"), ("l_knee", "table"), ("r_foot", "floor")))
    assert [s.name.split("/")[1] for s in segs] == ["shift", "swing:l_knee", "place:l_knee", "swing:l_elbow"]
    assert [s.unload for s in segs[1:]] == [("l_elbow",), ("l_elbow",), ()]


@pytest.fixture(scope="module")
def shifted(shift_weight_planned):
    scenario, plan, paths = shift_weight_planned
    return scenario, plan, read_plan_json(paths["plan.json"]), paths


def test_motion_block_is_valid_and_time_scaled(shifted):
    from toolbox.io.motion_block import validate_motion

    scenario, plan, data, paths = shifted
    assert plan.success and data["motion_plan"]["success"], data["motion_plan"]["failure"]
    validate_motion(data, robot=scenario.robot)
    m = data["motion"]
    t = np.asarray(m["t"])
    assert t[0] == 0 and np.all(np.diff(t) > 0) and m["rate_hz"] >= 50
    assert [s["kind"] for s in m["segments"]] == ["shift", "swing"]
    # knot spacing and joint speeds from the file, independently of the planner's own numbers
    for seg in data["motion_plan"]["segments"]:
        kt = np.asarray(seg["knots"]["t"])
        assert np.diff(kt).max() <= 0.1 + 1e-9, seg["name"]
        q = np.asarray(seg["knots"]["q"])
        speed = np.abs(np.diff(q[:, 7:], axis=0)) / np.diff(kt)[:, None]
        assert speed.max() <= 0.5 + 1e-6, seg["name"]
    joints = np.asarray(m["joints"])
    assert (np.abs(np.diff(joints, axis=0)) / np.diff(t)[:, None]).max() <= 0.5 + 1e-6
    # the shift unloads the right foot: its planned normal force goes to zero
    sites = m["forces"]["sites"]
    normal = np.asarray(m["forces"]["normal"])
    r = sites.index("r_foot")
    t_shift_end = m["segments"][0]["t1"]
    assert normal[0, r] > 100 and abs(normal[np.searchsorted(t, t_shift_end) - 1, r]) < 5.0


def test_statics_hold_at_every_knot(shifted):
    """Every knot of every segment, checked with Pinocchio numerics and the plan's forces."""
    from toolbox.check.statics import check_motion_statics

    scenario, plan, data, paths = shifted
    results = check_motion_statics(data, scenario.robot)
    assert len(results) == sum(len(s["knots"]["q"]) for s in data["motion_plan"]["segments"]) > 10
    bad = [(r["name"], r["failures"]) for r in results if not r["passed"]]
    assert not bad, bad[:3]


def test_short_motion_executes_in_pybullet(shifted):
    from toolbox.sim.execute import execute_motion

    scenario, plan, data, paths = shifted
    ex = execute_motion(data, scenario.robot)
    assert ex["executed"], ex
    assert ex["max_base_deviation_m"] <= 0.05 and ex["final_base_error_m"] <= 0.03


def test_lookahead_transition_unloads_the_right_foot_in_place(shifted):
    """The stance's look-ahead knot is the transition: the right foot where the stance has it, with
    no load; Pinocchio's CoM then lies over the left sole's force points; the independent statics
    check passes it; rebuilt from plan.json it re-solves to itself."""
    import pinocchio as pin

    from toolbox.plan import rebuild_stage
    from toolbox.kinematics.floating_base import posture_q
    from toolbox.check.statics import check_plan_statics

    scenario, paths = shifted[0], shifted[3]
    data = read_plan_json(paths["plan.json"])
    robot = scenario.robot
    stand, tr = data["postures"][0], data["postures"][1]
    assert tr["kind"] == "transition" and tr["solver"]["lookahead_of"] == stand["name"]
    assert tr["solver"]["unloaded"] == ["r_foot"] and stand["unload"]["sites"] == ["r_foot"]
    assert tr["problem"]["knot"] == "unload" and tr["problem"]["structure"]["unload"] == ["r_foot"]
    by_site = {c["site"]: c for c in tr["contacts"]}
    assert all(p["force"] == [0.0, 0.0, 0.0] for p in by_site["r_foot"]["points"])
    assert sum(p["force"][2] for p in by_site["l_foot"]["points"]) > 0.95 * robot.total_mass * 9.81
    model = robot.model
    d = model.createData()
    q = posture_q(model, tr)
    pin.framesForwardKinematics(model, d, q)
    com = pin.centerOfMass(model, d, q)
    corners = np.array([d.oMf[robot.frame_id(p["frame"])].translation[:2] for p in by_site["l_foot"]["points"]])
    assert np.all(com[:2] > corners.min(axis=0) + 0.005) and np.all(com[:2] < corners.max(axis=0) - 0.005)
    checks = {r["name"]: r for r in check_plan_statics(data, robot)}
    assert checks[tr["name"]]["passed"] and checks[tr["name"]]["metrics"]["contact_moved_m"] < 1e-3
    sol = rebuild_stage(paths["plan.json"], tr["name"]).solve()
    assert sol.success and np.max(np.abs(sol.q[7:] - q[7:])) < 1e-9
    # a moved foot fails the check: the transition must keep the stance's contacts
    moved = json.loads(json.dumps(data))
    moved["postures"][1]["base"]["position"][0] += 0.01
    assert not {r["name"]: r for r in check_plan_statics(moved, robot)}[tr["name"]]["passed"]


def test_the_motion_ends_in_the_last_stance_with_its_forces(shifted):
    """The last knot of the last segment is the last stance: its q and its planned forces (the
    hold after the motion is the posture the honest PyBullet hold checks)."""
    scenario, data = shifted[0], shifted[2]
    last = data["postures"][-1]
    seg = data["motion_plan"]["segments"][-1]
    planned = {(c["site"], p["frame"]): p["force"] for c in last["contacts"] for p in c["points"]}
    got = {(f["site"], f["frame"]): f["force"][-1] for f in seg["knots"]["forces"]}
    assert set(got) == set(planned)
    for pt, f in planned.items():
        np.testing.assert_allclose(got[pt], f, atol=1e-6, err_msg=str(pt))
    from toolbox.kinematics.floating_base import posture_q

    np.testing.assert_allclose(np.asarray(seg["knots"]["q"][-1])[7:], posture_q(scenario.robot.model, last)[7:],
                               atol=1e-9)


@pytest.mark.slow  # the default climb's first stance pair's motion
def test_default_climb_first_pair_statics_at_every_knot(default_plan):
    """The default climb's first stance pair (standing -> both hands on the table: 4 segments)
    planned from its plan.json: every knot passes the independent Pinocchio statics check with its
    planned forces (contacts on their surfaces, force and moment balance, friction, torque limits)."""
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.motion.planner import motion_builder, plan_motion
    from toolbox.plan import Planner
    from toolbox.check.statics import check_motion_statics

    scenario, plan, paths, out = default_plan
    data = read_plan_json(paths["plan.json"])
    sub = {**data, "postures": [p for p in data["postures"] if p["name"] in ("stage0", "transition0_1", "stage1")]}
    assert len(sub["postures"]) == 3
    planner = Planner(scenario.robot, SymbolicKinematics(scenario.robot.model), scenario.environment, scenario.options)
    motion = plan_motion(sub, scenario.robot, motion_builder(planner, scenario.motion), scenario.environment,
                         scenario.options, scenario.motion)
    assert motion.success, motion.failure
    assert [s.spec.name.split("/")[1] for s in motion.segments] == ["swing:l_hand", "place:l_hand", "swing:r_hand",
                                                                  "place:r_hand"]
    checks = check_motion_statics({**data, "motion_plan": motion.record()}, scenario.robot)
    assert len(checks) == sum(s.knots for s in motion.segments) > 20
    bad = [(c["name"], c["failures"]) for c in checks if not c["passed"]]
    assert not bad, bad[:3]


def test_stance_pairs_in_worker_processes_equal_the_sequential_motion(shifted):
    """Stance pairs planned in forked worker processes (motion.workers 2) give the motion planned
    in this process: the same segments, knots and times. Two pairs: the shift-weight stances
    there and back (the right foot put down again)."""
    import copy
    import dataclasses

    from toolbox.kinematics import SymbolicKinematics
    from toolbox.motion.planner import motion_builder, motion_workers, plan_motion
    from toolbox.plan import Planner

    scenario, plan, data, paths = shifted
    stances = [p for p in data["postures"] if p["kind"] == "stance"]
    back = copy.deepcopy(stances[0])
    back["name"], back["stage"] = "back", stances[-1]["stage"] + 1
    there_and_back = {**data, "postures": data["postures"] + [back]}
    planner = Planner(scenario.robot, SymbolicKinematics(scenario.robot.model), scenario.environment, scenario.options)
    runs = {}
    for workers in (1, 2):
        settings = dataclasses.replace(scenario.motion, workers=workers)
        assert motion_workers(settings, 2) == workers
        runs[workers] = plan_motion(there_and_back, scenario.robot, motion_builder(planner, settings),
                                    scenario.environment, scenario.options, settings)
    one, two = runs[1], runs[2]
    assert one.success and two.success, (one.failure, two.failure)
    assert [s.spec.name for s in one.segments] == [s.spec.name for s in two.segments]
    assert any(s.spec.from_stance == "back" or s.spec.to_stance == "back" for s in two.segments)
    for a, b, ta, tb in zip(one.segments, two.segments, one.times, two.times):
        np.testing.assert_allclose(a.q, b.q, atol=1e-9)
        np.testing.assert_allclose(ta, tb, atol=1e-9)
        assert a.forces.keys() == b.forces.keys()


def _replanned(shifted, **changes):
    """The shift-weight motion planned again with ``changes`` to its motion settings (one process):
    (the first segment's record as planned by default, the new MotionPlan)."""
    import dataclasses

    from toolbox.kinematics import SymbolicKinematics
    from toolbox.motion.planner import motion_builder, plan_motion
    from toolbox.plan import Planner

    scenario, plan, data, paths = shifted
    full = data["motion_plan"]["segments"][0]
    assert full["success"] and full["iterations"] > 6
    planner = Planner(scenario.robot, SymbolicKinematics(scenario.robot.model), scenario.environment, scenario.options)
    settings = dataclasses.replace(scenario.motion, workers=1, **changes)
    return full, plan_motion(data, scenario.robot, motion_builder(planner, settings), scenario.environment,
                             scenario.options, settings)

def test_a_segment_that_spends_its_iteration_budget_fails_and_says_so(shifted):
    """motion.max_iterations caps the Ipopt iterations of one segment over all its solves: with a
    budget far below what the shift needs, the motion fails at its first segment, the failure names
    the budget, and no more iterations than the budget were spent."""
    full, motion = _replanned(shifted, max_iterations=3)
    assert not motion.success
    first = motion.segments[0]
    assert not first.success and first.iterations <= 3
    assert "motion.max_iterations = 3" in motion.failure and first.spec.name in motion.failure


def test_a_segment_that_spends_its_time_budget_fails_and_says_so(shifted):
    """motion.max_segment_s caps a segment's wall time over all its solves (an iteration callback
    stops the running solve at the deadline, no new one starts after it): with 0.05 s the first
    segment stops after far fewer iterations than it needs (Ipopt: User_Requested_Stop), fails,
    and the failure names the budget."""
    assert shifted[0].motion.max_segment_s == 600.0  # the default guard, far above this segment's solve
    full, motion = _replanned(shifted, max_segment_s=0.05)
    assert not motion.success
    first = motion.segments[0]
    assert not first.success and first.iterations < full["iterations"]
    assert first.status.startswith("User_Requested_Stop")
    assert "motion.max_segment_s = 0.05 s" in motion.failure and first.spec.name in motion.failure

def test_a_small_initial_barrier_is_a_capped_first_try_with_a_fallback(shifted):
    """motion.mu_init > 0: every segment solve first tries Ipopt at that initial barrier, at most
    motion.mu_init_iterations iterations. With a cap of one iteration the tries fail and the same
    guess is solved at Ipopt's 0.1: the motion plans as without it (same knots and end postures,
    to the solver tolerance), the tries' iterations counted in the segment's total."""
    import dataclasses

    from toolbox.kinematics import SymbolicKinematics
    from toolbox.motion.planner import motion_builder, plan_motion
    from toolbox.plan import Planner

    scenario, plan, data, paths = shifted
    planner = Planner(scenario.robot, SymbolicKinematics(scenario.robot.model), scenario.environment, scenario.options)
    runs = {}
    for cap in (1, 200):
        settings = dataclasses.replace(scenario.motion, workers=1, mu_init=1e-3, mu_init_iterations=cap)
        runs[cap] = plan_motion(data, scenario.robot, motion_builder(planner, settings), scenario.environment,
                                scenario.options, settings)
        assert runs[cap].success, runs[cap].failure
    reference = data["motion_plan"]["segments"]
    for seg, ref in zip(runs[1].segments, reference):
        tries = seg.meta["small_mu"]
        assert tries["tries"] >= 1 and tries["solved"] == 0  # one iteration never converges here
        assert seg.knots == ref["n_knots"] and seg.iterations >= ref["iterations"] + tries["tries"]
        np.testing.assert_allclose(seg.q[-1], ref["knots"]["q"][-1], atol=1e-4)
    assert all(s.meta["small_mu"]["solved"] >= 1 for s in runs[200].segments)
    with pytest.raises(Exception, match="motion.mu_init"):
        dataclasses.replace(scenario.motion, mu_init=-1.0)


@pytest.mark.skipif(__import__("shutil").which(__import__("os").environ.get("CC", "gcc")) is None,
                    reason="no C compiler")
@pytest.mark.slow  # compiles the knot functions and plans a motion twice
def test_compiled_knot_functions_give_the_same_motion(shifted, tmp_path, monkeypatch):
    """motion.jit: the knot functions the segment NLPs map over their knots are compiled C, cached
    under $CLIMB_CACHE (nothing in the working directory). Ipopt takes the same iterates: the same
    segments, iteration counts and knots as the interpreted motion; a second run loads the
    libraries the first compiled."""
    import dataclasses

    from toolbox.kinematics import SymbolicKinematics
    from toolbox.motion.planner import motion_builder, plan_motion
    from toolbox.plan import Planner

    scenario, plan, data, paths = shifted
    cache, work = tmp_path / "cache", tmp_path / "work"
    work.mkdir()
    monkeypatch.setenv("CLIMB_CACHE", str(cache))
    monkeypatch.chdir(work)
    runs = []
    for _ in range(2):  # a new Planner each time: no knot types kept in memory between the runs
        planner = Planner(scenario.robot, SymbolicKinematics(scenario.robot.model), scenario.environment,
                          scenario.options)
        settings = dataclasses.replace(scenario.motion, workers=1, jit=True)
        runs.append(plan_motion(data, scenario.robot, motion_builder(planner, settings), scenario.environment,
                                scenario.options, settings))
        if len(runs) == 1:
            libs = {p.name: p.stat().st_mtime_ns for p in (cache / "jit").iterdir()}
    assert list(work.iterdir()) == []
    assert libs and all(name.startswith("fn_") for name in libs)
    assert {p.name: p.stat().st_mtime_ns for p in (cache / "jit").iterdir()} == libs  # loaded, not rebuilt
    reference = data["motion_plan"]["segments"]
    for run in runs:
        assert run.success, run.failure
        assert [s.spec.name for s in run.segments] == [r["name"] for r in reference]
        for seg, ref in zip(run.segments, reference):
            assert seg.knots == ref["n_knots"] and seg.iterations == ref["iterations"]
            np.testing.assert_allclose(seg.q, np.asarray(ref["knots"]["q"]), atol=1e-8)
    # fatrop differentiates the whole graph itself: compiled functions are refused there, not ignored
    with pytest.raises(Exception, match="motion.jit: expected false with motion.solver 'fatrop'"):
        dataclasses.replace(scenario.motion, jit=True, solver="fatrop")


def test_a_coarse_problem_found_infeasible_fails_its_segment_at_once(shifted, monkeypatch):
    """motion.coarse_fail_fast: when Ipopt reports a swing's coarse problem locally infeasible, the
    segment fails with that status at once; none of the fine solves (the real ones, minutes in a
    long swing) is tried. Off, the fine solves run as before."""
    import toolbox.motion.planner as mp

    real, calls = mp._solve_with_rows, []

    def coarse_infeasible(ctx, job, spec, *args, **kwargs):
        result = real(ctx, job, spec, *args, **kwargs)
        calls.append((spec.name, job.n))
        if spec.kind == "swing" and job.n == ctx.settings.coarse_knots:
            result.success, result.status = False, "Infeasible_Problem_Detected"
        return result

    monkeypatch.setattr(mp, "_solve_with_rows", coarse_infeasible)
    _, motion = _replanned(shifted, coarse_knots=4)
    failed = motion.segments[-1]
    assert not motion.success and failed.spec.kind == "swing", [s.spec.name for s in motion.segments]
    assert [n for name, n in calls if name == failed.spec.name] == [4]  # the coarse solve only
    assert "in the coarse problem (4 knots" in failed.status and "motion.coarse_fail_fast" in motion.failure
    assert failed.meta["coarse"]["fail_fast"] is True
    calls.clear()
    _, motion = _replanned(shifted, coarse_knots=4, coarse_fail_fast=False)
    assert len([n for name, n in calls if name == failed.spec.name]) > 1  # the fine solves were tried


def test_a_coarse_solve_stops_once_its_path_keeps_every_row(shifted, monkeypatch):
    """motion.coarse_tolerance: the coarse problem only gives the fine solves their guess, so its
    solve stops (Ipopt's acceptable exit on the violation alone) once the largest violation stayed
    below the tolerance for 15 iterations, and counts as solved then; the fine solves keep the full
    convergence test and 1e-6. The motion is then judged as always (statics at every knot)."""
    import toolbox.motion.problem as pr

    real, solves = pr.SegmentProblem.solve, []

    def recording(self, *args, **kwargs):
        r = real(self, *args, **kwargs)
        solves.append((self.n, self.acceptable_viol, r.status, r.iterations, r.max_violation, r.success))
        return r

    monkeypatch.setattr(pr.SegmentProblem, "solve", recording)
    runs = {}
    for tol in (0.0, 5e-2):  # loose: the short swing's coarse solve converges in 18 iterations
        solves.clear()
        _, motion = _replanned(shifted, coarse_knots=4, coarse_tolerance=tol)
        assert motion.success, motion.failure
        runs[tol] = list(solves)
    strict = [s for s in runs[0.0] if s[0] == 4]
    coarse, fine = [s for s in runs[5e-2] if s[0] == 4], [s for s in runs[5e-2] if s[0] != 4]
    assert coarse and fine and all(s[1] == 5e-2 for s in coarse) and all(s[1] == 0.0 for s in fine)
    assert all(s[5] == (s[4] <= 5e-2) for s in coarse if s[2] == "Solved_To_Acceptable_Level")
    assert all(s[4] <= 1e-6 for s in fine if s[5])
    assert all(s[2] == "Solve_Succeeded" for s in strict), strict
    assert any(s[2] == "Solved_To_Acceptable_Level" for s in coarse), coarse
    assert sum(s[3] for s in coarse) < sum(s[3] for s in strict), (coarse, strict)


def test_a_segment_stuck_inside_a_box_is_solved_again_with_the_push_out_rows(shifted, monkeypatch):
    """motion.push_out 'recover': a swing whose coarse problem Ipopt reports locally infeasible with
    a box row among the worst-violated (a link stuck inside the table, where the plain row has no
    gradient: tests/test_terms.py) is solved again with the push-out rows, and the rest of the
    segment keeps them; plan.json records it. With 'off' the same segment fails at once. The first
    failure is made on purpose here; docs/motion.md has the real one (the 0.20 m table)."""
    import toolbox.motion.planner as mp

    real_rows, real_solve, calls, structures = mp._solve_with_rows, mp.SegmentProblem.solve, [], []

    def stuck_in_the_table(ctx, job, spec, *args, **kwargs):
        result = real_rows(ctx, job, spec, *args, **kwargs)
        calls.append((spec.name, job.n, ctx.settings.push_out))
        if spec.kind == "swing" and job.n == ctx.settings.coarse_knots and ctx.settings.push_out != "always":
            result.success, result.status = False, "Infeasible_Problem_Detected"
            result.worst = [("collision.table@k2[RFoot.corner2]", 6.25e-4)]
        return result

    def recording(self, *args, **kwargs):
        structures.append((self.spec.name, self.structure.push_out))
        return real_solve(self, *args, **kwargs)

    monkeypatch.setattr(mp, "_solve_with_rows", stuck_in_the_table)
    monkeypatch.setattr(mp.SegmentProblem, "solve", recording)
    _, motion = _replanned(shifted, coarse_knots=4)
    assert motion.success, motion.failure
    swing = next(s for s in motion.segments if s.spec.kind == "swing")
    assert swing.meta["push_out"] == {"coarse": True, "solved": True, "after": "Infeasible_Problem_Detected; "
                                      "worst: collision.table@k2[RFoot.corner2] (6.25e-04 m^2)"}
    mine = [c for c in calls if c[0] == swing.spec.name]
    assert mine[:2] == [(swing.spec.name, 4, "recover"), (swing.spec.name, 4, "always")]
    assert all(push == "always" for _, _, push in mine[1:]), mine  # the fine solves keep the push-out rows
    assert any(name == swing.spec.name and pushed for name, pushed in structures)
    assert not any(pushed for name, pushed in structures if name != swing.spec.name)  # only where it failed
    assert motion.record()["segments"][motion.segments.index(swing)]["push_out"]["solved"] is True
    calls.clear()
    _, motion = _replanned(shifted, coarse_knots=4, push_out="off")
    assert not motion.success and "collision.table@k2[RFoot.corner2] (6.25e-04 m^2)" in motion.failure
    assert [n for name, n, _ in calls if name == swing.spec.name] == [4]


@pytest.mark.parametrize("status", ["Infeasible_Problem_Detected",
                                    "Stalled: constraint violation 7.3e-04 at its best after 300 iterations"])
def test_a_failed_fine_solve_gets_more_knots_not_the_adaptive_barrier(shifted, monkeypatch, status):
    """A fine solve Ipopt finds locally infeasible (step limits too tight for the knot count, the
    usual cause), or one the stall watch stopped (motion.stall_window), is solved again with 1.5x
    the knots at once: the adaptive-barrier retry is skipped for it (it rescued none of the traced
    fine infeasible solves and 0 of 5 stalls, motion.md)."""
    import toolbox.motion.planner as mp
    from toolbox.motion.problem import STALLED

    assert status.startswith(("Infeasible", STALLED))
    real, calls, marked = mp.SegmentProblem.solve, [], []

    def first_fine_failed(self, *args, **kwargs):
        result = real(self, *args, **kwargs)
        calls.append((self.spec.name, self.n, self.adaptive_mu))
        if self.spec.kind == "swing" and self.n > 4 and not marked:
            marked.append((self.spec.name, self.n))
            result.success, result.status = False, status
        return result

    monkeypatch.setattr(mp.SegmentProblem, "solve", first_fine_failed)
    _, motion = _replanned(shifted, coarse_knots=4)
    assert marked, "no fine swing solve ran"
    name, n = marked[0]
    at_n = [adaptive for seg, k, adaptive in calls if seg == name and k == n]
    assert at_n == [False], calls  # no adaptive-barrier retry at that knot count
    assert [k for seg, k, _ in calls if seg == name and k > n], calls  # more knots instead
    assert next(s for s in motion.segments if s.spec.name == name).success


def test_the_motion_does_not_depend_on_the_clock(shifted, monkeypatch):
    """Segment verdicts come from iteration budgets, not wall time (CI of f4f7917: a 180 s budget
    stopped the scaled climb's knee swing at another iterate than on a loaded machine, and the
    plan after it differed). Without the wall-time guard (motion.max_segment_s 0) and with a clock
    running a million times fast, as on a machine that much slower, the shift-weight motion is
    planned with the same iterations and knots as by default: nothing else in the motion reads
    the clock to decide."""
    import time

    real = time.perf_counter
    start = real()
    monkeypatch.setattr(time, "perf_counter", lambda: start + 1e6 * (real() - start))
    scenario, plan, data, paths = shifted
    _, motion = _replanned(shifted, max_segment_s=0.0)
    planned = data["motion_plan"]["segments"]
    assert motion.success and len(motion.segments) == len(planned)
    for seg, rec in zip(motion.segments, planned):
        assert (seg.spec.name, seg.iterations, seg.knots) == (rec["name"], rec["iterations"], rec["n_knots"])


def test_the_plans_time_budget_stops_the_motion_and_no_adaptation_starts(tmp_path):
    """planner.max_plan_s: the whole plan's wall time. With 1 ms the stances still plan (a stance
    solve is never cut), the first motion segment stops at once and fails naming the budget, and no
    motion-driven adaptation is tried after it."""
    from conftest import REPO, plan_quietly

    scenario, plan, paths = plan_quietly(REPO / "scenarios" / "shift_weight.yaml", tmp_path,
                                         {"planner.max_plan_s": 0.001})
    data = read_plan_json(paths["plan.json"])
    assert data["status"] == "complete" and all(p["solver"]["success"] for p in data["postures"])
    mp = data["motion_plan"]
    assert not mp["success"] and len(mp["segments"]) == 1
    assert "planner.max_plan_s = 0.001 s" in mp["failure"]
    assert not [a for a in data["adaptations"] if "failed_segment" in a]
