"""A climb run's results table for the docs (toolbox.app.record, ``climb run --markdown``): the
steps a foot stands on, how far the execution tracked the plan, the table's rows; the CLI checks
the block exists before it runs; docs/demonstrations.md holds the ladder's block."""
from __future__ import annotations

import pytest

from conftest import REPO


def _stage(i, name, contacts):
    return {"index": i, "name": name, "contacts": [{"site": s, "surface": b} for s, b in contacts]}


def test_the_steps_are_the_boxes_a_foot_stands_on_in_stage_order(robot):
    from toolbox.app.record import steps_of

    plan = {"stages": [
        _stage(0, "s0", [("l_foot", "floor"), ("r_foot", "floor")]),
        _stage(2, "s2", [("l_foot", "step2.top"), ("r_foot", "step1"), ("l_knee", "step3")]),
        _stage(1, "s1", [("l_foot", "floor"), ("r_foot", "step1"), ("l_hand", "hold1")]),
        _stage(3, "s3", [("l_foot", "step2"), ("r_foot", "step2")])]}
    # knees and hands do not count; a box counts once, at the first stage a foot is on it
    assert steps_of(plan, robot) == [(1, "step1"), (2, "step2")]


def _seg(name, dev, reached=True, kind="swing"):
    return {"name": name, "kind": kind, "reached": reached, "max_base_deviation_m": dev}


def test_the_execution_record_says_how_far_it_tracked_and_where_it_left_the_plan():
    from toolbox.app.record import _execution

    stage_of = {"s0": 0, "s1": 1, "s2": 2}
    steps = [(1, "step1"), (2, "step2")]
    ex = {"executed": False, "executed_through": "s1", "max_base_deviation_m": 0.4, "final_base_error_m": 0.3,
          "settings": {"max_base_deviation_m": 0.05}, "reasons": ["fell"],
          "segments": [_seg("s0->s1/swing:r_foot", 0.004), _seg("s1->s2/shift", 0.007),
                       _seg("s1->s2/swing:l_foot", 0.096), _seg("s1->s2/place:l_foot", 0.0, reached=False),
                       _seg("hold", 0.0, kind="hold")],
          "grasps": [{"max_force_N": 150.0}, {"max_force_N": 90.0}]}
    rec = _execution(ex, stage_of, steps)
    assert rec["steps_executed"] == ["step1"] and rec["through"] == "s1"
    assert rec["lost_in"] == "s1->s2/swing:l_foot" and rec["lost_deviation_mm"] == pytest.approx(96.0)
    assert rec["tracked_within_mm"] == pytest.approx(7.0) and rec["grip_max_N"] == 150.0
    done = _execution({**ex, "executed": True, "reasons": []}, stage_of, steps)
    assert done["steps_executed"] == ["step1", "step2"] and done["lost_in"] is None


def _record(executed: bool):
    from toolbox.app.record import _execution

    ex = {"executed": executed, "executed_through": None if executed else "s1", "max_base_deviation_m": 0.3,
          "final_base_error_m": 0.2, "settings": {"max_base_deviation_m": 0.05}, "reasons": [] if executed else ["x"],
          "segments": [_seg("s0->s1/swing:r_foot", 0.004), _seg("s1->s2/swing:l_foot", 0.3)], "grasps": []}
    summary = {"passed": 9, "total": 10, "failing": {"s1->s2/swing:l_foot": {"count": 1, "failures": ["deepest_frame_m"]}}}
    return {"steps": ["step1", "step2"], "steps_planned": ["step1", "step2"],
            "stances": {"passed": 3, "total": 3, "longest": {"name": "s1", "iterations": 400, "time_s": 12.0}},
            "transitions": {"passed": 2, "total": 2, "longest": None},
            "adaptations": [{"stage": 2, "rule": "via_stance", "outcome": "solved", "kept": True}],
            "statics_postures": {"passed": 5, "total": 5, "failing": {}}, "statics_knots": summary,
            "motion": {"planned": 2, "segments": 2, "duration_s": 4.0, "plan_s": 30.0, "failure": None},
            "overlap": {"knots_over_1mm": 1, "worst_m": 0.087, "worst_pair": "r_foot@step2", "worst_knot": "s1->s2#3"},
            "holds": {"passed": 5, "total": 5, "drift_mm": 0.7, "slip_mm": 1.4},
            "execution": _execution(ex, {"s0": 0, "s1": 1, "s2": 2}, [(1, "step1"), (2, "step2")]),
            "run_timings": {"total_s": 100.0, "plan_s": 20.0, "motion_s": 30.0, "checks_s": 10.0,
                            "execution_video_s": 30.0, "figures_s": 10.0}}


