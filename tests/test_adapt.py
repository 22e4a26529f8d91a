"""Adapting the contact sequence (toolbox.plan.adapt): the step_up rule on its own, and a stance
made infeasible on purpose (a knee onto a box) that gets the documented alternative (the foot of
that leg steps onto the box), recorded in plan.json, the adapted posture checked with Pinocchio."""
from __future__ import annotations

import dataclasses
import json
import warnings

import numpy as np
import pytest

from toolbox.scene.contacts import ContactSpec, StageSpec

from conftest import REPO

SCENARIO = f"""
name: knee_on_box
robot: {REPO / 'robots' / 'coman'}
environment:
  friction: 0.8
  boxes:
    - {{name: box, center: [0.33, 0.0, 0.05], size: [0.26, 0.6, 0.10]}}
planner: {{transitions: true}}
motion: {{enabled: false}}
stages:
  - name: stand
    contacts:
      - {{site: l_foot, surface: floor, reference: [0.05, 0.08, 0.0]}}
      - {{site: r_foot, surface: floor, reference: [0.05, -0.08, 0.0]}}
  - name: knee_up
    contacts:
      - {{site: r_foot, surface: floor, reference: null}}
      - {{site: l_knee, surface: box, reference: [0.27, 0.08, 0.10]}}
"""


def _c(site, surface, ref=None):
    return ContactSpec(site, surface, None if ref is None else np.asarray(ref, float))


def test_step_up_replaces_the_knee_made_and_its_later_uses(robot):
    from toolbox.plan.adapt import adapt_stages, step_up

    stages = [StageSpec(0, (_c("l_foot", "floor"), _c("r_foot", "floor"))),
              StageSpec(1, (_c("l_knee", "table", [0.4, 0.1, 0.36]), _c("r_foot", "floor")), made=("l_knee",)),
              StageSpec(2, (_c("l_knee", "table"), _c("r_knee", "table")), made=("r_knee",)),
              StageSpec(3, (_c("l_knee", "floor"), _c("r_knee", "table")))]
    out, a = step_up(robot, stages, 1, "stance 'stage1': Infeasible")
    assert a.rule == "step_up" and a.stage == 1 and a.replaced == {"l_knee": "l_foot"}
    assert out[0] is stages[0]
    assert [c.site for c in out[1].contacts] == ["l_foot", "r_foot"] and out[1].made == ("l_foot",)
    np.testing.assert_allclose(out[1].contacts[0].reference, [0.4, 0.1, 0.36])
    assert [c.site for c in out[2].contacts] == ["l_foot", "r_knee"]  # later stages keep the foot up there
    assert [c.site for c in out[3].contacts] == ["l_knee", "r_knee"]  # another surface: not this knee's move
    rec = out[2].meta["adapted_from"]
    assert rec["rule"] == "step_up" and rec["stage"] == 1 and [c["site"] for c in rec["contacts"]] == ["l_knee", "r_knee"]
    assert "adapted_from" not in out[3].meta
    # no knee made in stage 0: no rule applies; every rule is tried once per stage
    tried = set()
    assert adapt_stages(robot, stages, 0, "why", tried) is None
    assert tried == {"arrive_unloaded", "via_stance", "step_up", "elbows_up", "limb_order", "move_target"}
    assert adapt_stages(robot, stages, 1, "why", tried) is None  # already tried


def test_elbows_up_lifts_the_elbows_whose_hand_holds_the_surface(robot):
    from toolbox.plan.adapt import adapt_stages, elbows_up

    arms = (_c("l_hand", "table"), _c("l_elbow", "table"), _c("r_hand", "table"), _c("r_elbow", "floor"))
    stages = [StageSpec(0, (_c("l_foot", "floor"), _c("r_foot", "floor"))),
              StageSpec(1, arms + (_c("l_foot", "table"), _c("r_foot", "floor")), made=("l_elbow", "l_foot")),
              StageSpec(2, arms + (_c("l_knee", "table"), _c("r_foot", "floor")))]
    out, a = elbows_up(robot, stages, 1, "why")
    assert a.replaced == {"l_elbow": None}  # r_elbow is on another surface than its hand
    assert [c.site for c in out[1].contacts] == ["l_hand", "r_hand", "r_elbow", "l_foot", "r_foot"]
    assert out[1].made == ("l_foot",) and out[2] is stages[2]
    assert elbows_up(robot, stages, 0, "why") is None
    # the order: step_up first (no knee made in stage 1 here), then elbows_up
    tried = set()
    out2, a2 = adapt_stages(robot, stages, 1, "why", tried)
    assert a2.rule == "elbows_up" and tried == {"arrive_unloaded", "via_stance", "step_up", "elbows_up"}


