"""The public API: docs/api.md's example runs as written; the package root stays light."""
from __future__ import annotations

import re
import subprocess
import sys

from conftest import REPO


def test_api_example_runs(tmp_path, capsys):
    text = (REPO / "docs" / "api.md").read_text()
    code = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(code) == 1
    exec(compile(code[0], "docs/api.md", "exec"), {"out": str(tmp_path / "tc")})
    out = capsys.readouterr().out
    assert "13 of 13 postures statically feasible" in out
    assert "planner.priorities: unknown value 'hrad' (did you mean 'hard'?); allowed: soft, hard" in out
    assert (tmp_path / "tc" / "plan.json").is_file()


def test_all_names_resolve_and_import_is_light():
    import toolbox

    for name in toolbox.__all__:
        assert getattr(toolbox, name) is not None, name
    code = "import sys, toolbox; print(sorted(m for m in ('casadi', 'pinocchio', 'pybullet', 'matplotlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