def test_the_table_states_what_the_record_holds_and_the_count_reads_back():
    from toolbox.app.record import read_steps_executed, record_markdown

    text = record_markdown(_record(False), "climb run x.yaml --markdown d.md", "2026-12-24")
    assert text.startswith("Measured by `climb run x.yaml --markdown d.md` (2026-12-24; 100 s: stances 20 s")
    assert "| steps (boxes a foot stands on) | 2 of 2 planned (step1, step2); 1 executed (step1) |" in text
    assert "9 of 10 motion knots pass: failing `s1->s2/swing:l_foot` (1: deepest_frame_m)" in text
    assert "the deepest 87.0 mm, r_foot@step2" in text and "stage 2 `via_stance`: solved" in text
    assert "tracked the plan through **s1**; the base within 4.0 mm of the plan until `s1->s2/swing:l_foot` " \
           "deviates 300 mm" in text
    doc = f"before\n<!-- climb run x -->\n{text}<!-- /climb run x -->\nafter"
    assert read_steps_executed(doc, "climb run x") == 1
    full = record_markdown(_record(True), "c", "d")
    assert read_steps_executed(f"<!-- b -->{full}<!-- /b -->", "b") == 2 and "executed: worst base deviation" in full
    assert read_steps_executed(doc, "climb run y") is None


def test_climb_run_markdown_without_the_block_fails_before_planning(tmp_path, capsys):
    from toolbox.cli import main

    page = tmp_path / "page.md"
    page.write_text("# no block here\n")
    code = main(["run", str(REPO / "scenarios" / "step_up.yaml"), "--out", str(tmp_path / "out"),
                 "--markdown", str(page)])
    assert code == 2
    err = capsys.readouterr().err
    assert "page.md" in err and "<!-- climb run step_up -->" in err
    assert not (tmp_path / "out").exists()
    # given twice: a page with the wall-time block alone is accepted, the one with neither named
    readme = tmp_path / "README.md"
    readme.write_text("(<!-- climb run step_up: wall time -->\n<!-- /climb run step_up: wall time -->)\n")
    code = main(["run", str(REPO / "scenarios" / "step_up.yaml"), "--out", str(tmp_path / "out"),
                 "--markdown", str(readme), "--markdown", str(page)])
    err = capsys.readouterr().err
    assert code == 2 and "page.md: no '<!-- climb run step_up -->'" in err and "README.md" not in err
    assert not (tmp_path / "out").exists()


def test_the_readme_run_time_and_the_performance_table_come_from_one_run():
    """The README's run-time sentence and docs/performance.md's default-run table are the blocks
    one `climb run --markdown README.md --markdown docs/performance.md` wrote: the same command,
    date and wall times in both."""
    import re

    readme = (REPO / "README.md").read_text()
    perf = (REPO / "docs" / "performance.md").read_text()

    def block(doc, name):
        a, b = doc.index(f"<!-- {name} -->") + len(f"<!-- {name} -->"), doc.index(f"<!-- /{name} -->")
        return doc[a:b].strip()

    sentence = block(readme, "climb run table_climb: wall time")
    table = block(perf, "climb run table_climb")
    m = re.fullmatch(r"(\d+ s: stances \d+ s, motion \d+ s, checks \d+ s, execution and video \d+ s, figures \d+ s) "
                     r"\(`(climb run scenarios/table_climb\.yaml[^`]*)`, (\d{4}-\d\d-\d\d)\)", sentence)
    assert m, sentence
    times, command, date = m.groups()
    assert "--markdown README.md" in command and "--markdown docs/performance.md" in command
    assert table.startswith(f"Measured by `{command}` ({date}; {times}):")
    assert "| execution (PyBullet) | executed:" in table


