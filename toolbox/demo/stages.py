"""Contact stages from tags: the paper's split of a recording at each new contact.

A stage starts at a group of "make" events (events closer than ``merge_window`` [s] count as one
tag) and lasts until the next group. Its contact set is the set of active contacts just after its
makes. Each contact's reference is the median of its marker in the obstacle frame over the part
of the stage during which that contact is held, less the marker's height above the surface
(``marker_offsets``), so the reference lies on the surface.
"""
from __future__ import annotations

import numpy as np

from toolbox.errors import DemonstrationError
from toolbox.demo.model import ContactEvent, ContactStage, Demonstration

__all__ = ["extract_stages"]


def _groups(events: list[ContactEvent], window: float) -> list[list[ContactEvent]]:
    makes = sorted((e for e in events if e.kind == "make"), key=lambda e: e.time)
    groups: list[list[ContactEvent]] = []
    for e in makes:
        if groups and e.time - groups[-1][0].time <= window:
            groups[-1].append(e)
        else:
            groups.append([e])
    return groups


def extract_stages(demo: Demonstration, events: list[ContactEvent] | None = None,
                   merge_window: float = 0.05) -> list[ContactStage]:
    events = list(demo.events if events is None else events)
    src = demo.markers.source
    if not events:
        raise DemonstrationError(src, "events", "no contact events: tag the recording first (climb demo tag)")
    demo.check_events(events)
    events.sort(key=lambda e: (e.time, e.kind != "break"))
    groups = _groups(events, merge_window)
    t = demo.markers.times
    origin = np.nanmedian(demo.obstacle_origin(), axis=0)
    active: dict[str, str] = {}
    stages: list[ContactStage] = []
    cursor = 0
    for k, group in enumerate(groups):
        t_start = group[0].time
        t_end = groups[k + 1][0].time if k + 1 < len(groups) else float(t[-1])
        while cursor < len(events) and events[cursor].time <= group[-1].time + 1e-12:
            e = events[cursor]
            if e.kind == "make":
                active[e.part] = e.surface
            elif e.part in active:
                del active[e.part]
            else:
                raise DemonstrationError(src, f"event break '{e.part}' at {e.time:.3f} s", "breaks a contact that was never made")
            cursor += 1
        if not active:
            raise DemonstrationError(src, f"stage {k} at {t_start:.3f} s", "has no contacts")
        broken = sorted({e.part for e in events[cursor:] if e.kind == "break" and e.time < t_end})
        refs = {}
        for part in sorted(active):
            release = min([e.time for e in events[cursor:] if e.part == part and e.kind == "break"] + [t_end])
            mask = (t >= t_start) & (t <= release)
            samples = demo.markers.marker(part)[mask] - origin
            if samples.size == 0 or np.all(np.isnan(samples)):
                raise DemonstrationError(src, f"stage {k} contact '{part}'",
                                         f"marker has no valid sample in [{t_start:.3f}, {release:.3f}] s")
            ref = np.nanmedian(samples, axis=0)
            ref[2] -= demo.marker_offsets.get(part, 0.0)
            refs[part] = ref
        stages.append(ContactStage(k, float(t_start), float(t_end), tuple(sorted(active)),
                                   {p: s for p, s in sorted(active.items())}, refs,
                                   made=tuple(sorted(e.part for e in group)), broken_before_next=tuple(broken)))
    return stages
