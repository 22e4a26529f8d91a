"""Shared fixtures. Paths are resolved from this file, never from the working directory."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
REFERENCE_COMAN = REPO.parent / "shared" / "reference" / "coman" / "coman.urdf"


@pytest.fixture(scope="session")
def robot():
    from toolbox.model.robot import Robot

    return Robot.load(REPO / "robots" / "coman")


@pytest.fixture(scope="session")
def reference_model():
    if not REFERENCE_COMAN.is_file():
        pytest.skip(f"COMAN reference description not found at {REFERENCE_COMAN} (../shared/reference absent)")
    import pinocchio as pin

    return pin.buildModelFromUrdf(str(REFERENCE_COMAN), pin.JointModelFreeFlyer())


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def plan_quietly(scenario, out, overrides: dict | None = None):
    """``plan_scenario`` with its warnings (filled marker gaps, inferred axes) silenced:
    (scenario, plan, paths)."""
    import warnings

    from toolbox.app.pipeline import plan_scenario

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return plan_scenario(scenario, out, overrides=overrides)


@pytest.fixture(scope="session")
def default_plan(tmp_path_factory):
    """The default scenario's postures planned once per session (the motion off: the whole climb
    runs in CI through the README's command): (scenario, plan, paths, out_dir)."""
    out = tmp_path_factory.mktemp("default_plan")
    scenario, plan, paths = plan_quietly(REPO / "scenarios" / "table_climb.yaml", out, {"motion.enabled": False})
    return scenario, plan, paths, out


@pytest.fixture(scope="session")
def shift_weight_planned(tmp_path_factory):
    """The shift-weight scenario planned with its motion, once per session: (scenario, plan, paths);
    tests that execute it write check.json beside plan.json."""
    scenario, plan, paths = plan_quietly(REPO / "scenarios" / "shift_weight.yaml", tmp_path_factory.mktemp("shift_weight"))
    assert plan.success and plan.motion_plan["success"], plan.failure
    return scenario, plan, paths


@pytest.fixture(scope="session")
def shift_weight_plan(shift_weight_planned):
    """The shift-weight scenario's plan.json (see shift_weight_planned)."""
    return shift_weight_planned[2]["plan.json"]


def plan_first_stages(overrides: dict, n: int, out) -> tuple:
    """The default climb's first ``n`` stages planned (stances only, no adaptation) with the
    scenario ``overrides``: (scenario, plan, plan.json dict written to ``out`` and read back)."""
    import json
    from dataclasses import replace

    from toolbox.app.scenario import load_scenario
    from toolbox.io.plan_json import plan_to_dict
    from toolbox.kinematics import SymbolicKinematics
    from toolbox.plan import plan_stages

    scenario = load_scenario(REPO / "scenarios" / "table_climb.yaml", overrides)
    plan = plan_stages(scenario.robot, SymbolicKinematics(scenario.robot.model), scenario.environment,
                       scenario.stages[:n], replace(scenario.options, adaptation=False))
    return scenario, plan, json.loads(json.dumps(plan_to_dict(plan, Path(out))))


def scenario_copy(tmp_path, name: str, extra: str = "") -> Path:
    """A packaged scenario copied to ``tmp_path`` with absolute paths (and ``extra`` YAML appended)."""
    text = (REPO / "scenarios" / f"{name}.yaml").read_text()
    text = text.replace("../robots/", str(REPO / "robots") + "/").replace("demos/", str(REPO / "scenarios" / "demos") + "/")
    path = tmp_path / f"{name}.yaml"
    path.write_text(text + extra)
    return path
