"""Motion block (toolbox.io.motion_block) and its execution in PyBullet (toolbox.sim.execute)."""
from __future__ import annotations

import copy
import dataclasses
import json

import numpy as np
import pytest

from toolbox.errors import ToolboxError
from toolbox.io.motion_block import motion_block, read_motion, validate_motion
from toolbox.io.plan_json import read_plan_json
from toolbox.kinematics.floating_base import posture_q
from toolbox.sim.execute import ExecuteSettings, execute_motion

SHORT = ExecuteSettings(hold_s=0.5)


def stance_motion(plan: dict, robot, name: str = "stage0", seconds: float = 1.0, rate_hz: float = 100.0,
                  contacts=None, base_offset=None) -> dict:
    """A motion that holds one posture of the plan: constant samples, its planned forces.
    ``contacts``: the sites of the (one) segment (default: the posture's); ``base_offset``: added
    to the base position of the samples, growing linearly from 0 at t = 0 to the value at the end."""
    post = next(p for p in plan["postures"] if p["name"] == name)
    q = posture_q(robot.model, post)
    n = int(round(seconds * rate_hz)) + 1
    t = np.arange(n) / rate_hz
    qs = np.tile(q, (n, 1))
    if base_offset is not None:
        qs[:, :3] += np.outer(t / t[-1], base_offset)
    forces, normals = {}, {}
    for c in post["contacts"]:
        frames = robot.contact_site(c["site"]).force_frames
        by_frame = {p["frame"]: p["force"] for p in c["points"]}
        forces[c["site"]] = np.tile(np.array([by_frame[f] for f in frames]), (n, 1, 1))
        normals[c["site"]] = c["normal"]
    sites = [c["site"] for c in post["contacts"]] if contacts is None else contacts
    seg = {"name": f"hold {name}", "kind": "hold", "from": name, "to": name, "t0": 0.0, "t1": float(t[-1]),
           "contacts": sites, "moving": None}
    return motion_block(robot, t, qs, [seg], forces, normals=normals, rate_hz=rate_hz)


@pytest.fixture(scope="module")
def plan(default_plan):
    scenario, _, paths, out = default_plan
    return read_plan_json(paths["plan.json"])


@pytest.fixture(scope="module")
def stance(plan, robot):
    return dict(plan, motion=stance_motion(plan, robot))


# ------------------------------------------------------------------ the block


def test_tau_ff_is_gravity_minus_contact_jacobians(stance, robot):
    """motion_block's tau_ff against an independent Pinocchio computation: RNEA at rest minus
    J^T f with Jacobians computed frame by frame; and the planned forces balance the base."""
    import pinocchio as pin

    m = read_motion(stance, robot)
    model, data = robot.model, robot.model.createData()
    q = m.q[0]
    tau = pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv)).copy()
    for (site, frame), f in zip(m.points, m.vectors[0]):
        J = pin.computeFrameJacobian(model, data, q, robot.frame_id(frame), pin.LOCAL_WORLD_ALIGNED)[:3]
        tau -= J.T @ f
    assert np.allclose(m.tau_ff[0], tau[6:], atol=1e-9)
    assert np.linalg.norm(tau[:6]) < 1e-3 * robot.total_mass * 9.81  # statically balanced posture
    weight = robot.total_mass * 9.81
    assert m.normal[0].sum() == pytest.approx(weight, rel=1e-3)


def test_motion_block_fields(stance, robot):
    m = stance["motion"]
    assert set(m) == {"rate_hz", "joint_names", "t", "base_position", "base_quaternion", "joints", "tau_ff",
                      "segments", "controller", "forces", "feed_forward"}
    assert m["feed_forward"]["model"] == "inverse_dynamics" and m["feed_forward"]["max_force_correction_N"] < 1e-6
    assert [e["segment"] for e in m["controller"]["schedule"]] == [s["name"] for s in m["segments"]]
    assert m["joint_names"] == robot.joint_names and m["rate_hz"] >= 50
    assert set(m["segments"][0]) == {"name", "kind", "from", "to", "t0", "t1", "contacts", "moving"}
    assert set(m["forces"]) == {"sites", "normal", "points", "vectors"}
    assert np.asarray(m["forces"]["normal"]).shape == (len(m["t"]), len(m["forces"]["sites"]))
    json.dumps(m)  # plain JSON
    validate_motion(stance, "plan.json", robot)


