"""The default scenario plans, moves and executes as it did when the reference was stored: every
posture (base and joints), the motion (segment names, knot counts, the motion block sampled once a
second), check.json's verdicts (holds, execution) and the execution's worst base deviation and final
base error (to 0.1 mm) agree with ``tests/data/reference/table_climb.json``
within solver tolerance. A refactor that changes behaviour fails here.

The reference was written from main 067afa7 (before the layout of issue "Architecture you can see")
by ``summarise`` on its ``climb run scenarios/table_climb.yaml`` output; to store a new one after an
intended change of behaviour: ``write_reference(DIR)`` on a run's folder, and say why in the commit.
"""
from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, plan_quietly

REFERENCE = Path(__file__).resolve().parent / "data" / "reference" / "table_climb.json"
EVERY = 50  # one motion sample of 50 (once a second at the default 50 Hz)
TOL_Q = 1e-4  # [rad] / [m]: postures and motion samples (Ipopt's tolerance 1e-6 on the scaled problem)
TOL_EXECUTION_M = 1e-4  # [m]: the execution's worst base deviation and final base error


def summarise(plan: dict, check: dict) -> dict:
    """What the reference keeps of a run: postures, motion (sampled), verdicts."""
    postures = [{"name": p["name"], "kind": p["kind"], "success": p["solver"]["success"],
                 "base": p["base"]["position"] + p["base"]["quaternion"],
                 "joints": [p["joints"][j] for j in sorted(p["joints"])]} for p in plan["postures"]]
    out = {"status": plan["status"], "postures": postures, "motion": None, "check": {
        "passed": check["passed"],
        "holds": {p["name"]: p["passed"] for p in check["postures"]},
        "executed": (check.get("execution") or {}).get("executed")},
        "execution": {k: (check.get("execution") or {}).get(k) for k in ("max_base_deviation_m", "final_base_error_m")}}
    m = plan.get("motion")
    if m is not None:
        segs = plan["motion_plan"]["segments"]
        out["motion"] = {"segments": [[s["name"], s["n_knots"]] for s in segs],
                         "duration_s": m["t"][-1], "samples": len(m["t"]),
                         "t": m["t"][::EVERY],
                         "q": [m["base_position"][i] + m["base_quaternion"][i] + m["joints"][i]
                               for i in range(0, len(m["t"]), EVERY)]}
    return out


def write_reference(run_dir) -> Path:
    run_dir = Path(run_dir)
    data = summarise(json.loads((run_dir / "plan.json").read_text()), json.loads((run_dir / "check.json").read_text()))
    REFERENCE.parent.mkdir(parents=True, exist_ok=True)
    REFERENCE.write_text(json.dumps(data, indent=0))
    return REFERENCE


def compare(got: dict, ref: dict) -> list[str]:
    """Every difference beyond tolerance, as text (empty: the same run)."""
    diffs = []
    if got["status"] != ref["status"]:
        diffs.append(f"status {got['status']} != {ref['status']}")
    names = [p["name"] for p in got["postures"]]
    if names != [p["name"] for p in ref["postures"]]:
        return diffs + [f"postures {names} != {[p['name'] for p in ref['postures']]}"]
    for g, r in zip(got["postures"], ref["postures"]):
        d = float(np.abs(np.r_[g["base"], g["joints"]] - np.r_[r["base"], r["joints"]]).max())
        if d > TOL_Q or g["success"] != r["success"]:
            diffs.append(f"posture {g['name']}: differs by {d:.2e} (success {g['success']} vs {r['success']})")
    gm, rm = got["motion"], ref["motion"]
    if (gm is None) != (rm is None):
        return diffs + [f"motion present {gm is not None} != {rm is not None}"]
    if gm is not None:
        if gm["segments"] != rm["segments"]:
            diffs.append(f"segments {gm['segments']} != {rm['segments']}")
        elif gm["samples"] != rm["samples"]:
            diffs.append(f"motion samples {gm['samples']} != {rm['samples']}")
        else:
            d = float(np.abs(np.asarray(gm["q"]) - np.asarray(rm["q"])).max())
            if d > TOL_Q:
                diffs.append(f"motion differs by {d:.2e} at the 1 s samples")
    if got["check"] != ref["check"]:
        diffs.append(f"check {got['check']} != {ref['check']}")
    for key, r in ref["execution"].items():  # PyBullet is deterministic: the same run to 0.1 mm
        g = got["execution"][key]
        if (g is None) != (r is None) or (r is not None and abs(g - r) > TOL_EXECUTION_M):
            diffs.append(f"execution {key} {g} != {r}")
    return diffs


def test_compare_finds_a_moved_posture_and_a_lost_verdict():
    ref = json.loads(REFERENCE.read_text())
    assert compare(ref, ref) == []
    moved = json.loads(REFERENCE.read_text())
    moved["postures"][3]["joints"][5] += 2 * TOL_Q
    moved["check"]["executed"] = not ref["check"]["executed"]
    moved["execution"]["final_base_error_m"] += 2 * TOL_EXECUTION_M
    diffs = compare(moved, ref)
    assert len(diffs) == 3 and diffs[0].startswith(f"posture {ref['postures'][3]['name']}: differs by 2.00e-04")
    assert diffs[2].startswith("execution final_base_error_m")


@pytest.fixture(scope="module")
def default_climb(tmp_path_factory):
    """The default scenario planned with its motion (once for the slow tests below): plan.json."""
    _, _, paths = plan_quietly(REPO / "scenarios" / "table_climb.yaml", tmp_path_factory.mktemp("default_climb"))
    return paths["plan.json"]


@pytest.mark.slow
def test_default_climb_matches_the_stored_reference(default_climb):
    from toolbox.app.report import check_plan_file
    from toolbox.io.plan_json import read_plan_json

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check, _ = check_plan_file(default_climb)
    got = summarise(read_plan_json(default_climb), check)
    ref = json.loads(REFERENCE.read_text())
    assert ref["check"]["passed"] and ref["check"]["executed"]
    assert compare(got, ref) == []


@pytest.mark.slow
def test_default_climb_executes_in_mujoco_too(default_climb):
    """The second simulator: the default climb's motion, planned as in the reference, executes in
    MuJoCo (worst base deviation 14.5 mm, final 4.6 mm when measured; PyBullet 20.4 / 2.6 mm)."""
    pytest.importorskip("mujoco", reason="mujoco not installed")
    from toolbox.app.report import execute_plan_file

    mj, _ = execute_plan_file(default_climb, figures=False, simulator="mujoco")
    assert mj["executed"], mj["reasons"]
    assert mj["max_base_deviation_m"] < 0.03 and mj["final_base_error_m"] < 0.01
