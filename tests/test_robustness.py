"""Execution as a robot would see it (toolbox.sim.robustness, the perturbation settings of
toolbox.sim.execute): the shift-weight motion under one perturbation at a time, a case that must
fail reported as failed, the perturbations themselves checked in isolation, bad specs refused."""
from __future__ import annotations

import json

import numpy as np
import pytest

from toolbox.errors import ToolboxError
from toolbox.sim.execute import ExecuteSettings, _push_force, _Sensor
from toolbox.sim.robustness import CASES, REQUIRED, parse_cases



@pytest.fixture
def shift_plan(shift_weight_plan):
    return shift_weight_plan


def test_nominal_executes_and_gains_x20_is_reported_failed(shift_plan):
    from toolbox.app.report import execute_plan_file

    execution, paths = execute_plan_file(shift_plan, robustness="nominal,gain_scale=20,mass_x1.1")
    block = json.loads(paths[0].read_text())["robustness"]
    rows = {r["case"]: r for r in block["cases"]}
    assert [r["case"] for r in block["cases"]] == ["nominal", "gain_scale=20", "mass_x1.1"]
    assert rows["nominal"]["executed"] == execution["executed"] is True
    assert rows["nominal"]["max_base_deviation_m"] == execution["max_base_deviation_m"]
    stiff = rows["gain_scale=20"]
    assert not stiff["executed"] and stiff["reasons"] and stiff["failed_in"] is not None
    assert stiff["perturbation"] == {"gain_scale": 20.0} and not stiff["required"]
    assert rows["mass_x1.1"]["required"] and rows["mass_x1.1"]["perturbation"] == {"mass_scale": 1.1}
    assert block["required"] == ["nominal", "mass_x1.1"]
    assert block["all_required_executed"] == (rows["nominal"]["executed"] and rows["mass_x1.1"]["executed"])
    assert any(p.name == "robustness.png" and p.stat().st_size > 0 for p in paths)


def test_the_sensor_delays_whole_steps_and_adds_noise():
    s = _Sensor(ExecuteSettings(latency_s=0.002))
    seen = [s.measure(np.array([float(k)]), np.array([-float(k)]))[0][0] for k in range(5)]
    assert seen == [0.0, 0.0, 0.0, 1.0, 2.0]  # two steps late, the first sample until then
    n = _Sensor(ExecuteSettings(position_noise_rad=0.01, noise_seed=3))
    q = np.array([n.measure(np.zeros(3), np.zeros(3))[0] for _ in range(2000)])
    assert 0.009 < q.std() < 0.011 and abs(q.mean()) < 1e-3
    assert _Sensor(ExecuteSettings()).measure(np.ones(2), np.zeros(2))[0].tolist() == [1.0, 1.0]


def test_the_push_is_its_impulse_over_its_window():
    st = ExecuteSettings(push_N_s=5.0, push_direction=(0.0, 2.0, 0.0), push_duration_s=0.1)
    assert _push_force(st, 4.0, 1999) is None and _push_force(st, 4.0, 2100) is None
    np.testing.assert_allclose(_push_force(st, 4.0, 2000), [0.0, 50.0, 0.0])
    for duration in (4.0, 5.19, 7.777):  # any motion length: exactly 100 steps, exactly 5 N s
        pushed = [f for f in (_push_force(st, duration, k) for k in range(8000)) if f is not None]
        assert len(pushed) == 100
        np.testing.assert_allclose(sum(pushed) * 1e-3, [0.0, 5.0, 0.0], rtol=1e-12)
    assert _push_force(ExecuteSettings(), 4.0, 2000) is None
    with pytest.raises(ToolboxError, match=r"execution.latency_s: expected a whole number of time steps"):
        ExecuteSettings(latency_s=0.0005)


def test_masses_scale_in_pybullet(robot):
    from toolbox.sim.world import World

    env = {"floor_z": 0.0, "friction": 0.5, "boxes": []}
    with World(robot, env, 1e-3) as w:
        m0 = w.total_mass()
        w.scale_masses(1.1)
        assert w.total_mass() == pytest.approx(1.1 * m0, rel=1e-9)
    assert m0 == pytest.approx(robot.total_mass, rel=1e-6)


def test_friction_scale_reaches_every_surface():
    from toolbox.sim.execute import _perturbed_environment

    env = {"friction": 0.5, "boxes": [{"name": "table", "friction": 0.8}, {"name": "step"}]}
    out = _perturbed_environment(env, 0.7)
    assert out["friction"] == pytest.approx(0.35)
    assert [b["friction"] for b in out["boxes"]] == pytest.approx([0.56, 0.35])
    assert env["boxes"][1] == {"name": "step"}  # the plan's environment is not changed


def test_case_specs():
    assert list(parse_cases("all")) == list(CASES)
    assert list(parse_cases("latency_2ms")) == ["nominal", "latency_2ms"]
    assert parse_cases("latency_s=0.003")["latency_s=0.003"] == {"latency_s": 0.003}
    assert "latency_5ms" not in REQUIRED and "push_5Ns" in REQUIRED
    with pytest.raises(ToolboxError, match=r"unknown case 'latency_3ms'; allowed: all, nominal, latency_1ms"):
        parse_cases("nominal,latency_3ms")
    with pytest.raises(ToolboxError, match=r"latency_s expects a number, got 'soon'"):
        parse_cases("latency_s=soon")
    with pytest.raises(ToolboxError, match=r"unknown setting 'kp'; allowed: latency_s"):
        parse_cases("kp=3")
    with pytest.raises(ToolboxError, match=r"execution.gain_scale: expected a number > 0, got -1.0"):
        parse_cases("gain_scale=-1")
    with pytest.raises(ToolboxError, match="empty case list"):
        parse_cases(" ")


def test_cli_refuses_a_bad_spec_before_running(shift_plan, capsys):
    from toolbox.cli import main

    check = shift_plan.parent / "check.json"
    before = check.read_text() if check.is_file() else None
    assert main(["execute", str(shift_plan), "--robustness", "latency_9ms"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown case 'latency_9ms'" in err[0]
    assert (check.read_text() if check.is_file() else None) == before


def test_scenario_robustness_keys_are_checked_at_load(tmp_path):
    from toolbox.app.scenario import ScenarioError, load_scenario

    from conftest import scenario_copy

    bad = scenario_copy(tmp_path, "shift_weight", "execution:\n  robustness: latency_9ms\n")
    with pytest.raises(ScenarioError, match=r"shift_weight.yaml.*execution.robustness.*unknown case 'latency_9ms'"):
        load_scenario(bad)
    (tmp_path / "b").mkdir()
    missing = scenario_copy(tmp_path / "b", "shift_weight", "execution:\n  robustness: latency_1ms\n  required: [push_5Ns]\n")
    with pytest.raises(ScenarioError, match=r"execution.required.*case 'push_5Ns' is not run"):
        load_scenario(missing)
    (tmp_path / "c").mkdir()
    ok = scenario_copy(tmp_path / "c", "shift_weight", "execution:\n  robustness: all\n  workers: 2\n")
    assert load_scenario(ok).config["execution"]["workers"] == 2
