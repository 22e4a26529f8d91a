"""The demonstration on a 0.20 m table (scenarios/table_climb_low.yaml, shipped with the motion
off): every posture plans with the defaults (no planner key), passes the independent Pinocchio
statics check and holds in PyBullet under torque control."""
from __future__ import annotations

import pytest
import yaml

from conftest import REPO, plan_quietly

pytestmark = pytest.mark.slow  # 13 postures planned and held in PyBullet (about 2 minutes)

SCENARIO = REPO / "scenarios" / "table_climb_low.yaml"


@pytest.fixture(scope="module")
def low(tmp_path_factory):
    from toolbox.io.plan_json import read_plan_json

    scenario, plan, paths = plan_quietly(SCENARIO, tmp_path_factory.mktemp("low"))
    return scenario, read_plan_json(paths["plan.json"])


def test_the_low_table_plans_every_posture_with_the_defaults(low):
    scenario, data = low
    assert "planner" not in yaml.safe_load(SCENARIO.read_text())
    table = scenario.environment.box("table")
    assert table.center[2] + table.size[2] / 2 == pytest.approx(0.20, abs=1e-6)
    assert data["status"] == "complete", data.get("failure")
    assert len(data["postures"]) == 13 and all(p["solver"]["success"] for p in data["postures"])


def test_every_low_table_posture_is_statically_stable_and_holds(low):
    from toolbox.check.statics import check_plan_statics
    from toolbox.sim.pybullet_check import CheckSettings, check_plan

    scenario, data = low
    failed = [(r["name"], r["failures"]) for r in check_plan_statics(data, scenario.robot) if not r["passed"]]
    assert not failed, failed
    result = check_plan({**data, "motion": None}, scenario.robot, CheckSettings(replay=False))
    held = [(r["name"], r.get("reasons")) for r in result["postures"] if not r["passed"]]
    assert result["passed"] and not held, held