def test_arrive_unloaded_applies_to_a_failed_arrival_only(robot):
    """The rule needs a motion segment that brings a contact the stage makes; it keeps the
    contacts, marks the stage's look-ahead to unload that contact, and applies once per stage."""
    from toolbox.plan.adapt import adapt_stages, arrive_unloaded

    stages = [StageSpec(0, (_c("l_foot", "floor"), _c("r_foot", "floor"))),
              StageSpec(1, (_c("l_knee", "table", [0.4, 0.1, 0.36]), _c("r_foot", "floor")), made=("l_knee",))]
    assert arrive_unloaded(robot, stages, 1, "stance failed") is None  # a stance failure: no segment
    assert arrive_unloaded(robot, stages, 1, "why", "stage0->stage1/shift") is None  # not an arrival
    assert arrive_unloaded(robot, stages, 1, "why", "stage0->stage1/swing:r_foot") is None  # not made here
    out, a = arrive_unloaded(robot, stages, 1, "motion: knee", "stage0->stage1/swing:l_knee")
    assert a.rule == "arrive_unloaded" and a.stage == 1 and a.replaced == {}
    assert out[0] is stages[0] and out[1].contacts == stages[1].contacts and out[1].made == ("l_knee",)
    assert out[1].meta["arrive_unloaded"] == ["l_knee"]
    rec = out[1].meta["adapted_from"]
    assert rec["rule"] == "arrive_unloaded" and rec["unloaded"] == ["l_knee"] and rec["why"] == "motion: knee"
    assert arrive_unloaded(robot, out, 1, "why", "stage0->stage1/place:l_knee") is None  # applied there already
    # first in the order for a failed arrival; a stance failure skips it
    tried = set()
    assert adapt_stages(robot, stages, 1, "why", tried, segment="stage0->stage1/swing:l_knee")[1].rule == "arrive_unloaded"
    assert adapt_stages(robot, stages, 1, "why", set())[1].rule == "step_up"


def test_limb_order_moves_the_failed_arrival_last(robot):
    """For a failed arrival in a stage that makes two or more contacts, the rule reorders the
    stage's arrivals (the failed limb last, or first when it was last) and the motion's segments
    follow the new order; the contacts and the made sites stay; not for a stance failure, a
    single arrival, a limb the stage does not make, or twice."""
    from toolbox.motion.segments import pair_segments
    from toolbox.plan.adapt import adapt_stages, limb_order

    feet = (_c("l_foot", "floor"), _c("r_foot", "floor"))
    stages = [StageSpec(0, feet),
              StageSpec(1, feet + (_c("l_hand", "table", [0.4, 0.2, 0.3]), _c("r_hand", "table", [0.4, -0.2, 0.3])),
                        made=("l_hand", "r_hand"))]
    assert limb_order(robot, stages, 1, "stance failed") is None
    assert limb_order(robot, stages, 1, "why", "stage0->stage1/swing:l_foot") is None  # not made here
    assert limb_order(robot, stages[:1] + [StageSpec(1, feet + stages[1].contacts[2:3], made=("l_hand",))], 1, "why",
                      "stage0->stage1/swing:l_hand") is None  # one arrival: no other order
    out, a = limb_order(robot, stages, 1, "motion: hand", "stage0->stage1/swing:l_hand")
    assert a.rule == "limb_order" and a.replaced == {} and "l_hand -> r_hand now r_hand -> l_hand" in a.detail
    assert [c.site for c in out[1].contacts] == ["l_foot", "r_foot", "r_hand", "l_hand"]
    assert sorted(map(str, out[1].contacts)) == sorted(map(str, stages[1].contacts)) and out[1].made == stages[1].made
    assert out[1].meta["adapted_from"]["order"] == ["r_hand", "l_hand"]
    names = [sg.name for sg in pair_segments(robot, "stage0", out[0].contacts, "stage1", out[1].contacts)]
    assert names == ["stage0->stage1/swing:r_hand", "stage0->stage1/place:r_hand",
                     "stage0->stage1/swing:l_hand", "stage0->stage1/place:l_hand"]
    assert limb_order(robot, out, 1, "why", "stage0->stage1/swing:r_hand") is None  # applied there already
    first, _ = limb_order(robot, stages, 1, "why", "stage0->stage1/place:r_hand")  # the last one fails: first
    assert [c.site for c in first[1].contacts][2:] == ["r_hand", "l_hand"]
    tried = {"arrive_unloaded", "via_stance"}
    assert adapt_stages(robot, stages, 1, "why", tried, segment="stage0->stage1/swing:l_hand")[1].rule == "limb_order"