def _broken(stance, edit):
    bad = copy.deepcopy(stance)
    edit(bad["motion"])
    return bad


@pytest.mark.parametrize("edit, message", [
    (lambda m: m.pop("tau_ff"), "motion.tau_ff: missing"),
    (lambda m: m["joints"].pop(), "motion.joints: 100 samples, but t has 101"),
    (lambda m: m["base_position"].append([0, 0, 0]), "motion.base_position: 102 samples, but t has 101"),
    (lambda m: m["t"].__setitem__(5, m["t"][4]), "motion.t: not strictly increasing at sample 5"),
    (lambda m: m.__setitem__("t", [x + 0.1 for x in m["t"]]), "motion.t: t[0] must be 0, got 0.1"),
    (lambda m: m.__setitem__("tau_ff", [row[:-1] for row in m["tau_ff"]]),
     "motion.tau_ff: expected 29 columns per sample"),
    (lambda m: m.__setitem__("base_quaternion", [row[:3] for row in m["base_quaternion"]]),
     "motion.base_quaternion: expected 4 columns per sample"),
    (lambda m: m.__setitem__("rate_hz", 20), "motion.rate_hz: expected >= 50 Hz, got 20"),
    (lambda m: m["joint_names"].__setitem__(0, "LHipSagg"), "motion.joint_names: unknown joint 'LHipSagg'"),
    (lambda m: m["segments"][0].__setitem__("contacts", ["l_foot", "tail"]), "unknown contact site 'tail'"),
    (lambda m: m["segments"][0].pop("moving"), "motion.segments[0].moving: missing"),
    (lambda m: m["controller"].__setitem__("kp", {"LHipSag": 1.0}), "motion.controller.kp: no gain for joint"),
    (lambda m: m["forces"]["normal"].pop(), "motion.forces.normal: 100 samples, but t has 101"),
    (lambda m: m["controller"]["schedule"].append(m["controller"]["schedule"][0]),
     "motion.controller.schedule: expected a list with one entry per segment (1), got 2"),
    (lambda m: m["controller"]["schedule"][0].__setitem__("segment", "other"),
     "motion.controller.schedule[0]: expected the gains of segment 'hold stage0'"),
    (lambda m: m["controller"]["schedule"][0]["kd"].pop("RWrj2"),
     "motion.controller.schedule[0].kd: no gain for joint 'RWrj2'"),
])
def test_bad_motion_blocks_name_the_field(stance, robot, edit, message):
    with pytest.raises(ToolboxError) as exc:
        validate_motion(_broken(stance, edit), "DIR/plan.json", robot)
    text = str(exc.value)
    assert message in text and text.startswith("DIR/plan.json: motion") and "\n" not in text


def test_missing_motion_block(plan, robot):
    with pytest.raises(ToolboxError, match=r"^x/plan.json: motion: missing"):
        validate_motion({k: v for k, v in plan.items() if k != "motion"}, "x/plan.json", robot)
    with pytest.raises(ToolboxError, match="motion: missing"):
        execute_motion({k: v for k, v in plan.items() if k != "motion"}, robot)


def test_joint_columns_may_come_in_any_order(stance, robot):
    m = copy.deepcopy(stance)
    mo = m["motion"]
    perm = list(reversed(range(len(mo["joint_names"]))))
    mo["joint_names"] = [mo["joint_names"][i] for i in perm]
    mo["joints"] = [[row[i] for i in perm] for row in mo["joints"]]
    mo["tau_ff"] = [[row[i] for i in perm] for row in mo["tau_ff"]]
    a, b = read_motion(stance, robot), read_motion(m, robot)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau_ff, b.tau_ff)


# ------------------------------------------------------------------ execution


@pytest.fixture(scope="module")
def held(stance, robot):
    return execute_motion(stance, robot, SHORT)


