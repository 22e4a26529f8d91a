"""The demonstration on its own scaled table (scenarios/table_climb_scaled.yaml, 0.362 m, issue 13),
planned and executed as `climb run` does: every posture plans as demonstrated, the motion's first
plan stops at the right knee's arrival on the table, and the motion-driven adaptations (with the
default friction margin of 2026-12-24: `arrive_unloaded`, then `via_stance` inserting a stance
before stage 4) re-plan it until the motion plans; it then executes in PyBullet. Checked independently: Pinocchio
statics of every posture and every motion knot, the PyBullet hold of the postures, the executed
motion against the issue's limits (worst base deviation <= 5 cm, final error <= 3 cm, the final
contacts touching the table). About 9 minutes on a 2-core machine."""
from __future__ import annotations


import pytest

from conftest import REPO, plan_quietly

pytestmark = pytest.mark.slow  # the scaled 0.362 m climb planned, checked and executed (about 9 min)


@pytest.fixture(scope="module")
def scaled(tmp_path_factory):
    from toolbox.io.plan_json import read_plan_json

    scenario, plan, paths = plan_quietly(REPO / "scenarios" / "table_climb_scaled.yaml", tmp_path_factory.mktemp("scaled"))
    return scenario, read_plan_json(paths["plan.json"])


def test_the_scaled_table_is_the_demonstrations(scaled):
    scenario, data = scaled
    table = scenario.environment.box("table")
    assert table.center[2] + table.size[2] / 2 == pytest.approx(0.362, abs=0.001)


def test_the_demonstrated_contacts_plan_with_the_motion(scaled):
    """Every demonstrated stage keeps its demonstrated contacts (kneeling on the table in stage 3
    and 4), the motion planned; a stance the adaptation inserts (via_stance, recorded) holds only
    contacts of the stages around it, and each one adds a stance and a transition to the 13
    demonstrated postures."""
    scenario, data = scaled
    assert data["status"] == "complete"
    mp = data["motion_plan"]
    assert mp["success"], mp["failure"]
    stages = data["stages"]
    inserted = [i for i, st in enumerate(stages) if (st.get("adapted_from") or {}).get("inserted")]
    assert len(data["postures"]) == 13 + 2 * len(inserted)
    kept = [a for a in data["adaptations"] if a.get("kept", True)]
    assert sorted(a["inserted"] for a in kept if "inserted" in a) == sorted(stages[i]["name"] for i in inserted)
    assert all(a["replaced"] == {} for a in kept if "inserted" not in a), kept
    for i in inserted:
        around = {c["site"] for c in stages[i - 1]["contacts"]} | {c["site"] for c in stages[i + 1]["contacts"]}
        assert stages[i]["adapted_from"]["rule"] == "via_stance"
        assert {c["site"] for c in stages[i]["contacts"]} <= around, stages[i]["name"]
    for stage in stages:
        if "adapted_from" in stage and not stage["adapted_from"].get("inserted"):
            assert [c["site"] for c in stage["contacts"]] == [c["site"] for c in stage["adapted_from"]["contacts"]]
    sites = {p["name"]: {c["site"] for c in p["contacts"]} for p in data["postures"]}
    assert "l_knee" in sites["stage3"] and {"l_knee", "r_knee"} <= sites["stage4"]


def test_every_posture_and_knot_is_statically_stable(scaled):
    from toolbox.check.statics import check_motion_statics, check_plan_statics

    scenario, data = scaled
    failed = [(r["name"], r["failures"]) for r in check_plan_statics(data, scenario.robot) if not r["passed"]]
    assert not failed, failed
    knots = check_motion_statics(data, scenario.robot)
    assert len(knots) == sum(len(s["knots"]["q"]) for s in data["motion_plan"]["segments"])
    bad = [(r["name"], r["failures"]) for r in knots if not r["passed"]]
    assert not bad, bad[:3]


def test_every_posture_holds_in_pybullet(scaled):
    from toolbox.sim.pybullet_check import CheckSettings, check_plan

    scenario, data = scaled
    result = check_plan({**data, "motion": None}, scenario.robot, CheckSettings(replay=False))
    failed = [(r["name"], r.get("reasons")) for r in result["postures"] if not r["passed"]]
    assert result["passed"] and not failed, failed


def test_the_climb_executes_onto_the_table(scaled):
    from toolbox.sim.execute import execute_motion

    scenario, data = scaled
    ex = execute_motion(data, scenario.robot)
    assert ex["executed"], ex["reasons"]
    assert ex["max_base_deviation_m"] <= 0.05 and ex["final_base_error_m"] <= 0.03
    final = next(p for p in reversed(data["postures"]) if p["kind"] == "stance")
    on_table = {c["site"] for c in final["contacts"] if c["surface"].startswith("table")}
    assert on_table == set(ex["final_contacts_touching"]) and all(ex["final_contacts_touching"].values())
