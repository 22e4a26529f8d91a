"""The real CMU step-ladder climb (scenarios/step_ladder_cmu.yaml) with the planner's and the motion's
defaults, its hands grasping the holds (``environment.grasp``): every stance and motion segment
plans, the statics hold at every posture and motion knot and no knot has a box overlap over 1 mm
(its boards get the edge rows, planner.edge_rows_thin), the postures hold in PyBullet, and the
execution climbs all three steps (docs/demonstrations.md); this keeps the steps that execute from
regressing (slow tier)."""
from __future__ import annotations

import pytest

from conftest import REPO, plan_quietly


@pytest.fixture(scope="module")
def ladder(tmp_path_factory):
    from toolbox.io.plan_json import read_plan_json

    scenario, plan, paths = plan_quietly(REPO / "scenarios" / "step_ladder_cmu.yaml", tmp_path_factory.mktemp("ladder"))
    assert plan.success and plan.motion_plan["success"], plan.failure
    return scenario, read_plan_json(paths["plan.json"])


@pytest.mark.slow
def test_the_ladder_plans_every_stance_and_segment_with_its_hands_grasping(ladder):
    scenario, data = ladder
    stances = [p for p in data["postures"] if p["kind"] == "stance"]
    assert len(stances) == 8 and all(p["solver"]["success"] for p in data["postures"])
    grasped = {b["name"] for b in data["environment"]["boxes"] if b.get("grasp")}
    assert grasped == {"r_hold1", "r_hold2", "l_hold1", "l_hold2"}
    # every stance with a hand on a hold plans it as a grasp (the Grip term, no friction cone)
    for p in stances:
        hands = {c["site"] for c in p["contacts"] if c["surface"] in grasped}
        assert set(p["problem"]["structure"]["grasps"]) == hands, p["name"]


@pytest.mark.slow
def test_statics_hold_at_every_posture_and_knot_and_no_knot_is_in_a_box(ladder):
    from toolbox.app.record import OVERLAP_COUNTED_M, knot_overlaps
    from toolbox.check.statics import check_motion_statics, check_plan_statics

    scenario, data = ladder
    bad = [(r["name"], r["failures"]) for r in check_plan_statics(data, scenario.robot) if not r["passed"]]
    assert not bad, bad
    knots = check_motion_statics(data, scenario.robot)
    assert knots and not [(r["name"], r["failures"]) for r in knots if not r["passed"]]
    assert max(r["metrics"]["grip_ratio"] for r in knots) > 0.0  # the grasps carry load
    # the exact box overlap (a tread between a sole's corners, which the frame check cannot see)
    overlap = knot_overlaps(data, scenario.robot)
    assert overlap["knots_over_1mm"] == 0 and overlap["worst_m"] <= OVERLAP_COUNTED_M, overlap


@pytest.mark.slow
def test_the_postures_hold_and_the_execution_climbs_every_step(ladder):
    from toolbox.sim.pybullet_check import CheckSettings, check_plan

    scenario, data = ladder
    result = check_plan(data, scenario.robot, CheckSettings(replay=False))
    held = [(r["name"], r.get("reasons")) for r in result["postures"] if not r["passed"]]
    assert not held, held
    ex = result["execution"]
    assert ex["executed"], (ex["executed_through"], ex["reasons"])
    # the steps executed do not fall below the count docs/demonstrations.md's generated block states
    from toolbox.app.record import _execution, read_steps_executed, record_block_name, steps_of

    stated = read_steps_executed((REPO / "docs" / "demonstrations.md").read_text(),
                                 record_block_name("scenarios/step_ladder_cmu.yaml"))
    assert stated is not None, "docs/demonstrations.md has no generated ladder block with a step count"
    stage_of = {p["name"]: int(p["stage"]) for p in data["postures"]}
    done = _execution(ex, stage_of, steps_of(data, scenario.robot))["steps_executed"]
    assert len(done) >= stated, (done, stated)
    # Bullet caps the grip constraint's force per axis at grip_force (World.grip): at most sqrt(3) x
    assert ex["grasps"] and all(g["max_force_N"] <= 3 ** 0.5 * g["grip_force_N"] + 1e-6 for g in ex["grasps"])
