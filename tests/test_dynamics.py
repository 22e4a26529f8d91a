"""The motion's inertial loads against its contacts (toolbox.check.dynamics): the linear program
against closed-form answers for one sole, and the shift-weight motion at its planned speed and
twice as fast."""
import copy

import numpy as np
import pytest

from toolbox.check.dynamics import FACTOR_CAP, _cone_rows, _grip_rows, check_motion_dynamics, inertial_factor
from toolbox.io.motion_block import read_motion

WEIGHT = 300.0  # [N]
MU = 0.5


def _sole(a: float, b: float, h: float, back: float | None = None):
    """A rigid body with its base frame at the centre of mass, world-aligned, on a flat sole whose
    four corners are at (a or -back, +-b, -h) (back = a by default): the corners' base Jacobian
    columns (J^T f = [f; r x f]) and their friction pyramids on a floor of friction MU."""
    corners = [np.array([x, sy * b, -h]) for x in (a, -(a if back is None else back)) for sy in (1, -1)]
    jac = []
    for r in corners:
        skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
        jac.append(np.hstack([np.eye(3), skew.T]))  # J^T = [I; [r]x]
    ex, ey, ez = np.eye(3)
    return np.vstack(jac), [_cone_rows(ez, ex, ey, MU)] * 4


GRAVITY = np.array([0.0, 0.0, WEIGHT, 0.0, 0.0, 0.0])


def test_a_sole_pushed_forwards_tips_when_the_centre_of_pressure_reaches_its_edge():
    """A forward push F s on the body needs the centre of pressure h F s / (m g) behind the
    centre: it reaches the sole's back edge a at s = a m g / (h F)."""
    jac, cones = _sole(a=0.1, b=0.05, h=0.5)
    push = GRAVITY + np.array([20.0, 0, 0, 0, 0, 0])
    assert inertial_factor(jac, cones, GRAVITY, push) == pytest.approx(0.1 * WEIGHT / (0.5 * 20.0), rel=1e-6)


def test_a_grasp_carries_any_direction_up_to_its_grip():
    """A body held at its centre of mass by one grasped point (J^T f = [f; 0]), pushed sideways by
    F s: the point's force (F s, 0, m g) must stay in the cube inscribed in the grip's ball, so
    s = (grip / sqrt 3) / F, and nothing when m g alone is beyond it; a pull down (a load no top
    surface can carry) within it too."""
    jac = np.hstack([np.eye(3), np.zeros((3, 3))])
    push = GRAVITY + np.array([50.0, 0, 0, 0, 0, 0])
    assert inertial_factor(jac, [_grip_rows(600.0)], GRAVITY, push) == pytest.approx(600.0 / np.sqrt(3) / 50.0, rel=1e-6)
    assert inertial_factor(jac, [_grip_rows(400.0)], GRAVITY, push) == 0.0  # 231 N < 300 N: not even gravity
    down = -GRAVITY  # the body pushed up: the point must pull it down
    assert inertial_factor(jac, [_grip_rows(600.0)], down, down) == FACTOR_CAP
    ex, ey, ez = np.eye(3)
    assert inertial_factor(jac, [_cone_rows(ez, ex, ey, MU)], down, down) == 0.0


def test_an_off_centre_sole_tips_backwards_sooner_than_forwards():
    """The sole from 0.05 m behind the centre of mass to 0.15 m ahead: pushed forwards, the centre
    of pressure moves back and reaches the heel at s = 0.05 m g / (h F); pushed backwards, the toe
    at s = 0.15 m g / (h F) (a sign error in the inertial part would swap them)."""
    jac, cones = _sole(a=0.15, b=0.05, h=0.5, back=0.05)
    push = np.array([20.0, 0, 0, 0, 0, 0])
    assert inertial_factor(jac, cones, GRAVITY, GRAVITY + push) == pytest.approx(0.05 * WEIGHT / (0.5 * 20.0), rel=1e-6)
    assert inertial_factor(jac, cones, GRAVITY, GRAVITY - push) == pytest.approx(0.15 * WEIGHT / (0.5 * 20.0), rel=1e-6)


def test_a_low_sole_pushed_forwards_slides_before_it_tips():
    """Low down the tipping limit is far away and friction ends it: s F = mu m g (the friction
    pyramid has a vertex along the push)."""
    jac, cones = _sole(a=0.1, b=0.05, h=0.02)
    push = GRAVITY + np.array([20.0, 0, 0, 0, 0, 0])
    assert inertial_factor(jac, cones, GRAVITY, push) == pytest.approx(MU * WEIGHT / 20.0, rel=1e-6)


def test_a_sole_turned_about_its_normal_spins_at_its_corners_friction():
    """A moment M s about the vertical is carried by the corners' tangential forces, each at most
    mu times its normal force at its distance r from the centre: s = mu m g r / M (torsional
    friction of four corner points)."""
    jac, cones = _sole(a=0.1, b=0.1, h=0.5)
    turn = GRAVITY + np.array([0, 0, 0, 0, 0, 10.0])
    assert inertial_factor(jac, cones, GRAVITY, turn) == pytest.approx(MU * WEIGHT * np.hypot(0.1, 0.1) / 10.0,
                                                                       rel=1e-6)


def test_no_contact_carries_nothing_and_loads_far_inside_reach_the_cap():
    jac, cones = _sole(a=0.1, b=0.05, h=0.5)
    assert inertial_factor(np.zeros((0, 6)), [], GRAVITY, GRAVITY) == 0.0
    assert inertial_factor(jac, cones, GRAVITY, GRAVITY + np.array([0.01, 0, 0, 0, 0, 0])) == pytest.approx(FACTOR_CAP)
    # gravity outside the sole (the centre of mass 0.2 m ahead of a 0.1 m half-length): not even s = 0
    outside = np.array([0, 0, WEIGHT, 0, -0.2 * WEIGHT, 0])
    assert inertial_factor(jac, cones, outside, outside) == 0.0


