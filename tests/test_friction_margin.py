"""planner.friction_margin: the forces of postures and motion knots planned inside the cone of
(1 - margin) mu, judged from plan.json by an independent computation (the circular Coulomb cone
of each force point, here and in the statics check)."""
from __future__ import annotations

import copy
import json
from dataclasses import replace

import numpy as np
import pytest

from toolbox.app.scenario import ScenarioError, load_scenario
from toolbox.check.statics import check_plan_statics

from conftest import REPO


def _cone_ratios(data: dict) -> dict:
    """posture name -> the largest |f_t| / (mu f_n) of its force points, with the surfaces' normals
    and friction from plan.json's environment (numpy only: not the planner's rows)."""
    from toolbox.check.statics import environment_from_plan

    surfaces = environment_from_plan(data).surfaces()
    out = {}
    for post in data["postures"]:
        worst = 0.0
        for c in post["contacts"]:
            s = surfaces[c["surface"]]
            for p in c["points"]:
                f = np.asarray(p["force"], float)
                fn = f @ s.normal
                if np.linalg.norm(f) > 1e-3:
                    worst = max(worst, np.inf if fn <= 0 else np.linalg.norm(f - fn * s.normal) / (s.friction * fn))
        out[post["name"]] = worst
    return out


def test_the_default_plan_keeps_its_margin_and_a_larger_one_judges_it(default_plan):
    """The default climb (planner.friction_margin 0.1) keeps every force point within 0.9 mu, by
    the independent computation, and still leans on friction (> 0.8 mu somewhere, kneeling); the
    statics check passes it, and judged against a 20 % margin that posture fails by
    friction_margin_excess while standing (vertical forces) passes."""
    scenario, plan, paths, out = default_plan
    data = json.loads(paths["plan.json"].read_text())
    assert data["planner"]["friction_margin"] == 0.1
    ratios = _cone_ratios(data)
    edge = max(ratios, key=ratios.get)
    assert 0.8 < ratios[edge] <= 0.9 + 1e-4, ratios
    assert all(r["passed"] for r in check_plan_statics(data, scenario.robot))
    judged = copy.deepcopy(data)
    judged["planner"]["friction_margin"] = 0.2
    results = {r["name"]: r for r in check_plan_statics(judged, scenario.robot)}
    assert not results[edge]["passed"]
    assert any(f.startswith("friction_margin_excess") for f in results[edge]["failures"])
    assert results["stage0"]["passed"]


def test_planned_without_the_margin_the_forces_reach_the_cone_s_edge(tmp_path):
    """The default climb's first four stances (to the first kneeling one) planned with
    planner.friction_margin 0: some force point uses more than 0.95 of mu (the independent
    computation), inside the cone (the plain statics check passes), and the check judging the
    default margin fails it."""
    from toolbox.io.plan_json import plan_to_dict
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import plan_stages

    scenario = load_scenario(REPO / "scenarios" / "table_climb.yaml", {"planner.friction_margin": 0.0})
    assert scenario.options.friction_margin == 0.0
    options = replace(scenario.options, adaptation=False)
    plan = plan_stages(scenario.robot, SymbolicKinematics(scenario.robot.model), scenario.environment,
                       scenario.stages[:4], options)
    assert plan.status == "complete", plan.failure
    data = json.loads(json.dumps(plan_to_dict(plan, tmp_path)))
    ratios = _cone_ratios(data)
    edge = max(ratios, key=ratios.get)
    assert 0.95 < ratios[edge] <= 1.0 + 1e-4, ratios
    assert all(r["passed"] for r in check_plan_statics(data, scenario.robot))
    judged = copy.deepcopy(data)
    judged["planner"]["friction_margin"] = 0.1
    failed = {r["name"] for r in check_plan_statics(judged, scenario.robot) if not r["passed"]}
    assert edge in failed


@pytest.mark.parametrize("value", [1.0, -0.1, "a lot"])
def test_a_bad_friction_margin_names_the_key(value):
    with pytest.raises(ScenarioError, match="planner.friction_margin"):
        load_scenario(REPO / "scenarios" / "table_climb.yaml", {"planner.friction_margin": value})
