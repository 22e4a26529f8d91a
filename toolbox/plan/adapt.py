"""Adapting the contact sequence when a demonstrated stage cannot be planned.

When every initialisation strategy of a stage's postures fails, :func:`plan_stages` asks
:func:`adapt_stages` for an alternative sequence and plans the stage again from the same state.
The rules are tried in the order of :data:`RULES`; each derives its change from the failed stage
(and says why, with the failure's worst-violated constraints), and the search is bounded:
``planner.adaptation.max_attempts`` alternatives per stage, every rule at most once per stage.

Rules (in order):

``arrive_unloaded``
    Only for a failed motion segment that brings a contact the stage makes (its swing or place):
    the stage's stance is planned again with its look-ahead knot unloading that arriving contact
    (every contact where the stance has it, the arriving one touching with no load) instead of
    unloading what the next stage breaks. The motion's place segment then starts from that knot:
    the arriving limb can touch before it takes load, which a stance planned without it may not
    allow (the scaled 0.362 m table's stage 4: Ipopt found the right knee's place infeasible
    from stance 4's posture, its first knot, the knee touching unloaded, not statically held). The
    contacts do not change; the transition into the next stage is solved on its own (not from
    the look-ahead knot).
``via_stance``
    Only for a failed motion segment that moves a limb off a contact (its swing or place): an
    intermediate stance is inserted before the stage, with the contacts the failed swing holds
    (the stage before's, the limb moves before it done, the moving limb's old contact broken). The
    planner solves it like any stance (statically stable, the lifted limb kept
    ``planner.lift_clearance`` above its old place), so the limb's move is cut in two at a
    posture chosen for it: from the stage before to the intermediate stance the limb lifts off,
    from there it swings to its new place. When the failure's worst-violated constraints say that
    a contact the swing holds would have to leave its place (``contact.<site>.on_surface`` or
    ``.held`` violated by more than 1 mm: a right elbow that must lift 2.5 cm while the left knee
    swings), that contact is released in the intermediate stance too (lifted with the limb, put
    back after it), and the rule is tried first. When the segment out of the intermediate stance
    fails for the same limb naming other held contacts, the stance is made again once, releasing
    those instead (recorded as ``remade``). Stages keep their names (the inserted one is
    ``<stage>_via``) and are numbered by their position. Not applied when ``planner.phases`` sets
    phases by stage index (the numbers would shift under them).
``step_up``
    The failed stage makes a knee contact (e.g. kneeling on a table higher than the knee can
    fold to): that knee is replaced by the foot of the same leg on the same surface, at the knee's
    reference, in this stage and in every later one that still has the knee there: the robot
    steps up instead of kneeling. The foot is a surface contact with its sole's corners.
``elbows_up``
    The failed stage holds an elbow on the surface its hand holds: the elbow is lifted in this
    stage (the hand alone holds that arm's place), which lets the trunk rise over the arms; later
    stages put it down again as demonstrated.
``limb_order``
    Only for a failed motion segment whose limb arrives at a contact the stage makes, in a stage
    that makes two or more: the limbs move in another order (the failed one last, or first when it
    was last already). The contacts do not change; the stage's contact list is reordered, which
    is the order its arrivals are planned in (toolbox.motion.segments).
``move_target``
    Only for a failed motion segment whose limb arrives at a contact the stage makes with a
    reference: that reference is moved :data:`TARGET_SHIFT_M` (5 cm) along its surface towards
    the contacts of the stage before (a shorter reach from where the robot holds itself), kept
    :data:`TARGET_INSET_M` inside the surface's edges, in this stage and in the later ones that
    still hold the contact there. The references are the stance's tracking targets, so the
    planned place moves with them.

When a rule changes which contacts the stage before breaks (``elbows_up`` lifts elbows that
stance held), that stance is planned again too (its look-ahead knot unloads what now breaks).

Each adapted stage's ``meta["adapted_from"]`` records the rule, the original contacts, what was
replaced, the stage where the rule was applied and why; plan.json writes it per stage and per
posture (``adapted_from``, docs/plan-format.md), and ``climb run`` prints it under its table.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from toolbox.scene.contacts import ContactSpec, StageSpec, limb_moves

__all__ = ["Adaptation", "RULES", "adapt_stages", "arrive_unloaded", "via_stance", "blocking_holds", "step_up",
           "elbows_up", "limb_order", "move_target", "describe_replaced", "TARGET_SHIFT_M", "TARGET_INSET_M"]

#: how far move_target moves a failed arrival's reference along its surface [m]
TARGET_SHIFT_M = 0.05
#: how far inside its surface's edges move_target keeps the moved reference [m]
TARGET_INSET_M = 0.03


@dataclass(frozen=True)
class Adaptation:
    """One adaptation: ``rule`` applied at stage ``stage`` (its index in the sequence), the sites
    it replaced (``replaced``: {old site: new site, or None for a contact lifted}) and ``why``
    (the failure that triggered it)."""

    rule: str
    stage: int
    replaced: dict
    why: str
    detail: str = ""  # what a rule that replaces no contact changed, for a person (printed by climb run)

    def to_dict(self) -> dict:
        out = {"rule": self.rule, "stage": int(self.stage), "replaced": dict(self.replaced), "why": self.why}
        return {**out, "detail": self.detail} if self.detail else out


def _foot_of(robot, knee_site: str) -> str | None:
    """The surface contact site (the sole) on the knee's chain, or None."""
    chain = robot.contact_site(knee_site).chain
    for name in robot.contact_sites:
        s = robot.contact_site(name)
        if s.chain == chain and s.kind == "surface" and name != knee_site:
            return name
    return None


