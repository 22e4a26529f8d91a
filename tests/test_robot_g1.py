"""A second robot from its description alone: robot.yaml naming a URDF inside an installed Python
package (Unitree G1 from example-robot-data), frames robot.yaml adds to a URDF, and the error
when the package is missing."""
import shutil

import numpy as np
import pytest

from conftest import REPO
from toolbox.errors import RobotConfigError
from toolbox.model.robot import Robot
from toolbox.model.urdf import package_share


def _coman_copy(tmp_path, extra: str = "", old: str = "", new: str = ""):
    d = tmp_path / "coman"
    shutil.copytree(REPO / "robots" / "coman", d)
    text = (d / "robot.yaml").read_text()
    if old:
        assert old in text
        text = text.replace(old, new, 1)
    (d / "robot.yaml").write_text(text + extra)
    return d


def test_frames_robot_yaml_adds_sit_where_it_says(tmp_path):
    """A frame robot.yaml adds (parent link, offset, rotation) is where Pinocchio puts the parent
    link's placement times that offset; the URDF robot.yaml names is left as it is."""
    import pinocchio as pin

    d = _coman_copy(tmp_path, "\nframes:\n  l_toe_tip: {parent: LFoot, xyz: [0.1, 0.02, -0.05], rpy: [0.0, 0.0, 1.5707963]}\n")
    robot = Robot.load(d)
    assert robot.source_urdf_path == (d / "coman.urdf").resolve() and robot.urdf_path != robot.source_urdf_path
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.q_home)
    foot = data.oMf[robot.frame_id("LFoot")]
    tip = data.oMf[robot.frame_id("l_toe_tip")]
    assert np.allclose(tip.translation, foot.act(np.array([0.1, 0.02, -0.05])), atol=1e-9)
    assert np.allclose(foot.rotation.T @ tip.rotation, pin.rpy.rpyToMatrix(0.0, 0.0, 1.5707963), atol=1e-7)
    assert robot.total_mass == pytest.approx(Robot.load(REPO / "robots" / "coman").total_mass)  # massless
    assert "l_toe_tip" not in (d / "coman.urdf").read_text()


@pytest.mark.parametrize("frames, key, says", [
    ("  x: {parent: NoSuchLink}\n", "frames.x.parent", "unknown name 'NoSuchLink'"),
    ("  LFoot: {parent: LAnkSag}\n", "frames.LFoot", "already has a link 'LFoot'"),
    ("  x: {parent: LFoot, xyz: [0.1, 0.2]}\n", "frames.x.xyz", "expected 3 finite numbers"),
])
def test_a_bad_frame_is_named(tmp_path, frames, key, says):
    d = _coman_copy(tmp_path, "\nframes:\n" + frames)
    with pytest.raises(RobotConfigError, match=key) as e:
        Robot.load(d)
    assert says in str(e.value)


def test_a_robot_whose_package_is_missing_says_how_to_install_it(tmp_path):
    d = _coman_copy(tmp_path, old="urdf: coman.urdf", new="urdf: {package: no-such-robot-data, path: x.urdf, extra: robots}")
    with pytest.raises(RobotConfigError, match=r"urdf.package") as e:
        Robot.load(d)
    assert "'no-such-robot-data'" in str(e.value) and 'pip install -e ".[robots]"' in str(e.value)


def test_a_packaged_robot_loads_by_name():
    assert Robot.load("coman").config_path == (REPO / "robots" / "coman" / "robot.yaml")


@pytest.fixture(scope="module")
def g1():
    if package_share("example-robot-data") is None:
        pytest.skip('example-robot-data is not installed (pip install -e ".[test,robots]")')
    return Robot.load("g1")


