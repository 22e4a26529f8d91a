"""climb robot check: a robot description checked for what the planner assumes (masses, limits,
the home posture standing on both soles), each failure naming what is wrong."""
import shutil

import pytest

from conftest import REPO
from toolbox.model.robot import Robot
from toolbox.model.robot_check import check_robot


def _robot_copy(tmp_path, old: str, new: str):
    """robots/coman copied to tmp_path with one edit of its robot.yaml."""
    d = tmp_path / "coman"
    shutil.copytree(REPO / "robots" / "coman", d)
    text = (d / "robot.yaml").read_text()
    assert old in text
    (d / "robot.yaml").write_text(text.replace(old, new, 1))
    return d


def _verdicts(robot):
    return {r["name"]: r for r in check_robot(robot)}


def test_coman_passes_every_check(robot):
    got = _verdicts(robot)
    assert set(got) == {"masses", "joint_limits", "torque_limits", "home_limits", "home_soles", "home_balance"}
    assert all(r["passed"] for r in got.values()), got
    assert "31.4" in got["masses"]["detail"]  # 31.46 kg, the upstream description's total


def test_a_home_posture_off_the_floor_fails_and_names_the_soles(tmp_path):
    d = _robot_copy(tmp_path, "position: [0.0, 0.0, 0.50829242]", "position: [0.0, 0.0, 0.55829242]")
    got = _verdicts(Robot.load(d))
    assert not got["home_soles"]["passed"]
    assert "l_foot: points at z +50.0" in got["home_soles"]["detail"] and "r_foot" in got["home_soles"]["detail"]
    assert got["home_limits"]["passed"] and got["home_balance"]["passed"]  # the rest is as it was


def test_a_tilted_sole_and_a_joint_outside_its_limits_are_named(tmp_path):
    d = _robot_copy(tmp_path, "LAnkSag: -0.2", "LAnkSag: -3.0")
    got = _verdicts(Robot.load(d))
    assert not got["home_limits"]["passed"] and "LAnkSag -3.0000 outside" in got["home_limits"]["detail"]
    assert not got["home_soles"]["passed"] and "l_foot: frame l_sole tilted" in got["home_soles"]["detail"]
    assert "r_foot" not in got["home_soles"]["detail"]


def test_a_zero_torque_limit_fails(tmp_path):
    d = _robot_copy(tmp_path, "overrides: {}", "overrides: {LKneeSag: 0.0}")
    got = _verdicts(Robot.load(d))
    assert not got["torque_limits"]["passed"] and "LKneeSag 0 N m" in got["torque_limits"]["detail"]


def test_the_balance_margin_is_the_distance_to_the_support_polygons_nearest_edge(tmp_path):
    """The torso bent forwards and the arms held out ahead: the centre of mass moves 0.1 m towards
    the toes and its margin shrinks from 77 mm (sideways, at home) to about 22 mm (to the toes);
    and the polygon's signed distance itself on a square."""
    import numpy as np

    from toolbox.model.robot_check import _hull_margin

    home = _verdicts(Robot.load(REPO / "robots" / "coman"))["home_balance"]["detail"]
    assert "77.1 mm inside" in home
    d = _robot_copy(tmp_path, "LElbj: -0.3, RElbj: -0.3,", "LElbj: 0.0, RElbj: 0.0, WaistSag: 0.87, LShSag: -1.57, RShSag: -1.57,")
    got = _verdicts(Robot.load(d))
    assert got["home_soles"]["passed"]  # the soles do not move
    assert got["home_balance"]["passed"] and "centre of mass (+0.11" in got["home_balance"]["detail"]
    margin = float(got["home_balance"]["detail"].split("m, ")[1].split(" mm")[0])
    assert 15.0 < margin < 30.0
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], float)
    assert _hull_margin(square, np.array([0.5, 0.2])) == pytest.approx(0.2)
    assert _hull_margin(square, np.array([1.3, 0.5])) == pytest.approx(-0.3)
    assert _hull_margin(square[:2], np.array([0.5, 0.0])) == -np.inf  # two points: no polygon


def test_the_cli_exit_codes(tmp_path, capsys):
    from toolbox.cli import main

    assert main(["robot", "check", str(REPO / "robots" / "coman")]) == 0
    assert "robot check passed" in capsys.readouterr().out
    bad = _robot_copy(tmp_path, "overrides: {}", "overrides: {LKneeSag: 0.0}")
    assert main(["robot", "check", str(bad)]) == 1
    assert "robot check FAILED: 1 of 6 checks" in capsys.readouterr().out
    unknown = _robot_copy(tmp_path / "u", "frame: l_sole,", "frame: no_such_frame,")
    assert main(["robot", "check", str(unknown)]) == 2  # a one-line error naming the key and the frame
    err = capsys.readouterr().err
    assert "contact_sites.l_foot.frame" in err and "unknown frame 'no_such_frame'" in err


def test_climb_robot_spheres_prints_the_fit_and_its_coverage(capsys):
    """COMAN's thigh (two sphere primitives) fitted with two spheres: covered whole, on fresh
    samples; a bad count is a one-line error."""
    from toolbox.cli import main

    assert main(["robot", "spheres", str(REPO / "robots" / "coman" / "coman.urdf"), "--links", "RThighLowLeg",
                 "--spheres", "2", "--samples", "2000"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("| link (mesh) | spheres | covered")
    row = [c.strip() for c in out[2].split("|")[1:-1]]
    assert row[0] == "RThighLowLeg (primitives)" and row[1] == "2" and row[2] == "1.0000" and row[3] == "0.0"
    assert main(["robot", "spheres", "coman", "--spheres", "two"]) == 2
    assert "--spheres: expected comma-separated whole numbers" in capsys.readouterr().err
