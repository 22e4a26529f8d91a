"""Adapting the contact sequence when a demonstrated stage cannot be planned.

When every initialisation strategy of a stage's postures fails, :func:`plan_stages` asks
:func:`adapt_stages` for an alternative sequence and plans the stage again from the same state.
The rules are tried in the order of :data:`RULES`; each derives its change from the failed stage
(and says why, with the failure's worst-violated constraints), and the search is bounded:
``planner.adaptation.max_attempts`` alternatives per stage, every rule at most once per stage.

Rules (in order):

``step_up``
    The failed stage makes a knee contact (e.g. kneeling on a table higher than the knee can
    fold to): that knee is replaced by the foot of the same leg on the same surface, at the knee's
    reference, in this stage and in every later one that still has the knee there: the robot
    steps up instead of kneeling. The foot is a surface contact with its sole's corners.

Each adapted stage's ``meta["adapted_from"]`` records the rule, the original contacts, what was
replaced, the stage where the rule was applied and why; plan.json writes it per stage and per
posture (``adapted_from``, docs/plan-format.md), and ``climb run`` prints it under its table.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from ..contacts import ContactSpec, StageSpec

__all__ = ["Adaptation", "RULES", "adapt_stages", "step_up"]


@dataclass(frozen=True)
class Adaptation:
    """One adaptation: ``rule`` applied at stage ``stage`` (its index in the sequence), the sites
    it replaced (``replaced``: {old site: new site}) and ``why`` (the failure that triggered it)."""

    rule: str
    stage: int
    replaced: dict
    why: str

    def to_dict(self) -> dict:
        return {"rule": self.rule, "stage": int(self.stage), "replaced": dict(self.replaced), "why": self.why}


def _foot_of(robot, knee_site: str) -> str | None:
    """The surface contact site (the sole) on the knee's chain, or None."""
    chain = robot.contact_site(knee_site).chain
    for name in robot.contact_sites:
        s = robot.contact_site(name)
        if s.chain == chain and s.kind == "surface" and name != knee_site:
            return name
    return None


def step_up(robot, stages: list[StageSpec], k: int, why: str):
    """The knees that stage ``k`` makes replaced by their leg's foot (see the module docstring), or
    None when the stage makes no knee contact, or the foot is already in contact in that stage."""
    stage = stages[k]
    swap = {}
    for c in stage.contacts:
        if c.site in stage.made and robot.contact_site(c.site).kind == "point" and c.site.endswith("_knee"):
            foot = _foot_of(robot, c.site)
            if foot is not None and foot not in stage.sites:
                swap[c.site] = (foot, c.surface)
    if not swap:
        return None
    adaptation = Adaptation("step_up", k, {old: new for old, (new, _) in swap.items()}, why)
    out = list(stages[:k])
    for j, st in enumerate(stages[k:], start=k):
        contacts, changed = [], False
        for c in st.contacts:
            new = swap.get(c.site)
            if new is not None and c.surface == new[1] and new[0] not in st.sites:
                contacts.append(ContactSpec(new[0], c.surface, c.reference))
                changed = True
            else:
                contacts.append(c)
        if not changed:
            out.append(st)
            continue
        made = tuple(swap[s][0] if s in swap else s for s in st.made)
        record = {**adaptation.to_dict(), "contacts": [c.to_dict() for c in st.contacts]}
        out.append(replace(st, contacts=tuple(contacts), made=made, meta={**st.meta, "adapted_from": record}))
    return out, adaptation


#: The rules in the order they are tried: name -> function(robot, stages, k, why) -> (stages, Adaptation) | None.
RULES = {"step_up": step_up}


def adapt_stages(robot, stages: list[StageSpec], k: int, why: str, tried: set) -> tuple | None:
    """The first rule of :data:`RULES` not in ``tried`` that applies to stage ``k``: (new stages,
    Adaptation), ``tried`` updated; None when no rule is left."""
    for name, rule in RULES.items():
        if name in tried:
            continue
        tried.add(name)
        out = rule(robot, stages, k, why)
        if out is not None:
            return out
    return None
