import json

from toolbox.cli import main


def test_help_lists_subcommands(capsys):
    try:
        main(["--help"])
    except SystemExit as exc:
        assert exc.code == 0
    out = capsys.readouterr().out
    for sub in ("model", "urdf", "bench"):
        assert sub in out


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
