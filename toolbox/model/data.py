"""The toolbox's own data: the robot folders and the packaged scenarios.

In a source checkout (or an editable install) they are the repository's ``robots/`` and
``scenarios/``; in an installed wheel they ship inside the package as ``toolbox/_data/robots``
and ``toolbox/_data/scenarios`` (setup.py copies them at build time, keeping the relative paths
between them, so a scenario's ``robot: ../robots/coman`` holds in both).
"""
from __future__ import annotations

from pathlib import Path

from toolbox.errors import ToolboxError

__all__ = ["data_dir", "robots_dir", "scenarios_dir", "packaged_scenarios", "resolve_scenario"]

_PACKAGE = Path(__file__).resolve().parents[1]   # toolbox/


def data_dir() -> Path:
    """The folder holding ``robots/`` and ``scenarios/``."""
    installed = _PACKAGE / "_data"
    if (installed / "robots").is_dir():
        return installed
    checkout = _PACKAGE.parent
    if (checkout / "robots").is_dir():
        return checkout
    raise ToolboxError(f"the toolbox's data (robots/, scenarios/) is neither in {installed} nor in {checkout}: "
                       "reinstall the package")


def robots_dir() -> Path:
    return data_dir() / "robots"


def scenarios_dir() -> Path:
    return data_dir() / "scenarios"


def packaged_scenarios() -> dict[str, Path]:
    """name -> path of every packaged scenario (``scenarios/*.yaml``)."""
    return {p.stem: p for p in sorted(scenarios_dir().glob("*.yaml"))}


def resolve_scenario(name_or_path) -> tuple[Path, bool]:
    """(path, packaged): an existing file as it is; else a packaged scenario of that name (with or
    without ``.yaml``). Neither raises, listing the packaged names."""
    path = Path(name_or_path)
    if path.is_file():
        return path, False
    stem = path.name[:-5] if path.name.endswith(".yaml") else path.name
    if path.parent == Path("."):
        found = packaged_scenarios()
        if stem in found:
            return found[stem], True
        import difflib

        close = difflib.get_close_matches(stem, list(found), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise ToolboxError(f"{name_or_path}: no scenario file and no packaged scenario of that name{hint}; "
                           f"packaged: {', '.join(found)}")
    raise ToolboxError(f"{path}: scenario file not found")