def test_a_held_stance_executes(held, robot):
    ex = held
    assert ex["executed"], ex["reasons"]
    assert ex["max_base_deviation_m"] < 0.005 and ex["final_base_error_m"] < 0.005
    assert ex["final_contacts_touching"] == {"l_foot": True, "r_foot": True}
    assert [s["kind"] for s in ex["segments"]] == ["hold", "hold"]  # the segment, then the final hold
    seg = ex["segments"][0]
    assert seg["lost_contacts"] == [] and seg["unplanned_contacts"] == [] and seg["max_torque_ratio"] < 1.0
    # physics: the feet carry the weight (independent of the plan), each about its planned share
    weight = robot.total_mass * 9.81
    real = [c["realised_normal_N"] for c in seg["contacts"].values()]
    assert sum(real) == pytest.approx(weight, rel=0.02)
    for c in seg["contacts"].values():
        assert c["realised_normal_N"] == pytest.approx(c["planned_normal_N"], rel=0.10)
        assert c["touching_fraction"] > 0.99
    assert ex["simulated_s"] == pytest.approx(1.5, abs=2e-3)
    assert len(ex["trace"]["t"]) == pytest.approx(1.5 * 50, abs=2)


def test_without_feed_forward_and_low_gains_it_is_not_executed(stance, robot):
    bad = copy.deepcopy(stance)
    bad["motion"]["tau_ff"] = np.zeros_like(np.asarray(bad["motion"]["tau_ff"])).tolist()
    bad["motion"]["controller"] = {"kp": 5.0, "kd": 0.5}
    ex = execute_motion(bad, robot, SHORT)
    assert not ex["executed"] and ex["fallen"]  # the knees give way: COMAN collapses
    assert ex["max_base_deviation_m"] > 0.05 and ex["simulated_s"] < 1.5  # the run stops at the fall
    assert ex["reasons"][0].startswith("fell at t = ")


def test_a_base_the_robot_cannot_follow_is_not_executed(plan, robot):
    """The planned base slides 10 cm forward while the feet and joints stay: the robot stays up,
    the deviation and final-error verdicts fail (the joint loop alone: the stabiliser would lean
    the robot 2 cm towards that base's centre of mass, which it cannot reach either)."""
    far = dict(plan, motion=stance_motion(plan, robot, base_offset=[0.10, 0.0, 0.0]))
    ex = execute_motion(far, robot, dataclasses.replace(SHORT, stabiliser=False))
    assert not ex["executed"] and not ex["fallen"]
    assert ex["max_base_deviation_m"] > 0.05 and ex["final_base_error_m"] > 0.09
    assert any("final base error" in r for r in ex["reasons"])


def test_final_contacts_must_touch(plan, robot):
    """A last segment that claims the left hand on the table while standing: not executed, and
    the reported lost contact is the hand."""
    claim = dict(plan, motion=stance_motion(plan, robot, contacts=["l_foot", "r_foot", "l_hand"]))
    ex = execute_motion(claim, robot, SHORT)
    assert ex["max_base_deviation_m"] < 0.005
    assert not ex["executed"] and ex["final_contacts_touching"]["l_hand"] is False
    assert ex["segments"][0]["lost_contacts"] == ["l_hand"]
    assert any("l_hand" in r for r in ex["reasons"])


def test_saturation_is_demanded_before_clipping(stance, robot):
    """A plan with a 1 N m limit on RHipSag (about 6 N m needed): the ratio exceeds 1."""
    low = dict(stance, torque_limits={"RHipSag": 1.0})
    ex = execute_motion(low, robot, ExecuteSettings(hold_s=0.2))
    seg = ex["segments"][0]
    assert seg["max_torque_ratio"] > 5.0 and "RHipSag" in seg["saturated_joints"] and seg["saturated_fraction"] > 0.9


def test_time_step_above_1ms_is_refused(stance, robot):
    with pytest.raises(ToolboxError, match="time_step"):
        execute_motion(stance, robot, ExecuteSettings(time_step=0.002))


