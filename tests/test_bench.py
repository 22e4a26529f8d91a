"""`climb bench --quick` runs and writes valid JSON (benchmarks are never timed tests)."""
import json
import sys

import numpy as np
import pytest

from toolbox.cli import main


@pytest.mark.slow  # climb bench --quick (about 2 min)
def test_bench_quick_writes_the_documented_keys(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert {"machine", "stage_nlp", "plan", "baseline_scipy", "speedup_vs_scipy", "peak_rss_mb", "levers"} <= set(r)
    for key in ("exact", "lbfgs", "sqpmethod"):
        assert r["stage_nlp"][key]["median_ms"] > 0 and r["stage_nlp"][key]["iterations"] > 0
    assert "skipped" in r["stage_nlp"]["exact_jit"]  # --quick never compiles
    assert r["plan"]["warm_s"] > 0 and r["plan"]["complete"] is True
    # the quick bench solves the first 2 postures from the plan's stored starts: all must converge
    assert r["stage_nlp"]["exact"]["of"] == 2 and r["stage_nlp"]["exact"]["solved"] == 2
    assert r["plan"]["postures"] == 13
    # baselines: every posture, both SLSQP forms; success means feasible on the same rows
    b = r["baseline_scipy"]
    assert b["postures"] == 2 and [p["posture"] for p in b["per_posture"]] == ["stage0", "transition0_1"]
    for p in b["per_posture"]:
        for form in ("slsqp_exact", "slsqp_fd"):
            assert p[form]["ms"] > 0 and (p[form]["max_violation"] <= b["feasibility_tol"] or not p[form]["success"])
    ratios = [p["slsqp_exact"]["ms"] / p["ours_ms"] for p in b["per_posture"]]
    assert r["speedup_vs_scipy"] == pytest.approx(np.median(ratios))
    assert b["ratio_slsqp_exact"]["worst"] == pytest.approx(min(ratios))
    # the fewer-rows lever: its own (shorter) plan, each posture with fewer rows than the default's
    rows = r["levers"]["rows"]
    assert rows["stage_nlp"]["of"] == 2 and all(p["collision_rows"] > 0 for p in rows["per_posture"])
    assert b["levers"]["configuration"] == "rows" and b["levers"]["postures"] == 2
    # the stall watch off: the same postures (the watch only stops attempts that fail anyway)
    assert r["levers"]["stall_off"]["postures_moved"] == [] and r["levers"]["stall_off"]["complete"] is True
    assert r["peak_rss_mb"] > 50  # the process holds CasADi, Pinocchio and the graphs
    assert r["kinematics"]["max_abs_difference"] < 1e-9
    assert "stage solve exact" in capsys.readouterr().out
    # the docs' tables render from this record and name every posture and target key
    from toolbox.bench.docs import TARGETS, performance_markdown

    md = performance_markdown(r)
    assert all(f"| {p['posture']} |" in md for p in b["per_posture"])
    assert all(f"`{key}`" in md for key, *_ in TARGETS)
    # the machine's load average at the start and the end of the run, stated in the docs
    assert len(r["load"]["start"]) == 3 and len(r["load"]["end"]) == 3
    assert f"Load average (1 / 5 / 15 min) {r['load']['start'][0]:.2f}" in md and "shared" not in md.split("###")[0]


def test_scipy_is_imported_outside_the_timed_solve():
    import toolbox.bench.scipy_baseline as sb

    assert "scipy.optimize" in sys.modules and sb.minimize.__module__.startswith("scipy.optimize")


def test_bench_motion_into_refuses_a_file_that_is_not_a_planner_record(tmp_path, capsys):
    """`climb bench motion --into FILE` checks FILE before the run: a one-line error (exit 2)."""
    bad = tmp_path / "bench.json"
    bad.write_text(json.dumps({"motion": {}}))
    assert main(["bench", "motion", "--into", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "not a planner bench record" in err and str(bad) in err
    assert main(["bench", "motion", "--into", str(tmp_path / "missing.json")]) == 2
    assert "expected a planner bench record" in capsys.readouterr().err
