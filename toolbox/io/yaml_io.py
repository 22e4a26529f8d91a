"""Reading YAML mappings with errors that name the file."""
from __future__ import annotations

from pathlib import Path

import yaml

from toolbox.errors import ModelFileError

__all__ = ["read_mapping"]


def read_mapping(path: Path, missing: str) -> dict:
    """The top-level mapping of a YAML file; ``missing`` is the message when it does not exist."""
    if not path.is_file():
        raise ModelFileError(path, missing)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ModelFileError(path, f"not valid YAML: {exc}") from None
    if not isinstance(data, dict):
        raise ModelFileError(path, "expected a mapping at the top level")
    return data