def _record(stage: StageSpec, adaptation: Adaptation, **extra) -> dict:
    """The ``adapted_from`` record of ``stage`` adapted by ``adaptation``: the rule, what it replaced,
    why, the stage's contacts before; a stage adapted before keeps its first record's contacts and
    chains the rules ("step_up+elbows_up") and what they replaced."""
    record = {**adaptation.to_dict(), "contacts": [c.to_dict() for c in stage.contacts], **extra}
    if "adapted_from" in stage.meta:
        first = stage.meta["adapted_from"]
        record = {**record, "contacts": first["contacts"], "rule": f"{first['rule']}+{adaptation.rule}",
                  "replaced": {**first["replaced"], **adaptation.replaced}}
    return record


def describe_replaced(replaced: dict) -> str:
    """What an adaptation replaced, for a person: 'l_knee -> l_foot, l_elbow -> lifted', or
    'contacts kept'."""
    return ", ".join(f"{old} -> {new or 'lifted'}" for old, new in replaced.items()) or "contacts kept"


def _segment_site(segment: str | None) -> str | None:
    """The moving site of a motion segment's name ('a->b/swing:r_knee' -> 'r_knee'), or None."""
    if not segment or "/" not in segment:
        return None
    kind, _, site = segment.rsplit("/", 1)[1].partition(":")
    return site if kind in ("swing", "place") and site else None


def arrive_unloaded(robot, stages: list[StageSpec], k: int, why: str, segment: str | None = None,
                    environment=None):
    """Stage ``k``'s stance with its look-ahead knot unloading the site that the failed motion
    ``segment`` brings into the stage (see the module docstring), or None: no motion segment, the
    segment brings no contact stage ``k`` makes, or the rule was applied there already."""
    stage = stages[k]
    site = _segment_site(segment)
    if site is None or site not in stage.made or stage.meta.get("arrive_unloaded"):
        return None
    adaptation = Adaptation("arrive_unloaded", k, {}, why)
    out = list(stages)
    out[k] = replace(stage, meta={**stage.meta, "arrive_unloaded": [site],
                                  "adapted_from": _record(stage, adaptation, unloaded=[site])})
    return out, adaptation