def test_cli_execute(stance, robot, tmp_path, capsys, default_plan):
    from toolbox.cli import main

    _, _, paths, _ = default_plan
    base = json.loads(paths["plan.json"].read_text())
    (tmp_path / "plan.json").write_text(json.dumps(base))
    assert main(["execute", str(tmp_path / "plan.json")]) == 2
    assert "plan.json: motion: missing" in capsys.readouterr().err
    good = dict(base, motion=stance["motion"])
    # the plan moved to tmp_path: the files it names (relative to its old folder) made absolute
    good["robot"] = dict(base["robot"], **{k: str((paths["plan.json"].parent / base["robot"][k]).resolve())
                                           for k in ("urdf", "config") if k in base["robot"]})
    (tmp_path / "plan.json").write_text(json.dumps(good))
    (tmp_path / "check.json").write_text(json.dumps({"postures": [], "passed": True}))
    assert main(["execute", str(tmp_path / "plan.json")]) == 0
    out = capsys.readouterr().out
    assert "execution: EXECUTED" in out
    check = json.loads((tmp_path / "check.json").read_text())
    assert check["execution"]["executed"] is True and "postures" in check  # other blocks kept
    assert (tmp_path / "figures" / "contact_schedule.png").stat().st_size > 10_000
    from toolbox.app.report import make_figures

    assert "contact_schedule" in {p.stem for p in make_figures(tmp_path, robot, ("png",))}  # climb plot redraws it
    bad = copy.deepcopy(good)
    bad["motion"]["tau_ff"] = np.zeros_like(np.asarray(bad["motion"]["tau_ff"])).tolist()
    bad["motion"]["controller"] = {"kp": 5.0, "kd": 0.5}
    (tmp_path / "plan.json").write_text(json.dumps(bad))
    assert main(["execute", str(tmp_path / "plan.json"), "--no-figures"]) == 1
    assert "NOT executed" in capsys.readouterr().out


def _first_samples(plan: dict, n: int) -> dict:
    """A copy of the plan whose motion is its first ``n`` samples (one segment)."""
    short = copy.deepcopy(plan)
    m = short["motion"]
    for key in ("t", "base_position", "base_quaternion", "joints", "tau_ff"):
        m[key] = m[key][:n]
    m["forces"]["normal"], m["forces"]["vectors"] = m["forces"]["normal"][:n], m["forces"]["vectors"][:n]
    m["segments"][0]["t1"] = m["t"][-1]
    return short


def test_video(stance, robot, tmp_path):
    import imageio.v2 as imageio

    from toolbox.sim.video import record_execution

    short = _first_samples(stance, 41)
    ex, path = record_execution(short, robot, tmp_path / "climb.mp4", ExecuteSettings(hold_s=0.2), fps=25,
                                width=320, height=180)
    frames = list(imageio.get_reader(str(path)).iter_data())  # len() of an ffmpeg reader is inf
    assert len(frames) == ex["video"]["frames"] == 16  # 0.6 s of simulated time at 25 fps, real time
    img = frames[-1].astype(int)
    assert img.shape == (176, 320, 3)  # rounded down to H.264 macro blocks
    table = (img[:, :, 0] > img[:, :, 2] + 40)  # the brown table
    robot_px = (img[:, :, 2] > img[:, :, 0] + 60)  # the blue robot
    assert table.sum() > 200 and robot_px.sum() > 200


def test_video_rendered_beside_the_execution_matches_one_rendered_in_it(stance, robot, tmp_path):
    """The renderer process places the robot at the configuration the execution sends; its film is
    the one the executing process would render itself (same frames, same pictures up to the
    configuration's round trip through PyBullet's base frame), and the execution is the same."""
    import imageio.v2 as imageio

    from toolbox.sim.video import record_execution

    short = _first_samples(stance, 21)
    films = {}
    for parallel in (True, False):
        ex, path = record_execution(short, robot, tmp_path / f"{parallel}.mp4", ExecuteSettings(hold_s=0.1), fps=25,
                                    width=160, height=96, parallel=parallel)
        films[parallel] = (ex, [f.astype(int) for f in imageio.get_reader(str(path)).iter_data()])
    (ex_p, frames_p), (ex_s, frames_s) = films[True], films[False]
    assert ex_p["video"]["frames"] == ex_s["video"]["frames"] == len(frames_p) == len(frames_s) == 8
    assert ex_p["max_base_deviation_m"] == ex_s["max_base_deviation_m"]
    for a, b in zip(frames_p, frames_s):
        assert np.abs(a - b).mean() < 1.0  # grey levels of 255, the codec's rounding included
        assert (np.abs(a - b).max(axis=2) > 40).mean() < 0.002  # no robot or table pixel moved