def test_move_target_moves_the_reference_along_its_surface(robot):
    """For a failed arrival with a reference, the rule moves that reference 5 cm along its
    surface towards the stage before's contacts, keeps it 3 cm inside the surface's edges, and
    moves it in the later stages that still hold the contact there (not once it is made again);
    judged here from the surface geometry (height above the plane, tangent coordinates)."""
    from toolbox.plan.adapt import TARGET_INSET_M, TARGET_SHIFT_M, adapt_stages, move_target
    from toolbox.scene.environment import Box, Environment

    env = Environment(boxes=[Box("table", [0.55, 0.0, 0.15], [0.4, 0.8, 0.3])])  # top at 0.3 m, front edge x = 0.35
    feet = (_c("l_foot", "floor", [0.1, 0.1, 0.0]), _c("r_foot", "floor", [0.1, -0.1, 0.0]))
    knee = _c("l_knee", "table", [0.5, 0.1, 0.3])
    stages = [StageSpec(0, feet),
              StageSpec(1, (knee, feet[1]), made=("l_knee",)),
              StageSpec(2, (_c("l_knee", "table", [0.52, 0.1, 0.3]), _c("r_knee", "table", [0.5, -0.1, 0.3])),
                        made=("r_knee",)),
              StageSpec(3, (_c("l_knee", "table", [0.6, 0.1, 0.3]),), made=("l_knee",))]
    segment = "stage0->stage1/swing:l_knee"
    assert move_target(robot, stages, 1, "why", segment) is None  # no environment
    assert move_target(robot, stages, 1, "stance failed", environment=env) is None
    assert move_target(robot, stages, 1, "why", "stage0->stage1/swing:r_foot", environment=env) is None
    unset = stages[:1] + [StageSpec(1, (_c("l_knee", "table"), feet[1]), made=("l_knee",))]
    assert move_target(robot, unset, 1, "why", segment, environment=env) is None  # the planner chooses the place
    out, a = move_target(robot, stages, 1, "motion: knee", segment, environment=env)
    assert a.rule == "move_target" and a.replaced == {} and a.detail.startswith("l_knee target moved")
    top = env.surface("table")
    new = out[1].contact("l_knee").reference
    u, v, h = top.local(new)
    assert abs(h) < 1e-12  # on the table's plane
    assert np.linalg.norm(new - knee.reference) == pytest.approx(TARGET_SHIFT_M, abs=1e-9)
    centre = np.mean([c.reference for c in feet], axis=0)
    assert np.linalg.norm((new - centre)[:2]) < np.linalg.norm((knee.reference - centre)[:2]) - 0.049
    assert out[1].meta["adapted_from"]["moved"] == {"site": "l_knee", "from": [0.5, 0.1, 0.3], "to": new.tolist()}
    # held in stage 2: moved by the same shift; made again in stage 3: as demonstrated
    assert np.allclose(out[2].contact("l_knee").reference - [0.52, 0.1, 0.3], new - knee.reference)
    assert out[2].contact("r_knee") == stages[2].contact("r_knee") and out[3] is stages[3]
    assert move_target(robot, out, 1, "why", segment, environment=env) is None  # applied there already
    # near the edge: kept TARGET_INSET_M inside it
    edge = stages[:1] + [StageSpec(1, (_c("l_knee", "table", [0.37, 0.1, 0.3]), feet[1]), made=("l_knee",))]
    clipped = move_target(robot, edge, 1, "why", segment, environment=env)[0][1].contact("l_knee").reference
    assert top.local(clipped)[0] == pytest.approx(-(top.half_extent[0] - TARGET_INSET_M))
    assert clipped[0] == pytest.approx(0.35 + TARGET_INSET_M)
    tried = {"arrive_unloaded", "via_stance", "step_up", "elbows_up", "limb_order"}
    assert adapt_stages(robot, stages, 1, "why", tried, segment=segment, environment=env)[1].rule == "move_target"


