"""planner.friction_margin: the forces of postures and motion knots planned inside the cone of
(1 - margin) mu, judged from plan.json by an independent computation (the circular Coulomb cone
of each force point, here and in the statics check)."""
from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from toolbox.app.scenario import ScenarioError, load_scenario
from toolbox.check.statics import check_plan_statics

from conftest import REPO, plan_first_stages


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


def test_the_default_plan_uses_the_whole_cone_and_a_margin_judges_it(default_plan):
    """Without a margin the default climb's kneeling postures push some force point to the edge of
    the friction cone (> 0.95 of mu); judged against a 20 % margin those postures fail, by
    friction_margin_excess, and postures with no tangential load pass."""
    scenario, plan, paths, out = default_plan
    data = json.loads(paths["plan.json"].read_text())
    ratios = _cone_ratios(data)
    edge = max(ratios, key=ratios.get)
    assert ratios[edge] > 0.95, ratios
    judged = copy.deepcopy(data)
    judged["planner"]["friction_margin"] = 0.2
    results = {r["name"]: r for r in check_plan_statics(judged, scenario.robot)}
    assert not results[edge]["passed"]
    assert any(f.startswith("friction_margin_excess") for f in results[edge]["failures"])
    assert results["stage0"]["passed"]  # standing: vertical forces


def test_planned_with_a_margin_every_force_keeps_it(tmp_path):
    """The default climb's first four stances (to the first kneeling one) planned with a 20 %
    friction margin: every force point within 0.8 mu, by the independent computation, and the
    statics check passes them with the margin."""
    scenario, plan, data = plan_first_stages({"planner.friction_margin": 0.2}, 4, tmp_path)
    assert scenario.options.friction_margin == 0.2
    assert plan.status == "complete", plan.failure
    assert data["planner"]["friction_margin"] == 0.2
    ratios = _cone_ratios(data)
    assert max(ratios.values()) <= 0.8 + 1e-4, ratios
    assert max(ratios.values()) > 0.5  # the kneeling stances still lean on friction
    results = check_plan_statics(data, scenario.robot)
    assert all(r["passed"] for r in results), [(r["name"], r["failures"]) for r in results if not r["passed"]]


@pytest.mark.parametrize("value", [1.0, -0.1, "a lot"])
def test_a_bad_friction_margin_names_the_key(value):
    with pytest.raises(ScenarioError, match="planner.friction_margin"):
        load_scenario(REPO / "scenarios" / "table_climb.yaml", {"planner.friction_margin": value})
