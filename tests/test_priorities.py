"""Task priorities: the paper's tables, phases from the stage sequence, the rank-deficiency case,
and the hard (lexicographic) mode."""
from __future__ import annotations

import numpy as np
import pytest

from toolbox.nlp.priorities import (PHASE_TABLE, PRECEDENCE_TABLE, hard_priority_qp, jacobian_ranks, phase_weights,
                                    soft_priority_qp, stage_phases)
from toolbox.plan import soft_weights


def test_phase_table_reaches_the_nlp(default_plan):
    """phase 1: legs over arms, phase 2: arms over legs: the tracking weights each stance of the
    default plan was solved with (its stored parameters) follow its phase (legs 1 / arms 0.1 or
    the reverse), and both phases occur."""
    from toolbox.io.plan_json import read_plan_json

    scenario, plan, paths, out = default_plan
    seen = set()
    for post in read_plan_json(paths["plan.json"])["postures"]:
        if post["kind"] != "stance":
            continue
        par = post["problem"]["parameters"]
        high, weights = phase_weights(post["phase"])
        assert high == ("legs" if post["phase"] == 1 else "arms")
        assert (par["w_tracking_legs"][0], par["w_tracking_arms"][0]) == (weights["legs"], weights["arms"]), post["name"]
        assert max(weights.values()) == 1.0 and min(weights.values()) == 0.1
        seen.add(post["phase"])
    assert seen == set(PHASE_TABLE) == {1, 2}


def test_precedence_table(robot):
    assert PRECEDENCE_TABLE == {"arm": ["wrist", "elbow", "shoulder"], "leg": ["foot", "knee", "hip"]}
    # wrist < elbow, foot < knee: weight 1 for the higher-precedence contact, 0.1 for the lower
    assert soft_weights(robot, ["l_hand", "l_elbow"]) == {"l_hand": 0.1, "l_elbow": 1.0}
    assert soft_weights(robot, ["r_foot", "r_knee"]) == {"r_foot": 0.1, "r_knee": 1.0}
    assert soft_weights(robot, ["r_foot", "l_knee"]) == {"r_foot": 1.0, "l_knee": 1.0}  # different chains


def test_phases_of_the_default_scenario(robot):
    from toolbox.app.scenario import load_scenario

    from conftest import REPO

    sc = load_scenario(REPO / "scenarios" / "table_climb.yaml")
    # the arms become the support once they bear load and a leg moves next (stage 2 -> 3); at the
    # end the knees support while the hands move forward: phase 1 again
    assert stage_phases(robot, sc.stages) == [1, 1, 2, 2, 2, 1, 1]
    assert stage_phases(robot, sc.stages, {5: 2}) == [1, 1, 2, 2, 2, 2, 1]
    with pytest.raises(ValueError, match="phase must be 1 or 2"):
        stage_phases(robot, sc.stages, {2: 3})


def test_two_contacts_in_one_chain_lose_rank(default_plan):
    """The paper's fourth stage: wrist (palm) and elbow of one arm on the table. With hard
    priorities between them the stacked task has fewer independent rows than its parts, and a
    QP holding both exactly fails; one level with soft weights solves."""
    import pinocchio as pin

    scenario, plan, paths, out = default_plan
    robot = scenario.robot
    post = next(p for p in plan.postures if p.name == "stage2")
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, post.q)
    pin.framesForwardKinematics(model, data, post.q)
    cols = [model.joints[model.getJointId(j)].idx_v for j in robot.chains["left_arm"].joints]
    J_elbow = pin.getFrameJacobian(model, data, robot.frame_id("l_elbow"), pin.LOCAL_WORLD_ALIGNED)[:3, cols]
    J_palm = pin.getFrameJacobian(model, data, robot.frame_id("l_palm"), pin.LOCAL_WORLD_ALIGNED)[:, cols]
    r1, r2, r12 = jacobian_ranks(J_elbow, J_palm)
    assert (r1, r2) == (3, 6) and r12 == 7 < r1 + r2
    rng = np.random.default_rng(0)
    e1, e2 = rng.normal(size=3) * 0.01, rng.normal(size=6) * 0.01
    status, success, dq = hard_priority_qp(J_elbow, e1, J_palm, e2)
    assert not success, status
    dq, res1, res2 = soft_priority_qp(J_elbow, e1, J_palm, e2)
    assert res1 < np.linalg.norm(e1) and res2 < np.linalg.norm(e2)
    # the weights decide the compromise: with them swapped the elbow is met worse
    _, res1_swapped, res2_swapped = soft_priority_qp(J_elbow, e1, J_palm, e2, w1=0.1, w2=1.0)
    assert res1 < res1_swapped and res2 > res2_swapped