def _key(c: ContactSpec) -> tuple[str, str]:
    return (c.site, c.surface)


#: a held contact whose on-surface or held rows a failed segment violates by more than this [m] is
#: one the segment needs off its place (via_stance releases it)
BLOCKING_HOLD_M = 1e-3


def blocking_holds(why: str, moving: str | None = None) -> list[str]:
    """The contact sites whose ``contact.<site>.on_surface`` / ``.held`` rows the failure text
    ``why`` lists as violated by more than BLOCKING_HOLD_M (the moving site left out), in order."""
    import re

    out = []
    for site, value in re.findall(r"contact\.(\w+)\.(?:on_surface|held)@k\d+\[\d+\] \(([-+.\deE]+)\)", why):
        if site != moving and site not in out and float(value) > BLOCKING_HOLD_M:
            out.append(site)
    return out


def via_stance(robot, stages: list[StageSpec], k: int, why: str, segment: str | None = None,
               environment=None):
    """The stages with an intermediate stance inserted before stage ``k`` (see the module
    docstring), or None: no motion segment, stage ``k`` is the first, the failed segment's limb
    leaves no contact and no held contact blocks it (nothing to lift: the intermediate stance
    would be the stage before). When stage ``k`` follows its own intermediate stance already, that
    stance is made again once (:func:`_remade_via`)."""
    site = _segment_site(segment)
    if site is None or k == 0:
        return None
    if stages[k - 1].meta.get("via_of") is not None:
        return _remade_via(robot, stages, k, why, site)
    return _inserted_via(robot, stages, k, why, site)


def _inserted_via(robot, stages: list[StageSpec], k: int, why: str, site: str, released: list | None = None,
                  remade: dict | None = None):
    """:func:`via_stance`'s stance before stage ``k`` for the failed move of ``site``; ``released``:
    the held contacts to lift with it (None: those the failure text ``why`` names)."""
    a, b = stages[k - 1], stages[k]
    a_keys, b_keys = {_key(c) for c in a.contacts}, {_key(c) for c in b.contacts}
    moves = limb_moves(robot, [c for c in a.contacts if _key(c) not in b_keys],
                       [c for c in b.contacts if _key(c) not in a_keys])
    i = next((j for j, (leave, arrive) in enumerate(moves)
              if (arrive is not None and arrive.site == site) or (arrive is None and leave.site == site)), None)
    if i is None:
        return None
    current, made = list(a.contacts), []
    for leave, arrive in moves[:i]:  # the moves the failed one comes after, done
        if leave is not None:
            current = [c for c in current if _key(c) != _key(leave)]
        if arrive is not None:
            current.append(arrive)
            made.append(arrive.site)
    leave = moves[i][0]
    if leave is not None:
        current = [c for c in current if _key(c) != _key(leave)]
    if released is None:
        released = blocking_holds(why, site)
    released = [s for s in released if any(c.site == s for c in current)]
    current = [c for c in current if c.site not in released]
    if not current or (leave is None and not released):  # nothing lifts: the stance before again
        return None
    name_b = b.name or f"stage{b.index}"
    lifted = ([leave.site] if leave is not None else []) + released
    adaptation = Adaptation("via_stance", k, {s: None for s in lifted}, why)
    record = {**adaptation.to_dict(), "inserted": True, "released": released,
              "contacts": [c.to_dict() for c in current]}
    if remade is not None:
        record["remade"] = remade
    via = StageSpec(k, tuple(current), tuple(made), f"{name_b}_via",
                    meta={"via_of": name_b, "later_made": list(b.made), "adapted_from": record})
    back = tuple(s for s in released if s in b.sites and s not in b.made)  # put back in stage k
    later = replace(b, made=tuple(s for s in b.made if s not in made) + back)
    out = list(stages[:k]) + [via, later] + list(stages[k + 1:])
    return [replace(st, index=j, name=st.name or f"stage{st.index}") for j, st in enumerate(out)], adaptation


