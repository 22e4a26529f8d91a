"""PyBullet verification of the default plan, the figures, and the CLI over an output folder."""
from __future__ import annotations

import json

import pytest

from toolbox.errors import ToolboxError
from toolbox.app.report import check_plan_file, make_figures
from toolbox.sim.pybullet_check import CheckSettings, check_plan


@pytest.fixture(scope="module")
def checked(default_plan):
    scenario, plan, paths, out = default_plan
    result, path = check_plan_file(paths["plan.json"], CheckSettings(replay=True))
    return scenario, plan, paths, out, result, path


def test_the_honest_hold_judges_every_rule(checked):
    """Each posture's verdict is exactly its rules; the demanded torque ratio is at least the
    planned one computed independently with Pinocchio (the hold starts at rest at the posture with
    tau = tau_ff); loaded contacts are compared with their planned normal force."""
    from toolbox.check.statics import check_posture, environment_from_plan

    scenario, plan, paths, out, result, path = checked
    from toolbox.io.plan_json import read_plan_json

    data = read_plan_json(paths["plan.json"])
    env = environment_from_plan(data)
    weight = scenario.robot.total_mass * 9.81
    assert len(result["postures"]) == len(plan.postures)
    for r, post in zip(result["postures"], data["postures"]):
        statics = check_posture(scenario.robot, env, post)
        assert r["planned_max_torque_ratio"] == pytest.approx(statics["max_torque_ratio"], rel=1e-6)
        assert r["max_torque_ratio"] >= statics["max_torque_ratio"] - 1e-9
        assert bool(r["saturated_joints"]) == (r["max_torque_ratio"] > 1.0)
        for c in r["contacts"]:
            assert c["judged"] == (c["planned_normal_N"] >= 0.1 * weight)
            assert c["ok"] == (not c["judged"] or c["realised_normal_N"] >= 0.1 * c["planned_normal_N"])
        rules_ok = (r["base_drift_m"] < 0.02 and r["max_contact_slip_m"] < 0.01 and not r["saturated_joints"]
                    and all(c["ok"] for c in r["contacts"]))
        assert r["passed"] == rules_ok, r
    assert result["passed"] == all(r["passed"] for r in result["postures"])
    stage0 = result["postures"][0]  # two feet: PyBullet's contact forces carry the weight
    assert sum(c["realised_normal_N"] for c in stage0["contacts"]) == pytest.approx(weight, rel=0.02)


def test_a_torque_demanded_beyond_the_limit_fails_the_hold(default_plan):
    """plan.json's torque_limits override the robot's: RHipSag at 1 N m cannot hold stage0."""
    from toolbox.io.plan_json import read_plan_json

    scenario, plan, paths, out = default_plan
    data = read_plan_json(paths["plan.json"])
    data["postures"] = data["postures"][:1]
    data["torque_limits"] = {"RHipSag": 1.0}
    r = check_plan(data, scenario.robot, CheckSettings(duration_s=0.5, replay=False))["postures"][0]
    assert r["max_torque_ratio"] > 5.0 and r["worst_torque_joint"] == "RHipSag"
    assert not r["passed"] and "saturated: RHipSag" in r["reasons"]
    data["torque_limits"] = {"RHipSagg": 1.0}
    with pytest.raises(ToolboxError, match="torque_limits: unknown joint 'RHipSagg'"):
        check_plan(data, scenario.robot, CheckSettings(duration_s=0.5, replay=False))


def test_check_json_fields(checked, robot):
    *_, result, path = checked
    data = json.loads(path.read_text())
    for r in data["postures"]:
        assert {"name", "passed", "reasons", "base_drift_m", "max_contact_slip_m", "missing_contacts",
                "unexpected_contacts", "max_torque_ratio", "saturated_joints", "contacts"} <= set(r)
        for c in r["contacts"]:
            assert {"site", "planned_normal_N", "realised_normal_N", "judged", "ok"} <= set(c)
        # the verdicts follow from the reported numbers (settings in the file), not the other way round
        st = data["settings"]
        weight = robot.total_mass * 9.81
        for c in r["contacts"]:
            assert c["judged"] == (c["planned_normal_N"] >= st["loaded_share"] * weight - 1e-6), (r["name"], c)
            if c["judged"]:
                assert c["ok"] == (c["realised_normal_N"] >= st["min_force_share"] * c["planned_normal_N"]), c
        assert (r["base_drift_m"] >= st["max_base_drift_m"]) == any("base drift" in x for x in r["reasons"])
        assert r["passed"] == (not r["reasons"])
        assert r["max_torque_ratio"] > 0
    assert data["passed"] == all(r["passed"] for r in data["postures"])
    assert {"stayed_up", "last_posture_reached", "final_base_position"} <= set(data["replay"])
    assert data["replay"]["judged"] is False  # the naive replay is reported, not judged
    assert "execution" not in data  # the default plan has no motion block (yet)


