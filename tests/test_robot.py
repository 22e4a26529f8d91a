"""The project's COMAN model against the upstream reference, PyBullet, and bad robot.yaml input."""
from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml

from toolbox.errors import ChainError, FrameNotFoundError, ModelFileError, RobotConfigError, UnknownNameError
from toolbox.kinematics.floating_base import joint_dict, to_pinocchio_q
from toolbox.model.robot import Robot

from conftest import REPO

COMAN_MASS = 31.464


def test_total_mass(robot):
    assert robot.total_mass == pytest.approx(COMAN_MASS, abs=1e-3)
    assert len(robot.joint_names) == 29 and robot.model.nq == 36


def test_pybullet_mass_equals_pinocchio(robot):
    import pybullet

    cid = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(robot.urdf_path), physicsClientId=cid)
        n = pybullet.getNumJoints(body, physicsClientId=cid)
        mass = sum(pybullet.getDynamicsInfo(body, i, physicsClientId=cid)[0] for i in range(-1, n))
        movable = sum(pybullet.getJointInfo(body, i, physicsClientId=cid)[2] != pybullet.JOINT_FIXED for i in range(n))
    finally:
        pybullet.disconnect(cid)
    assert abs(mass - robot.total_mass) < 1e-3
    assert movable == 29


def test_matches_reference(robot, reference_model, rng):
    import pinocchio as pin

    ref, mine = reference_model, robot.model
    assert pin.computeTotalMass(ref) == pytest.approx(pin.computeTotalMass(mine), abs=1e-9)
    ref_names = {f.name for f in ref.frames}
    common = [f.name for f in mine.frames if f.name in ref_names and f.name not in ("universe", "root_joint")]
    assert len(common) >= 60, common  # every upstream link and joint frame
    assert {"l_sole", "r_sole", "l_wrist", "r_wrist", "l_foot_upper_left_link", "r_hand_lower_right_link"} <= set(common)
    d_ref, d_mine = ref.createData(), mine.createData()
    for _ in range(100):
        q = robot.random_configuration(rng)
        q_ref = to_pinocchio_q(ref, q[:3], q[3:7], joint_dict(mine, q))
        pin.framesForwardKinematics(ref, d_ref, q_ref)
        pin.framesForwardKinematics(mine, d_mine, q)
        for name in common:
            a = d_ref.oMf[ref.getFrameId(name)]
            b = d_mine.oMf[mine.getFrameId(name)]
            assert np.abs(a.translation - b.translation).max() < 1e-9, name
            assert np.abs(a.rotation - b.rotation).max() < 1e-9, name
        c_ref = pin.centerOfMass(ref, d_ref, q_ref)
        c_mine = pin.centerOfMass(mine, d_mine, q)
        assert np.abs(c_ref - c_mine).max() < 1e-9


def test_joint_limits_match_reference(robot, reference_model):
    ref = reference_model
    for name in robot.joint_names:
        i_ref = ref.joints[ref.getJointId(name)].idx_q
        i = robot.joint_index_q(name)
        assert robot.model.lowerPositionLimit[i] == ref.lowerPositionLimit[i_ref]
        assert robot.model.upperPositionLimit[i] == ref.upperPositionLimit[i_ref]
        assert robot.torque_limits[name] == ref.effortLimit[ref.joints[ref.getJointId(name)].idx_v]


def test_home_posture_stands_on_the_floor(robot):
    import pinocchio as pin

    d = robot.model.createData()
    pin.framesForwardKinematics(robot.model, d, robot.q_home)
    for side in "lr":
        for corner in ("upper_left", "upper_right", "lower_left", "lower_right"):
            z = d.oMf[robot.frame_id(f"{side}_foot_{corner}_link")].translation[2]
            assert abs(z) < 1e-6
        com = pin.centerOfMass(robot.model, d, robot.q_home)
    xs = [d.oMf[robot.frame_id(f"l_foot_{c}_link")].translation[0] for c in ("upper_left", "lower_left")]
    assert min(xs) < com[0] < max(xs)


def test_contact_sites_and_precedence(robot):
    sites = robot.contact_sites
    assert set(sites) == {"l_foot", "r_foot", "l_knee", "r_knee", "l_hand", "r_hand", "l_elbow", "r_elbow"}
    assert sites["l_hand"].precedence < sites["l_elbow"].precedence  # wrist < elbow
    assert sites["l_foot"].precedence < sites["l_knee"].precedence  # foot < knee
    assert sites["l_foot"].force_frames == sites["l_foot"].points and len(sites["l_foot"].points) == 4
    assert sites["l_knee"].force_frames == ("l_knee",)
    assert sites["l_hand"].support_mass == "l_shoulder" and sites["r_knee"].support_mass == "r_hip"
    assert robot.chains["left_arm"].joints[0] == "LShSag" and len(robot.chains["left_leg"].joints) == 6


def test_unknown_frame_lists_valid_names(robot):
    with pytest.raises(FrameNotFoundError) as err:
        robot.frame_id("l_soel")
    assert "unknown frame 'l_soel'" in str(err.value) and "l_sole" in str(err.value)
    assert isinstance(err.value, KeyError)
    with pytest.raises(UnknownNameError, match="unknown name 'l_foto'.*l_foot"):
        robot.contact_site("l_foto")


