"""Collision rows by distance: the numpy rows that check a motion segment after its solve are the
NLP's own rows (same values at random configurations), and selection/violation pick the right ones."""
from __future__ import annotations

import numpy as np
import pytest

from toolbox.scene.environment import Box, Environment
from toolbox.nlp.stage import StageStructure

ENV = Environment(0.0, 0.5, [Box("table", [0.6, 0.0, 0.15], [0.5, 0.8, 0.3])])


@pytest.fixture(scope="module")
def parts(robot):
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.nlp.rows import CollisionRows
    from toolbox.nlp.stage import StageBuilder, contact_links

    builder = StageBuilder(robot, SymbolicKinematics(robot.model))
    st = StageStructure((("l_foot", True), ("r_foot", True), ("r_hand", True)), ("floor", "floor", "table"), ("table",))
    built = builder.get(st)
    return builder, built, CollisionRows(builder), contact_links(robot, st)


def test_numpy_rows_equal_the_nlp_rows(robot, parts):
    builder, built, rows, links = parts
    P = built.problem
    fn = P.term_function()
    p = np.zeros(P.np)
    for name, par in P.parameters.items():  # the parameters the collision rows use
        if name == "floor_z":
            p[par.offset] = 0.0
        elif name == "box.table.center":
            p[par.offset:par.offset + 3] = ENV.box("table").center
        elif name == "box.table.half_size":
            p[par.offset:par.offset + 3] = ENV.box("table").size / 2
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = robot.random_configuration(rng, 0.5)
        out = fn(x=P.pack({"q": q}), p=p)
        v = rows.values(q, ENV, links)
        floor = np.concatenate([v["floor"][0], v["floor"][1][~np.isnan(v["floor"][1])]])
        table = np.concatenate([v["table"][0], v["table"][1][~np.isnan(v["table"][1])]])
        np.testing.assert_allclose(np.array(out["g:collision.floor"]).ravel(), floor, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(np.array(out["g:collision.table"]).ravel(), table, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(np.array(out["g:self_collision"]).ravel(), v["self"], rtol=1e-9, atol=1e-12)


def test_selection_and_violation(robot, parts):
    """At home: exactly the rows nearer than the threshold are selected (the shins' floor rows
    among them); nothing is violated; lowering the robot 30 cm into the floor violates floor rows."""
    builder, built, rows, links = parts
    q = robot.q_home.copy()
    sel = rows.select([q], ENV, [links], 0.15)
    gap = rows.values(q, ENV, links)["gap"]
    spheres = set(np.nonzero(gap["floor"][0] < 0.15)[0].tolist())
    assert spheres and sel["floor"].spheres == spheres
    assert sel["self"] == {p for p, g in zip(rows.pairs, gap["self"]) if g < 0.15}
    assert rows.count(rows.violated([q], ENV, [links])) == 0
    q[2] -= 0.3
    bad = rows.violated([q], ENV, [links])
    assert bad["floor"].spheres or bad["floor"].corners
    merged = rows.merge(sel, bad)
    assert rows.count(merged) >= rows.count(sel)


def _edge_parts(robot, env, push_out=False):
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.nlp.constraints import edge_boxes
    from toolbox.nlp.rows import CollisionRows
    from toolbox.nlp.stage import StageBuilder, contact_links

    builder = StageBuilder(robot, SymbolicKinematics(robot.model))
    edges = edge_boxes(env.boxes)
    st = StageStructure((("l_foot", True), ("r_foot", True)), ("floor", "floor"), tuple(b.name for b in env.boxes),
                        push_out=push_out, edge_boxes=edges)
    rows, links = CollisionRows(builder), contact_links(robot, st)
    # every row, the edge rows included (without a selection a structure has no edge row)
    every = rows.select([robot.q_home], env, [links], np.inf, edge_boxes=dict(edges), edge_near=np.inf)
    assert builder.get(st).problem.constraints["collision.board"].size < CollisionRows.count({"b": every["board"]})
    return builder.get(st.with_rows(every)), rows, links, dict(edges)


def _box_params(P, env):
    p = np.zeros(P.np)
    for name, par in P.parameters.items():
        for b in env.boxes:
            if name == f"box.{b.name}.center":
                p[par.offset:par.offset + 3] = b.center
            elif name == f"box.{b.name}.half_size":
                p[par.offset:par.offset + 3] = b.size / 2
    return p


@pytest.mark.parametrize("push_out", [False, True])
def test_edge_rows_are_the_nlp_rows(robot, push_out):
    """With edge rows, an 18 mm board and a 0.3 m table keep the robot boxes' edge points out and
    their own points out of each robot box: the numpy rows that check a segment are the NLP's rows,
    in the same order, at random configurations (with the push-out term too, never larger)."""
    env = Environment(0.0, 0.5, [Box("board", [0.25, 0.0, 0.2], [0.26, 0.4, 0.018]),
                                 Box("table", [0.6, 0.0, 0.15], [0.5, 0.8, 0.3])])
    built, rows, links, edges = _edge_parts(robot, env, push_out)
    assert set(edges) == {"board", "table"} and edges["board"] == (25, 39, 1)  # one point every 1 cm at most
    P = built.problem
    fn = P.term_function()
    p = _box_params(P, env)
    rng = np.random.default_rng(11)
    for _ in range(4):
        q = robot.random_configuration(rng, 0.5)
        out = fn(x=P.pack({"q": q}), p=p)
        v = rows.values(q, env, links, edge_boxes=edges)
        for body in ("board", "table"):
            expect = np.concatenate([x[~np.isnan(x)] for x in v[body]])
            np.testing.assert_allclose(np.array(out[f"g:collision.{body}"]).ravel(), expect, rtol=1e-9, atol=1e-12)
        assert len(v["board"][2]) > 0 and len(v["table"][2]) > len(v["board"][2])
        if not push_out:
            continue
        # the push-out rows are never larger than the plain ones
        plain = rows.values(q, env, links, edge_boxes=edges)["board"]
        assert np.all(np.array(out["g:collision.board"]).ravel()
                      <= np.concatenate([x[~np.isnan(x)] for x in plain]) + 1e-12)


def _foot_box(robot, q, link="LFoot"):
    """(centre, rotation, half-sizes) of a link's collision box in the world (Pinocchio)."""
    import pinocchio as pin
    from toolbox.kinematics.collision import box_frame, collision_model

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    M = data.oMf[robot.model.getFrameId(link)]
    bx = next(b for b in collision_model(robot)[1] if b.link == link)
    centre, axes, half = box_frame(bx.corners)
    return M.translation + M.rotation @ centre, M.rotation @ axes, half


@pytest.mark.parametrize("case", ["board_through_the_foot", "board_corner_into_the_foot"])
def test_a_board_between_the_corners_is_caught_by_the_edge_rows(robot, case):
    """Two ways an 18 mm board meets COMAN's 4 cm foot box with every corner of the foot outside
    it by more than the clearance (so the corner rows alone pass): slicing through the foot's
    height (the foot's vertical edges cross it), and its corner poking 2 cm into the foot's side
    face (the board's own points inside the foot). The edge rows are violated for that foot, and
    with the board 10 cm away from the foot none is."""
    from toolbox.nlp.rows import CollisionRows
    from toolbox.nlp.constraints import edge_boxes
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.nlp.stage import StageBuilder

    q = robot.q_home.copy()
    q[2] += 0.3  # lifted: nothing touches the floor
    centre, axes, half = _foot_box(robot, q)
    if case == "board_through_the_foot":
        size = np.array([0.4, 0.3, 0.018])
        at = centre
    else:
        size = np.array([0.06, 0.1, 0.018])
        at = centre + axes[:, 1] * (half[1] + 0.05 - 0.02)  # its edge 2 cm inside the foot's side face
    rows = CollisionRows(StageBuilder(robot, SymbolicKinematics(robot.model)))
    foot = [i for i, (b, _) in enumerate(rows.edge_point_ids) if rows.geo.boxes[b].link == "LFoot"]
    for offset, caught in ((0.0, True), (0.10, False)):
        env = Environment(-1.0, 0.5, [Box("board", at + np.array([0.0, 0.0, offset]), size)])
        edges = dict(edge_boxes(env.boxes))
        plain = rows.values(q, env, {})["gap"]["board"]
        corners = [i for i, (b, _) in enumerate(rows.corner_ids) if rows.geo.boxes[b].link == "LFoot"]
        assert np.all(plain[1][corners] > 0.0), "the foot's corners alone keep their clearance"
        gap = rows.values(q, env, {}, edge_boxes=edges)["gap"]["board"]
        own = [k for k, (b, _) in enumerate(rows.edge_ids(edges["board"])) if rows.geo.boxes[b].link == "LFoot"]
        violated = bool(np.any(gap[1][foot] < 0.0) or np.any(gap[2][own] < 0.0))
        assert violated == caught, (case, offset)
        if caught and case == "board_corner_into_the_foot":
            assert np.all(gap[1][foot] > 0.0) and np.min(gap[2][own]) < -0.015  # only the board's own points see it
        bad = rows.violated([q], env, [{}], edge_boxes=edges)["board"]
        assert bool(bad.corners or bad.edges) == caught
        assert bool(rows.violated([q], env, [{}])["board"].corners) is False  # without edge rows: unseen
        # only the moving limb's boxes have edge rows: with the right leg moving, the left foot's are out
        right = rows.violated([q], env, [{}], edge_boxes=edges, edge_links={"RFoot"})["board"]
        assert not any(rows.geo.boxes[b].link == "LFoot" for b, _ in right.corners | right.edges)
        sel = rows.select([q], env, [{}], 0.05, edge_boxes=edges, edge_links={"LFoot"}, edge_near=0.02)["board"]
        near = {ij for ij, g in zip(rows.edge_ids(edges["board"]), gap[2]) if g < 0.02 and rows.geo.boxes[ij[0]].link == "LFoot"}
        assert sel.edges == near


def test_thin_boxes_get_edge_rows_by_default_and_every_box_with_edge_rows_on():
    """planner.edge_rows_thin (5 cm): a board (a ladder's tread, 18 mm) gets the edge rows with the
    defaults, a table block does not; edge_rows on: every box; no collision rows: none."""
    from toolbox.plan.options import PlannerOptions
    from toolbox.scene.environment import Box

    tread = Box("tread", [0.3, 0.0, 0.2], [0.26, 0.6, 0.018])
    table = Box("table", [0.5, 0.0, 0.11], [0.4, 0.8, 0.22])
    names = lambda o: [n for n, _ in o.edge_row_boxes([tread, table])]  # noqa: E731
    assert names(PlannerOptions()) == ["tread"]
    assert names(PlannerOptions(edge_rows=True)) == ["tread", "table"]
    assert names(PlannerOptions(edge_rows_thin=0.0)) == []
    assert names(PlannerOptions(collision=False, edge_rows=True)) == []
