"""Postures solved with the collision rows near contact (``planner.collision_rows: near``): the
rows kept are recorded in the structure (plan.json's problem block), every row of the full
problem holds at the returned posture, and rebuild_stage reproduces the posture exactly."""
from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest

from toolbox.nlp.constraints import RowSelection
from toolbox.nlp.stage import StageStructure, rows_count, rows_key

from conftest import REPO


def test_structure_rows_round_trip_through_the_dict():
    sel = {"floor": RowSelection({3, 1}, {(0, 2)}), "table": RowSelection(set(), {(1, 0), (0, 7)}),
           "self": {(4, 9), (1, 2)}}
    st = StageStructure((("l_sole", True),), ("floor",), ("table",), rows=rows_key(sel))
    back = StageStructure.from_dict(st.to_dict())
    assert back == st and hash(back) == hash(st)
    assert rows_count(back.rows) == 2 + 1 + 2 + 2
    assert back.row_selection()["table"].corners == {(1, 0), (0, 7)}
    assert StageStructure.from_dict(replace(st, rows=None).to_dict()).rows is None
    # a structure written before rows existed still reads (all rows)
    d = st.to_dict()
    del d["rows"]
    assert StageStructure.from_dict(d).rows is None


def _every_row(planner, st):
    """``st`` with every collision row, the edge rows of its edge boxes included (a structure
    without a selection has every plain row and no edge row)."""
    from toolbox.nlp.stage import contact_links

    rows = planner._rows_fn().select([planner.robot.q_home], planner.env, [contact_links(planner.robot, st)], np.inf,
                                     edge_boxes=dict(st.edge_boxes), edge_near=np.inf)
    return st.with_rows(rows)


@pytest.fixture(scope="module")
def near_plan(tmp_path_factory):
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import Planner, plan_stages
    from toolbox.io.plan_json import plan_to_dict
    from toolbox.app.scenario import load_scenario

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = load_scenario(REPO / "scenarios" / "table_climb.yaml", {"planner.collision_rows": "near"})
    kin = SymbolicKinematics(sc.robot.model)
    planner = Planner(sc.robot, kin, sc.environment, sc.options)
    plan = plan_stages(sc.robot, kin, sc.environment, sc.stages[:2], sc.options, planner=planner)
    out = tmp_path_factory.mktemp("near_rows")
    return sc, planner, plan, plan_to_dict(plan, out)


def test_near_rows_keep_few_rows_and_every_row_holds(near_plan):
    sc, planner, plan, _ = near_plan
    assert plan.success and len(plan.postures) == 3
    for post in plan.postures:
        st = post.problem.structure
        assert st.rows is not None, post.name
        full = planner.builder.get(_every_row(planner, st))
        plain = planner.builder.get(replace(st, rows=None))  # every plain row, no edge row
        kept = planner.builder.get(st)
        n_plain = sum(c.size for n, c in plain.problem.constraints.items() if "collision" in n)
        n_kept = sum(c.size for n, c in kept.problem.constraints.items() if "collision" in n)
        n_edge = sum(len([k for _, k in sel.corners if k >= 8]) + len(sel.edges)
                     for body, sel in st.row_selection().items() if body != "self")
        assert n_kept == rows_count(st.rows) and n_kept - n_edge < n_plain / 4, post.name
        # the full problem (every collision row, every edge row too) is satisfied at the returned posture
        p = full.problem.pack_parameters(post.problem.parameters)
        _, viol, _ = full.problem.evaluate(post.solution.x, p)
        assert max(viol.values()) <= 1e-6, (post.name, max(viol.items(), key=lambda kv: kv[1]))
        assert post.solution.meta["collision_rows_worst"] <= 1e-6


def test_near_rows_rebuild_from_the_plan_dict(near_plan):
    from toolbox.plan import rebuild_stage

    sc, planner, plan, data = near_plan
    for post, live in zip(data["postures"], plan.postures):
        assert post["problem"]["structure"]["rows"] is not None
        rb = rebuild_stage(data, post["name"], planner.builder)
        assert rb.built.structure == live.problem.structure
        sol = rb.solve()
        assert sol.success and np.max(np.abs(sol.q - live.q)) < 1e-9, post["name"]


@pytest.fixture(scope="module")
def edge_plan():
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import Planner, plan_stages
    from toolbox.app.scenario import load_scenario

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = load_scenario(REPO / "scenarios" / "table_climb.yaml", {"planner.edge_rows": True})
    assert sc.options.edge_rows and sc.options.collision_rows == "all"
    kin = SymbolicKinematics(sc.robot.model)
    planner = Planner(sc.robot, kin, sc.environment, sc.options)
    return sc, planner, plan_stages(sc.robot, kin, sc.environment, sc.stages[:2], sc.options, planner=planner)


def test_postures_keep_every_plain_row_and_the_edge_rows_near_them(edge_plan):
    """With edge rows (collision_rows all, edge_rows on) a posture's NLP keeps every plain
    collision row and only the edge rows near its start point (robot box edge points beyond the
    corners, the table's own points); at the returned posture the full problem, every edge row of
    every box included, holds."""
    sc, planner, plan = edge_plan
    assert plan.success and len(plan.postures) == 3
    for post in plan.postures:
        st = post.problem.structure
        assert st.edge_boxes and st.rows is not None, post.name
        sel = st.row_selection()
        plain = planner.builder.get(replace(st, rows=None))  # no selection: every plain row, no edge row
        n_plain = sum(c.size for n, c in plain.problem.constraints.items() if "collision" in n)
        edge = {b: len([k for _, k in s.corners if k >= 8]) + len(s.edges) for b, s in sel.items() if b != "self"}
        assert rows_count(st.rows) - sum(edge.values()) == n_plain, post.name
        full = planner.builder.get(_every_row(planner, st))
        n_full = sum(c.size for n, c in full.problem.constraints.items() if "collision" in n)
        assert sum(edge.values()) < (n_full - n_plain) / 10, post.name
        p = full.problem.pack_parameters(post.problem.parameters)
        _, viol, _ = full.problem.evaluate(post.solution.x, p)
        assert max(viol.values()) <= 1e-6, (post.name, max(viol.items(), key=lambda kv: kv[1]))
