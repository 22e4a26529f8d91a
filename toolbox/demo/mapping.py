"""Marker mapping: the toolbox's body-part names <- a recording's labels.

The toolbox names the body parts it uses (:data:`TOOLBOX_MARKERS`): the contact parts
(ankles, knees, wrists, elbows, mapped to contact sites by robot.yaml's
``demonstration_markers``) and the parts that draw the skeleton and give the base hint (hips,
shoulders, head). A side file's ``markers: {l_knee: LKNE, ...}`` renames the recording's labels
to these names when it is loaded (:func:`apply_mapping`); every other label is kept as it is.
:func:`suggest_mapping` proposes a mapping from a file's labels for the common conventions
(:mod:`toolbox.demo.conventions`: Vicon Plug-in Gait, CMU / BVH joint names, OptiTrack Motive
skeleton markers, ISB anatomical labels as in Qualisys' sets, Character Creator / iClone,
Mixamo, SMPL / AMASS, Xsens MVN, the Unreal mannequin, Rokoko), and :func:`side_file_skeleton` writes a side file to edit
(``climb demo map FILE``).
"""
from __future__ import annotations

import difflib
import warnings
from pathlib import Path

import numpy as np

from toolbox.errors import DemonstrationError
from toolbox.demo.model import MarkerData

__all__ = ["TOOLBOX_MARKERS", "CONVENTIONS", "apply_mapping", "suggest_mapping", "recording_labels",
           "side_file_skeleton", "did_you_mean"]

from toolbox.demo.conventions import CONVENTIONS, SIGNATURES, TOOLBOX_MARKERS, suggest_mapping  # noqa: F401


def did_you_mean(name: str, valid, n: int = 3) -> str:
    close = difflib.get_close_matches(str(name), [str(v) for v in valid], n=n, cutoff=0.5)
    return f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""


def apply_mapping(markers: MarkerData, mapping: dict, source: str, key: str = "markers") -> MarkerData:
    """Rename the recording's labels to body-part names: ``mapping`` is {body part: label}.

    A body part not in :data:`TOOLBOX_MARKERS`, a label the recording does not have, or a label
    given twice raises :class:`DemonstrationError` with "did you mean"; an unmapped label that
    already has a body part's name is replaced by the mapped one, with a warning."""
    if not mapping:
        return markers
    if not isinstance(mapping, dict):
        raise DemonstrationError(source, key, f"expected {{body part: label}}, got {type(mapping).__name__}")
    labels = markers.names
    used: dict[str, str] = {}
    for part, label in mapping.items():
        part, label = str(part), str(label)
        if part not in TOOLBOX_MARKERS:
            raise DemonstrationError(source, f"{key}.{part}", f"unknown body part{did_you_mean(part, TOOLBOX_MARKERS)}; "
                                                              f"expected one of {', '.join(TOOLBOX_MARKERS)}")
        if label not in markers.positions:
            raise DemonstrationError(source, f"{key}.{part}",
                                     f"label '{label}' is not in {markers.source}{did_you_mean(label, labels)}")
        if label in used:
            raise DemonstrationError(source, f"{key}.{part}", f"label '{label}' is already mapped to '{used[label]}'")
        used[label] = part
    pos: dict[str, np.ndarray] = {}
    for label, part in used.items():
        pos[part] = markers.positions[label]
    for label, arr in markers.positions.items():
        if label in used:
            continue
        if label in pos:
            warnings.warn(f"{markers.source}: marker '{label}' replaced by '{[k for k, v in used.items() if v == label][0]}' "
                          f"(mapped to '{label}' by {key})", stacklevel=2)
            continue
        pos[label] = arr
    return MarkerData(markers.times, pos, markers.rate_hz, markers.source, markers.other, markers.other_kinds)


def recording_labels(path: Path | str) -> list[str]:
    """Marker labels of any readable recording (C3D points, BVH joints, Motive CSV markers,
    MCAP markers), without reading the side file."""
    from toolbox.demo.model import FORMATS

    path = Path(path)
    fmt = FORMATS.get(path.suffix.lower())
    if fmt == "c3d":
        from toolbox.demo.c3d_io import c3d_labels

        return c3d_labels(path)
    if fmt == "bvh":
        from toolbox.demo.bvh import parse_bvh

        return parse_bvh(path).names
    if fmt == "motive-csv":
        from toolbox.demo.motive_csv import read_motive_csv

        return read_motive_csv(path).names
    if fmt == "mcap":
        from toolbox.demo.mcap_log import read_demo_mcap

        return read_demo_mcap(path).markers.names
    raise DemonstrationError(str(path), "format", f"unknown format {path.suffix!r}; expected one of "
                                                  f"{', '.join(sorted(FORMATS))}")