def test_a_renderer_that_fails_is_reported_after_the_execution(stance, robot, tmp_path, monkeypatch):
    """An error in the renderer process does not hang or kill the execution: the renderer drops
    the remaining frames and the parent raises its error by name."""
    import toolbox.sim.video as video
    from toolbox.errors import ToolboxError

    def broken(self, world, t):
        raise ValueError("no picture")

    monkeypatch.setattr(video._Film, "add", broken)  # before the fork: the child has it too
    with pytest.raises(ToolboxError, match="filming the execution: ValueError: no picture"):
        video.record_execution(_first_samples(stance, 11), robot, tmp_path / "x.mp4", ExecuteSettings(hold_s=0.1),
                               width=160, height=96, parallel=True)


def test_plan_mcap_carries_the_motion(stance, robot, tmp_path):
    """After the posture slideshow (1 s per posture), /tf at every motion sample in real time and the
    planned forces as arrows whose lengths are 2 mm per N."""
    from toolbox.io.mcap_json import iter_json_messages
    from toolbox.io.plan_json import write_plan_mcap

    path = write_plan_mcap(stance, robot, tmp_path)
    n_links = len(robot.urdf.robot.links)
    n_post, n = len(stance["postures"]), len(stance["motion"]["t"])
    tf = list(iter_json_messages(path, ["/tf"]))
    assert len(tf) == (n_post + n) * n_links
    forces = list(iter_json_messages(path, ["/motion/forces"]))
    assert len(forces) == n
    times = [m["entities"][0]["timestamp"] for _, _, m in forces]
    assert times[0] == {"sec": n_post, "nsec": 0} and times[-1]["sec"] == n_post + 1  # 1 s of motion
    arrows = forces[0][2]["entities"][0]["arrows"]
    total = sum(a["shaft_length"] for a in arrows) / 0.002  # [N], all forces vertical-ish
    assert total == pytest.approx(robot.total_mass * 9.81, rel=0.02)
    segs = list(iter_json_messages(path, ["/motion/segment"]))
    assert len(segs) == n and segs[0][2]["name"] == "hold stage0"


def test_moving_references_are_tracked(plan, robot):
    """The naive interpolation of the first two postures (both on two feet): the references move
    (joints and base), the robot follows within 1 cm; it is executed."""
    from toolbox.sim.replay import interpolated_motion

    two = dict(plan, postures=plan["postures"][:2])
    two["motion"] = interpolated_motion(two, robot, seconds_per_transition=1.0)
    m = read_motion(two, robot)
    assert np.max(np.abs(np.diff(m.q[:, 7:], axis=0))) > 0  # not a constant motion
    ex = execute_motion(two, robot, SHORT)
    assert ex["executed"], ex["reasons"]
    assert ex["max_base_deviation_m"] < 0.01
    assert ex["segments"][0]["name"] == f"{plan['postures'][0]['name']}->{plan['postures'][1]['name']}"


def test_check_plan_executes_a_motion_block(stance, robot):
    from toolbox.sim.pybullet_check import CheckSettings, check_plan

    one = dict(stance, postures=stance["postures"][:1])
    result = check_plan(one, robot, CheckSettings(duration_s=0.5))
    assert result["execution"]["executed"] is True and "replay" not in result  # the naive replay is opt-in
    assert result["settings"]["controller"] == "motion.controller"  # the hold uses the motion's gains
    assert "execution" not in check_plan({**one, "motion": None}, robot, CheckSettings(duration_s=0.2, replay=False))


def test_the_naive_replay_runs_when_asked(plan, tmp_path):
    """climb check leaves the naive replay out unless --replay asks for it (reported, not judged)."""
    from toolbox.cli import main

    two = dict(plan, postures=plan["postures"][:2], motion=None)
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(two))
    assert main(["check", str(path)]) == 0
    assert "replay" not in json.loads((tmp_path / "check.json").read_text())
    assert main(["check", str(path), "--replay"]) == 0
    replay = json.loads((tmp_path / "check.json").read_text())["replay"]
    assert replay["judged"] is False and replay["stayed_up"] is True


def test_fall_test_is_relative_to_the_planned_tilt(rng):
    """The execution's fall test compares the base's z-axis with the planned one: a base pitched
    past the horizontal as planned (the waist bent over the table) has not fallen; the same tilt
    against an upright plan has. The z-axis against Pinocchio's rotation matrix."""
    import pinocchio as pin

    from toolbox.sim.execute import _z_axis

    for _ in range(5):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        R = pin.Quaternion(q[3], q[0], q[1], q[2]).toRotationMatrix()
        np.testing.assert_allclose(_z_axis(q), R[:, 2], atol=1e-12)
    pitch = np.deg2rad(100.0)
    bent = np.array([0.0, np.sin(pitch / 2), 0.0, np.cos(pitch / 2)])
    upright = np.array([0.0, 0.0, 0.0, 1.0])
    assert _z_axis(bent)[2] < 0  # the old rule (z-axis pointing down) called this a fall
    assert _z_axis(bent) @ _z_axis(bent) > 0 and _z_axis(bent) @ _z_axis(upright) < 0


