"""Point contacts on a pad sphere (the knees): the contact is the sphere's lowest point, as PyBullet
touches a surface with that sphere. The NLP's position and joint torques of such a contact against
Pinocchio numerics, the numeric Jacobian against the finite-difference velocity of the body point,
and the error for a pad on a surface that is not horizontal."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from toolbox.scene.contacts import ContactSpec
from toolbox.scene.environment import Box, Environment
from toolbox.errors import ToolboxError
from toolbox.check.statics import contact_torques

ENV = Environment(0.0, 0.5, [Box("table", [0.5, 0.0, 0.11], [0.4, 0.8, 0.22])])


def test_pads_are_the_knee_spheres(robot):
    pads = robot.pads
    assert set(pads) == {"l_knee", "r_knee"}
    for frame, link in (("l_knee", "LLowLeg"), ("r_knee", "RLowLeg")):
        assert pads[frame].link == link and pads[frame].radius == pytest.approx(0.045)


def test_pad_point_is_the_lowest_point_of_the_sphere(robot):
    rng = np.random.default_rng(3)
    model = robot.model
    data = model.createData()
    for _ in range(5):
        q = robot.random_configuration(rng, 0.5)
        pin.framesForwardKinematics(model, data, q)
        pad = robot.pads["l_knee"]
        M = data.oMf[robot.frame_id(pad.link)]
        centre = M.translation + M.rotation @ pad.center
        x = robot.contact_position(data, "l_knee")
        # on the sphere, straight below its centre: the lowest point whatever the tilt
        assert np.linalg.norm(x - centre) == pytest.approx(pad.radius, abs=1e-12)
        assert np.allclose(x[:2], centre[:2], atol=1e-12) and x[2] < centre[2]
        # a frame without a pad is the frame itself
        assert np.allclose(robot.contact_position(data, "l_elbow"), data.oMf[robot.frame_id("l_elbow")].translation)


def test_contact_point_jacobian_is_the_velocity_of_the_body_point(robot):
    """J v against the finite difference of the material point of the knee's link that is lowest at q."""
    rng = np.random.default_rng(4)
    model = robot.model
    data, d2 = model.createData(), model.createData()
    pad = robot.pads["r_knee"]
    lid = robot.frame_id(pad.link)
    for _ in range(4):
        q = robot.random_configuration(rng, 0.5)
        v = rng.normal(size=model.nv)
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        x, J = robot.contact_point(data, "r_knee")
        local = data.oMf[lid].actInv(x)
        eps = 1e-7
        pin.framesForwardKinematics(model, d2, pin.integrate(model, q, eps * v))
        moved = d2.oMf[lid].act(local)
        assert np.allclose(J @ v, (moved - x) / eps, atol=1e-5)
        # not the knee frame's own Jacobian: the knee point and the lowest point differ in general
        Jk = pin.getFrameJacobian(model, data, robot.frame_id("r_knee"), pin.LOCAL_WORLD_ALIGNED)[:3]
        assert np.abs(J - Jk).max() > 1e-3


def test_knot_with_pads_matches_pinocchio(robot):
    """A knee and a foot in contact: the knot's contact position and g(q) - sum J^T f against
    :func:`toolbox.check.statics.contact_torques` (Pinocchio) at random configurations and forces."""
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.nlp.problem import StageProblem
    from toolbox.nlp.stage import StageBuilder, StageStructure

    builder = StageBuilder(robot, SymbolicKinematics(robot.model))
    st = StageStructure((("l_knee", False), ("r_foot", False)), ("table", "floor"), ("table",), pads=True)
    knot = builder.knot(StageProblem("t"), st)
    fn = ca.Function("t", [knot.q, knot.f], [knot.tau, knot.position("l_knee")])
    rng = np.random.default_rng(5)
    data = robot.model.createData()
    for _ in range(3):
        q = robot.random_configuration(rng, 0.5)
        f = rng.normal(size=knot.f.numel())
        tau, x = fn(q, f)
        F = f.reshape(-1, 3) * builder.weight
        expected = contact_torques(robot, q, [(frame, F[k]) for k, (_, frame) in enumerate(knot.points)])
        assert np.abs(np.array(tau).ravel() - expected).max() < 1e-9
        pin.framesForwardKinematics(robot.model, data, q)
        assert np.allclose(np.array(x).ravel(), robot.contact_position(data, "l_knee"), atol=1e-12)
    # without the flag (plans made before pads) the knee frame is the contact, as it was
    old = builder.knot(StageProblem("t"), StageStructure((("l_knee", False),), ("table",), ("table",)))
    q = robot.random_configuration(rng, 0.5)
    pin.framesForwardKinematics(robot.model, data, q)
    x_old = np.array(ca.Function("x", [old.q], [old.position("l_knee")])(q)).ravel()
    assert np.allclose(x_old, data.oMf[robot.frame_id("l_knee")].translation, atol=1e-12)


