"""Parameter sweeps on a real Dask LocalCluster: results, resume, faults, a killed worker."""
from __future__ import annotations

import csv
from pathlib import Path
import threading
import time

import pytest

from toolbox.errors import ToolboxError
from toolbox.app.sweep import collect_results, grid_points, parse_grid, point_id, run_point, run_sweep


pytestmark = pytest.mark.slow  # sweeps of full runs on Dask workers

def _motion_off() -> Path:
    """hands_on_table with the motion off (the sweep machinery is under test, not the motion)."""
    import tempfile

    from conftest import scenario_copy

    return scenario_copy(Path(tempfile.mkdtemp(prefix="sweep_scenario_")), "hands_on_table", "motion: {enabled: false}\n")


SCENARIO = _motion_off()
GRID = ["environment.table.height=0.25:0.30:0.05", "environment.friction=0.4,0.8"]


def test_parse_grid():
    assert parse_grid("environment.table.height=0.30:0.70:0.05") == (
        "environment.table.height", [0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7])
    assert parse_grid("environment.friction=0.3,0.5,0.8") == ("environment.friction", [0.3, 0.5, 0.8])
    assert parse_grid("planner.solver=ipopt,ipopt-lbfgs")[1] == ["ipopt", "ipopt-lbfgs"]
    assert parse_grid("planner.adaptation.enabled=false,True") == ("planner.adaptation.enabled", [False, True])
    assert len(grid_points([parse_grid(g) for g in GRID])) == 4
    for bad, msg in [("height", "expected KEY=START:STOP:STEP"), ("a=1:2", "a range is START:STOP:STEP"),
                     ("a=2:1:0.5", "STOP >= START"), ("a=x:2:1", "must be numbers")]:
        with pytest.raises(ToolboxError, match=msg):
            parse_grid(bad)


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    calls = []
    results = run_sweep(SCENARIO, GRID, out, workers=2, progress=lambda k, n, r: calls.append(r))
    return out, results, calls


def test_small_sweep_on_two_workers(swept):
    out, results, calls = swept
    assert len(results) == len(calls) == 4
    assert sorted(r["id"] for r in results) == sorted(point_id(p) for p in grid_points([parse_grid(g) for g in GRID]))
    for r in results:
        # the postures hold; with the motion off nothing was executed, so nothing counts as climbed
        assert r["status"] == "complete" and r["postures_hold"] and r["check_passed"] and not r["climbed"], r
        assert (out / "points" / r["id"] / "plan.json").is_file() and (out / "points" / r["id"] / "check.json").is_file()
    rows = list(csv.DictReader(open(out / "results.csv")))
    assert len(rows) == 4 and {"environment.table.height", "environment.friction", "climbed"} <= set(rows[0])


def test_resume_skips_finished_points(swept):
    out, results, _ = swept
    calls = []
    again = run_sweep(SCENARIO, GRID, out, workers=1, progress=lambda k, n, r: calls.append(r))
    assert calls == [] and [r["id"] for r in again] == [r["id"] for r in results]


def test_points_are_deterministic(swept, tmp_path):
    out, results, _ = swept
    r0 = results[0]
    again = run_point(str(SCENARIO), r0["params"], str(tmp_path), pybullet=False)
    assert again["stability_costs"] == r0["stability_costs"] and again["stages_ok"] == r0["stages_ok"]


def test_a_failing_point_is_recorded(tmp_path):
    results = run_sweep(SCENARIO, ["environment.friction=0.5,-1"], tmp_path, workers=1, pybullet=False)
    by = {r["params"]["environment.friction"]: r for r in results}
    assert by[0.5]["status"] == "complete"
    assert by[-1]["status"] == "error" and "environment.friction: expected a positive friction" in by[-1]["error"]


def test_killed_worker_every_point_reported_once(tmp_path):
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    try:
        done = {}
        thread = threading.Thread(target=lambda: done.setdefault(
            "r", run_sweep(SCENARIO, GRID, tmp_path, client=client, pybullet=False)))
        thread.start()
        deadline = time.time() + 60
        while time.time() < deadline and not any(client.processing().values()):
            time.sleep(0.1)
        time.sleep(1.0)
        victim = next(iter(cluster.workers.values()))
        victim.process.process.kill()  # a worker dies mid-sweep; its tasks run again elsewhere
        thread.join(timeout=300)
        assert not thread.is_alive()
    finally:
        client.close()
        cluster.close()
    results = done["r"]
    ids = [r["id"] for r in collect_results(tmp_path)]
    assert len(ids) == len(set(ids)) == 4 and len(results) == 4
    assert all(r["status"] == "complete" for r in results)


def test_sweep_on_an_existing_scheduler(tmp_path):
    """--scheduler tcp://HOST:PORT: the same sweep sent to a cluster started elsewhere."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        results = run_sweep(SCENARIO, ["environment.friction=0.5,0.7"], tmp_path, scheduler=cluster.scheduler_address,
                            pybullet=False)
    assert cluster.scheduler_address.startswith("tcp://") and [r["status"] for r in results] == ["complete"] * 2
