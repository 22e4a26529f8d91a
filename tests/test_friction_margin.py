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


def test_without_the_margin_the_forces_reach_the_cone_edge_and_a_margin_judges_them(tmp_path):
    """With the margin turned off (0) the default climb's first kneeling posture pushes some force
    point to the edge of the friction cone (> 0.95 of mu); judged against a 20 % margin that
    posture fails, by friction_margin_excess, and the standing posture (vertical forces) passes."""
    scenario, plan, data = plan_first_stages({"planner.friction_margin": 0.0}, 4, tmp_path)
    assert plan.status == "complete", plan.failure
    ratios = _cone_ratios(data)
    edge = max(ratios, key=ratios.get)
    assert ratios[edge] > 0.95, ratios
    judged = copy.deepcopy(data)
    judged["planner"]["friction_margin"] = 0.2
    results = {r["name"]: r for r in check_plan_statics(judged, scenario.robot)}
    assert not results[edge]["passed"]
    assert any(f.startswith("friction_margin_excess") for f in results[edge]["failures"])
    assert results["stage0"]["passed"]


def test_the_default_plan_keeps_the_default_margin(default_plan):
    """The margin is on by default (0.1): every force point of every default posture within 0.9 mu
    by the independent computation, while the kneeling postures still lean on friction."""
    scenario, plan, paths, out = default_plan
    data = json.loads(paths["plan.json"].read_text())
    assert scenario.options.friction_margin == 0.1
    assert data["planner"]["friction_margin"] == 0.1
    ratios = _cone_ratios(data)
    assert max(ratios.values()) <= 0.9 + 1e-4, ratios
    assert max(ratios.values()) > 0.5, ratios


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


def test_the_friction_free_start_reaches_the_warm_solution_faster(tmp_path):
    """friction_free (solve without the margin, then with it from there): the default climb's
    stage 3 planned with corner rows only (planner.edge_rows off; with the edge rows warm_small_mu
    solves it at once), which warm_small_mu cannot solve with the margin, is solved by it, and
    reaches the posture that a plain warm start reaches after several times the iterations (the
    attempts planner.attempts [warm_small_mu, warm] without the continuation), within 1e-6 rad.
    Five stages: stage 3 then has its look-ahead knot (unloading what stage 4 breaks), as in the
    whole climb; as the last stage, without it, warm_small_mu solves it at once."""
    corners = {"planner.edge_rows": False}
    _, _, data = plan_first_stages(corners, 5, tmp_path / "continuation")
    stage3 = next(p for p in data["postures"] if p["name"] == "stage3")
    ran = [a for a in stage3["attempts"] if a["ran"]]
    assert [a["strategy"] for a in ran] == ["warm_small_mu", "friction_free"]
    assert not ran[0]["success"] and ran[1]["success"] and ran[1]["used"]
    _, _, warm = plan_first_stages({**corners, "planner.attempts": ["warm_small_mu", "warm"]}, 5, tmp_path / "warm")
    plain = next(p for p in warm["postures"] if p["name"] == "stage3")
    assert [a["strategy"] for a in plain["attempts"]] == ["warm_small_mu", "warm"] and plain["attempts"][-1]["success"]
    assert max(abs(plain["joints"][j] - stage3["joints"][j]) for j in plain["joints"]) < 1e-6
    assert plain["attempts"][-1]["iterations"] > 3 * ran[1]["iterations"]