def test_the_ladder_page_holds_the_ladder_runs_generated_block():
    from toolbox.app.record import read_steps_executed, record_block_name

    doc = (REPO / "docs" / "demonstrations.md").read_text()
    name = record_block_name("scenarios/step_ladder_cmu.yaml")
    assert name == "climb run step_ladder_cmu"
    block = doc[doc.index(f"<!-- {name} -->"):doc.index(f"<!-- /{name} -->")]
    assert "Measured by `climb run scenarios/step_ladder_cmu.yaml --markdown docs/demonstrations.md`" in block
    assert read_steps_executed(doc, name) is not None


def test_failing_knots_are_grouped_by_their_segment():
    from toolbox.app.record import _statics_summary

    results = [{"name": "a->b/swing:r_foot@k10", "passed": False, "failures": ["deepest_frame_m=0.008"]},
               {"name": "a->b/swing:r_foot@k11", "passed": False, "failures": ["deepest_frame_m=0.01", "cop_m=1"]},
               {"name": "a->b/shift@k2", "passed": True, "failures": []},
               {"name": "b->c/swing:l_foot@k3", "passed": False, "failures": ["friction_ratio=0.9"]}]
    s = _statics_summary(results)
    assert (s["passed"], s["total"]) == (1, 4)
    assert s["failing"] == {"a->b/swing:r_foot": {"count": 2, "failures": ["cop_m", "deepest_frame_m"]},
                            "b->c/swing:l_foot": {"count": 1, "failures": ["friction_ratio"]}}


def test_climb_run_writes_the_record_of_its_plan_into_the_block(shift_weight_plan, tmp_path):
    """What `climb run --markdown` does after the run (toolbox.cli.write_run_record), on a
    planned and executed motion: the block is replaced, the rest of the page kept."""
    import json

    from toolbox.app.record import read_steps_executed
    from toolbox.cli import write_run_record
    from toolbox.model.robot import plan_with_robot
    from toolbox.sim.pybullet_check import CheckSettings, check_plan

    plan, robot = plan_with_robot(shift_weight_plan)
    check = check_plan(plan, robot, CheckSettings(replay=False))
    (shift_weight_plan.parent / "check.json").write_text(json.dumps(check, default=float))
    page = tmp_path / "page.md"
    page.write_text("# title\n<!-- climb run shift_weight -->\nold text\n<!-- /climb run shift_weight -->\ntail\n")
    write_run_record(page, "climb run shift_weight", shift_weight_plan, "climb run shift_weight --markdown page.md")
    text = page.read_text()
    assert text.startswith("# title\n<!-- climb run shift_weight -->\nMeasured by `climb run shift_weight --markdown")
    assert "old text" not in text and text.endswith("<!-- /climb run shift_weight -->\ntail\n")
    assert "| motion | 2 of 2 segments plan" in text and "motion knots pass" in text
    assert ("| execution (PyBullet) | executed:" in text) == bool(check["execution"]["executed"])
    assert read_steps_executed(text, "climb run shift_weight") is None  # no box a foot stands on
    # the README's sentence: the wall time per phase from check.json's run_timings, alone in its block
    from toolbox.errors import ToolboxError

    readme = tmp_path / "README.md"
    readme.write_text("It takes (<!-- climb run shift_weight: wall time -->\nold\n"
                      "<!-- /climb run shift_weight: wall time -->) on 2 cores.\n")
    with pytest.raises(ToolboxError, match="check.json: no run_timings"):
        write_run_record(readme, "climb run shift_weight: wall time", shift_weight_plan, "cmd", sentence=True)
    check["run_timings"] = {"plan_s": 20.4, "motion_s": 49.2, "checks_s": 12.0, "execution_video_s": 27.0,
                            "robustness_s": 0.0, "figures_s": 6.1, "total_s": 119.3}
    (shift_weight_plan.parent / "check.json").write_text(json.dumps(check, default=float))
    write_run_record(readme, "climb run shift_weight: wall time", shift_weight_plan, "cmd", sentence=True)
    text = readme.read_text()
    assert text.startswith("It takes (<!-- climb run shift_weight: wall time -->\n119 s: stances 20 s, motion 49 s, "
                           "checks 12 s, execution and video 27 s, figures 6 s (`cmd`, 20")
    assert text.endswith("<!-- /climb run shift_weight: wall time -->) on 2 cores.\n") and "old" not in text
