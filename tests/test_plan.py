"""The planner on the default scenario, checked with Pinocchio numerics (toolbox.check.statics), not
with the NLP's own constraint values; plus solvers, chaining and bad input."""
from __future__ import annotations

import json

import numpy as np
import pytest

from toolbox.scene.contacts import ContactSpec, StageSpec
from toolbox.errors import BackendNotFoundError
from toolbox.plan import PlannerOptions, PlanningError, plan_stages, soft_weights, validate_stages
from toolbox.io.plan_json import read_plan_json
from toolbox.solve.registry import solve_stage
from toolbox.check.statics import check_posture, environment_from_plan

from conftest import REPO

SCENARIO = REPO / "scenarios" / "table_climb.yaml"


@pytest.fixture(scope="module")
def planned(default_plan):
    return default_plan


def test_default_plan_is_complete(planned):
    scenario, plan, paths, out = planned
    assert plan.status == "complete", plan.failure
    stances = [p for p in plan.postures if p.kind == "stance"]
    transitions = [p for p in plan.postures if p.kind == "transition"]
    assert len(stances) == len(scenario.stages) == 7 and len(transitions) == 6
    # graphs are reused: fewer distinct problem structures than solves
    assert len({p.problem.structure for p in plan.postures}) < len(plan.postures)


def test_every_posture_statically_feasible_by_pinocchio(planned):
    from toolbox.check.statics import StaticsTolerance, check_plan_statics

    scenario, plan, paths, out = planned
    data = read_plan_json(paths["plan.json"])
    results = check_plan_statics(data, scenario.robot)
    assert [r["name"] for r in results] == [p["name"] for p in data["postures"]]
    for r in results:
        assert r["passed"], (r["name"], r["failures"])
    # the rule can fail: a posture moved 5 cm up leaves its contacts
    lifted = dict(data["postures"][0])
    lifted["base"] = {**lifted["base"], "position": [*lifted["base"]["position"][:2], lifted["base"]["position"][2] + 0.05]}

    m = check_posture(scenario.robot, environment_from_plan(data), lifted, data["torque_limits"])
    assert StaticsTolerance().failures(m) and "contact_distance_m" in StaticsTolerance().failures(m)[0]
    # a point pulling on its surface with 1 N is no contact force; 3 uN (the NLP's precision) is none
    import copy

    pulled = copy.deepcopy(data["postures"][0])
    pulled["contacts"][0]["points"][0]["force"] = [0.0, 0.0, -1.0]
    assert check_posture(scenario.robot, environment_from_plan(data), pulled)["friction_ratio"] == float("inf")
    pulled["contacts"][0]["points"][0]["force"] = [0.0, 0.0, -3e-6]
    assert check_posture(scenario.robot, environment_from_plan(data), pulled)["friction_ratio"] <= 1.0


def test_plan_json_format(planned):
    scenario, plan, paths, out = planned
    data = json.loads(paths["plan.json"].read_text())
    assert data["format"] == "toolbox.plan/1" and data["status"] == "complete"
    assert (out / data["robot"]["urdf"]).resolve() == scenario.robot.urdf_path
    frames = set(scenario.robot.frame_names)
    assert data["environment"]["boxes"][0]["name"] == "table" and len(data["environment"]["boxes"][0]["size"]) == 3
    for post in data["postures"]:
        assert post["kind"] in ("stance", "transition") and isinstance(post["stage"], int)
        assert set(post["joints"]) == set(scenario.robot.joint_names)
        assert len(post["base"]["quaternion"]) == 4 and abs(np.linalg.norm(post["base"]["quaternion"]) - 1) < 1e-9
        assert post["solver"]["success"] is True and post["solver"]["name"] == "ipopt"
        for c in post["contacts"]:
            assert c["frame"] in frames and len(c["normal"]) == 3
            for p in c["points"]:
                assert p["frame"] in frames and len(p["position"]) == 3 and len(p["force"]) == 3


def test_contacts_held_between_stages(planned):
    scenario, plan, paths, out = planned
    data = read_plan_json(paths["plan.json"])
    posts = data["postures"]
    for a, b in zip(posts, posts[1:]):
        pa = {p["frame"]: np.array(p["position"]) for c in a["contacts"] for p in c["points"]}
        for c in b["contacts"]:
            if any(c["site"] == d["site"] and c["surface"] == d["surface"] for d in a["contacts"]):
                for p in c["points"]:
                    assert np.linalg.norm(np.array(p["position"]) - pa[p["frame"]]) < 1.5e-3, (a["name"], b["name"], p["frame"])
    # a transition stands on the contacts common to the stances around it; after a stance that
    # breaks contacts it is the stance's look-ahead knot: every contact of the stance, the breaking
    # ones without load
    lookahead = 0
    for i, post in enumerate(posts):
        if post["kind"] == "transition":
            before = {c["site"] for c in posts[i - 1]["contacts"]}
            after = {c["site"] for c in posts[i + 1]["contacts"]}
            sites = {c["site"] for c in post["contacts"]}
            if before - after:
                lookahead += 1
                assert post["solver"]["lookahead_of"] == posts[i - 1]["name"] and sites == before
                assert set(post["solver"]["unloaded"]) == before - after
                for c in post["contacts"]:
                    load = sum(p["force"][2] for p in c["points"])
                    assert (load == 0.0) == (c["site"] in before - after), (post["name"], c["site"], load)
            else:
                assert sites == before & after and "lookahead_of" not in post["solver"]
    assert lookahead == 4


