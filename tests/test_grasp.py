"""Grasps: a hand (a contact site with ``grip_force``) on a box the scenario lists in
``environment.grasp`` may pull and twist. The rule that decides a grasp, the NLP's Grip term
against its numpy reference, the independent statics check of a pulling hand (Pinocchio numerics),
PyBullet's grip constraint carrying up to its force, and the bad inputs."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import yaml

from toolbox.app.scenario import ScenarioError, load_scenario
from toolbox.check.statics import StaticsTolerance, check_posture, environment_from_plan
from toolbox.errors import RobotConfigError
from toolbox.kinematics.floating_base import joint_dict
from toolbox.nlp import constraints as C
from toolbox.nlp.stage import StageBuilder, StageStructure
from toolbox.nlp.registry import weights_from
from toolbox.nlp.term import StageInputs
from toolbox.plan.options import PlannerOptions
from toolbox.scene.contacts import ContactSpec, grasping
from toolbox.scene.environment import Box, Environment

from conftest import REPO

RAIL = Box("rail", [0.45, 0.2, 0.6], [0.05, 0.6, 0.05], 0.6, grasp=True)
ENV = Environment(0.0, 0.6, [RAIL, Box("table", [0.6, -0.3, 0.15], [0.5, 0.4, 0.3])])
CONTACTS = (ContactSpec("l_foot", "floor", np.array([0.0, 0.1, 0.0])), ContactSpec("r_foot", "floor", None),
            ContactSpec("l_hand", "rail", np.array([0.45, 0.2, 0.625])), ContactSpec("r_hand", "table", None))


def test_a_hand_on_a_grasp_box_grasps_and_nothing_else_does(robot):
    assert grasping(robot, ENV, CONTACTS) == ("l_hand",)  # r_hand is on the table: it presses
    assert grasping(robot, ENV, [("l_foot", "rail"), ("l_knee", "rail"), ("r_hand", "rail.front")]) == ()
    assert ENV.grasped("rail") and not ENV.grasped("table") and not ENV.grasped("rail.front")
    assert robot.contact_site("l_hand").grip_force == 120.0 and robot.contact_site("l_foot").grip_force is None


def test_a_grasp_box_survives_plan_json():
    """Box.to_dict (plan.json's environment) keeps the grasp and each box's own friction; the
    checks read them back."""
    plan = {"environment": {**ENV.to_dict()}}
    env = environment_from_plan(plan)
    assert [b.grasp for b in env.boxes] == [True, False]
    assert env.boxes[0].friction == 0.6 and "grasp" not in ENV.boxes[1].to_dict()


@pytest.fixture(scope="module")
def built(robot):
    from toolbox.kinematics import SymbolicKinematics

    st = StageStructure(tuple((c.site, False) for c in CONTACTS), tuple(c.surface for c in CONTACTS),
                        ("rail", "table"), cop_margin=True, min_load=True, grasps=grasping(robot, ENV, CONTACTS))
    builder = StageBuilder(robot, SymbolicKinematics(robot.model))
    inputs = StageInputs(robot, ENV, CONTACTS, robot.q_home.copy(), weights_from(PlannerOptions(), "planner"),
                         {j: 50.0 for j in robot.joint_names}, site_weights={c.site: 1.0 for c in CONTACTS},
                         stability_margin=0.02, min_load=12.0,
                         friction_margin=0.2)
    b = builder.get(st)
    return builder, b, inputs, b.bind(inputs), b.problem.term_function()


def test_the_grasp_has_a_grip_term_instead_of_cone_load_and_cop(built):
    _, b, _, _, _ = built
    names = b.term_names()
    assert "contact.l_hand.grip" in names
    assert not {"friction.l_hand", "contact.l_hand.min_load", "contact.l_hand.cop_margin"} & set(names)
    # the pressing hand keeps all three
    assert {"friction.r_hand", "contact.r_hand.min_load", "contact.r_hand.cop_margin"} <= set(names)
    assert "contact.r_hand.grip" not in names


def test_grip_rows_against_their_reference_and_the_bound(robot, built):
    from toolbox.nlp.reference import NumericKnot

    builder, b, inputs, p, fn = built
    P = b.problem
    rng = np.random.default_rng(3)
    q = robot.random_configuration(rng, 0.3)
    grip = next(t for t in b.terms if t.name == "contact.l_hand.grip")
    per_point = 120.0 * (1 - 0.2) / 4  # grip_force less the friction margin, shared by the 4 corners
    assert grip.per_point(inputs) == pytest.approx(per_point)
    hand = [k for k, (s, _) in enumerate(b.force_points) if s == "l_hand"]
    for scale, inside in ((0.9, True), (1.1, False)):
        f = rng.normal(size=(len(b.force_points), 3)) * 0.01
        for k in hand:  # pulling up and sideways: outside any friction cone, inside / outside the grip
            d = np.array([0.3, -0.2, -1.0])
            f[k] = -scale * per_point * d / np.linalg.norm(d) / builder.weight
        x = P.pack({"q": q, "f": f.ravel()})
        rows = np.array(fn(x=x, p=p)["g:contact.l_hand.grip"]).ravel()
        F = f.ravel() * builder.weight
        nk = NumericKnot(robot, inputs, q, {pt: F[3 * k:3 * k + 3] for k, pt in enumerate(b.force_points)},
                         builder.weight)
        np.testing.assert_allclose(rows, grip.reference(nk), rtol=1e-9, atol=1e-12)
        assert (rows.min() >= 0) == inside


def _pulling_posture(robot, pull_per_corner: float):
    """COMAN at home, its left palm pulled by ``pull_per_corner`` [N] at each corner, forwards and
    down (the rail draws the hand towards it: no top surface can push that way), the
    soles' corner forces the least-norm ones that balance the rest (Pinocchio numerics): a
    posture in equilibrium whose hand pulls. Returns (posture, the rail under the palm)."""
    model, data = robot.model, robot.model.createData()
    q = robot.q_home.copy()
    pin.framesForwardKinematics(model, data, q)
    com = pin.centerOfMass(model, data, q)
    feet = [(s, f) for s in ("l_foot", "r_foot") for f in robot.contact_site(s).force_frames]
    hand = [("l_hand", f) for f in robot.contact_site("l_hand").force_frames]
    x = {f: robot.contact_point(data, f)[0] for _, f in feet + hand}
    f_hand = pull_per_corner * np.array([0.6, 0.0, -0.8])
    want_f = -robot.total_mass * model.gravity.linear - len(hand) * f_hand
    want_m = -sum(np.cross(x[f] - com, f_hand) for _, f in hand)
    A = np.zeros((6, 3 * len(feet)))
    for i, (_, f) in enumerate(feet):
        A[:3, 3 * i:3 * i + 3] = np.eye(3)
        r = x[f] - com
        A[3:, 3 * i:3 * i + 3] = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    sol = np.linalg.lstsq(A, np.concatenate([want_f, want_m]), rcond=None)[0].reshape(-1, 3)
    forces = {f: sol[i] for i, (_, f) in enumerate(feet)} | {f: f_hand for _, f in hand}
    palm = np.mean([x[f] for _, f in hand], axis=0)
    rail = Box("rail", palm - [0.0, 0.0, 0.025], [0.05, 0.3, 0.05], 0.5, grasp=True)
    contacts = [{"site": s, "surface": surf, "points": [{"frame": f, "force": forces[f].tolist()}
                                                        for f in robot.contact_site(s).force_frames]}
                for s, surf in (("l_foot", "floor"), ("r_foot", "floor"), ("l_hand", "rail"))]
    post = {"name": "pull", "base": {"position": q[:3].tolist(), "quaternion": q[3:7].tolist()},
            "joints": joint_dict(model, q), "contacts": contacts}
    return post, rail


def test_the_statics_check_judges_a_pulling_hand_by_its_grip(robot):
    post, rail = _pulling_posture(robot, 10.0)
    grasped = check_posture(robot, Environment(0.0, 0.8, [rail]), post)
    assert grasped["force_residual"] < 1e-9 and grasped["moment_residual"] < 1e-9  # in equilibrium
    assert grasped["grip_ratio"] == pytest.approx(10.0 / 30.0)
    assert grasped["friction_ratio"] < 1.0  # the soles only
    assert not any(f.startswith(("grip_ratio", "friction_ratio")) for f in StaticsTolerance().failures(grasped))
    pressed = check_posture(robot, Environment(0.0, 0.8, [Box("rail", rail.center, rail.size, 0.5)]), post)
    assert pressed["friction_ratio"] == np.inf and pressed["grip_ratio"] == 0.0  # a box top cannot be pulled
    post, rail = _pulling_posture(robot, 40.0)  # 160 N > the 120 N grip
    over = check_posture(robot, Environment(0.0, 0.8, [rail]), post)
    assert over["grip_ratio"] == pytest.approx(40.0 / 30.0)
    assert any(f.startswith("grip_ratio") for f in StaticsTolerance().failures(over))


def test_pybullet_grip_carries_up_to_its_force(robot):
    """A fixed constraint from COMAN's root link to a bar holds the whole robot (~309 N) up when its
    force allows it, and lets it drop when it does not."""
    from toolbox.sim.world import World

    env = {"floor_z": 0.0, "friction": 0.5, "boxes": [{"name": "bar", "center": [0.0, 0.0, 2.2], "size": [0.1, 0.1, 0.1]}]}
    q = robot.q_home.copy()
    q[2] += 1.0
    drops = {}
    for force in (1000.0, 100.0):
        with World(robot, env, 1e-3) as w:
            w.set_state(q)
            z0 = w.base()[0][2]
            c = w.grip(w.link_names[-1], "bar", force)
            for _ in range(500):
                w.step()
            drops[force] = z0 - w.base()[0][2]
            carried = w.grip_force(c)
            w.release(c)
        if force == 1000.0:
            assert carried == pytest.approx(robot.weight, rel=0.1)
    assert drops[1000.0] < 0.01 and drops[100.0] > 0.1


def test_bad_grasp_inputs_are_named(robot, tmp_path):
    sc = REPO / "scenarios" / "table_climb.yaml"
    with pytest.raises(ScenarioError, match=r"environment.grasp\[0\]: no box named 'tabel' \(did you mean 'table'\?\)"):
        load_scenario(sc, {"motion.enabled": False, "environment.grasp": ["tabel"]})
    assert load_scenario(sc, {"environment.grasp": ["table"]}).environment.boxes[0].grasp
    import shutil

    from toolbox.model.robot import Robot

    for site, value, message in (("l_hand", -5, "expected a positive force"), ("l_knee", 50, "only a surface site")):
        dst = tmp_path / f"coman_{site}"
        dst.mkdir()
        shutil.copy(REPO / "robots" / "coman" / "coman.urdf", dst / "coman.urdf")
        config = yaml.safe_load((REPO / "robots" / "coman" / "robot.yaml").read_text())
        config["contact_sites"][site]["grip_force"] = value
        (dst / "robot.yaml").write_text(yaml.safe_dump(config))
        with pytest.raises(RobotConfigError, match=f"'contact_sites.{site}.grip_force': {message}"):
            Robot.load(dst)
    with pytest.raises(ValueError, match="no grip_force"):
        C.Grip(robot.contact_site("l_foot"))