def test_hard_priorities_keep_the_higher_group(robot):
    """Lexicographic mode: a stance tracking both groups (feet and hands placed at once, phase 1:
    legs first). Measured with Pinocchio: the legs' tracking stays at the legs-only optimum (a
    separate solve without the hands' references), the arms track better than in that solve, and
    the soft treatment gives up some of the legs' tracking."""
    from toolbox.scene.contacts import ContactSpec, StageSpec
    from toolbox.scene.environment import Box, Environment
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import PlannerOptions, plan_stages

    env = Environment(0.0, 0.6, [Box("table", [0.475, 0, 0.15], [0.45, 0.8, 0.3])])
    stage = StageSpec(0, (ContactSpec("l_foot", "floor", np.array([0.10, 0.08, 0.0])),
                          ContactSpec("r_foot", "floor", np.array([0.10, -0.08, 0.0])),
                          ContactSpec("l_hand", "table", np.array([0.45, 0.15, 0.30])),
                          ContactSpec("r_hand", "table", np.array([0.45, -0.15, 0.30]))), name="both")
    kin = SymbolicKinematics(robot.model)
    hard = plan_stages(robot, kin, env, [stage], PlannerOptions(priorities="hard"))
    soft = plan_stages(robot, kin, env, [stage], PlannerOptions(priorities="soft"))
    # the legs' optimum on their own: the same stance with the hands' references dropped
    legs_only = StageSpec(0, stage.contacts[:2] + tuple(ContactSpec(c.site, c.surface) for c in stage.contacts[2:]))
    alone = plan_stages(robot, kin, env, [legs_only], PlannerOptions(priorities="soft"))
    assert hard.success and soft.success and alone.success
    # tracking measured with Pinocchio numerics on the postures found (soft weight 1 on each foot)
    best_legs = _tracking(robot, alone.postures[0].q, stage.contacts[:2])
    hard_legs, soft_legs = (_tracking(robot, p.postures[0].q, stage.contacts[:2]) for p in (hard, soft))
    hard_arms = _tracking(robot, hard.postures[0].q, stage.contacts[2:])
    assert hard_legs <= best_legs * (1 + 1e-3) + 1e-6 + 1e-7  # the higher group keeps its optimum (+ solver tol)
    # the second pass improves the arms over the legs-only optimum, where they had no weight
    assert hard_arms < 0.5 * _tracking(robot, alone.postures[0].q, stage.contacts[2:])
    # the soft treatment (one solve; legs weight 1, arms 0.1) gives up some of the legs' tracking
    assert soft_legs > hard_legs + 1e-6


def _tracking(robot, q, contacts) -> float:
    import pinocchio as pin

    d = robot.model.createData()
    pin.framesForwardKinematics(robot.model, d, q)
    return float(sum(np.sum((d.oMf[robot.frame_id(robot.contact_site(c.site).frame)].translation - c.reference) ** 2)
                     for c in contacts))


@pytest.mark.slow  # the paper's pipeline on the whole default climb
def test_paper_pipeline_mode(robot):
    """The paper's pipeline as a baseline: completes on the default scenario; every stance's
    posture admits contact forces, verified with the independent Pinocchio check."""
    import warnings

    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import plan_stages
    from toolbox.io.plan_json import plan_to_dict
    from toolbox.app.scenario import load_scenario
    from toolbox.check.statics import check_posture, environment_from_plan

    from conftest import REPO

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = load_scenario(REPO / "scenarios" / "table_climb.yaml", {"planner.mode": "paper"})
    plan = plan_stages(sc.robot, SymbolicKinematics(sc.robot.model), sc.environment, sc.stages, sc.options)
    assert plan.success, plan.failure
    assert [p.kind for p in plan.postures] == ["stance"] * 7  # the paper's pipeline has no transition postures
    data = plan_to_dict(plan, REPO)
    env = environment_from_plan(data)
    for post, d in zip(plan.postures, data["postures"]):
        assert [s[0] for s in post.solution.meta["steps"]][-2:] == ["ipopt-lbfgs", "paper"]
        assert post.solution.meta["statically_feasible"], (post.name, post.solution.meta["statics_worst"])
        m = check_posture(sc.robot, env, d)
        assert m["force_residual"] < 1e-3 and m["moment_residual"] < 1e-3 and m["friction_ratio"] <= 1 + 1e-6
        assert m["max_torque_ratio"] <= 1 + 1e-6 and m["contact_distance_m"] < 1e-3 and m["deepest_frame_m"] <= 1e-3
