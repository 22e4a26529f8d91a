"""Where the toolbox keeps files it can rebuild (compiled NLP code): ``$CLIMB_CACHE`` if set,
else ``$XDG_CACHE_HOME/climb-toolbox`` (default ``~/.cache/climb-toolbox``); never the working
directory."""
from __future__ import annotations

import contextlib
import os
from pathlib import Path

__all__ = ["cache_dir", "in_directory"]


def cache_dir(sub: str = "") -> Path:
    root = os.environ.get("CLIMB_CACHE")
    if root:
        base = Path(root)
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "climb-toolbox"
    path = base / sub if sub else base
    path.mkdir(parents=True, exist_ok=True)
    return path


@contextlib.contextmanager
def in_directory(path: Path):
    """Run the block with ``path`` as the working directory (CasADi's shell compiler writes its
    jit_tmp*.c and object files there)."""
    old = os.getcwd()
    os.chdir(path)
    try:
        yield path
    finally:
        os.chdir(old)
