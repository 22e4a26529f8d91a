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
