"""Shipped scenarios written as a new user would, with every planner and motion setting at its
default (issue "Any scenario climbs with the defaults"): a hands-and-knees climb written as explicit
stages (no demonstration), the default climb at a low friction coefficient and on a 0.20 m table
(whose right-knee swing needs motion.push_out). Each plans its postures and motion, passes the
independent Pinocchio statics check at every posture and motion knot, holds its postures in
PyBullet and executes there."""
from __future__ import annotations

import pytest
import yaml

from conftest import REPO, plan_quietly

UNTUNED = ("hands_and_knees", "table_climb_low_friction", "table_climb_low")


def test_the_untuned_scenarios_set_no_planner_or_motion_key():
    """Nothing in them is tuned: no planner section, and the motion section at most switches the
    motion on."""
    for name in UNTUNED:
        raw = yaml.safe_load((REPO / "scenarios" / f"{name}.yaml").read_text())
        assert "planner" not in raw, name
        assert set(raw.get("motion", {})) <= {"enabled"}, (name, raw["motion"])
        assert raw.get("motion", {}).get("enabled", True) is True, name


@pytest.fixture(scope="module", params=UNTUNED)
def untuned(request, tmp_path_factory):
    from toolbox.io.plan_json import read_plan_json

    scenario, plan, paths = plan_quietly(REPO / "scenarios" / f"{request.param}.yaml",
                                         tmp_path_factory.mktemp(request.param))
    assert plan.success and plan.motion_plan["success"], plan.failure
    return scenario, read_plan_json(paths["plan.json"])


@pytest.mark.slow
def test_every_posture_and_knot_is_statically_stable(untuned):
    from toolbox.check.statics import check_motion_statics, check_plan_statics

    scenario, data = untuned
    failed = [(r["name"], r["failures"]) for r in check_plan_statics(data, scenario.robot) if not r["passed"]]
    assert not failed, failed
    knots = check_motion_statics(data, scenario.robot)
    assert len(knots) == sum(len(s["knots"]["q"]) for s in data["motion_plan"]["segments"])
    bad = [(r["name"], r["failures"]) for r in knots if not r["passed"]]
    assert not bad, bad[:3]


@pytest.mark.slow
def test_every_posture_holds_in_pybullet(untuned):
    from toolbox.sim.pybullet_check import CheckSettings, check_plan

    scenario, data = untuned
    result = check_plan({**data, "motion": None}, scenario.robot, CheckSettings(replay=False))
    held = [(r["name"], r.get("reasons")) for r in result["postures"] if not r["passed"]]
    assert result["passed"] and not held, held


@pytest.mark.slow
def test_the_climb_executes_onto_the_table(untuned):
    """Executed in PyBullet (the default controller and stabiliser), within the limits the other
    climbs are held to, ending with the last stance's table contacts touching the table."""
    from toolbox.sim.execute import execute_motion

    scenario, data = untuned
    ex = execute_motion(data, scenario.robot)
    assert ex["executed"], ex["reasons"]
    assert ex["max_base_deviation_m"] <= 0.05 and ex["final_base_error_m"] <= 0.03
    final = next(p for p in reversed(data["postures"]) if p["kind"] == "stance")
    on_table = {c["site"] for c in final["contacts"] if c["surface"].startswith("table")}
    assert on_table and on_table == set(ex["final_contacts_touching"]) and all(ex["final_contacts_touching"].values())
