"""planner.min_load (off by default): the least normal load of every held contact, planned in
the stances and the motion's knots, and judged by the independent statics check from plan.json."""
from __future__ import annotations

import copy
import json

import numpy as np

from toolbox.check.statics import check_motion_statics, check_plan_statics
from toolbox.motion.problem import min_load_sites
from toolbox.motion.segments import SegmentSpec
from toolbox.scene.contacts import ContactSpec


def _spec(kind, sites, **kw):
    return SegmentSpec("s", kind, "a", "b", tuple(ContactSpec(s, "floor", None) for s in sites), **kw)


def test_which_contacts_carry_the_least_load_at_each_knot():
    shift = min_load_sites(_spec("shift", ("l_foot", "r_foot"), unload=("l_foot",)), 4)
    assert shift == [frozenset({"r_foot"})] * 4  # the unloading foot is free all along its ramp
    place = min_load_sites(_spec("place", ("l_foot", "r_foot"), load=("l_foot",)), 3)
    assert place == [frozenset({"r_foot"}), frozenset({"r_foot"}), frozenset({"l_foot", "r_foot"})]
    swing = min_load_sites(_spec("swing", ("r_foot",), moving="l_foot"), 2)
    assert swing == [frozenset({"r_foot"})] * 2


def _with_min_load(data: dict, share: float) -> dict:
    out = copy.deepcopy(data)
    out["planner"]["min_load"] = share
    return out


def test_the_default_plan_leaves_held_contacts_unloaded_and_the_check_sees_it(default_plan):
    """Without the option, the default climb's stage3 look-ahead knot holds both hands at 0 N:
    judged against a 3 % least load that knot fails, by the hands; the plan as made passes."""
    scenario, plan, paths, out = default_plan
    data = json.loads(paths["plan.json"].read_text())
    assert all(r["passed"] for r in check_plan_statics(data, scenario.robot))
    judged = {r["name"]: r for r in check_plan_statics(_with_min_load(data, 0.03), scenario.robot)}
    bad = judged["transition3_4"]
    assert not bad["passed"] and any(f.startswith("min_load_shortfall") for f in bad["failures"])
    assert bad["metrics"]["least_loaded_site"] in {"l_hand", "r_hand"}
    assert judged["stage0"]["passed"]  # two feet carry ~150 N each


def test_planned_with_min_load_every_held_contact_carries_it(tmp_path):
    """The default climb's first five stances planned with planner.min_load 0.03: every stance and
    look-ahead knot keeps each loaded contact at >= 3 % of the weight (Pinocchio check from plan.json)."""
    from conftest import plan_first_stages

    scenario, plan, data = plan_first_stages({"planner.min_load": 0.03}, 5, tmp_path)
    assert scenario.options.min_load == 0.03
    assert plan.status == "complete", plan.failure
    results = {r["name"]: r for r in check_plan_statics(data, scenario.robot)}
    assert all(r["passed"] for r in results.values()), [(n, r["failures"]) for n, r in results.items() if not r["passed"]]
    ahead = next(p for p in data["postures"] if p["name"] == "transition3_4")
    hands = [sum(pt["force"][2] for pt in c["points"]) for c in ahead["contacts"] if c["site"] in ("l_hand", "r_hand")]
    assert min(hands) >= 0.03 * scenario.robot.weight - 0.3


def test_motion_check_judges_the_recorded_least_load(shift_weight_planned):
    """The knot check reads each segment's min_load record: an impossible load fails, none passes."""
    scenario, plan, paths = shift_weight_planned
    data = json.loads(paths["plan.json"].read_text())
    assert all(r["passed"] for r in check_motion_statics(data, scenario.robot))
    seg = data["motion_plan"]["segments"][0]
    n = len(seg["knots"]["q"])
    site = seg["contacts"][0][0]
    seg["min_load"] = {"load_N": 2.0 * scenario.robot.weight, "knots": {site: list(range(n))}}
    failed = [r for r in check_motion_statics(data, scenario.robot) if not r["passed"]]
    assert len(failed) == n and all(r["metrics"]["least_loaded_site"] == site for r in failed)
    assert np.isfinite(failed[0]["metrics"]["min_load_shortfall"])
