"""The motion between two consecutive stances as segments with a fixed contact set.

For stances k and k+1 (contact sets C_k, C_k+1): B = C_k \\ C_k+1 the contacts that break, M =
C_k+1 \\ C_k those that are made. Limb moves pair a breaking and a making site on one chain (a
foot leaving the floor while the knee of that leg goes onto the table is one move); the others
move alone. The segments, in order:

- ``shift`` (if B is not empty): the contacts of stance k held; at the last knot the forces of B
  are zero (the weight has left them);
- per limb move: ``swing``: the contacts not moving held (a contact that breaks in a later move of
  the pair is unloaded again at the segment's last knot, as at the shift's); the limb lifts off its old place along
  the surface normal (if it had one) and approaches its new place along the new normal, clear of
  the obstacles and of the other limbs; at the last knot the arriving site touches its target
  with no load; ``place`` (if the move makes a contact): the new contact held, its force zero at
  the first knot.

The last segment of a pair ends in stance k+1's posture; the other segment ends are solved with
the segment (free end knots).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from toolbox.scene.contacts import ContactSpec, limb_moves

__all__ = ["SegmentSpec", "pair_segments"]


@dataclass
class SegmentSpec:
    """One segment: its ``contacts`` (held all through), the site that ``moving`` (or None),
    the sites whose force is zero at the first knot (``load``) or at the last (``unload``),
    the site lifting off its old place (``lift``: (site, surface)) and the one arriving
    (``arrive``: (site, surface)); ``end``: the plan posture it ends in, or None (free end)."""

    name: str
    kind: str
    from_stance: str
    to_stance: str
    contacts: tuple[ContactSpec, ...]
    moving: str | None = None
    load: tuple[str, ...] = ()
    unload: tuple[str, ...] = ()
    lift: tuple[str, str] | None = None
    arrive: tuple[str, str] | None = None
    end: str | None = None
    meta: dict = field(default_factory=dict)

    @property
    def sites(self) -> tuple[str, ...]:
        return tuple(c.site for c in self.contacts)


def _key(c) -> tuple[str, str]:
    return (c.site, c.surface)


def pair_segments(robot, a_name: str, a_contacts, b_name: str, b_contacts) -> list[SegmentSpec]:
    """The segments from stance ``a`` to stance ``b`` (ContactSpecs of each)."""
    a_keys, b_keys = {_key(c) for c in a_contacts}, {_key(c) for c in b_contacts}
    breaking = [c for c in a_contacts if _key(c) not in b_keys]
    making = [c for c in b_contacts if _key(c) not in a_keys]
    segs: list[SegmentSpec] = []
    current = list(a_contacts)
    tag = f"{a_name}->{b_name}"
    if breaking:
        segs.append(SegmentSpec(f"{tag}/shift", "shift", a_name, b_name, tuple(current),
                                unload=tuple(c.site for c in breaking)))
    moves = limb_moves(robot, breaking, making)
    waiting = [leave for leave, _ in moves if leave is not None]  # unloaded by the shift, not lifted yet
    for i, (leave, arrive) in enumerate(moves):
        last = i == len(moves) - 1
        if leave is not None:
            current = [c for c in current if _key(c) != _key(leave)]
            waiting = [c for c in waiting if _key(c) != _key(leave)]
        # the contacts that break later in this pair end every segment before their own swing
        # unloaded again (the swing then starts in equilibrium without them)
        later = tuple(c.site for c in waiting)
        moving = arrive.site if arrive is not None else leave.site
        segs.append(SegmentSpec(f"{tag}/swing:{moving}", "swing", a_name, b_name, tuple(current), moving,
                                unload=later, lift=_key(leave) if leave is not None else None,
                                arrive=_key(arrive) if arrive is not None else None,
                                end=b_name if last and arrive is None else None))
        if arrive is not None:
            current = current + [arrive]
            segs.append(SegmentSpec(f"{tag}/place:{arrive.site}", "place", a_name, b_name, tuple(current), arrive.site,
                                    load=(arrive.site,), unload=later, end=b_name if last else None))
    if not segs:  # the same contacts: one segment moving the posture
        segs.append(SegmentSpec(f"{tag}/shift", "shift", a_name, b_name, tuple(current), end=b_name))
    elif segs[-1].end is None:
        segs[-1].end = b_name
    return segs