def _copy_robot(tmp_path, edit):
    src = REPO / "robots" / "coman"
    dst = tmp_path / "coman"
    dst.mkdir()
    shutil.copy(src / "coman.urdf", dst / "coman.urdf")
    config = yaml.safe_load((src / "robot.yaml").read_text())
    edit(config)
    (dst / "robot.yaml").write_text(yaml.safe_dump(config))
    return dst


def test_robot_yaml_frame_not_in_urdf(tmp_path):
    path = _copy_robot(tmp_path, lambda c: c["contact_sites"]["l_knee"].update(frame="l_kneecap"))
    with pytest.raises(RobotConfigError) as err:
        Robot.load(path)
    msg = str(err.value)
    assert "robot.yaml" in msg and "contact_sites.l_knee.frame" in msg and "unknown frame 'l_kneecap'" in msg


def test_chain_that_is_not_a_chain(tmp_path):
    path = _copy_robot(tmp_path, lambda c: c["chains"].update(bad={"root": "LFoot", "tip": "RFoot", "group": "leg"}))
    with pytest.raises(ChainError, match="chain 'bad' from 'LFoot' to 'RFoot' is not a kinematic chain: "
                                         "'LFoot' is not an ancestor of 'RFoot'"):
        Robot.load(path)


def test_contact_site_off_its_chain(tmp_path):
    path = _copy_robot(tmp_path, lambda c: c["contact_sites"]["l_knee"].update(chain="right_leg"))
    with pytest.raises(RobotConfigError, match="frame 'l_knee' is not on chain 'right_leg'"):
        Robot.load(path)


def test_missing_files(tmp_path):
    with pytest.raises(ModelFileError, match="robot.yaml not found"):
        Robot.load(tmp_path)
    path = _copy_robot(tmp_path, lambda c: c.update(urdf="nothere.urdf"))
    with pytest.raises(RobotConfigError, match="key 'urdf'.*nothere.urdf not found"):
        Robot.load(path)


def test_urdf_that_does_not_parse(tmp_path):
    path = _copy_robot(tmp_path, lambda c: None)
    text = (path / "coman.urdf").read_text()
    (path / "coman.urdf").write_text(text[: len(text) // 2])
    with pytest.raises(ModelFileError, match="coman.urdf: URDF is not well-formed XML"):
        Robot.load(path)
    (path / "coman.urdf").write_text(text.replace('<child link="LFoot"/>', '<child link="LFooot"/>'))
    with pytest.raises(ModelFileError, match="joint 'LAnkSag' names child link 'LFooot', which is not a <link>"):
        Robot.load(path)


def test_chain_group_is_required_and_checked(tmp_path):
    path = _copy_robot(tmp_path, lambda c: c["chains"]["left_leg"].pop("group"))
    with pytest.raises(RobotConfigError, match=r"key 'chains.left_leg': expected \{root: <link>, tip: <link>, group: leg \| arm \| torso\}"):
        Robot.load(path)
    (tmp_path / "b").mkdir()
    path = _copy_robot(tmp_path / "b", lambda c: c["chains"]["left_leg"].update(group="limb"))
    with pytest.raises(RobotConfigError, match="key 'chains.left_leg.group': expected one of leg, arm, torso, got 'limb'"):
        Robot.load(path)


def test_tree_queries(robot):
    import pinocchio as pin

    # parent of every link agrees with the URDF's joints; the root has none
    for j in robot.urdf.robot.joints:
        p = robot.parent(j.child)
        assert (p.link, p.joint, p.type) == (j.parent, j.name, j.type)
    assert robot.parent("Waist") is None
    with pytest.raises(UnknownNameError, match="'LFooot'.*did you mean 'LFoot'"):
        robot.parent("LFooot")
    # a frame's link: Pinocchio's parent joint of the frame carries that link's body frame
    model = robot.model
    for site in robot.contact_sites.values():
        link = robot.link_of_frame(site.frame)
        f = model.frames[model.getFrameId(site.frame)]
        assert model.frames[model.getFrameId(link)].parentJoint == f.parentJoint
    # the rigid group: every member moves with the link (same joint in Pinocchio)
    group = robot.rigid_group("LFoot")
    assert "LFoot" in group and len(group) > 1
    joint = model.frames[model.getFrameId("LFoot")].parentJoint
    assert all(model.frames[model.getFrameId(g)].parentJoint == joint for g in group)
    others = {fr.name for fr in model.frames if fr.type == pin.FrameType.BODY and fr.parentJoint == joint}
    assert group == others
    # groups of the sites come from robot.yaml, not from the chain names
    assert {s: robot.group_of_site(s) for s in robot.contact_sites} == {
        "l_foot": "leg", "r_foot": "leg", "l_knee": "leg", "r_knee": "leg",
        "l_hand": "arm", "r_hand": "arm", "l_elbow": "arm", "r_elbow": "arm"}
