"""The single-support motion (scenarios/step_up.yaml: both feet onto a 0.12 m box, left first)
plans and executes in PyBullet and in MuJoCo; with the quasi-static feed-forward instead of the
path's inverse dynamics the same motion falls (what the inverse dynamics buys)."""
from __future__ import annotations

import copy

import numpy as np
import pytest

from conftest import REPO, plan_quietly


@pytest.fixture(scope="module")
def step_up(tmp_path_factory):
    scenario, plan, paths = plan_quietly(REPO / "scenarios" / "step_up.yaml", tmp_path_factory.mktemp("step_up"))
    assert plan.success and plan.motion_plan["success"], plan.failure
    return scenario, paths["plan.json"]


@pytest.mark.slow
def test_the_step_up_executes_in_both_simulators(step_up):
    from toolbox.app.report import execute_plan_file

    _, path = step_up
    ex, _ = execute_plan_file(path, figures=False)
    assert ex["executed"], ex["reasons"]
    assert ex["max_base_deviation_m"] < 0.03 and ex["final_base_error_m"] < 0.02
    pytest.importorskip("mujoco", reason="mujoco not installed")
    mj, _ = execute_plan_file(path, figures=False, simulator="mujoco")
    assert mj["executed"], mj["reasons"]


@pytest.mark.slow
def test_with_the_static_feed_forward_the_step_up_falls(step_up):
    from toolbox.check.statics import contact_torques
    from toolbox.io.motion_block import read_motion
    from toolbox.io.plan_json import read_plan_json
    from toolbox.sim.execute import ExecuteSettings, execute_motion

    scenario, path = step_up
    plan = read_plan_json(path)
    robot = scenario.robot
    m = copy.copy(read_motion(plan, robot))
    m.tau_ff = np.array([contact_torques(robot, m.q[k], [(f, m.vectors[k, i]) for i, (_, f) in enumerate(m.points)])[6:]
                         for k in range(len(m.t))])
    # the joint loop alone (what the feed-forward buys before any balance feedback)
    ex = execute_motion(plan, robot, ExecuteSettings(stabiliser=False), motion=m)
    assert not ex["executed"] and ex["max_base_deviation_m"] > 0.05


@pytest.mark.slow
def test_the_stabiliser_keeps_the_step_up_upright_with_more_mass(step_up):
    """10 % more mass than planned: without balance feedback the robot falls in single support; with
    the centre-of-mass feedback through the stance sole (toolbox.sim.stabiliser) it executes."""
    from toolbox.io.plan_json import read_plan_json
    from toolbox.sim.execute import ExecuteSettings, execute_motion

    scenario, path = step_up
    plan = read_plan_json(path)
    without = execute_motion(plan, scenario.robot, ExecuteSettings(mass_scale=1.1, stabiliser=False))
    with_it = execute_motion(plan, scenario.robot, ExecuteSettings(mass_scale=1.1))  # on by default
    assert not without["executed"] and without["fallen"]
    assert with_it["executed"], with_it["reasons"]
    assert with_it["settings"]["stabiliser"] is True


def _right_foot_first(text: str, height: float) -> str:
    """scenarios/step_up.yaml with the right foot stepping first onto a box of ``height`` [m]."""
    h = f"{height:g}"
    text = text.replace("height: 0.12", f"height: {h}").replace("0.12]", f"{h}]")
    left, right = "{site: l_foot, surface: table, reference: [0.25, 0.08, %s]}" % h, \
                  "{site: r_foot, surface: table, reference: [0.25, -0.08, %s]}" % h
    stages = (f"  - name: right_up\n    contacts:\n      - {right}\n"
              "      - {site: l_foot, surface: floor, reference: null}\n"
              "  - name: both_up\n    contacts:\n      - {site: r_foot, surface: table, reference: null}\n"
              f"      - {left}\n")
    head, rest = text.split("  - name: left_up\n", 1)
    return head + stages + rest[rest.index("outputs:"):]


@pytest.mark.slow
def test_the_right_foot_first_onto_a_higher_box_plans_and_executes_with_the_defaults(tmp_path):
    """Not the scenario the step-up was tuned on: the right foot first, the box 0.15 m (the issue's
    range is 0.10-0.15 m either foot first), every setting the default. Measured: the motion plans
    in 19 s and executes, worst base deviation 7.1 mm, final 5.1 mm; the inertial check's least
    factor is 1.94, in place:r_foot."""
    from conftest import scenario_copy
    from toolbox.app.report import check_plan_file

    path = scenario_copy(tmp_path, "step_up")
    path.write_text(_right_foot_first(path.read_text(), 0.15))
    scenario, plan, paths = plan_quietly(path, tmp_path / "out")
    assert [s.name for s in scenario.stages] == ["stand", "right_up", "both_up"]
    assert scenario.environment.boxes[0].size[2] == pytest.approx(0.15)
    assert plan.success and plan.motion_plan["success"], plan.failure
    check, _ = check_plan_file(paths["plan.json"])
    assert check["passed"], check["dynamics"]
    assert min(s["min_inertial_factor"] for s in check["dynamics"]["segments"]) >= 1.0
    ex = check["execution"]
    assert ex["executed"], ex["reasons"]
    assert ex["max_base_deviation_m"] < 0.03 and ex["final_base_error_m"] < 0.02


@pytest.mark.slow
def test_with_edge_rows_the_step_up_swings_low_keeps_the_box_clear_and_executes(tmp_path):
    """planner.edge_rows on: the coarse problem keeps the corner rows only and the fine solves add
    the edge rows from its path. With edge rows in the coarse problem too, the left foot's swing
    kicked up to 0.97 m (78 knots) and the execution fell; measured here independently (Pinocchio
    frames, the exact box overlap, PyBullet)."""
    import pinocchio as pin

    from toolbox.app.report import execute_plan_file
    from toolbox.check.statics import box_overlap, environment_from_plan, motion_knot_postures
    from toolbox.io.plan_json import read_plan_json
    from toolbox.kinematics.floating_base import posture_q

    scenario, plan, paths = plan_quietly(REPO / "scenarios" / "step_up.yaml", tmp_path, {"planner.edge_rows": True})
    assert plan.success and plan.motion_plan["success"], plan.failure
    data, robot = read_plan_json(paths["plan.json"]), scenario.robot
    env = environment_from_plan(data)
    frame = robot.model.getFrameId(robot.contact_sites["l_foot"].frame)
    pd = robot.model.createData()
    heights, overlaps = [], []
    for post in motion_knot_postures(data, robot):
        pin.framesForwardKinematics(robot.model, pd, posture_q(robot.model, post))
        overlaps.append(box_overlap(robot, pd, env, post["contacts"])[0])
        if post["name"].startswith("stand->left_up/swing:l_foot@"):
            heights.append(pd.oMf[frame].translation[2])
    assert heights and max(heights) < 0.12 + 0.15, max(heights)  # the box's top + 15 cm
    assert max(overlaps) <= 1e-3, max(overlaps)
    ex, _ = execute_plan_file(paths["plan.json"], figures=False)
    assert ex["executed"], ex["reasons"]