def test_check_is_deterministic(default_plan):
    from toolbox.io.plan_json import read_plan_json

    scenario, plan, paths, out = default_plan
    data = read_plan_json(paths["plan.json"])
    data["postures"] = data["postures"][:2]
    settings = CheckSettings(duration_s=1.0, replay=False)
    a = check_plan(data, scenario.robot, settings)
    b = check_plan(data, scenario.robot, settings)
    assert a["postures"] == b["postures"]


def test_holds_in_a_second_process_give_the_same_entries(default_plan):
    """hold_postures splits the postures between this process and a forked child; every entry,
    and the order, is that of holding them one after the other in one world."""
    from toolbox.io.controller import default_gains, gain_arrays
    from toolbox.io.plan_json import read_plan_json
    from toolbox.sim.controller import effective_torque_limits
    from toolbox.sim.pybullet_check import hold_postures

    scenario, plan, paths, out = default_plan
    robot = scenario.robot
    data = read_plan_json(paths["plan.json"])
    data["postures"] = data["postures"][:3]
    limits = effective_torque_limits(robot, data)
    kp, kd = gain_arrays(default_gains(robot), robot.joint_names)
    settings = CheckSettings(duration_s=0.5)
    seen = []
    split = hold_postures(data, robot, kp, kd, limits, settings, progress=lambda r: seen.append(r["name"]), parallel=True)
    alone = hold_postures(data, robot, kp, kd, limits, settings, parallel=False)
    assert split == alone
    assert seen == [p["name"] for p in data["postures"]]


def test_an_error_in_a_forked_child_is_raised_by_name():
    from toolbox.errors import ToolboxError
    from toolbox.sim.forked import Forked

    def fails(x):
        raise ValueError(f"bad {x}")

    assert Forked("doubling", lambda x: 2 * x, 21).result() == 42
    with pytest.raises(ToolboxError, match="holding: ValueError: bad 3"):
        Forked("holding", fails, 3).result()
    with pytest.raises(ToolboxError, match="ended without answering"):
        Forked("dying", __import__("os")._exit, 3).result()


def test_a_bad_posture_fails_the_check(default_plan):
    """An unsupported posture (the stance of stage 1 with the table removed) must not pass."""
    from toolbox.io.plan_json import read_plan_json

    scenario, plan, paths, out = default_plan
    data = read_plan_json(paths["plan.json"])
    data["postures"] = [p for p in data["postures"] if p["name"] == "stage1"]
    data["environment"]["boxes"] = []
    result = check_plan(data, scenario.robot, CheckSettings(duration_s=1.5, replay=False))
    r = result["postures"][0]
    assert not r["passed"] and r["base_drift_m"] > 0.02
    assert "LSoftHand@table" in r["missing_contacts"]
    hands = {c["site"]: c for c in r["contacts"] if c["site"] in ("l_hand", "r_hand")}
    assert all(c["judged"] and not c["ok"] and c["realised_normal_N"] == 0.0 for c in hands.values()), hands
    unloaded = [x for x in r["reasons"] if x.startswith("unloaded: ")]
    assert unloaded and "l_hand" in unloaded[0] and "r_hand" in unloaded[0]


def test_figures(checked):
    scenario, plan, paths, out, result, path = checked
    figs = make_figures(out, scenario.robot, ("png",))
    names = {p.stem for p in figs}
    assert {"snapshots", "com_support", "forces_torques", "tracking"} <= names
    assert all(p.stat().st_size > 10_000 for p in figs)


def test_cli_check_and_plot(checked, capsys):
    from toolbox.cli import main

    scenario, plan, paths, out, result, path = checked
    assert main(["plot", str(out), "--formats", "png"]) == 0
    assert "snapshots.png" in capsys.readouterr().out
    assert main(["check", str(out / "missing.json")]) == 2
    assert "plan file not found" in capsys.readouterr().err