def test_g1_loads_from_the_installed_package_and_stands_at_home(g1):
    """Unitree G1 from example-robot-data's URDF, nothing copied: 29 joints, 33.34 kg, its real
    efforts; robots/g1/robot.yaml's home stands on both soles (climb robot check)."""
    from toolbox.model.robot_check import check_robot

    share = package_share("example-robot-data")
    assert g1.source_urdf_path.is_relative_to(share) and not (REPO / "robots" / "g1" / "g1_29dof_rev_1_0.urdf").exists()
    assert len(g1.joint_names) == 29 and g1.model.nq == 36
    assert g1.total_mass == pytest.approx(33.34, abs=0.01)
    assert g1.torque_limits["left_knee_joint"] == 139 and g1.torque_limits["left_hip_pitch_joint"] == 88
    assert g1.torque_limits["left_wrist_yaw_joint"] == 5 and g1.torque_limits["left_elbow_joint"] == 25
    got = {r["name"]: r for r in check_robot(g1)}
    assert all(r["passed"] for r in got.values()), got
    assert set(g1.contact_sites) == set(Robot.load("coman").contact_sites)  # the same sites as COMAN's


def _fake_distribution(root, name: str, files: dict) -> None:
    """An installed distribution ``name`` under ``root`` (a sys.path entry), the way the cmeel
    wheels install theirs: its ``files`` (path under the distribution -> text) listed in RECORD."""
    info = root / f"{name.replace('-', '_')}-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.0\n")
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    (info / "RECORD").write_text("".join(f"{rel},,\n" for rel in files) + f"{info.name}/METADATA,,\n")


def test_a_urdf_and_its_meshes_found_through_an_installed_package(tmp_path, monkeypatch):
    """robot.yaml's {package, path} and a package:// mesh resolve to the files an installed
    distribution carries under its share folder (found from its RECORD, not from a path)."""
    import trimesh

    from toolbox.model.urdf import prepared_urdf

    site = tmp_path / "site"
    urdf = (REPO / "robots" / "coman" / "coman.urdf").read_text()
    stl = trimesh.creation.box(extents=[0.1, 0.1, 0.1]).export(file_type="stl_ascii")
    # the mesh in a second package, which is no folder above the URDF: found from its RECORD only
    box = ('<robot name="b"><link name="a"><collision><geometry>'
           '<mesh filename="package://fake-mesh-data/meshes/box.stl"/></geometry></collision></link></robot>')
    _fake_distribution(site, "fake-robot-data", {"cmeel.prefix/share/fake-robot-data/robots/coman.urdf": urdf,
                                                 "cmeel.prefix/share/fake-robot-data/robots/box.urdf": box})
    _fake_distribution(site, "fake-mesh-data", {"cmeel.prefix/share/fake-mesh-data/meshes/box.stl": stl})
    monkeypatch.syspath_prepend(str(site))
    share = package_share("fake-robot-data")
    assert share == site / "cmeel.prefix" / "share" / "fake-robot-data"
    d = _coman_copy(tmp_path, old="urdf: coman.urdf", new="urdf: {package: fake-robot-data, path: robots/coman.urdf}")
    robot = Robot.load(d)
    assert robot.source_urdf_path == share / "robots" / "coman.urdf"
    assert len(robot.joint_names) == 29
    prepared = prepared_urdf(share / "robots" / "box.urdf")
    meshes = site / "cmeel.prefix" / "share" / "fake-mesh-data"
    assert package_share("fake-mesh-data") == meshes
    assert f'filename="{meshes / "meshes" / "box.stl"}"' in prepared.read_text()


def test_g1_collision_model_takes_the_fitted_spheres(g1):
    """robots/g1/collision_spheres.yaml (climb robot spheres g1 --spheres 2 --write ...): two
    spheres on every link whose collision geometry is a mesh or a cylinder, beside the URDF's own
    foot spheres, each limb's on its chain."""
    from toolbox.kinematics.collision import collision_model

    spheres, boxes = collision_model(g1)
    fitted = [s for s in spheres if s.link in g1.collision_spheres]
    assert len(fitted) == sum(len(v) for v in g1.collision_spheres.values()) >= 50
    assert {"left_knee_link", "right_elbow_link", "torso_link", "left_shoulder_pitch_link"} <= set(g1.collision_spheres)
    assert all(0.01 < s.radius < 0.2 for s in fitted)
    assert {s.limb for s in spheres if s.link == "left_knee_link"} == {"left_leg"}
    assert sum(s.link == "left_ankle_roll_link" and s.radius == 0.005 for s in spheres) == 4  # the URDF's own


