import pytest

from toolbox.app.scenario import ScenarioError, load_config, load_scenario, schema_markdown

from conftest import REPO


def test_docs_key_reference_is_current():
    text = (REPO / "docs" / "scenarios.md").read_text()
    assert text.endswith(schema_markdown()), "regenerate docs/scenarios.md from toolbox.app.scenario.schema_markdown()"


def test_every_scenario_validates():
    files = sorted((REPO / "scenarios").glob("*.yaml"))
    assert files
    for f in files:
        load_config(f)


def test_no_shipped_scenario_tunes_the_collision_slack():
    """The shipped scenarios plan with the defaults (issue "Any scenario climbs"): none sets
    planner.contact_slack or motion.contact_slack, and the default climb runs at the defaults."""
    from toolbox.motion.settings import MotionSettings
    from toolbox.plan.options import PlannerOptions

    import yaml

    for f in sorted((REPO / "scenarios").glob("*.yaml")):
        cfg = yaml.safe_load(f.read_text())  # as written, before the defaults fill it
        for section in ("planner", "motion"):
            assert "contact_slack" not in (cfg.get(section) or {}), f"{f.name}: {section}.contact_slack is set"
    sc = load_scenario(REPO / "scenarios" / "table_climb.yaml")
    assert sc.options.contact_slack == PlannerOptions().contact_slack == 0.005
    assert sc.motion.contact_slack == MotionSettings().contact_slack == 0.008


def test_default_scenario_loads():
    sc = load_scenario(REPO / "scenarios" / "table_climb.yaml")
    assert len(sc.stages) == 7 and sc.environment.box("table").size[2] == pytest.approx(0.22)
    assert {c.site for c in sc.stages[2].contacts} == {"l_foot", "r_foot", "l_hand", "r_hand", "l_elbow", "r_elbow"}


def _write(tmp_path, text):
    p = tmp_path / "s.yaml"
    p.write_text(text)
    return p


def test_bad_scenarios(tmp_path):
    with pytest.raises(ScenarioError, match=r"s.yaml:1: planner.solvr: unknown key \(did you mean 'planner.solver'\?\)"):
        load_config(_write(tmp_path, "planner: {solvr: ipopt}\n"))
    with pytest.raises(ScenarioError, match=r"s.yaml:4: environment.table.height: expected int/float/str, got list"):
        load_config(_write(tmp_path, "name: x\nenvironment:\n  table:\n    height: [1, 2]\n"))
    with pytest.raises(ScenarioError, match=r"s.yaml:3: YAML: does not parse: expected .,. or .\]."):
        load_config(_write(tmp_path, "planner:\n  solver: [ipopt\n"))
    with pytest.raises(ScenarioError, match=r"environment.friction: expected int/float, got str 'high'"):
        load_config(_write(tmp_path, "environment: {friction: high}\n"))
    with pytest.raises(ScenarioError, match="scenario file not found"):
        load_config(tmp_path / "none.yaml")
    p = _write(tmp_path, f"robot: {REPO / 'robots' / 'coman'}\nstages:\n  - contacts: [{{site: l_fot, surface: floor}}]\n")
    with pytest.raises(ScenarioError, match=r"stages\[0\].contacts\[0\].site: unknown contact site 'l_fot'"):
        load_scenario(p)
    p = _write(tmp_path, f"robot: {REPO / 'robots' / 'coman'}\nstages:\n  - contacts: []\n")
    with pytest.raises(ScenarioError, match=r"stages\[0\].contacts: a stage needs at least one contact"):
        load_scenario(p)
    p = _write(tmp_path, f"robot: {tmp_path / 'nowhere'}\nstages: []\n")
    with pytest.raises(ScenarioError, match="robot: .*robot.yaml not found"):
        load_scenario(p)
    p = _write(tmp_path, f"robot: {REPO / 'robots' / 'coman'}\ndemonstration: {{file: missing.mcap}}\n")
    with pytest.raises(ScenarioError, match="demonstration.file: .*missing.mcap: file: not found"):
        load_scenario(p)


