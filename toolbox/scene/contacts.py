"""What a planner stage needs: which robot contact sites touch which surfaces, with references.

Built from a demonstration (``toolbox.demo.retarget``) or listed explicitly in a scenario.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

__all__ = ["ContactSpec", "StageSpec"]


@dataclass(frozen=True)
class ContactSpec:
    """Robot contact site ``site`` on environment surface ``surface``; ``reference`` [m] (world)
    is the demonstrated contact position, or None to let the planner choose."""

    site: str
    surface: str
    reference: Optional[np.ndarray] = None

    def to_dict(self) -> dict:
        return {"site": self.site, "surface": self.surface,
                "reference": None if self.reference is None else [float(x) for x in self.reference]}


@dataclass(frozen=True)
class StageSpec:
    """One contact stage for the planner: its contacts and which of them were just made."""

    index: int
    contacts: tuple[ContactSpec, ...]
    made: tuple[str, ...] = ()
    name: str = ""
    phase: Optional[int] = None
    meta: dict = field(default_factory=dict)

    @property
    def sites(self) -> tuple[str, ...]:
        return tuple(c.site for c in self.contacts)

    def contact(self, site: str) -> ContactSpec:
        for c in self.contacts:
            if c.site == site:
                return c
        raise KeyError(site)
