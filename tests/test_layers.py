"""The toolbox's layers (docs/architecture.md): every import inside ``toolbox/`` (module level and
function level, read with ``ast``; ``if TYPE_CHECKING:`` blocks excluded, they never run) points down
the layer order below, and no two modules import each other, directly or round a circle.

A unit is a root module (``toolbox/errors.py``) or a subpackage (``toolbox/plan/``); an import
between two units must go from a higher layer to a lower one; inside a unit, modules may import each
other in any direction as long as no circle forms.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

TOOLBOX = Path(__file__).resolve().parents[1] / "toolbox"

#: bottom up; a unit imports only from units in lower layers (or from itself)
LAYERS: list[tuple[str, ...]] = [
    ("errors",),
    ("options",),
    ("kinematics", "scene"),
    ("check",),
    ("io",),
    ("model",),
    ("demo",),
    ("nlp",),
    ("sim", "plots"),
    ("solve",),
    ("plan",),
    ("motion",),
    ("app",),
    ("bench",),
    ("cli", "pytest_plugin"),
]


def _modules(root: Path) -> dict[str, Path]:
    out = {}
    for f in root.rglob("*.py"):
        parts = list(f.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


def _runtime_imports(tree: ast.AST):
    """Import nodes that run: everything but the bodies of ``if TYPE_CHECKING:``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and getattr(node.test, "id", getattr(node.test, "attr", None)) == "TYPE_CHECKING":
            stack.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def import_graph(root: Path) -> tuple[dict[str, set[str]], list[str]]:
    """(module -> the package's modules it imports, unresolved imports as 'file:line: name') for the
    package folder ``root``."""
    pkg = root.name
    mods = _modules(root)
    edges: dict[str, set[str]] = {m: set() for m in mods}
    unresolved = []
    for mod, path in mods.items():
        here = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
        for node in _runtime_imports(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                base = node.module or ""
                if node.level:
                    base = ".".join(here[:len(here) - node.level + 1] + ([base] if base else []))
                names = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names]
            for name in names:
                if name.split(".")[0] != pkg:
                    continue
                if name not in mods:
                    unresolved.append(f"{path.relative_to(root.parent)}:{node.lineno}: {name}")
                    continue
                if name != mod:
                    edges[mod].add(name)
    return edges, unresolved


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan, iterative)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]
    for start in sorted(edges):
        if start in index:
            continue
        work = [(start, iter(sorted(edges[start])))]
        index[start] = low[start] = counter[0]; counter[0] += 1
        stack.append(start); on.add(start)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter[0]; counter[0] += 1
                    stack.append(w); on.add(w)
                    work.append((w, iter(sorted(edges.get(w, ())))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop(); on.discard(w); comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    out.append(sorted(comp))
    return out


def unit(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def layer_violations(edges: dict[str, set[str]], layers=LAYERS) -> list[str]:
    """Every import between units that does not go down ``layers``, and every unit in no layer."""
    rank = {u: i for i, names in enumerate(layers) for u in names}
    out = []
    for src in sorted(edges):
        a = unit(src)
        if a not in rank and src.count(".") > 0:
            out.append(f"{src}: unit '{a}' is in no layer")
            continue
        for dst in sorted(edges[src]):
            b = unit(dst)
            if a == b or src.count(".") == 0:  # the package's own __init__ may name anything (lazily)
                continue
            if b not in rank:
                out.append(f"{src} -> {dst}: unit '{b}' is in no layer")
            elif rank[b] >= rank[a]:
                out.append(f"{src} -> {dst}: '{a}' (layer {rank[a]}) may not import '{b}' (layer {rank[b]})")
    return out


def test_every_toolbox_import_resolves_to_a_module():
    _, unresolved = import_graph(TOOLBOX)
    assert not unresolved, "imports of toolbox modules that do not exist:\n" + "\n".join(unresolved)


def test_no_import_circle_between_toolbox_modules():
    edges, _ = import_graph(TOOLBOX)
    assert cycles(edges) == []


def test_every_import_goes_down_the_layers():
    edges, _ = import_graph(TOOLBOX)
    assert layer_violations(edges) == []


def test_root_keeps_only_the_entry_points():
    """The root of toolbox/ holds __init__, cli, errors, pytest_plugin and at most three more modules."""
    root = sorted(p.stem for p in TOOLBOX.glob("*.py"))
    extra = set(root) - {"__init__", "cli", "errors", "pytest_plugin"}
    assert len(extra) <= 3, f"root modules besides the entry points: {sorted(extra)}"


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "toolbox"
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    for d in [root, *[p for p in root.rglob("*") if p.is_dir()]]:
        (d / "__init__.py").touch()
    return root


def test_the_checker_finds_a_function_level_circle(tmp_path):
    """The circle motion_io -> statics -> plan_io -> motion_io that the toolbox had, two of its arrows
    inside functions and one relative."""
    root = _tree(tmp_path, {
        "motion_io.py": "def f():\n    from .statics import contact_torques\n",
        "statics.py": "from toolbox.plan_io import posture_q\n",
        "plan_io.py": "def g():\n    from toolbox.motion_io import read_motion\n",
        "errors.py": "class ToolboxError(Exception):\n    pass\n",
    })
    edges, unresolved = import_graph(root)
    assert unresolved == []
    assert cycles(edges) == [["toolbox.motion_io", "toolbox.plan_io", "toolbox.statics"]]


def test_the_checker_finds_an_arrow_up_and_ignores_type_checking(tmp_path):
    """motion/settings importing plan/options (an arrow up: plan is below motion, so the reverse) is
    reported; an import under ``if TYPE_CHECKING:`` is not."""
    root = _tree(tmp_path, {
        "plan/options.py": "def opt():\n    from toolbox.motion.settings import MotionSettings\n",
        "motion/settings.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from toolbox.app.x import Y\n",
        "app/x.py": "",
        "old.py": "",
        "io/plan_json.py": "from toolbox.robot import Robot\n",
    })
    edges, unresolved = import_graph(root)
    assert unresolved == ["toolbox/io/plan_json.py:1: toolbox.robot"]
    assert "toolbox.app.x" not in edges["toolbox.motion.settings"]
    violations = layer_violations(edges)
    assert "toolbox.plan.options -> toolbox.motion.settings: 'plan' (layer 10) may not import 'motion' (layer 11)" \
        in violations
    assert "toolbox.old: unit 'old' is in no layer" in violations


@pytest.mark.parametrize("layer", [names for names in LAYERS])
def test_every_unit_of_the_layers_exists(layer):
    for name in layer:
        assert (TOOLBOX / f"{name}.py").is_file() or (TOOLBOX / name / "__init__.py").is_file(), name


MAX_FUNCTION_LINES = 120


def long_functions(root: Path, limit: int = MAX_FUNCTION_LINES) -> list[str]:
    out = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > limit:
                    out.append(f"{path.relative_to(root.parent)}:{node.lineno} {node.name}: {n} lines")
    return out


def test_no_function_over_120_lines(tmp_path):
    assert long_functions(TOOLBOX) == []
    root = _tree(tmp_path, {"big.py": "def f():\n" + "    x = 1\n" * 120})
    assert long_functions(root) == ["toolbox/big.py:1 f: 121 lines"]