def test_degenerate_scenarios_are_refused(tmp_path):
    """Inputs that used to validate or blame the wrong file (issue 29 item 5): no stages, a site
    twice in one stage, a NaN or infinite number anywhere, a non-finite explicit reference."""
    robot = REPO / "robots" / "coman"
    with pytest.raises(ScenarioError, match=r"s.yaml: stages: expected at least one stage .*empty list"):
        load_scenario(_write(tmp_path, f"robot: {robot}\nstages: []\n"))
    twice = (f"robot: {robot}\nstages:\n  - contacts:\n      - {{site: l_foot, surface: floor}}\n"
             "      - {site: r_foot, surface: floor}\n      - {site: l_foot, surface: floor}\n")
    with pytest.raises(ScenarioError, match=r"stages\[0\].contacts\[2\].site: site 'l_foot' is listed twice"):
        load_scenario(_write(tmp_path, twice))
    bad_ref = f"robot: {robot}\nstages:\n  - contacts: [{{site: l_foot, surface: floor, reference: [0, .nan, 0]}}]\n"
    with pytest.raises(ScenarioError, match=r"stages\[0\].contacts\[0\].reference: expected finite"):
        load_scenario(_write(tmp_path, bad_ref))
    # a NaN table height is the scenario's fault, named before the demonstration is retargeted
    default = (REPO / "scenarios" / "table_climb.yaml").read_text().replace("height: 0.22", "height: .nan")
    default = default.replace("robot: ../robots/coman", f"robot: {robot}")
    default = default.replace("file: demos/", f"file: {REPO / 'scenarios' / 'demos'}/")
    assert ".nan" in default
    with pytest.raises(ScenarioError, match=r"s.yaml:\d+: environment.table.height: expected a finite number, got nan"):
        load_scenario(_write(tmp_path, default))
    with pytest.raises(ScenarioError, match=r"planner.stability_margin: expected a finite number, got inf"):
        load_config(_write(tmp_path, "planner: {stability_margin: .inf}\n"))


def test_progress_bar_counts_postures_once(capsys):
    """An adaptation that solves a posture again does not push the bar past its total."""
    from types import SimpleNamespace

    from toolbox.cli import _Progress

    bar = _Progress()
    bar.total = 3
    sol = SimpleNamespace(success=True, iterations=4, time_s=0.01)
    for name in ("stage0", "stage1", "stage1", "stage2", "stage2b"):
        bar(SimpleNamespace(name=name, solution=sol))
    lines = capsys.readouterr().err.splitlines()
    assert [line.split("]")[1].split()[0] for line in lines] == ["1/3", "2/3", "2/3", "3/3", "4/4"]
    assert "(again)" in lines[2] and "(again)" not in lines[1]


def test_cli_validate(tmp_path, capsys):
    from toolbox.cli import main

    assert main(["validate", str(REPO / "scenarios" / "table_climb.yaml")]) == 0
    out = capsys.readouterr().out
    assert "valid; robot coman, 7 stages" in out and "l_elbow@table" in out
    bad = _write(tmp_path, "environment: {tabel: {height: 0.3}}\n")
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "s.yaml:1: environment.tabel: unknown key (did you mean 'environment.table'?)" in err


def test_environment_boxes_and_their_errors(tmp_path):
    """environment.boxes replaces the table with any number of boxes; a bad entry names the file,
    the key and what was expected."""
    body = f"""name: two_boxes
robot: {REPO / 'robots' / 'coman'}
environment:
  boxes:
    - {{name: step, center: [0.4, 0.0, 0.05], size: [0.3, 0.8, 0.1]}}
    - {{name: table, center: [0.8, 0.0, 0.15], size: [0.4, 0.8, 0.3], friction: 0.7}}
stages:
  - name: stand
    contacts:
      - {{site: l_foot, surface: floor, reference: [0.0, 0.08, 0.0]}}
      - {{site: r_foot, surface: step, reference: null}}
"""
    f = tmp_path / "two.yaml"
    f.write_text(body)
    sc = load_scenario(f)
    assert [b.name for b in sc.environment.boxes] == ["step", "table"]
    assert sc.environment.box("table").friction == 0.7 and "step.front" in sc.environment.surfaces()
    f.write_text(body.replace("size: [0.3, 0.8, 0.1]", "size: [0.3, -0.8, 0.1]"))
    with pytest.raises(ScenarioError, match=r"two.yaml.*environment.boxes\[0\].size"):
        load_scenario(f)