def test_a_moved_target_moves_the_planned_place(robot, tmp_path):
    """The stance planned again after move_target puts the knee where the moved reference is
    rather than where the old one was (the references are the stance's tracking targets), and
    the adapted stances pass the independent statics check."""
    from toolbox.app.scenario import load_scenario
    from toolbox.check.statics import check_plan_statics
    from toolbox.io.plan_json import plan_to_dict
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import plan_stages
    from toolbox.plan.adapt import move_target

    (tmp_path / "knee_on_box.yaml").write_text(SCENARIO)
    sc = load_scenario(tmp_path / "knee_on_box.yaml")
    kin = SymbolicKinematics(robot.model)
    options = dataclasses.replace(sc.options, adaptation=False, transitions=False)
    moved = move_target(robot, list(sc.stages), 1, "why", "stand->knee_up/swing:l_knee", environment=sc.environment)[0]
    plans = {}
    for name, stages in (("demonstrated", list(sc.stages)), ("moved", moved)):
        plan = plan_stages(robot, kin, sc.environment, stages, options)
        assert plan.success, (name, plan.failure)
        plans[name] = json.loads(json.dumps(plan_to_dict(plan, tmp_path)))
    placed = {k: np.mean([p["position"] for p in next(c for c in d["postures"][-1]["contacts"] if c["site"] == "l_knee")["points"]], axis=0)
              for k, d in plans.items()}
    old, new = np.array([0.27, 0.08, 0.10]), moved[1].contact("l_knee").reference
    assert 0.03 < np.linalg.norm(new - old) <= 0.05 and new[0] >= 0.20 + 0.03 - 1e-9  # towards the feet, 3 cm inside the edge
    assert np.linalg.norm(placed["moved"] - new) < np.linalg.norm(placed["moved"] - old) - 0.02, placed
    assert all(r["passed"] for r in check_plan_statics(plans["moved"], robot))


def test_via_stance_inserts_the_swing_s_own_stance(robot):
    """For a failed swing that lifts a limb off a contact, the rule inserts a stance holding what
    that swing holds (the limb moves before it done, the moving limb's old contact broken) before
    the stage; stages keep their names and are numbered by position; the made sites move with the
    moves; not for a stance failure, an arrival with nothing to lift, or twice in a row."""
    from toolbox.plan.adapt import adapt_stages, via_stance

    stages = [StageSpec(0, (_c("l_foot", "floor"), _c("r_foot", "floor"))),
              StageSpec(1, (_c("l_foot", "floor"), _c("r_foot", "floor"), _c("l_hand", "table", [0.4, 0.2, 0.3])),
                        made=("l_hand",)),
              StageSpec(2, (_c("l_hand", "table"), _c("l_knee", "table", [0.4, 0.1, 0.3]),
                            _c("r_knee", "table", [0.4, -0.1, 0.3])), made=("l_knee", "r_knee"), name="kneel")]
    assert via_stance(robot, stages, 2, "stance failed") is None  # no motion segment
    assert via_stance(robot, stages, 1, "why", "stage0->stage1/swing:l_hand") is None  # nothing to lift
    out, a = via_stance(robot, stages, 2, "motion: knee", "stage1->kneel/swing:l_knee")
    assert a.rule == "via_stance" and a.stage == 2 and a.replaced == {"l_foot": None}
    assert [st.name for st in out] == ["stage0", "stage1", "kneel_via", "kneel"]
    assert [st.index for st in out] == [0, 1, 2, 3]
    via = out[2]
    assert [c.site for c in via.contacts] == ["r_foot", "l_hand"] and via.made == ()
    assert via.meta["via_of"] == "kneel" and via.meta["adapted_from"]["inserted"] is True
    assert out[3].contacts == stages[2].contacts and out[3].made == ("l_knee", "r_knee")
    assert via_stance(robot, out, 3, "why", "kneel_via->kneel/swing:l_knee") is None  # once per stage
    # the right knee moves after the left: its failed swing holds the left knee already
    out2, a2 = via_stance(robot, stages, 2, "why", "stage1->kneel/place:r_knee")
    assert a2.replaced == {"r_foot": None}
    assert [(c.site, c.surface) for c in out2[2].contacts] == [("l_hand", "table"), ("l_knee", "table")]
    assert out2[2].made == ("l_knee",) and out2[3].made == ("r_knee",)
    np.testing.assert_allclose(out2[2].contacts[1].reference, [0.4, 0.1, 0.3])
    # in the order: after arrive_unloaded, before step_up; skipped when planner.phases numbers stages
    seg = "stage1->kneel/swing:l_knee"
    tried = set()
    assert adapt_stages(robot, stages, 2, "why", tried, segment=seg)[1].rule == "arrive_unloaded"
    assert adapt_stages(robot, stages, 2, "why", tried, segment=seg)[1].rule == "via_stance"
    assert adapt_stages(robot, stages, 2, "why", {"arrive_unloaded"}, segment=seg, phases={2: 1})[1].rule == "step_up"