def test_plan_mcap(planned):
    from toolbox.io.mcap_json import iter_json_messages

    scenario, plan, paths, out = planned
    postures = list(iter_json_messages(paths["plan.mcap"], ["/plan/posture"]))
    assert [m["name"] for _, _, m in postures] == [p.name for p in plan.postures]
    tf = list(iter_json_messages(paths["plan.mcap"], ["/tf"]))
    assert len(tf) == len(plan.postures) * len(scenario.robot.urdf.robot.links)
    scene = list(iter_json_messages(paths["plan.mcap"], ["/scene"]))
    assert all(m["entities"][0]["spheres"] for _, _, m in scene)


@pytest.fixture(scope="module")
def planner(planned):
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import Planner

    scenario = planned[0]
    return Planner(scenario.robot, SymbolicKinematics(scenario.robot.model), scenario.environment, scenario.options)


def _stage_problem(planned, planner, index):
    """The rebuilt problem of posture ``index`` (from plan.json alone) and the posture."""
    from toolbox.plan import rebuild_stage

    scenario, plan, paths, out = planned
    return rebuild_stage(paths["plan.json"], plan.postures[index].name, planner.builder), plan.postures[index]


def test_lbfgs_reaches_the_exact_hessian_cost(planned, planner):
    rb, post = _stage_problem(planned, planner, 1)  # transition0_1, from its stored start
    exact = solve_stage(rb.built, rb.p, rb.x0, "ipopt")
    lbfgs = solve_stage(rb.built, rb.p, rb.x0, "ipopt-lbfgs")
    assert exact.success and lbfgs.success
    assert abs(lbfgs.cost - exact.cost) <= 1e-4 * abs(exact.cost)


@pytest.mark.slow  # sqpmethod on the default climb's postures
def test_sqpmethod_solves_stage0_at_least_as_well_as_ipopt(planned, planner):
    from toolbox.plan.chain import _start_posture

    scenario, plan, paths, out = planned
    stage = scenario.stages[0]
    q0 = _start_posture(scenario.robot, stage)
    built = planner.builder.get(planner.structure(stage.contacts, set()))
    p = planner.parameters(built, stage.contacts, {}, q0)
    sqp = solve_stage(built, p, planner.initial_guess(built, q0), "sqpmethod")
    exact = solve_stage(built, p, planner.initial_guess(built, q0), "ipopt")
    lbfgs = solve_stage(built, p, planner.initial_guess(built, q0), "ipopt-lbfgs")
    assert sqp.success and sqp.max_violation < 1e-6 and exact.success and lbfgs.success
    # a nonconvex problem: each method may stop in another local minimum; SQP must not be worse
    assert sqp.cost <= min(exact.cost, lbfgs.cost) * (1 + 1e-3)


def test_warm_start_needs_fewer_iterations(planned, planner):
    """The chain's warm start (the posture before) against a cold start from the home posture
    placed under the stage's feet: same problem, same parameters."""
    from toolbox.plan.chain import _start_posture

    scenario, plan, paths, out = planned
    rb, post = _stage_problem(planned, planner, 3)  # transition1_2, warm-started from stage1
    assert post.attempts[0].strategy == "warm_small_mu" and post.attempts[0].used
    warm = solve_stage(rb.built, rb.p, rb.x0, "ipopt", extra=rb.extra)
    cold_q = _start_posture(scenario.robot, scenario.stages[1])
    cold = solve_stage(rb.built, rb.p, planner.initial_guess(rb.built, cold_q), "ipopt", extra=rb.extra)
    assert warm.success and cold.iterations > warm.iterations, (warm.iterations, cold.iterations)


def test_terms_are_named_and_reported(planned):
    scenario, plan, paths, out = planned
    sol = plan.postures[4].solution  # stage2: wrists and elbows on the table
    assert set(sol.term_costs) == {"stability", "tracking_legs", "tracking_arms", "posture", "force",
                                   "posture@unload", "force@unload"}  # the look-ahead knot's costs too
    names = set(sol.violations)
    assert {"contact.l_foot.coincident@unload", "friction.l_hand@unload", "static_equilibrium@unload"} <= names
    assert "friction.l_foot@unload" not in names  # the left foot breaks next: no force there
    for n in ("static_equilibrium", "torque_limits", "friction.l_hand", "contact.l_elbow.on_surface",
              "contact.l_hand.flat", "collision.table", "collision.floor", "self_collision", "quaternion_norm"):
        assert n in names, n
    assert sol.stability_cost == pytest.approx(np.sqrt(sol.term_costs["stability"]))


def test_soft_weights_by_precedence(robot):
    w = soft_weights(robot, ["l_hand", "l_elbow", "r_hand", "l_foot", "l_knee"])
    assert w == {"l_hand": 0.1, "l_elbow": 1.0, "r_hand": 1.0, "l_foot": 0.1, "l_knee": 1.0}


