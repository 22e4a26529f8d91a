"""`climb bench --quick` runs and writes valid JSON (benchmarks are never timed tests)."""
import json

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
    assert r["baseline_scipy"]["median_ms"] > 0 and r["baseline_scipy"]["max_violation"] >= 0
    assert r["speedup_vs_scipy"] > 0 and r["peak_rss_mb"] > 0
    assert r["kinematics"]["max_abs_difference"] < 1e-9
    assert "stage solve exact" in capsys.readouterr().out