def test_via_stance_releases_a_held_contact_that_blocks_the_swing(robot):
    """A failure whose worst constraints show a held contact that must leave its place by more than
    1 mm (the 0.20 m table: the right elbow 2.57 cm off its surface while the left knee swings):
    via_stance comes first, and its intermediate stance lifts that contact too; stage k puts it
    back (made there again). Violations below 1 mm, the moving site's own rows and other terms
    name no blocking contact."""
    from toolbox.plan.adapt import adapt_stages, blocking_holds, via_stance

    why = ("motion: segment 'stage1->stage2/swing:l_knee' failed: solver status Infeasible_Problem_Detected; "
           "worst-violated constraints: contact.r_elbow.on_surface@k33[0] (2.57e-02), contact.l_knee.held@k3[1] "
           "(4.0e-02), contact.l_hand.on_surface@k32[0] (4.8e-04), collision.table@k5[RFoot.corner4] (2.50e-05)")
    assert blocking_holds(why, "l_knee") == ["r_elbow"]
    assert blocking_holds(why) == ["r_elbow", "l_knee"]
    assert blocking_holds("worst-violated constraints: collision.table@k9[LLowLeg#1] (1.38e-04)") == []
    arms = (_c("l_hand", "table"), _c("r_hand", "table"), _c("r_elbow", "table"))
    stages = [StageSpec(0, (_c("l_foot", "floor"), _c("r_foot", "floor"))),
              StageSpec(1, (_c("l_foot", "floor"), _c("r_foot", "floor")) + arms, made=("l_hand", "r_hand", "r_elbow")),
              StageSpec(2, (_c("r_foot", "floor"), _c("l_knee", "table", [0.4, 0.1, 0.3])) + arms, made=("l_knee",))]
    out, a = via_stance(robot, stages, 2, why, "stage1->stage2/swing:l_knee")
    assert a.replaced == {"l_foot": None, "r_elbow": None}
    via = out[2]
    assert [c.site for c in via.contacts] == ["r_foot", "l_hand", "r_hand"]
    assert via.meta["adapted_from"]["released"] == ["r_elbow"]
    assert out[3].made == ("l_knee", "r_elbow") and out[3].contacts == stages[2].contacts
    seg = "stage1->stage2/swing:l_knee"
    assert adapt_stages(robot, stages, 2, why, set(), segment=seg)[1].rule == "via_stance"
    assert adapt_stages(robot, stages, 2, "no holds named", set(), segment=seg)[1].rule == "arrive_unloaded"


def test_via_stance_is_made_again_when_its_own_segment_names_other_blocking_contacts(robot):
    """The intermediate stance's released contacts come from one failed iterate's worst
    constraints. When the segment from it into stage k fails for the same limb naming other held
    contacts, the stance is made again releasing those instead (the first ones held again, stage k
    putting back only the new ones), recorded as remade; at most once, and not when the same
    contacts are named again or none the stance holds."""
    from toolbox.plan.adapt import via_stance

    arms = (_c("l_hand", "table"), _c("r_hand", "table"), _c("r_elbow", "table"))
    stages = [StageSpec(0, (_c("l_foot", "floor"), _c("r_foot", "floor"))),
              StageSpec(1, (_c("l_foot", "floor"), _c("r_foot", "floor")) + arms, made=("l_hand", "r_hand", "r_elbow")),
              StageSpec(2, (_c("r_foot", "floor"), _c("l_knee", "table", [0.4, 0.1, 0.3])) + arms, made=("l_knee",))]
    first = "worst-violated constraints: contact.r_elbow.on_surface@k33[0] (2.57e-02)"
    out, _ = via_stance(robot, stages, 2, first, "stage1->stage2/swing:l_knee")
    assert [c.site for c in out[2].contacts] == ["r_foot", "l_hand", "r_hand"] and out[3].made == ("l_knee", "r_elbow")
    again = ("worst-violated constraints: contact.l_hand.held@k40[1] (3.2e-03), contact.l_knee.held@k2[0] (5e-02), "
             "contact.r_elbow.on_surface@k3[0] (4.0e-04)")
    out2, a2 = via_stance(robot, out, 3, again, "stage2_via->stage2/swing:l_knee")
    assert a2.rule == "via_stance" and a2.stage == 2 and a2.replaced == {"l_foot": None, "l_hand": None}
    via = out2[2]
    assert [st.name for st in out2] == ["stage0", "stage1", "stage2_via", "stage2"]
    assert [c.site for c in via.contacts] == ["r_foot", "r_hand", "r_elbow"]
    assert via.meta["adapted_from"]["released"] == ["l_hand"]
    assert via.meta["adapted_from"]["remade"] == {"released_before": ["r_elbow"], "blocking": ["l_hand"]}
    assert out2[3].made == ("l_knee", "l_hand") and out2[3].contacts == stages[2].contacts
    assert via_stance(robot, out2, 3, first, "stage2_via->stage2/swing:l_knee") is None  # once
    assert via_stance(robot, out, 3, first, "stage2_via->stage2/swing:l_knee") is None  # the same contacts
    assert via_stance(robot, out, 3, "worst-violated constraints: contact.l_foot.held@k1[0] (1e-2)",
                      "stage2_via->stage2/swing:l_knee") is None  # none the stance holds


