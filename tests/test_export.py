"""Stage NLPs for other planners: export, reload, and the docs' example run as written."""
import json
import re

import casadi as ca
import numpy as np

from toolbox.app.export import export_stage, stage_for_embedding

from conftest import REPO

SCENARIO = REPO / "scenarios" / "table_climb.yaml"


def test_embedding_api_solves():
    ex = stage_for_embedding(SCENARIO, 0)
    S = ex.solver("ipopt")
    res = S(x0=ex.x0, p=ex.p, lbx=ex.lbx, ubx=ex.ubx, lbg=ex.lbg, ubg=ex.ubg)
    assert S.stats()["success"]
    assert set(ex.layout["variables"]) == {"q", "f"} and "contact.l_foot.reference" in ex.layout["parameters"]
    assert ex.layout["costs"] == ["stability", "tracking_legs", "tracking_arms", "posture", "force"]
    assert np.array(res["x"]).size == ex.nlp["x"].numel()


def test_export_files_and_docs_example(tmp_path):
    paths = export_stage(SCENARIO, 1, tmp_path)
    assert {p.name for p in paths.values()} == {"stage1.casadi", "stage1_nlp.c", "stage1_nlp.h", "stage1.json"}
    spec = json.loads(paths["json"].read_text())
    assert len(spec["x0"]) == sum(n for _, n in spec["layout"]["variables"].values())
    header = paths["h"].read_text()
    for fn in ("stage1_f", "stage1_g", "stage1_grad_f", "stage1_jac_g", "stage1_hess_l"):
        assert fn in header
    loaded = ca.Function.load(str(paths["casadi"]))
    assert loaded.name().startswith("stage1")
    text = (REPO / "docs" / "embedding.md").read_text()
    code = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(code) == 1
    exec(compile(code[0], "docs/embedding.md", "exec"), {"out": str(tmp_path)})


def test_export_bad_stage(tmp_path, capsys):
    from toolbox.cli import main

    assert main(["export", str(SCENARIO), "--stage", "42", "--out", str(tmp_path)]) == 2
    assert "--stage: expected a stage index 0..6, got 42" in capsys.readouterr().err