def test_pad_on_a_side_face_is_rejected(robot):
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import Planner
    from toolbox.plan.options import PlannerOptions

    planner = Planner(robot, SymbolicKinematics(robot.model), ENV, PlannerOptions())
    contacts = (ContactSpec("l_knee", "table.front", np.array([0.1, 0.1, 0.1])),)
    with pytest.raises(ToolboxError, match=r"l_knee.*table\.front.*horizontal"):
        planner.inputs(contacts, {}, robot.q_home)
    planner.inputs((ContactSpec("l_knee", "table", np.array([0.4, 0.1, 0.22])),), {}, robot.q_home)  # the top is fine


def test_a_plan_is_checked_with_the_contact_model_it_was_planned_with(robot):
    """plan.json's planner.pads decides where the numeric checks put the knee contact: plans made
    with pads off (or before the option) at the knee frame."""
    from toolbox.io.plan_json import robot_for_plan

    assert set(robot_for_plan(robot, {"planner": {"pads": True}}).pads) == {"l_knee", "r_knee"}
    for plan in ({"planner": {"pads": False}}, {"planner": {}}):
        other = robot_for_plan(robot, plan)
        data = other.model.createData()
        q = robot.q_home.copy()
        pin.framesForwardKinematics(other.model, data, q)
        assert other.pads == {}
        assert np.allclose(other.contact_position(data, "l_knee"), data.oMf[robot.frame_id("l_knee")].translation)
    assert set(robot.pads) == {"l_knee", "r_knee"}  # the original is untouched


def test_default_plan_knees_rest_on_the_table_top_not_its_edge(default_plan):
    """Every kneeling posture of the default plan, by Pinocchio and the URDF's collision sphere
    (not the NLP): the knee sphere's centre at its radius above the table top and over the face,
    at least the planner's margin inside its edges; and the contact point plan.json reports is that
    sphere's lowest point, not the knee frame (the knee frame of a tilted shin is above the table)."""
    from toolbox.io.plan_json import read_plan_json
    from toolbox.kinematics.floating_base import posture_q

    scenario, _, paths, _ = default_plan
    robot, env = scenario.robot, scenario.environment
    data = read_plan_json(paths["plan.json"])
    table = env.box("table")
    lo, hi = table.center - table.size / 2, table.center + table.size / 2
    margin = data["planner"]["margin"]
    pdata = robot.model.createData()
    kneeling, frame_above = 0, 0.0
    for post in data["postures"]:
        pin.framesForwardKinematics(robot.model, pdata, posture_q(robot.model, post))
        for c in post["contacts"]:
            if c["site"] not in ("l_knee", "r_knee"):
                continue
            kneeling += 1
            pad = robot.pads[c["frame"]]
            M = pdata.oMf[robot.frame_id(pad.link)]
            centre = M.translation + M.rotation @ pad.center
            assert centre[2] - hi[2] == pytest.approx(pad.radius, abs=1e-5), (post["name"], c["site"])
            # a transition (the stance's look-ahead knot) holds each contact within the 0.5 mm hold tolerance
            inset = margin - (5e-4 if post["kind"] == "transition" else 0.0) - 1e-6
            assert np.all(centre[:2] >= lo[:2] + inset) and np.all(centre[:2] <= hi[:2] - inset), \
                (post["name"], c["site"], centre)
            assert np.allclose(c["position"], centre - [0.0, 0.0, pad.radius], atol=1e-9)
            frame_above = max(frame_above, pdata.oMf[robot.frame_id(c["frame"])].translation[2] - hi[2])
    assert frame_above > 0.005  # the shin tilts: the knee frame itself is well above the table
    assert kneeling >= 8  # stages 3-6 and their transitions kneel on one or both knees