def _bvh_frame_lines(path: Path, labels: list[str]) -> list[str]:
    """Side-file lines for a BVH file's units and axes: inferred from the skeleton
    (:mod:`toolbox.demo.infer`), CMU's units for the CMU joint names, else placeholders."""
    from toolbox.demo.bvh import CMU_UNITS, bvh_positions, looks_like_cmu, parse_bvh
    from toolbox.demo.infer import infer_frame

    inf = infer_frame(bvh_positions(parse_bvh(path)), default_up="y")
    plain = lambda axis: axis.lstrip("+") if axis else None  # noqa: E731
    lines = ["# BVH files state neither units nor axes: metres per file unit (or mm, cm, m, in) and the",
             "# file's up and forward (climbing direction) axes."]
    if inf.units is not None:
        lines.append(f"units: {inf.units:.9g}   # inferred: {inf.unit_name}, the skeleton {inf.height_m:.2f} m tall")
    elif looks_like_cmu(labels):
        lines.append(f"units: {CMU_UNITS:.9f}   # the CMU skeleton's joints: CMU's 0.45 units per inch")
    else:
        lines.append("units: 1.0   # not inferred: no unit makes the skeleton 1.4-2.1 m tall; edit")
    lines.append(f"up_axis: {plain(inf.up)}   # inferred: the head highest, the feet lowest" if inf.up
                 else "up_axis: y   # not inferred (head or feet not found); edit")
    lines.append(f"forward_axis: {plain(inf.forward)}   # inferred from the travel or the facing" if inf.forward
                 else "forward_axis: z   # not inferred; edit")
    return lines


def side_file_skeleton(path: Path | str) -> tuple[str, dict[str, str], str]:
    """A side file (YAML text) to edit for ``path``: the suggested mapping, the axes and units
    the file does not state, placeholders for obstacles and tags. Returns (text, mapping,
    convention)."""
    import yaml

    path = Path(path)
    labels = recording_labels(path)
    mapping, conv = suggest_mapping(labels)
    missing = [p for p in TOOLBOX_MARKERS if p not in mapping]
    bvh = path.suffix.lower() == ".bvh"
    lines = [f"# Side file for {path.name} (written by `climb demo map`; edit, then keep it beside the recording",
             f"# as {path.name.rsplit('.', 1)[0]}.demo.yaml). Keys: docs/demonstrations.md.",
             f"# Marker mapping suggested from the {conv} convention: toolbox body part -> label in the file."
             if mapping else "# No known marker convention matched: map toolbox body parts to labels by hand."]
    if missing:
        lines.append(f"# Not found (map by hand if the file has them): {', '.join(missing)}")
    lines.append(yaml.safe_dump({"markers": mapping or {}}, sort_keys=False).rstrip())
    lines.append(f"# Labels in the file: {', '.join(labels[:60])}{' ...' if len(labels) > 60 else ''}")
    if bvh:
        lines += _bvh_frame_lines(path, labels)
    else:
        lines += ["# Axes and units are read from the file; uncomment to override.",
                  "# units: mm", "# up_axis: z", "# forward_axis: x"]
    lines += ["# Obstacles in the recording's frame after the axis change (x forward, y left, z up) [m]:",
              "floor_z: 0.0",
              "obstacles: []   # e.g. [{name: step1, center: [x, y, z], size: [depth, width, height]}]",
              "# Height [m] of each contact marker above the surface it touches:",
              yaml.safe_dump({"marker_offsets": {p: (0.07 if "ankle" in p else 0.03) for p in mapping
                                                 if p.split("_")[-1] in ("ankle", "knee", "wrist", "elbow")}},
                             sort_keys=False).rstrip(),
              "subject_height: 1.75", "events: []   # tags: climb demo tag FILE --out tags.yaml, then events: tags.yaml"]
    return "\n".join(lines) + "\n", mapping, conv
