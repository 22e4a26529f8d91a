"""The demonstration on its own scaled table (scenarios/table_climb_scaled.yaml, 0.362 m, issue 13):
every posture plans as demonstrated (the left knee onto the table included), passes the
independent Pinocchio statics check and holds in PyBullet. The motion between them does not
execute yet (docs/method.md), so it is off here."""
from __future__ import annotations

import warnings

import pytest

from conftest import REPO


@pytest.fixture(scope="module")
def scaled_plan(tmp_path_factory):
    from toolbox.plan_io import read_plan_json
    from toolbox.run import plan_scenario

    out = tmp_path_factory.mktemp("scaled")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario, plan, paths = plan_scenario(REPO / "scenarios" / "table_climb_scaled.yaml", out,
                                              overrides={"motion.enabled": False})
    return scenario, read_plan_json(paths["plan.json"])


def test_the_scaled_table_is_the_demonstrations(scaled_plan):
    scenario, data = scaled_plan
    table = scenario.environment.box("table")
    assert table.center[2] + table.size[2] / 2 == pytest.approx(0.362, abs=0.001)


def test_every_scaled_posture_plans_as_demonstrated_and_is_statically_stable(scaled_plan):
    from toolbox.statics import check_plan_statics

    scenario, data = scaled_plan
    assert data["status"] == "complete" and len(data["postures"]) == 13
    assert not data["adaptations"], data["adaptations"]  # the demonstrated sequence, unchanged
    stage3 = next(p for p in data["postures"] if p["name"] == "stage3")
    assert {c["site"] for c in stage3["contacts"]} >= {"l_knee"}  # kneeling on the table
    failed = [(r["name"], r.get("worst")) for r in check_plan_statics(data, scenario.robot) if not r["passed"]]
    assert not failed, failed


def test_every_scaled_posture_holds_in_pybullet(scaled_plan):
    from toolbox.sim.pybullet_check import CheckSettings, check_plan

    scenario, data = scaled_plan
    result = check_plan({**data, "motion": None}, scenario.robot, CheckSettings(replay=False))
    failed = [(r["name"], r.get("reasons")) for r in result["postures"] if not r["passed"]]
    assert result["passed"] and not failed, failed
