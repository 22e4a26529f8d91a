"""`climb bench --quick` runs and writes valid JSON (benchmarks are never timed tests)."""
import json

import pytest

from toolbox.cli import main


def test_bench_quick_writes_the_documented_keys(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert {"machine", "stage_nlp", "plan", "baseline_scipy", "speedup_vs_scipy", "peak_rss_mb"} <= set(r)
    for key in ("exact", "lbfgs", "sqpmethod"):
        assert r["stage_nlp"][key]["median_ms"] > 0 and r["stage_nlp"][key]["iterations"] > 0
    assert "exact_jit" in r["stage_nlp"]
    assert r["plan"]["warm_s"] > 0 and r["plan"]["complete"] is True
    # the quick bench solves the first 3 postures from the plan's stored starts: all must converge
    assert r["stage_nlp"]["exact"]["of"] == 3 and r["stage_nlp"]["exact"]["solved"] == 3
    assert r["plan"]["postures"] == 13
    # the baseline reports what it reached: success means feasible on the same rows
    b = r["baseline_scipy"]
    assert b["median_ms"] > 0 and (b["max_violation"] <= 1e-6 or not b["success"])
    assert r["speedup_vs_scipy"] == pytest.approx(b["median_ms"] / b["ours_ms"])
    assert r["peak_rss_mb"] > 50  # the process holds CasADi, Pinocchio and the graphs
    assert r["kinematics"]["max_abs_difference"] < 1e-9
    assert "stage solve exact" in capsys.readouterr().out
