"""What a planner stage needs: which robot contact sites touch which surfaces, with references.

Built from a demonstration (``toolbox.demo.retarget``) or listed explicitly in a scenario.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

__all__ = ["ContactSpec", "StageSpec", "limb_moves", "grasping", "is_grasp"]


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


def limb_moves(robot, breaking, making) -> list[tuple[ContactSpec | None, ContactSpec | None]]:
    """(leaving, arriving) pairs of the limb moves from one stage to the next (``breaking``: the
    contacts the first has and the second does not, ``making``: the reverse): a breaking and a
    making contact on one chain move together (a foot leaving the floor as that leg's knee goes
    onto the table), the others alone, arrivals in the order of ``making``, then the breaks left."""
    moves, used = [], set()
    for m in making:
        chain = robot.contact_site(m.site).chain
        b = next((b for b in breaking if robot.contact_site(b.site).chain == chain and b.site not in used), None)
        if b is not None:
            used.add(b.site)
        moves.append((b, m))
    moves += [(b, None) for b in breaking if b.site not in used]
    return moves


def is_grasp(robot, environment, site: str, surface: str) -> bool:
    """The one rule of a grasp: contact site ``site`` has a ``grip_force`` and ``surface`` is the top
    of a box the environment marks ``grasp`` (``Environment.grasped``). A foot on such a box, or a
    hand on any other surface (a grasp box's side included), presses as usual."""
    return robot.contact_site(site).grip_force is not None and environment.grasped(surface)


def grasping(robot, environment, contacts) -> tuple[str, ...]:
    """The sites among ``contacts`` (ContactSpec or (site, surface) pairs) that grasp (:func:`is_grasp`)."""
    pairs = [(c.site, c.surface) if isinstance(c, ContactSpec) else c for c in contacts]
    return tuple(site for site, surface in pairs if is_grasp(robot, environment, site, surface))
