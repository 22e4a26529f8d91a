"""Results stand alone: plan.json rebuilds every posture's exact NLP (rebuild_stage), re-solving
from the stored start gives the stored posture, the attempts and effective torque limits are
recorded, and the default plan still matches the reference stored before the term redesign."""
from __future__ import annotations

import json

import numpy as np
import pytest

from toolbox.io.plan_json import read_plan_json

from conftest import REPO, plan_first_stages


def test_every_posture_rebuilds_and_resolves_to_itself(default_plan):
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.nlp.stage import StageBuilder
    from toolbox.plan import rebuild_stage

    scenario, plan, paths, out = default_plan
    data = read_plan_json(paths["plan.json"])
    # the builder the plan records (the scenario's planner.contact_slack)
    builder = StageBuilder(scenario.robot, SymbolicKinematics(scenario.robot.model), **data["postures"][0]["problem"]["builder"])
    for post in data["postures"]:
        rb = rebuild_stage(paths["plan.json"], post["name"], builder)
        sol = rb.solve()
        assert sol.success, post["name"]
        joints = np.array([post["joints"][j] for j in scenario.robot.joint_names])
        assert np.max(np.abs(sol.q[7:] - joints)) < 1e-9, post["name"]
        assert np.max(np.abs(sol.q[:3] - post["base"]["position"])) < 1e-9, post["name"]
        assert sol.cost == pytest.approx(post["solver"]["cost"], rel=1e-9, abs=1e-12)


def test_attempts_and_start_points_are_recorded(default_plan):
    scenario, plan, paths, out = default_plan
    data = read_plan_json(paths["plan.json"])
    assert data["planner"]["attempts"] == ["warm_small_mu", "friction_free", "warm", "adaptive_mu", "demonstrator_base", "lookahead_free", "margin_free",
                                          "collision_free"]
    for post, live in zip(data["postures"], plan.postures):
        att = post["attempts"]
        assert att and sum(a["used"] for a in att) == 1, post["name"]
        used = next(a for a in att if a["used"])
        assert used["ran"] and used["success"] and used["status"] == post["solver"]["status"]
        # every attempt before the one used ran and failed, or did not apply (with a reason)
        for a in att[:att.index(used)]:
            assert (a["ran"] and not a["success"]) or (not a["ran"] and a["note"]), (post["name"], a)
        assert len(post["problem"]["x0"]) == len(live.problem.x0)
        assert np.allclose(post["problem"]["x0"], live.problem.x0)
    # the transitions after the stances that break contacts are their look-ahead knots
    assert [p["name"] for p in data["postures"] if p["attempts"][0]["strategy"] == "lookahead"] == [
        "transition2_3", "transition3_4", "transition4_5", "transition5_6"]


def test_effective_torque_limits_in_plan_json_and_used_by_the_checks(tmp_path):
    import warnings

    from toolbox.app.pipeline import plan_scenario
    from toolbox.check.statics import check_plan_statics

    sc_path = REPO / "scenarios" / "hands_on_table.yaml"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario, plan, paths = plan_scenario(sc_path, tmp_path, overrides={"planner.torque_limits": {"LKneeSag": 40.0}})
    data = read_plan_json(paths["plan.json"])
    assert data["torque_limits"]["LKneeSag"] == 40.0 and data["torque_limits"]["RKneeSag"] == 50.0
    # the NLP plans against the limit less the torque margin
    margin = data["planner"]["torque_margin"]
    assert margin == 0.1
    tau_max = data["postures"][0]["problem"]["parameters"]["tau_max"]
    assert tau_max[scenario.robot.joint_names.index("LKneeSag")] == pytest.approx(40.0 * (1 - margin))
    assert tau_max[scenario.robot.joint_names.index("RKneeSag")] == pytest.approx(50.0 * (1 - margin))
    # the check uses the plan's limits: tighter limits in the file make the same postures fail it
    data["torque_limits"] = {j: 1.0 for j in data["torque_limits"]}
    assert not any(r["passed"] for r in check_plan_statics(data, scenario.robot))


def test_default_plan_agrees_with_the_plan_before_warm_small_mu(default_plan):
    """tests/data/default_plan_51a0347.json: the default postures planned before the warm_small_mu
    attempt (Ipopt's barrier from 1e-3 instead of 0.1, issue 15). Measured: joints within 4.0e-4
    rad, base within 2.1e-5 m, costs within 3.7e-4 (relative); stages 0-2 within 8e-5 rad. Stage 3
    has nearby local minima (the old path, started 1e-5 away, ends at the iteration limit), so the
    chain does not reproduce it to the solver's 1e-5."""
    scenario, plan, paths, out = default_plan
    for r, n in _postures_beside(paths["plan.json"], "default_plan_51a0347.json", q_tol=1e-3, base_tol=1e-4):
        assert n["solver"]["cost"] == pytest.approx(r["cost"], rel=1e-3), n["name"]


def _postures_beside(plan_json, reference: str, q_tol: float, base_tol: float):
    """(stored, planned) posture pairs of a plan and tests/data/<reference>, after checking the
    names match and every joint [rad] and base position [m] agree within the tolerances."""
    ref = json.loads((REPO / "tests" / "data" / reference).read_text())["postures"]
    data = read_plan_json(plan_json)["postures"]
    assert [p["name"] for p in data] == [p["name"] for p in ref]
    for r, n in zip(ref, data):
        dq = max(abs(r["joints"][j] - n["joints"][j]) for j in r["joints"])
        db = np.max(np.abs(np.subtract(r["base"]["position"], n["base"]["position"])))
        assert dq < q_tol and db < base_tol, (n["name"], dq, db)
    return list(zip(ref, data))