def test_a_stance_marked_arrive_unloaded_unloads_the_arriving_contact(robot, tmp_path):
    """plan_stages with the knee_on_box stages, the knee stance marked by arrive_unloaded: its
    look-ahead knot has the knee on the box with no load, the independent statics check
    (Pinocchio) passes it as ``stage1@unload``, and the transition into the next stage is solved on
    its own (not that knot)."""
    from toolbox.scene.environment import Box, Environment
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import plan_stages
    from toolbox.plan.options import PlannerOptions
    from toolbox.io.plan_json import read_plan_json, write_plan_json
    from toolbox.check.statics import check_plan_statics

    env = Environment(friction=0.8, boxes=[Box("box", np.array([0.33, 0.0, 0.05]), np.array([0.26, 0.6, 0.10]), 0.8)])
    stages = [StageSpec(0, (_c("l_foot", "floor", [0.05, 0.08, 0.0]), _c("r_foot", "floor", [0.05, -0.08, 0.0]))),
              StageSpec(1, (_c("r_foot", "floor"), _c("l_knee", "box", [0.27, 0.08, 0.10])), made=("l_knee",),
                        meta={"arrive_unloaded": ["l_knee"]}),
              StageSpec(2, (_c("l_knee", "box"), _c("r_foot", "floor", [0.12, -0.08, 0.0])), made=("r_foot",))]
    plan = plan_stages(robot, SymbolicKinematics(robot.model), env, stages, PlannerOptions())
    assert plan.success, plan.failure
    data = read_plan_json(write_plan_json(plan, tmp_path))
    stance = next(p for p in data["postures"] if p["name"] == "stage1")
    assert stance["unload"]["sites"] == ["l_knee"]
    assert all(abs(f) < 1e-6 for p in stance["unload"]["points"] if p["site"] == "l_knee" for f in p["force"])
    transition = next(p for p in data["postures"] if p["name"] == "transition1_2")
    assert transition["solver"].get("lookahead_of") is None and transition["solver"]["iterations"] > 0
    checks = {r["name"]: r for r in check_plan_statics(data, robot)}
    assert checks["stage1@unload"]["passed"], checks["stage1@unload"]
    assert checks["stage1"]["passed"] and checks["transition1_2"]["passed"]


@pytest.fixture(scope="module")
def forced(tmp_path_factory):
    """The knee_on_box scenario with the knee stance forced to fail (its real solve, then marked
    failed), adaptation on and off."""
    from toolbox.plan.planner import Planner
    from toolbox.io.plan_json import read_plan_json
    from toolbox.app.pipeline import plan_scenario

    real = Planner.solve

    def failing_knee(self, name, kind, stage_index, contacts, *args, **kw):
        post = real(self, name, kind, stage_index, contacts, *args, **kw)
        if kind == "stance" and any(c.site.endswith("_knee") for c in contacts):
            post.solution = dataclasses.replace(post.solution, success=False, status="Infeasible_Problem_Detected",
                                                worst=[("forced.by.the.test", 1.0)])
        return post

    out = {}
    mp = pytest.MonkeyPatch()
    mp.setattr(Planner, "solve", failing_knee)
    try:
        for on in (True, False, "budget"):
            d = tmp_path_factory.mktemp(f"adapt_{on}")
            (d / "knee_on_box.yaml").write_text(SCENARIO)
            overrides = ({"planner.adaptation.enabled": True, "planner.max_plan_s": 0.001} if on == "budget"
                         else {"planner.adaptation.enabled": on})
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                scenario, plan, paths = plan_scenario(d / "knee_on_box.yaml", d / "out", overrides=overrides)
            out[on] = (scenario, plan, read_plan_json(paths["plan.json"]), paths)
    finally:
        mp.undo()
    return out


