"""The segment NLP built per knot type (toolbox.motion.problem.SegmentProblem) is the NLP of the
all-knot SX formulation (SegmentProblemSX): the same knots on a shift, a swing lifting a foot and
a swing arriving with a hand; a bad solver name is refused."""
from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from toolbox.errors import ToolboxError
from toolbox.motion.problem import SOLVERS, SegmentProblem, SegmentProblemSX
from toolbox.motion.settings import MotionSettings

from conftest import REPO


def _stances(name, tmp_path_factory):
    from toolbox.plan import Planner
    from toolbox.io.plan_json import read_plan_json
    from toolbox.app.pipeline import plan_scenario

    out = tmp_path_factory.mktemp(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario, plan, paths = plan_scenario(REPO / "scenarios" / f"{name}.yaml", out,
                                              overrides={"motion.enabled": False})
    assert plan.success
    from toolbox.kinematics import SymbolicKinematics

    planner = Planner(scenario.robot, SymbolicKinematics(scenario.robot.model), scenario.environment, scenario.options)
    return scenario, planner.builder, read_plan_json(paths["plan.json"])


class Segments:
    """The segments of a plan's first stance pair, set up as toolbox.motion.planner does, with
    ``n`` knots each; ``inputs(i, q0, f0)`` gives SegmentProblem's arguments and solve's."""

    def __init__(self, scenario, builder, plan):
        from toolbox.scene.contacts import ContactSpec
        from toolbox.motion.planner import _align, stance_states
        from toolbox.motion.segments import pair_segments
        from toolbox.kinematics.floating_base import posture_q

        self.scenario, self.builder, self.plan = scenario, builder, plan
        robot, env = scenario.robot, scenario.environment
        a, b = [p for p in plan["postures"] if p["kind"] == "stance"][:2]
        A = tuple(ContactSpec(c["site"], c["surface"]) for c in a["contacts"])
        B = tuple(ContactSpec(c["site"], c["surface"]) for c in b["contacts"])
        sa, sb = stance_states(robot, env, a), stance_states(robot, env, b)
        self.targets = {**sb, **sa}
        for s in sb:
            if not any(c.site == s for c in A):
                self.targets[s] = sb[s]
        self.a, self.b = a, b
        self.q_a = posture_q(robot.model, a)
        self.f_a = {(c["site"], p["frame"]): np.asarray(p["force"], float) for c in a["contacts"] for p in c["points"]}
        self.q_b = _align(posture_q(robot.model, b), self.q_a)
        self.specs = pair_segments(robot, a["name"], A, b["name"], B)
        self.limits = {j: float(v) for j, v in plan["torque_limits"].items()}

    def problem(self, cls, i, n, q0, f0, settings=None, loosen=True):
        from toolbox.motion.planner import _force_guess
        from toolbox.motion.problem import _line, links_per_knot
        from toolbox.nlp.rows import CollisionRows
        from toolbox.nlp.stage import StageStructure

        sc, spec = self.scenario, self.specs[i]
        # few knots keep the test short: the step limits (speed x max_knot_dt) loosened to allow them
        settings = settings or sc.motion
        if loosen:
            settings = dataclasses.replace(settings, max_knot_dt=1.0)
        qs = _line(q0, self.q_b, n)
        fs = _force_guess(f0, spec, self.b, n)
        st = StageStructure(tuple((c.site, True) for c in spec.contacts), tuple(c.surface for c in spec.contacts),
                            tuple(b.name for b in sc.environment.boxes))
        rows = CollisionRows(self.builder).select(qs, sc.environment, links_per_knot(self.builder.robot, st, spec, n),
                                                  settings.near_rows)
        P = cls(self.builder, sc.environment, spec, n, sc.options, settings, self.limits, self.targets, rows)
        lift = self.targets[spec.lift[0]][0] if spec.lift is not None else None
        return P, (qs, fs, q0, f0, self.q_b if spec.end is not None else None, lift)


@pytest.fixture(scope="module")
def shift_weight(tmp_path_factory):
    return Segments(*_stances("shift_weight", tmp_path_factory))


@pytest.fixture(scope="module")
def hands(tmp_path_factory):
    return Segments(*_stances("hands_on_table", tmp_path_factory))


def _compare(segs, i, n, q0, f0, monkeypatch):
    """Solve segment i both ways; returns (SX result, per-knot-type result with knot 0's rows
    kept, per-knot-type result as the planner runs it)."""
    P, args = segs.problem(SegmentProblemSX, i, n, q0, f0)
    ref = P.solve(*args)
    assert ref.success, ref.worst
    out = []
    for keep in (True, False):
        monkeypatch.setattr(SegmentProblem, "drop_fixed_first", not keep)
        M, args = segs.problem(SegmentProblem, i, n, q0, f0)
        out.append(M.solve(*args))
        assert out[-1].success, out[-1].worst
        assert out[-1].knots == n and out[-1].q.shape == ref.q.shape and set(out[-1].forces) == set(ref.forces)
    assert M.links_per_knot() == P.links_per_knot() and M.clearance_knot == P.clearance_knot
    same = M.mapped.nlp("ipopt", True)  # the same rows (bounds as multisets), variables and parameters
    assert np.array_equal(np.sort(same.lbg), np.sort(P.problem.lbg)) and np.array_equal(np.sort(same.ubg), np.sort(P.problem.ubg))
    assert same.nw == P.problem.nx
    return ref, out[0], out[1]


def _dq(a, b):
    return float(np.abs(a.q - b.q).max())


def test_shift_then_lifting_swing_match_the_sx_formulation(shift_weight, monkeypatch):
    segs = shift_weight
    assert [s.kind for s in segs.specs] == ["shift", "swing"] and segs.specs[1].lift is not None
    ref, same_rows, planner_like = _compare(segs, 0, 6, segs.q_a, segs.f_a, monkeypatch)
    assert _dq(same_rows, ref) < 1e-8  # the same NLP: the same iterates
    assert _dq(planner_like, ref) < 1e-4
    f_end = {pt: v[-1] for pt, v in ref.forces.items()}
    ref2, same2, like2 = _compare(segs, 1, 7, ref.q[-1], f_end, monkeypatch)
    assert _dq(same2, ref2) < 1e-8 and _dq(like2, ref2) < 1e-4
    assert np.allclose(like2.q[-1], segs.q_b)  # ends in the next stance


def test_arriving_swing_matches_the_sx_formulation(hands, monkeypatch):
    segs = hands
    assert segs.specs[0].arrive is not None
    ref, same_rows, planner_like = _compare(segs, 0, 7, segs.q_a, segs.f_a, monkeypatch)
    assert _dq(same_rows, ref) < 1e-8
    assert _dq(planner_like, ref) < 1e-4
    # the reported violations name the knot (as the SX formulation's rows do)
    assert planner_like.max_violation <= 1e-6


def test_fatrop_solves_the_shift_like_ipopt(shift_weight):
    segs = shift_weight
    settings = dataclasses.replace(segs.scenario.motion, solver="fatrop")
    P, args = segs.problem(SegmentProblem, 0, 6, segs.q_a, segs.f_a, settings)
    res = P.solve(*args)
    ref_p, args = segs.problem(SegmentProblem, 0, 6, segs.q_a, segs.f_a)
    ref = ref_p.solve(*args)
    assert res.meta["solver"] == "fatrop" and ref.meta["solver"] == "ipopt"
    assert res.success, (res.status, res.worst)
    assert _dq(res, ref) < 1e-3


def test_bad_solver_name_is_refused(shift_weight):
    with pytest.raises(ToolboxError, match=r"motion\.solver.*ipopt, fatrop"):
        MotionSettings(solver="snopt")
    settings = MotionSettings()
    settings.solver = "snopt"  # set after validation
    with pytest.raises(ToolboxError, match=r"motion\.solver: unknown value 'snopt'; allowed: ipopt, fatrop"):
        shift_weight.problem(SegmentProblem, 0, 4, shift_weight.q_a, shift_weight.f_a, settings, loosen=False)
    assert SOLVERS == ("ipopt", "fatrop")
