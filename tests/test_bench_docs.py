"""docs/performance.md's planner tables and docs/method.md's exact-vs-L-BFGS sentence are what
docs/bench-results.json says (written by `climb bench --json ... --markdown ...`); the values are
not judged here (no timed tests), only that the docs and the measurement agree."""
from __future__ import annotations

import json

import pytest

from toolbox.bench.docs import (BEGIN, END, LBFGS_BEGIN, LBFGS_END, DocsError, lbfgs_sentence, performance_markdown,
                                replace_block)

from conftest import REPO


@pytest.fixture(scope="module")
def record():
    return json.loads((REPO / "docs" / "bench-results.json").read_text())


def test_performance_tables_are_the_bench_json(record):
    text = (REPO / "docs" / "performance.md").read_text()
    assert performance_markdown(record) in text, \
        "regenerate: climb bench --json docs/bench-results.json --markdown docs/performance.md"


def test_method_lbfgs_sentence_is_the_bench_json(record):
    text = (REPO / "docs" / "method.md").read_text()
    assert lbfgs_sentence(record) in text


def test_lbfgs_sentence_counts_agreement(record):
    r = json.loads(json.dumps(record))
    for p in r["per_posture"]:
        p["lbfgs"]["cost"] = p["exact"]["cost"]
        p["exact"]["success"] = p["lbfgs"]["success"] = True
    n = len(r["per_posture"])
    assert f"on {n} of {n} postures" in lbfgs_sentence(r) and "they differ" not in lbfgs_sentence(r)
    r["per_posture"][0]["lbfgs"]["cost"] = 2 * r["per_posture"][0]["exact"]["cost"] + 1.0
    assert f"on {n - 1} of {n} postures" in lbfgs_sentence(r) and r["per_posture"][0]["posture"] in lbfgs_sentence(r)


def test_replace_block_keeps_the_rest_and_names_a_missing_marker(tmp_path):
    text = f"intro\n{BEGIN}\nold\n{END}\noutro\n"
    out = replace_block(text, f"{BEGIN}\nnew\n{END}", BEGIN, END)
    assert out == f"intro\n{BEGIN}\nnew\n{END}\noutro\n"
    with pytest.raises(DocsError, match="performance.md: marker line"):
        replace_block("no markers", "x", BEGIN, END, tmp_path / "performance.md")
    assert LBFGS_BEGIN != LBFGS_END


def test_the_motion_jit_run_is_a_column_and_judged_against_the_target(record):
    """A motion record with a motion.jit run: the targets table judges its plan_s in the opt-in
    column, and the segment table gets its solve times; a run that did not compile says why."""
    r = json.loads(json.dumps(record))
    mo = r["motion"]
    segs = [{**s, "solve_s": s["solve_s"] / 2} for s in mo["per_segment"]]
    mo["jit"] = {"first_s": 400.0, "compiled": 150, "plan_s": 9.5, "success": True, "failure": "",
                 "same_iterations": True, "per_segment": segs, "cache": "/c"}
    md = performance_markdown(r)
    row = next(line for line in md.splitlines() if line.startswith("| `motion.plan_s`"))
    assert row.endswith("| 9.5 | met |") and "| MISSED |" in row
    assert "solve, motion.jit [s] |" in md and "compiled 150 functions" in md
    first = mo["per_segment"][0]
    assert f"| {first['name']} | {first['n_knots']} | {first['iterations']} | {first['solve_s']:.1f} | " \
           f"{first['solve_s'] / 2:.1f} |" in md
    mo["jit"] = {"skipped": "no C compiler ($CC or gcc)"}
    md = performance_markdown(r)
    assert "`motion.jit` not measured: no C compiler" in md and "solve, motion.jit" not in md


def test_peak_rss_of_both_columns_is_a_plan_process(record):
    """The targets' peak RSS compares like with like: the default cold plan's process beside the
    rows + JIT one's; the bench process's own peak is stated under the table, and is the column's
    value only in a record without cold plans (--quick)."""
    md = performance_markdown(record)
    row = next(line for line in md.splitlines() if line.startswith("| `peak_rss_mb`"))
    cold = record["plan"]["levers_cold"]
    assert f"| {cold['default']['peak_rss_mb']:.1f} |" in row and f"| {cold['rows_jit']['peak_rss_mb']:.1f} |" in row
    assert f"peaked at {record['peak_rss_mb']:.0f} MB" in md
    quick = json.loads(json.dumps(record))
    quick["plan"]["levers_cold"] = None
    row = next(line for line in performance_markdown(quick).splitlines() if line.startswith("| `peak_rss_mb`"))
    assert f"| {record['peak_rss_mb']:.1f} |" in row
