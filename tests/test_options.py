"""PlannerOptions validate on construction; the scenario schema and the CLI flags come from them."""
from __future__ import annotations

import pytest

from toolbox.plan.options import OptionError, PlannerOptions, planner_schema

from conftest import REPO


@pytest.mark.parametrize("kwargs, message", [
    ({"priorities": "hrad"}, "planner.priorities: unknown value 'hrad' (did you mean 'hard'?); allowed: soft, hard"),
    ({"mode": "papr"}, "planner.mode: unknown value 'papr' (did you mean 'paper'?); allowed: nlp, paper"),
    ({"solver": "ipopt-lbgfs"}, "planner.solver: unknown value 'ipopt-lbgfs' (did you mean 'ipopt-lbfgs'?); allowed: ipopt, ipopt-lbfgs, sqpmethod"),
    ({"attempts": ["warm", "colision_free"]}, "planner.attempts[1]: unknown value 'colision_free' (did you mean 'collision_free'?)"),
    ({"attempts": []}, "planner.attempts: give at least one initialisation strategy"),
    ({"w_tracking": -1.0}, "planner.weights.tracking: expected a number >= 0.0, got -1.0"),
    ({"transitions": "yes"}, "planner.transitions: expected bool, got str 'yes'"),
    ({"margin": True}, "planner.margin: expected number, got bool True"),
    ({"torque_limits": {"LKneeSag": 0}}, "planner.torque_limits.LKneeSag: expected a positive torque [N m], got 0"),
    ({"warm_mu_init": 0}, "planner.warm_mu_init: expected a number >= 1e-12, got 0"),
    ({"stall_iterations": -1}, "planner.stall_iterations: expected a number >= 0, got -1"),
    ({"stall_iterations": 2.5}, "planner.stall_iterations: expected integer, got float 2.5"),
    ({"phases": {1: 3}}, "planner.phases.1: expected a stage index >= 0 -> 1 or 2"),
])
def test_bad_options_name_the_key_and_the_allowed_values(kwargs, message):
    with pytest.raises(OptionError) as err:
        PlannerOptions(**kwargs)
    assert message in str(err.value)


def test_defaults_are_valid_and_every_field_is_in_the_schema():
    from dataclasses import fields

    o = PlannerOptions()
    schema = planner_schema()
    for f in fields(o):
        node = schema
        for part in f.metadata["key"].split("."):
            node = node[part]
        assert node[1] == getattr(o, f.name), f.name


def test_scenario_typo_names_the_file_line_and_allowed_values(tmp_path):
    from toolbox.app.scenario import ScenarioError, load_scenario

    text = (REPO / "scenarios" / "table_climb.yaml").read_text()
    assert "planner:" in text
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("planner:", "planner:\n  priorities: hrad", 1)
                   .replace("demos/", str(REPO / "scenarios" / "demos") + "/")
                   .replace("../robots/", str(REPO / "robots") + "/"))
    with pytest.raises(ScenarioError) as err:
        load_scenario(bad)
    msg = str(err.value)
    line = 1 + text.replace("planner:", "planner:\n  priorities: hrad", 1).splitlines().index("  priorities: hrad")
    assert f"bad.yaml:{line}: planner.priorities: unknown value 'hrad' (did you mean 'hard'?); allowed: soft, hard" in msg


def test_cli_flags_come_from_the_options(capsys):
    from toolbox.cli import build_parser

    help_text = build_parser().parse_args.__self__.format_help()  # the parser itself
    assert "run" in help_text
    for cmd in ("run", "plan"):
        sub = build_parser()
        with pytest.raises(SystemExit) as ex:
            sub.parse_args([cmd, "--help"])
        assert ex.value.code == 0
        out = capsys.readouterr().out
        for flag, values in (("--solver", "ipopt"), ("--mode", "paper"), ("--priorities", "hard")):
            assert flag in out and values in out, (cmd, flag)