@pytest.mark.parametrize("change, key", [({"stabiliser": "yes"}, "execution.stabiliser:"),
                                         ({"stabiliser_kp": -1.0}, "execution.stabiliser_kp:"),
                                         ({"stabiliser_kd": "x"}, "execution.stabiliser_kd:")])
def test_stabiliser_settings_are_checked(change, key):
    with pytest.raises(ToolboxError) as exc:
        ExecuteSettings(**change)
    assert str(exc.value).startswith(key)


def test_the_scenario_key_turns_the_stabiliser_off(tmp_path):
    """execution.stabiliser (default true) reaches every execution of climb run; a non-boolean is a
    named error."""
    from conftest import scenario_copy
    from toolbox.app.pipeline import execution_settings
    from toolbox.app.scenario import ScenarioError, load_scenario

    assert ExecuteSettings().stabiliser is True
    assert execution_settings(load_scenario(scenario_copy(tmp_path, "shift_weight"))).stabiliser is True
    off = load_scenario(scenario_copy(tmp_path, "shift_weight", "\nexecution: {stabiliser: false}\n"))
    assert execution_settings(off).stabiliser is False
    with pytest.raises(ScenarioError, match=r"execution.stabiliser: expected bool, got str 'sometimes'"):
        load_scenario(scenario_copy(tmp_path, "shift_weight", "\nexecution: {stabiliser: sometimes}\n"))


def test_the_stabilisers_gain_rate_and_latency_are_scenario_settings(tmp_path):
    """execution.stabiliser_force_gain / _rate_hz / _latency_s reach the execution; a value the
    execution cannot run is a named error at load, before anything is planned."""
    from conftest import scenario_copy
    from toolbox.app.pipeline import execution_settings
    from toolbox.app.scenario import ScenarioError, load_scenario

    s = execution_settings(load_scenario(scenario_copy(
        tmp_path, "shift_weight", "\nexecution: {stabiliser_force_gain: 0.2, stabiliser_rate_hz: 250, "
                                  "stabiliser_latency_s: 0.002}\n")))
    assert (s.stabiliser_force_gain, s.stabiliser_rate_hz, s.stabiliser_latency_s) == (0.2, 250.0, 0.002)
    for extra, message in (("stabiliser_rate_hz: 5000", r"execution.stabiliser_rate_hz: expected 0 < rate <= "),
                           ("stabiliser_latency_s: 0.0015", r"execution.stabiliser_latency_s: expected a whole number"),
                           ("stabiliser_force_gain: -1", r"execution.stabiliser_force_gain: expected a number >= 0")):
        with pytest.raises(ScenarioError, match=message):
            load_scenario(scenario_copy(tmp_path, "shift_weight", f"\nexecution: {{{extra}}}\n"))


def test_a_slower_and_later_stabiliser_is_what_the_execution_runs(shift_weight_plan):
    """The stabiliser's own rate and latency: at 1 kHz and the joint loop's latency it is the default
    execution, step for step; at 100 Hz, 20 ms late, the same motion runs differently (and, this
    slow motion, still executes)."""
    from toolbox.model.robot import plan_with_robot

    plan, robot = plan_with_robot(shift_weight_plan)
    nominal = execute_motion(plan, robot, ExecuteSettings())
    same = execute_motion(plan, robot, ExecuteSettings(stabiliser_rate_hz=1000.0, stabiliser_latency_s=0.0))
    slow = execute_motion(plan, robot, ExecuteSettings(stabiliser_rate_hz=100.0, stabiliser_latency_s=0.02))
    assert same["trace"]["base_position"] == nominal["trace"]["base_position"]
    assert slow["trace"]["base_position"] != nominal["trace"]["base_position"]
    assert slow["executed"], slow["reasons"]


