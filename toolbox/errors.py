"""One exception hierarchy for the toolbox.

Every error the toolbox raises on bad input derives from :class:`ToolboxError` and carries the
data a caller needs (the file, the item asked for, the valid choices), so that a CLI can print one
clear line and a test can assert on it.
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterable, Optional, Sequence

__all__ = [
    "ToolboxError",
    "ModelFileError",
    "RobotConfigError",
    "UnknownNameError",
    "FrameNotFoundError",
    "ChainError",
    "BackendNotFoundError",
    "UnsupportedJointError",
    "DemonstrationError",
]


def _short_list(names: Iterable[str], limit: int = 40) -> str:
    names = sorted(names)
    shown = ", ".join(names[:limit])
    if len(names) > limit:
        shown += f", ... ({len(names) - limit} more)"
    return shown


class ToolboxError(Exception):
    """Root of every error raised by the toolbox on bad input or failed work."""


class ModelFileError(ToolboxError):
    """A robot description file is missing, unreadable or malformed."""

    def __init__(self, path: Path | str, reason: str):
        self.path = Path(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")


class RobotConfigError(ToolboxError):
    """robot.yaml (or a model table) has a key or value that does not fit the robot."""

    def __init__(self, path: Path | str, key: str, reason: str):
        self.path = Path(path)
        self.key = key
        self.reason = reason
        super().__init__(f"{self.path}: key '{key}': {reason}")


class UnknownNameError(ToolboxError, KeyError):
    """A name (frame, joint, chain, contact site, ...) that does not exist.

    Subclasses KeyError so that dict-like lookups keep their usual contract, but its message
    names what was asked for and lists the valid names.
    """

    kind = "name"

    def __init__(self, name: str, valid: Sequence[str], where: Optional[str] = None):
        self.name = name
        self.valid = list(valid)
        self.where = where
        place = f" in {where}" if where else ""
        import difflib

        close = difflib.get_close_matches(str(name), [str(v) for v in self.valid], n=3, cutoff=0.6)
        hint = f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""
        self.message = (f"unknown {self.kind} '{name}'{place}{hint}; "
                        f"valid {self.kind}s: {_short_list(self.valid)}")
        super().__init__(self.message)

    def __str__(self) -> str:  # KeyError would quote the message
        return self.message


class FrameNotFoundError(UnknownNameError):
    kind = "frame"


class ChainError(ToolboxError):
    """A chain in robot.yaml whose root is not an ancestor of its tip."""

    def __init__(self, path: Path | str, chain: str, root: str, tip: str, detail: str):
        self.path = Path(path)
        self.chain, self.root, self.tip = chain, root, tip
        super().__init__(
            f"{self.path}: chain '{chain}' from '{root}' to '{tip}' is not a kinematic chain: {detail}"
        )


class BackendNotFoundError(UnknownNameError):
    kind = "backend"


class UnsupportedJointError(ToolboxError):
    def __init__(self, joint: str, joint_type: str, supported: Sequence[str]):
        self.joint, self.joint_type, self.supported = joint, joint_type, list(supported)
        super().__init__(
            f"joint '{joint}' has type {joint_type}, which the transcribed kinematics backend does not "
            f"support; supported: {', '.join(self.supported)}"
        )


class DemonstrationError(ToolboxError):
    """A demonstration (marker recording, tags, stages) that cannot be used as it is."""

    def __init__(self, source: str, item: str, reason: str):
        self.source, self.item, self.reason = source, item, reason
        super().__init__(f"{source}: {item}: {reason}")