def test_forced_failure_gets_the_step_up_recorded_in_plan_json(forced):
    from toolbox.check.statics import check_plan_statics

    scenario, plan, data, paths = forced[True]
    assert plan.success, plan.failure
    assert [a["rule"] for a in data["adaptations"]] == ["step_up"]
    a = data["adaptations"][0]
    assert a["replaced"] == {"l_knee": "l_foot"} and a["failed_posture"] == "knee_up" and a["outcome"] == "planned"
    assert "forced.by.the.test" in a["why"]
    stage = data["stages"][1]
    assert [c["site"] for c in stage["contacts"]] == ["r_foot", "l_foot"]
    assert [c["site"] for c in stage["adapted_from"]["contacts"]] == ["r_foot", "l_knee"]
    post = next(p for p in data["postures"] if p["name"] == "knee_up")
    assert post["adapted_from"]["rule"] == "step_up"
    foot = next(c for c in post["contacts"] if c["site"] == "l_foot")
    assert foot["surface"] == "box" and abs(foot["position"][2] - 0.10) < 2e-3
    # the adapted posture, checked independently (Pinocchio statics with its planned forces)
    checks = {r["name"]: r for r in check_plan_statics(data, scenario.robot)}
    assert checks["knee_up"]["passed"], checks["knee_up"]
    json.dumps(data["adaptations"])  # plain JSON


def test_without_adaptation_the_forced_failure_ends_the_plan(forced):
    scenario, plan, data, paths = forced[False]
    assert not plan.success and "knee_up" in plan.failure and "forced.by.the.test" in plan.failure
    assert data["adaptations"] == [] and "adapted_from" not in data["stages"][1]


def test_a_stance_failing_after_the_plans_time_budget_is_not_adapted(forced):
    """planner.max_plan_s covers the stances too: with 1 ms, adaptation on, the forced knee failure
    ends the plan at once, naming the budget, and no rule is tried."""
    scenario, plan, data, paths = forced["budget"]
    assert not plan.success and "knee_up" in plan.failure and "forced.by.the.test" in plan.failure
    assert "planner.max_plan_s = 0.001 s" in plan.failure
    assert data["adaptations"] == [] and "adapted_from" not in data["stages"][1]


MOTION_SCENARIO = SCENARIO.replace("motion: {enabled: false}", "motion: {enabled: true, workers: 1}").replace(
    "planner: {transitions: true}", "planner: {transitions: true, adaptation: {max_attempts: 3}}").replace(
    """  - name: knee_up""", """  - name: step
    contacts:
      - {site: l_foot, surface: floor, reference: null}
      - {site: r_foot, surface: floor, reference: [0.10, -0.08, 0.0]}
  - name: knee_up""")


@pytest.fixture(scope="module")
def motion_forced(tmp_path_factory):
    """stand -> step (right foot forward) -> knee_up, with every segment that brings a knee down
    forced to fail (solved, then marked failed): the motion fails at the knee's swing."""
    from toolbox.motion import planner as motion_planner
    from toolbox.io.plan_json import read_plan_json
    from toolbox.app.pipeline import plan_scenario

    real = motion_planner._solve_segment

    def failing_knee(builder, env, spec, *args, **kw):
        result, dt = real(builder, env, spec, *args, **kw)
        if spec.arrive is not None and spec.arrive[0].endswith("_knee"):
            result.success, result.status, result.worst = False, "forced by the test", [("forced.knee", 1.0)]
        return result, dt

    mp = pytest.MonkeyPatch()
    mp.setattr(motion_planner, "_solve_segment", failing_knee)
    try:
        d = tmp_path_factory.mktemp("adapt_motion")
        (d / "knee_on_box.yaml").write_text(MOTION_SCENARIO)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scenario, plan, paths = plan_scenario(d / "knee_on_box.yaml", d / "out")
    finally:
        mp.undo()
    return scenario, plan, read_plan_json(paths["plan.json"])