def _faster(plan: dict, robot, c: float) -> dict:
    """The plan with its motion block rebuilt on times x c (the same path, 1/c as fast; the
    feed-forward recomputed for it)."""
    from toolbox.io.motion_block import motion_block, read_motion

    mo = read_motion(plan, robot)
    segs = copy.deepcopy(mo.segments)
    for s in segs:
        s["t0"], s["t1"] = s["t0"] * c, s["t1"] * c
    forces = {}
    for i, (site, _) in enumerate(mo.points):
        forces.setdefault(site, []).append(mo.vectors[:, i])
    forces = {s: np.stack(v, axis=1) for s, v in forces.items()}
    return dict(plan, motion=motion_block(robot, mo.t * c, mo.q, segs, forces, rate_hz=mo.rate_hz))


def test_the_shift_weight_motion_carries_its_inertial_loads_but_not_at_twice_the_speed(shift_weight_plan):
    """At its planned speed every sample's gravito-inertial wrench is inside the held contacts'
    wrench cone; twice as fast, the swing on one foot asks for more than the left sole can give
    (the accelerations x 4), while the shift on two feet still has room."""
    from toolbox.model.robot import plan_with_robot

    plan, robot = plan_with_robot(shift_weight_plan)
    nominal = check_motion_dynamics(plan, robot, read_motion(plan, robot))
    assert nominal["passed"], nominal
    kinds = {s["kind"]: s for s in nominal["segments"]}
    assert set(kinds) == {"shift", "swing"}  # the final hold is not judged: it does not move
    assert 1.0 < kinds["swing"]["min_inertial_factor"] < FACTOR_CAP
    assert 0.0 < kinds["swing"]["max_momentum_rate_ratio"] < 0.1
    faster = _faster(plan, robot, 0.5)
    fast = check_motion_dynamics(faster, robot, read_motion(faster, robot))
    assert not fast["passed"]
    by_kind = {s["kind"]: s for s in fast["segments"]}
    assert not by_kind["swing"]["passed"] and by_kind["shift"]["passed"]
    assert by_kind["swing"]["min_inertial_factor"] < kinds["swing"]["min_inertial_factor"]
    assert by_kind["swing"]["max_momentum_rate_ratio"] > 2.0 * kinds["swing"]["max_momentum_rate_ratio"]


def test_the_planned_forces_balance_the_base_rows_the_check_uses(shift_weight_plan):
    """The check's frames: at a sample of the shift, the planned point forces through
    the contact Jacobians' base columns (LOCAL_WORLD_ALIGNED) give the base rows of g(q), which
    Pinocchio expresses in the base's own frame, to the statics residual."""
    import pinocchio as pin

    from toolbox.model.robot import plan_with_robot

    plan, robot = plan_with_robot(shift_weight_plan)
    m = read_motion(plan, robot)
    model, data = robot.model, robot.model.createData()
    k = len(m.t) // 3
    pin.computeJointJacobians(model, data, m.q[k])
    pin.framesForwardKinematics(model, data, m.q[k])
    wrench = sum(robot.contact_point(data, f)[1][:, :6].T @ m.vectors[k, i] for i, (_, f) in enumerate(m.points))
    gravity = pin.computeGeneralizedGravity(model, data, m.q[k])[:6]
    assert np.linalg.norm(m.q[k, 3:6]) > 1e-3  # the base is turned: a frame error would show
    # measured 3e-4 N; the base rows taken in the world frame instead would miss by 8 N
    assert np.abs(wrench - gravity).max() < 1e-3 * robot.weight


def test_corners_beyond_a_surfaces_edge_are_left_out_and_listed(shift_weight_plan):
    """The feet on a box whose front edge runs 1 cm behind the toes (the floor far below): the
    toe corners rest on nothing, so the program leaves them out and the segment lists them; with
    the floor gone entirely the held feet are on no surface, which fails the segment, named."""
    import pinocchio as pin

    from toolbox.model.robot import plan_with_robot

    plan, robot = plan_with_robot(shift_weight_plan)
    m = read_motion(plan, robot)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, m.q[0])
    x = [robot.contact_position(data, f)[0] for s in ("l_foot", "r_foot") for f in robot.contact_site(s).force_frames]
    edge = max(x) - 0.01
    ledge = copy.deepcopy(plan)
    ledge["environment"]["floor_z"] = -1.0
    ledge["environment"]["boxes"] = [{"name": "ledge", "center": [edge - 1.0, 0.0, -0.5], "size": [2.0, 2.0, 1.0]}]
    got = check_motion_dynamics(ledge, robot, read_motion(ledge, robot))
    off = {o["point"] for s in got["segments"] for o in s["off_surface"]}
    toes = {f"{s}:{f}" for s in ("l_foot", "r_foot") for f in robot.contact_site(s).force_frames
            if robot.contact_position(data, f)[0] > edge}
    assert toes and toes <= off
    nominal = check_motion_dynamics(plan, robot, m)
    assert all(not s["off_surface"] for s in nominal["segments"])
    sunk = copy.deepcopy(plan)
    sunk["environment"]["floor_z"] = -0.2
    bad = check_motion_dynamics(sunk, robot, read_motion(sunk, robot))
    assert not bad["passed"]
    first = bad["segments"][0]
    assert first["name"] == "stand->left_foot/shift" and not first["passed"]
    assert "held contact 'l_foot' is on no surface" in first["error"]