@pytest.mark.slow
def test_g1_plans_a_stance_and_a_step_that_pass_the_statics_check_and_hold(g1, tmp_path):
    """G1 standing, then its left foot on a 0.12 m box (the stages written as a user would, every
    setting the default): both stances and the transition plan, pass the independent Pinocchio
    statics check and hold in PyBullet (measured: 1.5 s and 4.7 s to plan, worst torque 0.35 of
    the limits)."""
    from conftest import plan_quietly
    from toolbox.app.report import check_plan_file
    from toolbox.check.statics import check_plan_statics
    from toolbox.io.plan_json import read_plan_json

    scenario = tmp_path / "g1_step.yaml"
    scenario.write_text(f"""name: g1_step
robot: {REPO / 'robots' / 'g1'}
environment:
  friction: 0.8
  table: {{height: 0.12, front_x: 0.3, depth: 0.4, width: 0.8}}
stages:
  - name: stand
    contacts:
      - {{site: l_foot, surface: floor, reference: [0.0, 0.12, 0.0]}}
      - {{site: r_foot, surface: floor, reference: [0.0, -0.12, 0.0]}}
  - name: left_up
    contacts:
      - {{site: l_foot, surface: table, reference: [0.4, 0.12, 0.12]}}
      - {{site: r_foot, surface: floor, reference: null}}
motion:
  enabled: false
""")
    sc, plan, paths = plan_quietly(scenario, tmp_path / "out")
    assert sc.robot.name == "g1" and plan.success, plan.failure
    data = read_plan_json(paths["plan.json"])
    statics = check_plan_statics(data, sc.robot)
    assert [r["name"] for r in statics] == ["stand", "transition0_1", "left_up"]
    assert all(r["passed"] for r in statics), [r["failures"] for r in statics]
    check, _ = check_plan_file(paths["plan.json"])
    assert check["passed"], [(r["name"], r["reasons"]) for r in check["postures"]]


def test_a_collision_spheres_file_is_written_read_and_checked(tmp_path):
    """climb robot spheres --write on a URDF with one mesh link: its spheres cover it (the comment
    says so); robot.yaml's collision_spheres adds a file's spheres to the collision model; a link
    the URDF lacks is named."""
    import trimesh
    import yaml

    from toolbox.cli import main
    from toolbox.kinematics.collision import collision_model

    trimesh.creation.box(extents=[0.3, 0.1, 0.1]).export(tmp_path / "bar.stl")
    (tmp_path / "bar.urdf").write_text('<robot name="bar"><link name="a"><collision><geometry>'
                                       '<mesh filename="bar.stl"/></geometry></collision></link></robot>')
    out = tmp_path / "spheres.yaml"
    assert main(["robot", "spheres", str(tmp_path / "bar.urdf"), "--spheres", "2", "--write", str(out)]) == 0
    text = out.read_text()
    assert "covered 1.0000, gap 0.0 mm" in text and "--spheres 2 --write" in text
    fitted = yaml.safe_load(text)["links"]["a"]
    assert len(fitted) == 2 and all(r["radius"] > 0.05 for r in fitted)  # a 0.3 m bar in two balls

    d = _coman_copy(tmp_path / "c", "\ncollision_spheres: extra.yaml\n")
    (d / "extra.yaml").write_text("links:\n  LFoot:\n    - {xyz: [0.0, 0.0, 0.1], radius: 0.03}\n")
    robot = Robot.load(d)
    spheres, _ = collision_model(robot)
    assert [(s.radius, s.limb) for s in spheres if s.link == "LFoot" and s.radius == 0.03] == [(0.03, "left_leg")]
    (d / "extra.yaml").write_text("links:\n  NoSuchLink:\n    - {xyz: [0.0, 0.0, 0.1], radius: 0.03}\n")
    with pytest.raises(RobotConfigError, match=r"extra.yaml.*links.NoSuchLink"):
        Robot.load(d)
    (d / "extra.yaml").write_text("links:\n  LFoot:\n    - {xyz: [0.0, 0.0], radius: 0.03}\n")
    with pytest.raises(RobotConfigError, match=r"links.LFoot\[0\]"):
        Robot.load(d)