def test_bad_references_rejected_before_building(robot):
    from toolbox.scene.environment import Box, Environment

    env = Environment(0.0, 0.5, [Box("table", [0.5, 0, 0.1], [0.4, 0.8, 0.2])])
    nan = [StageSpec(0, (ContactSpec("l_foot", "floor", np.array([np.nan, 0.0, 0.0])),))]
    with pytest.raises(PlanningError, match=r"stage 0 \(\) contact 'l_foot': reference \[nan, 0.0, 0.0\] is not 3 finite"):
        validate_stages(robot, env, nan)
    far = [StageSpec(0, (ContactSpec("r_hand", "table", np.array([9.0, 0.0, 0.2])),), name="reach")]
    with pytest.raises(PlanningError, match=r"stage 0 \(reach\) contact 'r_hand': reference .* outside the 3.0 m workspace"):
        validate_stages(robot, env, far)
    with pytest.raises(PlanningError, match="unknown surface 'tabel'"):
        validate_stages(robot, env, [StageSpec(0, (ContactSpec("l_foot", "tabel"),))])
    with pytest.raises(PlanningError, match="has no contacts"):
        validate_stages(robot, env, [StageSpec(0, ())])
    with pytest.raises(BackendNotFoundError, match="unknown backend 'ipopt-exact'.*ipopt-lbfgs"):
        from toolbox.solve.registry import solver_options

        solver_options("ipopt-exact")


def test_infeasible_stage_gives_partial_plan(robot, tmp_path):
    from toolbox.scene.environment import Box, Environment
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.io.plan_json import write_plan_json

    env = Environment(0.0, 0.5, [Box("table", [0.6, 0, 0.1], [0.4, 0.8, 0.2])])
    feet = (ContactSpec("l_foot", "floor", np.array([0.0, 0.08, 0.0])), ContactSpec("r_foot", "floor", np.array([0.0, -0.08, 0.0])))
    # the underside of a table standing on the floor cannot be reached
    stages = [StageSpec(0, feet, name="stand"),
              StageSpec(1, feet + (ContactSpec("l_hand", "table.bottom"),), name="under_table")]
    plan = plan_stages(robot, SymbolicKinematics(robot.model), env, stages, PlannerOptions(transitions=False))
    assert plan.status == "partial" and len(plan.postures) == 2
    assert plan.postures[0].solution.success and not plan.postures[1].solution.success
    assert "stance 'under_table' (stage 1) failed" in plan.failure and "worst-violated constraints:" in plan.failure
    path = write_plan_json(plan, tmp_path)
    data = read_plan_json(path)
    assert data["status"] == "partial" and data["postures"][0]["solver"]["success"] is True
    assert data["postures"][1]["solver"]["success"] is False and data["postures"][1]["solver"]["worst_constraints"]


def test_problem_builds_without_solver(planned, robot):
    """A stage NLP built on a fresh builder creates no solver, and its stability term at the
    stored posture equals the paper's cost computed with Pinocchio numerics from plan.json."""
    import casadi as ca
    import pinocchio as pin

    from toolbox.kinematics import SymbolicKinematics
    from toolbox.nlp.stage import StageBuilder, StageStructure
    from toolbox.kinematics.floating_base import posture_q

    scenario, plan, paths, out = planned
    data = read_plan_json(paths["plan.json"])
    post = data["postures"][4]  # stage2: hands and feet
    builder = StageBuilder(robot, SymbolicKinematics(robot.model))
    built = builder.get(StageStructure.from_dict(post["problem"]["structure"]))
    assert not [k for k in built.functions if k.startswith("solver")]
    nlp = built.problem.nlp_dict()
    assert set(nlp) == {"x", "p", "f", "g"} and nlp["x"].numel() == built.problem.nx
    q = posture_q(robot.model, post)
    d = robot.model.createData()
    pin.framesForwardKinematics(robot.model, d, q)
    offset = np.zeros(2)
    for c in post["contacts"]:
        site = robot.contact_site(c["site"])
        offset += (d.oMf[robot.frame_id(site.support_mass)].translation - d.oMf[robot.frame_id(site.frame)].translation)[:2]
    x = built.problem.pack({"q": q, "f": np.zeros(built.problem.variables["f"].sym.numel())})
    p = built.problem.pack_parameters(post["problem"]["parameters"])
    stab = ca.Function("s", [nlp["x"], nlp["p"]], [built.problem.costs["stability"].expr])
    assert float(stab(x, p)) == pytest.approx(float(offset @ offset), rel=1e-9, abs=1e-12)
    assert post["stability_cost"] == pytest.approx(np.linalg.norm(offset), rel=1e-6, abs=1e-9)


def test_cli_plan(tmp_path, capsys):
    from toolbox.cli import main

    assert main(["plan", str(SCENARIO), "--out", str(tmp_path), "--solver", "nope"]) == 2
    assert "planner.solver (override planner.solver='nope'): unknown value 'nope'; allowed: ipopt, ipopt-lbfgs, sqpmethod" in capsys.readouterr().err
