"""PyBullet verification of the default plan, the figures, and the CLI over an output folder."""
from __future__ import annotations

import json

import pytest

from toolbox.report import check_plan_file, make_figures
from toolbox.sim.pybullet_check import CheckSettings, check_plan


@pytest.fixture(scope="module")
def checked(default_plan):
    scenario, plan, paths, out = default_plan
    result, path = check_plan_file(paths["plan.json"])
    return scenario, plan, paths, out, result, path


def test_every_posture_holds_in_pybullet(checked):
    scenario, plan, paths, out, result, path = checked
    assert len(result["postures"]) == len(plan.postures)
    for r in result["postures"]:
        assert r["passed"], r
        assert r["base_drift_m"] < 0.02 and r["max_contact_slip_m"] < 0.01
        assert r["max_torque_ratio"] <= 1.0 + 1e-6  # motors are capped at the limits
    assert result["passed"] is True


def test_check_json_fields(checked):
    *_, result, path = checked
    data = json.loads(path.read_text())
    for r in data["postures"]:
        assert {"name", "passed", "base_drift_m", "max_contact_slip_m", "missing_contacts",
                "unexpected_contacts", "max_torque_ratio"} <= set(r)
    assert {"stayed_up", "last_posture_reached", "final_base_position"} <= set(data["replay"])


def test_check_is_deterministic(default_plan):
    from toolbox.plan_io import read_plan_json

    scenario, plan, paths, out = default_plan
    data = read_plan_json(paths["plan.json"])
    data["postures"] = data["postures"][:2]
    settings = CheckSettings(duration_s=1.0, replay=False)
    a = check_plan(data, scenario.robot, settings)
    b = check_plan(data, scenario.robot, settings)
    assert a["postures"] == b["postures"]


def test_a_bad_posture_fails_the_check(default_plan):
    """An unsupported posture (the stance of stage 1 with the table removed) must not pass."""
    from toolbox.plan_io import read_plan_json

    scenario, plan, paths, out = default_plan
    data = read_plan_json(paths["plan.json"])
    data["postures"] = [p for p in data["postures"] if p["name"] == "stage1"]
    data["environment"]["boxes"] = []
    result = check_plan(data, scenario.robot, CheckSettings(duration_s=1.5, replay=False))
    r = result["postures"][0]
    assert not r["passed"] and r["base_drift_m"] > 0.02
    assert "LSoftHand@table" in r["missing_contacts"]


def test_figures(checked):
    scenario, plan, paths, out, result, path = checked
    figs = make_figures(out, scenario.robot, ("png",))
    names = {p.stem for p in figs}
    assert {"snapshots", "com_support", "forces_torques", "tracking"} <= names
    assert all(p.stat().st_size > 10_000 for p in figs)


def test_cli_check_and_plot(checked, capsys):
    from toolbox.cli import main

    scenario, plan, paths, out, result, path = checked
    assert main(["plot", str(out), "--formats", "png"]) == 0
    assert "snapshots.png" in capsys.readouterr().out
    assert main(["check", str(out / "missing.json")]) == 2
    assert "plan file not found" in capsys.readouterr().err