@pytest.mark.slow  # plans a motion that fails and its adaptation
def test_a_failed_motion_adapts_the_stage_it_moves_into(motion_forced):
    """The knee's swing fails, so the stage it moves into (knee_up) is adapted: first
    arrive_unloaded (the contacts kept; the swing, forced, fails again), then via_stance (a stance
    on the right foot alone, the left foot lifted, inserted before knee_up; the knee's swing from
    there, forced, fails again), then step_up on top of both (the knee is no contact any more):
    the stances are planned again, the unchanged pair stand -> step is reused, the foot steps
    onto the box and the motion plans; plan.json records the three attempts and their outcomes;
    the adapted stances and every knot of the motion pass the Pinocchio statics check."""
    from toolbox.check.statics import check_motion_statics, check_plan_statics

    scenario, plan, data = motion_forced
    mp = data["motion_plan"]
    assert plan.success and mp["success"], mp["failure"]
    assert mp["reused_pairs"] == 2  # stand -> step and step -> knee_up_via: their stances did not change
    assert [s["name"].split("/")[-1] for s in mp["segments"]][-2:] == ["swing:l_foot", "place:l_foot"]
    first, via, a = data["adaptations"]
    assert first["rule"] == "arrive_unloaded" and first["replaced"] == {} and first["stage"] == 2
    # the attempts are cumulative (each applied on the stages the one before returned): all kept
    assert first["failed_segment"] == "step->knee_up/swing:l_knee" and first["kept"] is True
    assert first["outcome"].startswith("motion failed") and "forced.knee" in first["outcome"]
    assert via["rule"] == "via_stance" and via["replaced"] == {"l_foot": None} and via["stage"] == 2
    assert via["inserted"] == "knee_up_via" and via["kept"] is True
    assert via["outcome"].startswith("motion failed") and "knee_up_via->knee_up/swing:l_knee" in via["outcome"]
    assert [s["name"] for s in data["stages"]] == ["stand", "step", "knee_up_via", "knee_up"]
    assert [c["site"] for c in data["stages"][2]["contacts"]] == ["r_foot"]
    assert a["rule"] == "step_up" and a["replaced"] == {"l_knee": "l_foot"} and a["stage"] == 3
    assert a["failed_segment"] == "knee_up_via->knee_up/swing:l_knee" and "forced.knee" in a["why"]
    assert a["outcome"] == "motion planned" and a["kept"] is True
    assert data["stages"][3]["adapted_from"]["rule"] == "step_up"
    checks = {r["name"]: r for r in check_plan_statics(data, scenario.robot)}
    assert checks["knee_up"]["passed"] and checks["knee_up_via"]["passed"], (checks["knee_up"], checks["knee_up_via"])
    knots = check_motion_statics(data, scenario.robot)
    assert knots and all(c["passed"] for c in knots), [c["name"] for c in knots if not c["passed"]][:3]


def test_a_rule_that_does_not_apply_uses_no_attempt(robot, monkeypatch):
    """planner.adaptation.max_attempts counts the alternatives planned at a stage, not the rules
    looked at: with a first rule that never applies (like arrive_unloaded for a stance failure)
    and a stance that always fails, the next two rules are both planned, then the plan fails."""
    from toolbox.scene.environment import Box, Environment
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import adapt, plan_stages
    from toolbox.plan.adapt import Adaptation
    from toolbox.plan.options import PlannerOptions
    from toolbox.plan.planner import Planner

    def never(robot, stages, k, why, segment=None, environment=None):
        return None

    def tag(name):
        def rule(robot, stages, k, why, segment=None, environment=None):
            out = list(stages)
            out[k] = dataclasses.replace(stages[k], meta={**stages[k].meta, name: True})
            return out, Adaptation(name, k, {}, why)
        return rule

    monkeypatch.setattr(adapt, "RULES", {"never": never, "first": tag("first"), "second": tag("second"),
                                         "third": tag("third")})
    real = Planner.solve

    def failing(self, name, kind, stage_index, contacts, *args, **kw):
        post = real(self, name, kind, stage_index, contacts, *args, **kw)
        if kind == "stance" and stage_index == 1:
            post.solution = dataclasses.replace(post.solution, success=False, status="forced",
                                                worst=[("forced.by.the.test", 1.0)])
        return post

    monkeypatch.setattr(Planner, "solve", failing)
    env = Environment(friction=0.8, boxes=[Box("box", np.array([0.33, 0.0, 0.05]), np.array([0.26, 0.6, 0.10]), 0.8)])
    stages = [StageSpec(0, (_c("l_foot", "floor", [0.05, 0.08, 0.0]), _c("r_foot", "floor", [0.05, -0.08, 0.0]))),
              StageSpec(1, (_c("r_foot", "floor"), _c("l_knee", "box", [0.27, 0.08, 0.10])), made=("l_knee",))]
    plan = plan_stages(robot, SymbolicKinematics(robot.model), env, stages, PlannerOptions(adaptation_attempts=2))
    assert not plan.success
    assert [a["rule"] for a in plan.adaptations] == ["first", "second"]
    assert all(a["outcome"].startswith("failed") for a in plan.adaptations)