def test_a_schedules_rolling_sole_must_be_a_contact_of_its_segment(shift_weight_plan):
    """controller.schedule[].rolling (the soles the gains design as rolling points, which the wrench
    feedback then tracks in their normal force only) names contacts of its own segment."""
    from toolbox.model.robot import plan_with_robot

    plan, robot = plan_with_robot(shift_weight_plan)
    assert read_motion(plan, robot).rolling is not None
    bad = copy.deepcopy(plan)
    bad["motion"]["controller"]["schedule"][0]["rolling"] = ["l_hand"]
    with pytest.raises(ToolboxError, match=r"schedule\[0\]\.rolling: expected a list of segment .*got \['l_hand'\]"):
        read_motion(bad, robot)


def test_executed_through_names_the_last_stance_tracked():
    """The last stance whose incoming segments all stayed within the deviation limit: not a stance
    entered only part-way (stage2->stage3 has three segments, the third deviates), None when the
    first deviates, the last stance when everything tracks."""
    from toolbox.sim.execute import executed_through

    def seg(name, dev, reached=True):
        return {"name": name, "kind": "swing", "reached": reached, "max_base_deviation_m": dev}
    segs = [seg("stage0->stage1/swing:r_foot", 0.01), seg("stage0->stage1/place:r_foot", 0.01),
            seg("stage1->stage2/swing:l_hand", 0.02), seg("stage2->stage3/shift", 0.01),
            seg("stage2->stage3/swing:l_foot", 0.03), seg("stage2->stage3/place:l_foot", 0.2),
            seg("stage3->stage4/shift", 0.3, reached=False)]
    assert executed_through(segs, 0.05) == "stage2"
    assert executed_through(segs, 0.5) == "stage3"  # the unreached segment stops it after stage3
    assert executed_through(segs[:1] + segs[1:2], 0.05) == "stage1"
    assert executed_through([seg("stage0->stage1/swing:r_foot", 0.1)] + segs[1:], 0.05) is None
    assert executed_through(segs + [{"name": "final hold", "kind": "hold", "reached": True,
                                     "max_base_deviation_m": 0.9}], 0.5) == "stage3"


def test_the_execution_report_says_how_far_a_failed_climb_tracked():
    from toolbox.app.report import format_execution

    seg = {"name": "stage0->stage1/swing:r_foot", "kind": "swing", "reached": True, "max_base_deviation_m": 0.2,
           "max_torque_ratio": 0.9, "saturated_fraction": 0.0, "lost_contacts": [], "unplanned_contacts": []}
    ex = {"segments": [seg], "executed": False, "reasons": ["base deviation 0.200 m > 0.05 m"],
          "max_base_deviation_m": 0.2, "final_base_error_m": 0.1, "executed_through": "stage3"}
    assert format_execution(ex).splitlines()[-1].endswith("; tracked the plan through stage3")
    assert format_execution({**ex, "executed_through": None}).endswith("tracked the plan through none of its stances")
    assert "tracked" not in format_execution({**ex, "executed": True, "reasons": []})


def test_a_hand_held_on_a_grasp_box_is_closed_around_it(plan, robot):
    """A stance with both palms on the table, the table marked grasp: PyBullet closes each hand for
    the whole hold (execution.grasps) and the stance still executes; MuJoCo, which has no grasp
    model, refuses before it runs, naming the hands."""
    post = next(p for p in plan["postures"] if p["kind"] == "stance"
                and {"l_hand", "r_hand"} <= {c["site"] for c in p["contacts"] if c["surface"] == "table"})
    env = dict(plan["environment"], boxes=[dict(b, grasp=True) for b in plan["environment"]["boxes"]])
    grasped = dict(plan, environment=env, motion=stance_motion(plan, robot, post["name"]))
    ex = execute_motion(grasped, robot, SHORT)
    assert ex["executed"], ex["reasons"]
    assert sorted((g["site"], g["box"], g["from_s"], g["to_s"]) for g in ex["grasps"]) == [
        ("l_hand", "table", 0.0, None), ("r_hand", "table", 0.0, None)]
    assert all(0.0 < g["max_force_N"] <= 3 ** 0.5 * g["grip_force_N"] + 1e-6 for g in ex["grasps"])
    with pytest.raises(ToolboxError, match=r"mujoco execution has no grasp model.*l_hand on table"):
        execute_motion(grasped, robot, dataclasses.replace(SHORT, simulator="mujoco"))
