import re
import json

from toolbox.cli import main


def test_help_lists_subcommands(capsys):
    import pytest

    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for sub in ("model", "urdf", "bench", "run", "plan", "check", "plot", "scenarios", "validate", "sweep", "export", "demo"):
        assert re.search(rf"^\s+{sub}\s", out, re.M), sub


def test_model_prints_joints_frames_chains_sites(capsys):
    assert main(["model"]) == 0
    out = capsys.readouterr().out
    assert "total mass 31.46386" in out and "WaistLat" in out and "left_arm" in out and "l_knee" in out
    assert "joints (29)" in out and "contact sites (8)" in out


def test_bad_input_is_one_message(tmp_path, capsys):
    assert main(["model", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("climb: error: ") and "robot.yaml not found" in err and "Traceback" not in err


def test_urdf_check(capsys):
    from conftest import REPO

    assert main(["urdf", str(REPO / "robots" / "coman" / "model.yaml"), "--check"]) == 0


def test_bench_kinematics_quick_writes_json(tmp_path, capsys):
    out = tmp_path / "k.json"
    assert main(["bench", "kinematics", "--quick", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["max_abs_difference"] < 1e-9 and result["casadi_fk_jac_median_us"] > 0


def test_packaged_scenarios_by_name(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # outside the checkout
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    assert "table_climb " in out and "hands_on_table" in out
    assert main(["validate", "hands_on_table"]) == 0
    assert "2 stages" in capsys.readouterr().out
    assert main(["validate", "table_clim"]) == 2
    err = capsys.readouterr().err
    assert "table_clim: no scenario file and no packaged scenario of that name (did you mean 'table_climb'?)" in err
    from toolbox.app.scenario import load_scenario

    assert load_scenario("hands_on_table").output_dir == tmp_path / "out" / "hands_on_table"


def test_run_timings_split_the_motion_from_the_stances():
    """climb run's phase times: the motion's planning time (plan.json's motion_plan) is taken out
    of the first phase; the total is the sum of the phases."""
    from types import SimpleNamespace

    from toolbox.app.pipeline import run_timings

    clock = {"start": 0.0, "last": 9.0, "plan_and_motion_s": 70.0, "checks_s": 30.0, "execution_video_s": 50.0,
             "figures_s": 8.0}
    t = run_timings(clock, SimpleNamespace(motion_plan={"plan_s": 52.0}))
    assert t["plan_s"] == 18.0 and t["motion_s"] == 52.0 and t["total_s"] == 158.0
    assert run_timings({"plan_and_motion_s": 5.0}, SimpleNamespace(motion_plan=None))["motion_s"] == 0.0
