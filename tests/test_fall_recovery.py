"""execution.fall_min_load: a plan whose PyBullet execution falls is planned again with
planner.min_load, checked and executed again; the first attempt is kept in DIR/fell/ (issue "Any
scenario climbs": fail, then recover). The fall is made on purpose here (the first execution's
result marked fallen); docs/sweeps.md has the real one (the default climb on a 0.34 m table)."""
from __future__ import annotations

import json

import pytest

from conftest import REPO

SCENARIO = REPO / "scenarios" / "shift_weight.yaml"


def _falling_once(monkeypatch):
    """execute_motion whose first run is reported fallen mid-way through the first segment."""
    import toolbox.sim.execute as ex

    real, calls = ex.execute_motion, []

    def execute(plan, robot, settings=None, *args, **kwargs):
        out = real(plan, robot, settings, *args, **kwargs)
        calls.append(out)
        if len(calls) == 1:
            seg = out["segments"][0]
            t = 0.5 * (seg["t0"] + seg["t1"])
            out.update(executed=False, fallen=True, fell_at_s=t, reasons=[f"fell at t = {t:.2f} s"])
        return out

    monkeypatch.setattr(ex, "execute_motion", execute)
    return calls


def test_a_fall_is_planned_again_with_a_least_load_and_both_attempts_are_kept(tmp_path, monkeypatch):
    from toolbox.app.pipeline import plan_and_check
    from toolbox.check.statics import check_motion_statics
    from toolbox.io.plan_json import read_plan_json

    calls = _falling_once(monkeypatch)
    scenario, plan, paths, result, check_path = plan_and_check(SCENARIO, tmp_path)
    assert len(calls) == 2
    first = json.loads((tmp_path / "fell" / "check.json").read_text())
    from toolbox.model.robot import plan_with_robot

    kept, robot = plan_with_robot(tmp_path / "fell" / "plan.json")  # it still loads where it was moved
    assert robot.name == scenario.robot.name and kept["postures"]
    assert first["execution"]["fallen"] is True
    assert json.loads((tmp_path / "fell" / "plan.json").read_text())["planner"]["min_load"] == 0.0
    data = read_plan_json(paths["plan.json"])
    assert data["planner"]["min_load"] == pytest.approx(0.03) and scenario.options.min_load == pytest.approx(0.03)
    weight = scenario.robot.weight
    # judged independently: every motion knot's held contacts carry at least 3 % of the weight
    knots = check_motion_statics(data, scenario.robot)
    assert knots and all(r["passed"] for r in knots), [r["failures"] for r in knots if not r["passed"]][:2]
    held = [sum(p["force"][2] for p in c["points"]) for post in data["postures"] if post["kind"] == "stance"
            for c in post["contacts"]]  # (a transition unloads the contact its next stage breaks)
    assert len(held) >= 3 and min(held) >= 0.03 * weight * (1 - 1e-3)
    rec = json.loads(check_path.read_text())["fall_recovery"]
    assert rec == result["fall_recovery"]
    assert rec["executed"] is True and rec["replanned_with"] == {"planner.min_load": 0.03}
    # the second plan gets what the first attempt left of planner.max_plan_s (840 s)
    assert 0 < rec["max_plan_s"] < 840 and data["planner"]["max_plan_s"] == pytest.approx(rec["max_plan_s"])
    assert rec["first"]["segment"] == first["execution"]["segments"][0]["name"]
    assert rec["first"]["fell_at_s"] == pytest.approx(first["execution"]["fell_at_s"])
    from toolbox.app.report import format_run

    assert "planned again with planner.min_load 0.03 (execution.fall_min_load): executed" in format_run(plan, result)


def test_no_recovery_when_it_is_off_and_a_bad_share_names_the_key(tmp_path, monkeypatch):
    from toolbox.app.pipeline import plan_and_check
    from toolbox.app.scenario import load_scenario
    from toolbox.errors import ToolboxError

    calls = _falling_once(monkeypatch)
    _, _, paths, result, _ = plan_and_check(SCENARIO, tmp_path, overrides={"execution.fall_min_load": 0})
    assert len(calls) == 1 and "fall_recovery" not in result and not (tmp_path / "fell").exists()
    assert result["execution"]["fallen"] is True
    for bad in (0.5, -0.1):
        with pytest.raises(ToolboxError, match=r"execution.fall_min_load: expected a share of the weight in \[0, 0.2\]"):
            load_scenario(SCENARIO, {"execution.fall_min_load": bad})


def test_no_second_plan_without_the_time_for_it(tmp_path, monkeypatch):
    """A fall with less than a minute of planner.max_plan_s left: no second plan, the first attempt
    stays in DIR, and check.json says why."""
    from toolbox.app.pipeline import RECOVERY_MIN_S, plan_and_check
    from toolbox.app.report import format_run

    calls = _falling_once(monkeypatch)
    _, plan, paths, result, check_path = plan_and_check(SCENARIO, tmp_path, overrides={"planner.max_plan_s": 61})
    assert "recovery: none; the plan fell at t = " in format_run(plan, result)
    assert len(calls) == 1 and not (tmp_path / "fell").exists() and paths["plan.json"].exists()
    rec = json.loads(check_path.read_text())["fall_recovery"]
    assert rec["executed"] is False and f"less than {RECOVERY_MIN_S:g} s" in rec["skipped"]
    assert "planner.max_plan_s (61 s)" in rec["skipped"]