def _remade_via(robot, stages: list[StageSpec], k: int, why: str, site: str):
    """Stage ``k``'s intermediate stance made again, or None. Its released contacts came from the
    worst-violated constraints at the iterate where one failed solve stopped; when the segment
    from it into stage ``k`` fails for the same limb with other held contacts blocking, the stance
    is made again releasing those instead (once: a remade stance is not remade). On the scaled
    0.362 m table the first failure of the right knee's swing names the left elbow at one budget
    and the right elbow and left hand at another (docs/motion.md)."""
    via, b = stages[k - 1], stages[k]
    if via.meta.get("via_of") != (b.name or f"stage{b.index}") or via.meta.get("adapted_from", {}).get("remade"):
        return None
    before = list(via.meta.get("adapted_from", {}).get("released", []))
    blocking = [s for s in blocking_holds(why, site) if any(c.site == s for c in via.contacts)]
    if not blocking:  # the contacts it released are not in it: named again, they block nothing new
        return None
    base = list(stages[:k - 1]) + [replace(b, made=tuple(via.meta.get("later_made", b.made)))] + list(stages[k + 1:])
    base = [replace(st, index=j) for j, st in enumerate(base)]
    return _inserted_via(robot, base, k - 1, why, site, released=blocking,
                         remade={"released_before": before, "blocking": blocking})


def step_up(robot, stages: list[StageSpec], k: int, why: str, segment: str | None = None,
            environment=None):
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


def elbows_up(robot, stages: list[StageSpec], k: int, why: str, segment: str | None = None,
              environment=None):
    """The elbows of stage ``k`` whose hand also holds the table lifted (the stage without them), or
    None when the stage has no elbow with its hand in contact."""
    stage = stages[k]
    hands = {robot.contact_site(c.site).chain: c for c in stage.contacts
             if robot.contact_site(c.site).kind == "surface" and c.site.endswith("_hand")}
    drop = [c for c in stage.contacts if c.site.endswith("_elbow") and robot.contact_site(c.site).chain in hands
            and hands[robot.contact_site(c.site).chain].surface == c.surface]
    if not drop:
        return None
    adaptation = Adaptation("elbows_up", k, {c.site: None for c in drop}, why)
    contacts = tuple(c for c in stage.contacts if c not in drop)
    made = tuple(s for s in stage.made if s not in {c.site for c in drop})
    out = list(stages)
    out[k] = replace(stage, contacts=contacts, made=made, meta={**stage.meta, "adapted_from": _record(stage, adaptation)})
    return out, adaptation


def limb_order(robot, stages: list[StageSpec], k: int, why: str, segment: str | None = None, environment=None):
    """Stage ``k`` with its arrivals in another order (see the module docstring), or None: no
    motion segment, the failed limb arrives at no contact the stage makes, the stage makes fewer
    than two, or the rule was applied there already."""
    site = _segment_site(segment)
    if site is None or k == 0:
        return None
    a, b = stages[k - 1], stages[k]
    a_keys = {_key(c) for c in a.contacts}
    slots = [j for j, c in enumerate(b.contacts) if _key(c) not in a_keys]  # the arrivals, in planning order
    order = [b.contacts[j].site for j in slots]
    if len(order) < 2 or site not in order or b.meta.get("limb_order"):
        return None
    rest = [s for s in order if s != site]
    new = rest + [site] if order[-1] != site else [site] + rest
    by_site = {b.contacts[j].site: b.contacts[j] for j in slots}
    contacts = list(b.contacts)
    for j, s in zip(slots, new):
        contacts[j] = by_site[s]
    adaptation = Adaptation("limb_order", k, {}, why, detail=f"arrivals {' -> '.join(order)} now {' -> '.join(new)}")
    out = list(stages)
    out[k] = replace(b, contacts=tuple(contacts), meta={**b.meta, "limb_order": new,
                                                        "adapted_from": _record(b, adaptation, order=new)})
    return out, adaptation


