"""The cost registry (toolbox.nlp.registry) and the motion's coupling terms (toolbox.motion.terms):
every cost's weight is an option generated from its registry line, its switch removes it, bad
lines are refused; the coupling terms' CasADi values equal their numpy references; the term list
in docs/method.md is the generated one."""
from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from toolbox.errors import ToolboxError
from toolbox.motion import terms as MT
from toolbox.motion.settings import MotionSettings
from toolbox.nlp import costs, registry
from toolbox.nlp.stage import StageStructure, knot_terms, stage_terms
from toolbox.plan.options import PlannerOptions

from conftest import REPO

STRUCTURE = StageStructure((("l_foot", True), ("r_hand", False)), ("floor", "table"), ("table",))


def _defaults(cls) -> dict:
    return {f.name: f.default for f in dataclasses.fields(cls)}


def test_every_cost_weight_is_an_option_with_the_registry_default():
    planner, motion = _defaults(PlannerOptions), _defaults(MotionSettings)
    for name, e in registry.COSTS.items():
        for section, fields in (("planner", planner), ("motion", motion)):
            if section in e.weights:
                assert fields[f"w_{name}"] == e.weights[section], (section, name)
            else:
                assert f"w_{name}" not in fields, (section, name)
    for name, entry in MT.COUPLING.items():
        if entry.weight is not None:
            assert motion[f"w_{name}"] == entry.weight
    keys = {f.metadata["key"] for f in dataclasses.fields(PlannerOptions)}
    assert {"weights.stability", "weights.tracking", "weights.posture", "weights.force"} <= keys


def test_weights_from_options_zero_the_costs_a_section_does_not_weight():
    w = registry.weights_from(MotionSettings(w_posture=0.5), "motion")
    assert set(w) == set(registry.COSTS)
    assert {k: w[k] for k in ("stability", "tracking", "posture", "force")} == \
        {"stability": 0.0, "tracking": 0.0, "posture": 0.5, "force": 0.001}
    assert registry.weights_from(PlannerOptions(), "planner", tracking=0.0)["tracking"] == 0.0


def test_the_switch_removes_a_cost_and_its_constraint_partner(robot, monkeypatch):
    from toolbox.nlp.stage import StageBuilder
    from toolbox.kinematics import SymbolicKinematics

    geometry = StageBuilder(robot, SymbolicKinematics(robot.model)).geometry
    names = [t.name for t in stage_terms(robot, STRUCTURE, geometry)]
    known = ["stability", "tracking_legs", "tracking_arms", "priority", "posture", "force"]
    assert [n for n in names if n in known] == known  # in registry order, the priority after the tracking
    monkeypatch.setitem(registry.COSTS, "tracking", dataclasses.replace(registry.COSTS["tracking"], active=False))
    monkeypatch.setitem(registry.COSTS, "force", dataclasses.replace(registry.COSTS["force"], active=False))
    names = [t.name for t in stage_terms(robot, STRUCTURE, geometry)]
    assert [n for n in names if n in known] == ["stability", "posture"]
    knot = [t.name for t in knot_terms(robot, STRUCTURE, geometry, None, None, None)]
    assert "posture" in knot and "force" not in knot


def test_bad_registry_lines_are_refused(monkeypatch):
    monkeypatch.setattr(registry, "COSTS", dict(registry.COSTS))
    with pytest.raises(ToolboxError, match="not a CostTerm subclass"):
        registry.add_cost("nothing", dict, {"planner": 1.0}, ("stance",))
    with pytest.raises(ToolboxError, match=r"Posture.weight_name is 'posture', expected 'upright'"):
        registry.add_cost("upright", costs.Posture, {"planner": 1.0}, ("stance",))
    with pytest.raises(ToolboxError, match="unknown scope 'segment'; allowed: stance, unload, knot"):
        registry.add_cost("posture", costs.Posture, {"planner": 1.0}, ("segment",))