def test_default_gains_do_not_chatter_at_1ms(default_plan):
    """At 1 ms the light arm-yaw joints chatter under kd = 3 N m s/rad (explicit damping with
    kd dt / I > 2); the default gains cap kd by the joint's inertia and hold still."""
    import numpy as np

    from toolbox.io.plan_json import read_plan_json
    from toolbox.io.controller import default_gains, gain_arrays
    from toolbox.sim.controller import effective_torque_limits
    from toolbox.sim.pybullet_check import hold_posture
    from toolbox.sim.world import World

    scenario, plan, paths, out = default_plan
    robot = scenario.robot
    data = read_plan_json(paths["plan.json"])
    post = data["postures"][0]
    settings = CheckSettings(duration_s=1.0)
    limits = effective_torque_limits(robot, data)
    kp, kd = gain_arrays(default_gains(robot), robot.joint_names)
    with World(robot, data["environment"], 1e-3) as world:
        calm = hold_posture(world, robot, post, kp, kd, limits, settings)
        shaky = hold_posture(world, robot, post, np.full_like(kp, 300.0), np.full_like(kd, 3.0), limits, settings)
    assert calm["max_joint_speed_rms"] < 0.05 and calm["passed"]
    assert shaky["max_joint_speed_rms"] > 5.0
    assert shaky["max_joint_speed_rms_joint"] in {"LShYaw", "RShYaw", "LForearmPlate", "RForearmPlate"}


def test_simulated_robot_matches_pinocchio(robot, rng):
    """The pruned URDF PyBullet loads: same mass, CoM and link frames as the Pinocchio model, and
    World.q() reads back the configuration it was given (base link frame, not the inertial one)."""
    import numpy as np
    import pinocchio as pin
    import pybullet as pb

    from toolbox.sim.world import World

    model, data = robot.model, robot.model.createData()
    env = {"floor_z": -5.0, "friction": 0.5, "boxes": []}
    with World(robot, env, 1e-3) as world:
        assert len(world.link_names) < 40  # massless frames pruned
        for _ in range(3):
            q = robot.random_configuration(rng)
            world.set_state(q)
            assert np.allclose(world.q()[:3], q[:3], atol=1e-9) and np.allclose(world.q()[7:], q[7:], atol=1e-9)
            assert abs(abs(np.dot(world.q()[3:7], q[3:7] / np.linalg.norm(q[3:7]))) - 1) < 1e-9
            pin.framesForwardKinematics(model, data, q)
            for name in world.link_names.values():
                assert np.allclose(world.link_position(name), data.oMf[robot.frame_id(name)].translation, atol=1e-6)
            mass, com = 0.0, np.zeros(3)
            for i in world.link_names:
                m = pb.getDynamicsInfo(world.body, i, physicsClientId=world.cid)[0]
                x = (pb.getBasePositionAndOrientation(world.body, physicsClientId=world.cid)[0] if i == -1 else
                     pb.getLinkState(world.body, i, physicsClientId=world.cid)[0])
                mass, com = mass + m, com + m * np.asarray(x)
            assert mass == pytest.approx(robot.total_mass, rel=1e-9)
            assert np.allclose(com / mass, pin.centerOfMass(model, data, q), atol=1e-6)


def test_the_side_view_window_holds_a_robot_high_up(robot):
    """The snapshots' window grows with the climb (a ladder's top stance) and keeps the default
    climb's -0.3..0.9 m when that holds everything."""
    import pinocchio as pin

    from toolbox.plots.plan import _side_window
    from toolbox.scene.environment import Box, Environment

    env = Environment(0.0, 0.5, [Box("table", [0.45, 0.0, 0.11], [0.4, 0.8, 0.22])])
    (x0, x1), (z0, z1) = _side_window(robot, env, [robot.q_home])
    assert (x0, x1, z0) == (-0.3, 0.9, -0.05) and 1.0 <= z1 < 1.1  # standing: the head 0.93 m up, + 0.1
    high = robot.q_home.copy()
    high[:2] += [0.8, 0.0]
    high[2] += 0.7
    (x0, x1), (z0, z1) = _side_window(robot, env, [robot.q_home, high])
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, high)
    top = max(f.translation[2] for f in data.oMf)
    front = max(f.translation[0] for f in data.oMf)
    assert z1 >= top + 0.1 - 1e-9 and x1 >= front + 0.1 - 1e-9 and (x0, z0) == (-0.3, -0.05)