def move_target(robot, stages: list[StageSpec], k: int, why: str, segment: str | None = None, environment=None):
    """Stage ``k`` with the failed arrival's reference moved along its surface (see the module
    docstring), or None: no motion segment or environment, the failed limb arrives at no contact
    the stage makes, that contact has no reference (the planner chooses it), the stage before has
    no reference to move towards, the move stays under 1 mm inside the edges, or the rule was
    applied there already."""
    site = _segment_site(segment)
    if site is None or environment is None or k == 0 or site not in stages[k].made or stages[k].meta.get("moved_target"):
        return None
    stage = stages[k]
    c = stage.contact(site)
    towards = [x.reference for x in stages[k - 1].contacts if x.reference is not None]
    if c.reference is None or not towards:
        return None
    s = environment.surface(c.surface)
    old = np.asarray(c.reference, float)
    d = np.mean(towards, axis=0) - old
    d = d - (d @ s.normal) * s.normal  # along the surface
    if np.linalg.norm(d) < 1e-6:
        return None
    u, v, h = s.local(old + min(TARGET_SHIFT_M, float(np.linalg.norm(d))) * d / np.linalg.norm(d))
    lim = np.maximum(np.asarray(s.half_extent, float) - TARGET_INSET_M, 0.0)
    u, v = float(np.clip(u, -lim[0], lim[0])), float(np.clip(v, -lim[1], lim[1]))
    new = s.point + u * s.t1 + v * s.t2 + h * s.normal
    shift = new - old
    if np.linalg.norm(shift) < 1e-3:
        return None
    adaptation = Adaptation("move_target", k, {}, why,
                            detail=f"{site} target moved {100 * np.linalg.norm(shift):.1f} cm to {np.round(new, 3).tolist()}")
    extra = {"site": site, "from": old.tolist(), "to": new.tolist()}
    out = list(stages)
    for j in range(k, len(stages)):  # this stage and the later ones that still hold the contact there
        st = stages[j]
        held = next((x for x in st.contacts if _key(x) == _key(c)), None)
        if held is None or (j > k and site in st.made):
            break
        contacts = tuple(x if x is not held or x.reference is None else replace(x, reference=np.asarray(x.reference, float) + shift)
                         for x in st.contacts)
        meta = {**st.meta, "adapted_from": _record(st, adaptation, moved=extra)}
        if j == k:
            meta["moved_target"] = site
        out[j] = replace(st, contacts=contacts, meta=meta)
    return out, adaptation


#: The rules in the order they are tried: name -> function(robot, stages, k, why, segment,
#: environment=None) -> (stages, Adaptation) | None.
RULES = {"arrive_unloaded": arrive_unloaded, "via_stance": via_stance, "step_up": step_up, "elbows_up": elbows_up,
         "limb_order": limb_order, "move_target": move_target}


def adapt_stages(robot, stages: list[StageSpec], k: int, why: str, tried: set,
                 segment: str | None = None, phases: dict | None = None, environment=None) -> tuple | None:
    """The first rule of :data:`RULES` not in ``tried`` that applies to stage ``k``: (new stages,
    Adaptation), ``tried`` updated; None when no rule is left. ``segment``: the name of the failed
    motion segment (None: a stance failed); ``phases``: planner.phases (set: no via_stance, which
    renumbers the stages); ``environment``: the surfaces (move_target needs them). A failed
    segment whose worst constraints show a held contact that must leave its place
    (:func:`blocking_holds`) tries via_stance first."""
    names = list(RULES)
    if segment is not None and blocking_holds(why, _segment_site(segment)):
        names.insert(0, names.pop(names.index("via_stance")))  # a held contact is in the swing's way
    for name in names:
        rule = RULES[name]
        if name in tried:
            continue
        tried.add(name)
        if name == "via_stance" and phases:
            continue
        out = rule(robot, stages, k, why, segment, environment=environment)
        if out is not None:
            return out
    return None