def test_coupling_terms_against_their_numpy_references():
    """The symbolic coupling costs and step rows, evaluated at random knot matrices, equal the
    numpy references; the acceleration needs three knots."""
    rng = np.random.default_rng(4)
    nq, nf, n = 9, 6, 5
    points = [("l_foot", "a"), ("r_hand", "c")]
    Q, F = rng.normal(size=(nq, n)), rng.normal(size=(nf, n))
    Qs, Fs = ca.SX.sym("Q", nq, n), ca.SX.sym("F", nf, n)
    d = MT.matrix_differences(Qs, Fs)
    terms = MT.coupling_terms(points, 300.0)
    assert [type(t).__name__ for t in terms] == ["Velocity", "ForceRate", "Acceleration", "StepLimits"]
    for t in terms[:3]:
        got = float(ca.Function("v", [Qs, Fs], [t.value(d)])(Q, F))
        assert got == pytest.approx(t.reference(Q, F), rel=1e-12), t.name
    dq = np.diff(Q, axis=1)
    assert terms[0].reference(Q, F) == pytest.approx(np.sum(dq ** 2))
    assert terms[2].reference(Q, F) == pytest.approx(np.sum(np.diff(dq, axis=1) ** 2))
    assert terms[2].reference(Q[:, :2], F[:, :2]) == 0.0
    steps = terms[3]
    values = {"step_joint": 0.05, "step_base": 0.01, "step_force": 15.0}
    lim = tuple(ca.SX(values[s.name]) for s in steps.parameters())
    rows = ca.Function("r", [Qs, Fs], [ca.horzcat(*[steps.rows(d.dq[:, i], d.df[:, i], lim) for i in range(n - 1)])])
    ref = steps.reference(Q, F, values)
    np.testing.assert_allclose(np.array(rows(Q, F)), ref, rtol=1e-12)
    # by hand: site l_foot's load change over the first interval (force point 0's normal component)
    assert ref[-2, 0] == pytest.approx(300.0 * (F[2, 1] - F[2, 0]) / 15.0)
    assert ref.shape == (nq - 7 + 3 + 2, n - 1)


def test_method_md_lists_the_registered_terms():
    text = (REPO / "docs" / "method.md").read_text()
    block = registry.terms_markdown(MT.coupling_table())
    assert block in text, "regenerate docs/method.md's term list: toolbox.nlp.registry.terms_markdown(" \
                          "toolbox.motion.terms.coupling_table())"
    for e in registry.COSTS.values():
        assert f"`{e.cls.__name__}`" in block
    for c in registry.constraint_classes():
        assert f"`{c.__name__}`" in block


def test_a_missing_weight_names_the_cost(robot):
    from toolbox.nlp.term import StageInputs
    from toolbox.scene.environment import Environment

    inputs = StageInputs(robot, Environment(0.0, 0.5, []), (), robot.q_home.copy(), {"posture": 0.01}, {})
    with pytest.raises(ToolboxError, match=r"no weight for the cost 'force' \(weights given: posture\)"):
        costs.ForceRegularisation().bind(inputs)


def test_regenerating_the_docs_changes_nothing_when_current(tmp_path):
    """toolbox.app.docs rewrites only the generated parts: on current docs nothing changes; a stale
    term list is rewritten to the generated one and the rest of the file is kept."""
    import shutil

    from toolbox.app.docs import regenerate

    for name in ("scenarios.md", "method.md"):
        shutil.copy(REPO / "docs" / name, tmp_path / name)
    assert regenerate(tmp_path) == []
    text = (tmp_path / "method.md").read_text()
    (tmp_path / "method.md").write_text(text.replace("| `posture` | `Posture` |", "| `posture` | `Old` |"))
    assert regenerate(tmp_path) == [tmp_path / "method.md"]
    assert (tmp_path / "method.md").read_text() == text


def test_coupling_terms_against_loops_written_out():
    """Independent of the terms' own differences: the costs and the step rows computed with plain
    loops over intervals and force points (sites grouped by name here, not by StepLimits)."""
    rng = np.random.default_rng(9)
    nq, n = 10, 6
    points = [("r_hand", "p0"), ("l_foot", "a"), ("r_hand", "p1"), ("l_foot", "b")]
    Q, F = rng.normal(size=(nq, n)), rng.normal(size=(3 * len(points), n))
    vel = sum(float(np.sum((Q[:, k + 1] - Q[:, k]) ** 2)) for k in range(n - 1))
    acc = sum(float(np.sum((Q[:, k + 1] - 2 * Q[:, k] + Q[:, k - 1]) ** 2)) for k in range(1, n - 1))
    rate = sum(float(np.sum((F[:, k + 1] - F[:, k]) ** 2)) for k in range(n - 1))
    v, r, a, steps = MT.coupling_terms(points, 250.0)
    Qs, Fs = ca.SX.sym("Q", nq, n), ca.SX.sym("F", 3 * len(points), n)
    d = MT.matrix_differences(Qs, Fs)
    for term, want in ((v, vel), (a, acc), (r, rate)):
        got = float(ca.Function("c", [Qs, Fs], [term.value(d)])(Q, F))
        assert got == pytest.approx(want, rel=1e-12) and term.reference(Q, F) == pytest.approx(want, rel=1e-12)
    limits = {"step_joint": 0.1, "step_base": 0.02, "step_force": 20.0}
    rows = steps.reference(Q, F, limits)
    for k in range(n - 1):
        dq = Q[:, k + 1] - Q[:, k]
        want = list(dq[7:] / 0.1) + list(dq[:3] / 0.02)
        for site in ("l_foot", "r_hand"):  # sorted by name
            load = sum(250.0 * (F[3 * j + 2, k + 1] - F[3 * j + 2, k]) for j, (s, _) in enumerate(points) if s == site)
            want.append(load / 20.0)
        np.testing.assert_allclose(rows[:, k], want, rtol=1e-12)