def test_default_plan_matches_the_reference(tmp_path):
    """tests/data/reference_plan.json: the default plan before the term-object redesign, with the
    options of then (no stability, torque or friction margin, knees at their frames, corner rows only)."""
    import warnings

    from toolbox.app.pipeline import plan_scenario

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario, plan, paths = plan_scenario(REPO / "scenarios" / "table_climb.yaml", tmp_path, overrides={
            "planner.stability_margin": 0.0, "planner.torque_margin": 0.0, "planner.friction_margin": 0.0,
            "planner.lookahead": False,
            "planner.lift_clearance": 0.0, "planner.contact_slack": 0.003, "planner.pads": False,
            "planner.edge_rows": False,
            "planner.attempts": ["warm", "demonstrator_base", "margin_free", "collision_free"],
            "motion.enabled": False})
    for r, n in _postures_beside(paths["plan.json"], "reference_plan.json", q_tol=1e-5, base_tol=1e-5):
        assert n["solver"]["cost"] == pytest.approx(r["cost"], rel=1e-6, abs=1e-9)
        for k, v in r["terms"].items():
            assert n["terms"][k] == pytest.approx(v, rel=1e-5, abs=1e-9), (n["name"], k)


def test_attempts_stopped_by_the_stall_watch_fail_without_it(tmp_path):
    """planner.stall_iterations (60) stops an attempt whose iterate is stuck on a violated row; in
    the default climb's stage4 planned with corner rows only (planner.edge_rows off, as the
    reference above; with the edge rows adaptive_mu stalls too and demonstrator_base solves it,
    from another start), its first two attempts sink a foot corner into the table. Run again from
    the same start without the watch, Ipopt takes longer and fails as well, so the watch changed
    only how soon the next strategy runs."""
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.nlp.stage import StageBuilder
    from toolbox.plan import rebuild_stage
    from toolbox.solve.registry import solve_stage

    scenario, _, data = plan_first_stages({"planner.edge_rows": False}, 6, tmp_path)
    assert data["planner"]["stall_iterations"] == 60
    stopped = {p["name"]: [a for a in p["attempts"] if a["status"].startswith("stalled: ")] for p in data["postures"]}
    stopped = {k: v for k, v in stopped.items() if v}
    assert list(stopped) == ["stage4"]
    assert [a["strategy"] for a in stopped["stage4"]] == ["warm_small_mu", "warm"]
    for a in stopped["stage4"]:
        assert "collision.table[" in a["status"] and "unchanged for 60 iterations" in a["status"]
        assert 60 <= a["iterations"] <= 70
    post = next(p for p in data["postures"] if p["name"] == "stage4")
    assert next(a for a in post["attempts"] if a["used"])["strategy"] == "adaptive_mu"
    # warm_small_mu, warm and adaptive_mu start from the same point: the one stored
    builder = StageBuilder(scenario.robot, SymbolicKinematics(scenario.robot.model), **post["problem"]["builder"])
    rb = rebuild_stage(data, "stage4", builder)
    for a, extra in zip(stopped["stage4"], ({"ipopt.mu_init": data["planner"]["warm_mu_init"]}, None)):
        sol = solve_stage(rb.built, rb.p, rb.x0, "ipopt", extra=extra)
        assert not sol.success, a["strategy"]
        assert sol.iterations > a["iterations"] + 50, (a["strategy"], sol.iterations)
    # the two solvers (other Ipopt options, one NLP) share the Hessian the first one generated
    solvers = [f for k, f in rb.built.functions.items() if k.startswith("solver:ipopt") and not k.endswith(":watch")]
    assert len(solvers) == 2
    assert hash(solvers[0].get_function("nlp_hess_l")) == hash(solvers[1].get_function("nlp_hess_l"))
    assert hash(rb.built.functions["derivatives"]["hess_lag"]) == hash(solvers[0].get_function("nlp_hess_l"))


def test_mumps_working_space_changes_no_iterate(default_plan):
    """The solvers give MUMPS twice its estimated working space (ipopt.mumps_mem_percent 100, not
    Ipopt's 1000): less memory touched per factorisation, and the same iterates bit for bit, here
    on the stance with the most rows and on stage 3 (the hardest warm start of the climb)."""
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.nlp.stage import StageBuilder
    from toolbox.plan import rebuild_stage
    from toolbox.solve.registry import solve_stage, solver_options

    assert solver_options("ipopt")[1]["ipopt.mumps_mem_percent"] == 100
    scenario, plan, paths, out = default_plan
    data = read_plan_json(paths["plan.json"])
    builder = StageBuilder(scenario.robot, SymbolicKinematics(scenario.robot.model), **data["postures"][0]["problem"]["builder"])
    for name in ("stage2", "stage3"):
        rb = rebuild_stage(paths["plan.json"], name, builder)
        ours = solve_stage(rb.built, rb.p, rb.x0, "ipopt", extra=rb.extra or None)
        ipopt_default = solve_stage(rb.built, rb.p, rb.x0, "ipopt", extra={**rb.extra, "ipopt.mumps_mem_percent": 1000})
        assert ours.success and ipopt_default.success, name
        assert ours.iterations == ipopt_default.iterations, name
        assert np.array_equal(ours.x, ipopt_default.x), name
